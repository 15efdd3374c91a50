#!/usr/bin/env bash
# Benchmark (a figure, not a test): time to the first drawn frame of the episode report page for
# a long episode in headless Chromium (SwiftShader WebGL), from the page's own status line
# (first_frame_ms: navigation start → first frame, scene set-up included; complete_ms: the
# bulky streams and the plots are in too; jump_ms: median / max of 20 slider jumps over the
# episode, URL option jumps=20, timed after complete_ms).
#   bench/report_first_frame.sh [TICKS (3000)] [RUNS (5)]
# Prints every run and the medians; needs the release build (report_fixture, spatialchain).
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
median() { sort -n | awk '{a[NR]=$1} END {print (NR%2 ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2)}'; }
times=() completes=() jumps=()
for ((i = 0; i < runs; ++i)); do
  # A fresh profile per run: no cache between runs.
  html=$(timeout 120 chromium "${flags[@]}" --user-data-dir="$work/profile$i" --dump-dom \
         "file://$work/episode/report.html#jumps=20" 2>/dev/null)
  field() { sed -n "s/.*[ >]$1=\([0-9./]*\).*/\1/p" <<<"$html" | head -1; }
  ms=$(field first_frame_ms) complete=$(field complete_ms) jump=$(field jump_ms)
  [ -n "$ms" ] || { echo "run $i: no first_frame_ms in the page status" >&2; exit 1; }
  echo "run $i: first frame ${ms} ms, complete ${complete} ms, slider jump median/max ${jump} ms"
  times+=("$ms") completes+=("$complete") jumps+=("${jump%%/*}")
done
median=$(printf '%s\n' "${times[@]}" | median)
echo "episode of $ticks ticks, page ${size} kB: first frame median ${median} ms over $runs runs" \
     "(complete $(printf '%s\n' "${completes[@]}" | median) ms," \
     "slider jump $(printf '%s\n' "${jumps[@]}" | median) ms)"
