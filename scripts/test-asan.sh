#!/usr/bin/env bash
# The unit tests (label "unit") under AddressSanitizer + UBSan (preset asan).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh asan
ctest --preset asan -j "${SC_JOBS:-$(nproc)}" "$@"
