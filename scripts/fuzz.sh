#!/usr/bin/env bash
# Builds the libFuzzer targets (preset fuzz: clang, ASan + UBSan) and runs each for a bounded
# time from its seed corpus. Fails on any crash, leak, sanitizer report, hang (> 5 s on one
# input) or memory blow-up (> 2 GB). Seeds: fuzz/corpus/<name>/ plus the shipped data/ and
# tests/data/ files, copied into build/fuzz/corpus/<name>/ (libFuzzer adds what it finds there;
# the repository stays unchanged). A finding is saved under build/fuzz/artifacts/<name>/.
#   FUZZ_SECONDS  time per target (default 45)    FUZZ_JOBS  targets run at once (default 2)
#   scripts/fuzz.sh [TARGET...]                    default: every target
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${FUZZ_SECONDS:-45}"
jobs="${FUZZ_JOBS:-2}"
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  targets=(urdf scenario pcd xyz region_json shape_spec steps_csv grid)
fi
bash scripts/install-deps.sh
if ! command -v clang++ >/dev/null; then
  echo "fuzz.sh: clang++ missing (Debian package clang)" >&2
  exit 1
fi
launcher=()
if command -v ccache >/dev/null; then
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
fi
cmake --preset fuzz "${launcher[@]}" >/dev/null
cmake --build --preset fuzz -j "${SC_JOBS:-$(nproc)}"

out=build/fuzz
seed() {  # seed NAME: fills $out/corpus/NAME
  local name=$1 dir=$out/corpus/$1
  mkdir -p "$dir"
  if [ -d "fuzz/corpus/$name" ]; then cp fuzz/corpus/"$name"/* "$dir"/; fi  # incl. past findings
  case $name in
    urdf)
      for u in data/robots/*.urdf; do
        cat "$u" > "$dir/$(basename "$u")"
        printf '\n---sidecar---\n' >> "$dir/$(basename "$u")"
        cat "${u%.urdf}.sidecar.yaml" >> "$dir/$(basename "$u")"
      done
      cp tests/data/*.urdf "$dir"/ ;;
    scenario) cp data/scenarios/*.yaml tests/data/*.yaml "$dir"/ ;;
    grid) cp data/ablations/*.yaml tests/data/*grid*.yaml "$dir"/ ;;
    steps_csv)  # first byte: the joint count (6: the gen3 arm of audit_board.yaml)
      for f in tests/data/*steps*.csv; do
        { printf '\x06'; cat "$f"; } > "$dir/$(basename "$f")"
      done ;;
  esac
}
run() {  # run NAME: one target, its log in $out/logs/NAME.log
  local name=$1
  mkdir -p "$out/artifacts/$name" "$out/logs"
  seed "$name"
  if ASAN_OPTIONS=detect_leaks=1:allocator_may_return_null=1 \
     LSAN_OPTIONS=suppressions=$PWD/fuzz/lsan.supp \
     UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
     "$out/fuzz/fuzz_$name" "$out/corpus/$name" -max_total_time="$seconds" -timeout=5 \
       -rss_limit_mb=2048 -error_exitcode=77 -timeout_exitcode=78 -print_final_stats=1 \
       -artifact_prefix="$out/artifacts/$name/" >"$out/logs/$name.log" 2>&1; then
    echo "fuzz $name: ok, $(grep -o 'stat::number_of_executed_units: *[0-9]*' \
      "$out/logs/$name.log" | grep -o '[0-9]*$') runs in ${seconds} s"
  else
    echo "fuzz $name: FAILED (log $out/logs/$name.log, input in $out/artifacts/$name/)" >&2
    tail -n 40 "$out/logs/$name.log" >&2
    return 1
  fi
}

status=0
pids=()
for t in "${targets[@]}"; do
  run "$t" &
  pids+=($!)
  if [ ${#pids[@]} -ge "$jobs" ]; then
    wait "${pids[0]}" || status=1
    pids=("${pids[@]:1}")
  fi
done
for p in "${pids[@]}"; do wait "$p" || status=1; done
exit $status
