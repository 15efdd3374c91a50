#!/usr/bin/env bash
# Browser test of the report pages (ctest label "browser"): headless Chromium loads a synthetic
# episode page, experiment page and ablation page from disk and checks that
#   - each page's self-check passes and nothing was logged as an error (console, exceptions),
#   - the 3-D canvas is not blank (luminance variance of a screenshot of it),
#   - moving the slider (URL #t=...) moves the robot's drawn pose (robot-only screenshots differ).
# usage: browser_test.sh REPORT_FIXTURE WORKDIR [SPATIALCHAIN]   (with SPATIALCHAIN the pages
# are written by `spatialchain report`, else by the fixture)
set -euo pipefail
fixture=$1 work=$2 cli=${3:-}
here=$(cd "$(dirname "$0")" && pwd)
stats="python3 $here/png_stats.py"
rm -rf "$work" && mkdir -p "$work"

if ! command -v chromium >/dev/null; then
  echo "FAIL: chromium not found (Debian package chromium; scripts/install-deps.sh)"; exit 1
fi
if [ -n "$cli" ]; then
  "$fixture" episode "$work/episode" 200
  "$fixture" experiment "$work/experiment"
  "$cli" report "$work/episode"
  "$cli" report "$work/experiment"
  "$fixture" ablation "$work/ablation"
  "$cli" report "$work/ablation"
else
  "$fixture" episode "$work/episode" 200 --report
  "$fixture" experiment "$work/experiment" --report
  "$fixture" ablation "$work/ablation" --report
fi

chrome() {  # chrome LOG ARGS... : one headless run with its own profile
  local log=$1; shift
  local flags=(--headless --use-gl=swiftshader --enable-unsafe-swiftshader --hide-scrollbars
               --user-data-dir="$work/profile" --enable-logging=stderr --v=0
               --window-size=1280,800)
  if [ "$(id -u)" -eq 0 ]; then flags+=(--no-sandbox); fi
  timeout 150 chromium "${flags[@]}" "$@" 2>"$log"
}
fail() { echo "FAIL: $*"; exit 1; }

status_of() {  # status_of URL NAME: the page's #sc-status text after load
  chrome "$work/$2.log" --dump-dom "$1" >"$work/$2.html"
  python3 - "$work/$2.html" <<'PY'
import html, re, sys
m = re.search(r'<pre id="sc-status" data-state="(\w+)">(.*?)</pre>', open(sys.argv[1]).read(), re.S)
print(html.unescape(m.group(2)) if m else 'missing status element')
PY
}

check_page() {  # check_page URL NAME
  local s
  s=$(status_of "$1" "$2")
  echo "$s" >"$work/$2.status"
  echo "$2: $s"
  [[ $s == "ok "* ]] || fail "$2: page self-check did not pass"
  [[ $s == *" errors=0 "* ]] || fail "$2: errors were logged"
  # Console output of the page itself (Chromium's GL driver notes aside) is an error too.
  if grep "CONSOLE" "$work/$2.log" | grep -v "GL Driver Message" | grep -q .; then
    grep "CONSOLE" "$work/$2.log" | grep -v "GL Driver Message" | head -5
    fail "$2: console messages"
  fi
  if grep -q "Uncaught" "$work/$2.log"; then fail "$2: uncaught exception"; fi
}

ep="file://$work/episode/report.html"
check_page "$ep#t=2" episode
check_page "file://$work/experiment/report.html" experiment
s=$(cat "$work/episode.status")
rect=$(sed -n 's/.*viewer_rect=\([0-9,]*\).*/\1/p' <<<"$s")
[ -n "$rect" ] || fail "episode: no viewer_rect in the status"
ex=$(cat "$work/experiment.status")
links=$(sed -n 's/.* links=\([0-9]*\).*/\1/p' <<<"$ex")
[ "${links:-0}" -gt 0 ] || fail "experiment: no links to episode replays"
# The ablation page (hostile cell names included): a drawn chart per group, every cell listed.
check_page "file://$work/ablation/report.html" ablation
ab=$(cat "$work/ablation.status")
[[ $ab == *" groups=3 cells=12 charts=3 "* ]] || fail "ablation: expected 3 groups, 12 cells, 3 charts"
# Not blank: the full scene at t = 2 s.
chrome "$work/shot_full.log" --screenshot="$work/full.png" "$ep#t=2"
var=$($stats variance "$work/full.png" "$rect")
echo "3-D canvas luminance variance: $var"
python3 -c "import sys; sys.exit(0 if float('$var') > 50 else 1)" || fail "3-D canvas is blank"

# The slider moves the robot: only the robot drawn, fixed top camera, two times.
only="camera=top&hide=cloud,regions,obstacles,carrot,contacts,reference"
chrome "$work/shot_a.log" --screenshot="$work/a.png" "$ep#t=0&$only"
chrome "$work/shot_b.log" --screenshot="$work/b.png" "$ep#t=8&$only"
chrome "$work/shot_c.log" --screenshot="$work/c.png" "$ep#t=0&$only"
moved=$($stats diff "$work/a.png" "$work/b.png" "$rect")
same=$($stats diff "$work/a.png" "$work/c.png" "$rect")
echo "robot-only canvas: changed pixels t=0 vs t=8: $moved, t=0 vs t=0: $same"
python3 -c "import sys; sys.exit(0 if float('$moved') > 0.0005 and float('$same') < 0.0002 else 1)" \
  || fail "moving the slider did not change the robot's drawn pose (or rendering is not repeatable)"
echo "PASS"
