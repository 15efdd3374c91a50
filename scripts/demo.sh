#!/usr/bin/env bash
# The main job on the default data: installs what is missing, builds, then runs the solver
# comparison and the closed-loop demo, printing the tables and writing a report to out/demo/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh release
exec build/release/apps/spatialchain demo --out out/demo "$@"
