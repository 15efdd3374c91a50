#!/usr/bin/env bash
# The README's two screenshots of an episode report, taken with headless Chromium:
# docs/report_replay.png (the 3-D replay) and docs/report_plots.png (the plots over time).
#   scripts/screenshots.sh [EPISODE_DIR] [TIME]
# EPISODE_DIR: an episode folder with replay.json (simulate --out); without one, the synthetic
# episode of the report tests (tests/report/report_fixture.cc) is written to out/screenshots/.
set -euo pipefail
cd "$(dirname "$0")/.."
dir=${1:-}
t=${2:-4}
if [ -z "$dir" ]; then
  cmake --build --preset release --target report_fixture >/dev/null
  dir=out/screenshots/episode
  build/release/tests/report/report_fixture episode "$dir" 240
fi
build/release/apps/spatialchain report "$dir" --out "$dir/report.html"
mkdir -p docs
page="file://$(cd "$dir" && pwd)/report.html"
flags=(--headless --use-gl=swiftshader --enable-unsafe-swiftshader --hide-scrollbars
       --user-data-dir="$(mktemp -d)" --window-size=1280,800)
if [ "$(id -u)" -eq 0 ]; then flags+=(--no-sandbox); fi
chromium "${flags[@]}" --screenshot="$PWD/docs/report_replay.png" "$page#t=$t" 2>/dev/null
chromium "${flags[@]}" --screenshot="$PWD/docs/report_plots.png" "$page#t=$t&view=plots" 2>/dev/null
echo "wrote docs/report_replay.png and docs/report_plots.png from $dir/report.html"
