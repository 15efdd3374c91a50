#!/usr/bin/env bash
# Benchmark (a figure, not a test): time to the first drawn frame of the episode report page for
# a long episode in headless Chromium (SwiftShader WebGL), from the page's own status line
# (first_frame_ms: navigation start → first frame, JSON parse and scene set-up included).
#   bench/report_first_frame.sh [TICKS (3000)] [RUNS (5)]
# Prints every run and the median; needs the release build (report_fixture, spatialchain).
set -euo pipefail
cd "$(dirname "$0")/.."
ticks=${1:-3000}
runs=${2:-5}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
build/release/tests/report/report_fixture episode "$work/episode" "$ticks" >/dev/null
build/release/apps/spatialchain report "$work/episode" --out "$work/episode/report.html" >/dev/null
size=$(du -k "$work/episode/report.html" | cut -f1)
flags=(--headless --use-gl=swiftshader --enable-unsafe-swiftshader --hide-scrollbars
       --window-size=1280,800)
if [ "$(id -u)" -eq 0 ]; then flags+=(--no-sandbox); fi
times=()
for ((i = 0; i < runs; ++i)); do
  # A fresh profile per run: no cache between runs.
  html=$(timeout 120 chromium "${flags[@]}" --user-data-dir="$work/profile$i" --dump-dom \
         "file://$work/episode/report.html" 2>/dev/null)
  ms=$(sed -n 's/.*first_frame_ms=\([0-9]*\).*/\1/p' <<<"$html" | head -1)
  [ -n "$ms" ] || { echo "run $i: no first_frame_ms in the page status" >&2; exit 1; }
  echo "run $i: first frame ${ms} ms"
  times+=("$ms")
done
median=$(printf '%s\n' "${times[@]}" | sort -n | awk '{a[NR]=$1} END {print (NR%2 ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2)}')
echo "episode of $ticks ticks, page ${size} kB: first frame median ${median} ms over $runs runs"
