#!/usr/bin/env bash
# Runs every libFuzzer target of fuzz/ for SECONDS each (default 300; CI's smoke run uses 5).
#   scripts/fuzz.sh [SECONDS] [BUILD_DIR]     BUILD_DIR defaults to build-fuzz (configured here
#                                             with CXX=clang++ -DDSPBENCH_FUZZ=ON when missing)
#   DSPBENCH_FUZZ_ONLY=dataset scripts/fuzz.sh 3600     one target only
# Seeds come from fuzz/corpus/<target>/ (never written to); what the fuzzer finds goes to
# BUILD_DIR/fuzz-corpus/<target>/, kept between runs; a crashing input is saved as
# BUILD_DIR/fuzz-artifacts/<target>-crash-* and the script exits non-zero naming it.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-300}"
build="${2:-build-fuzz}"
case "$seconds" in ''|*[!0-9]*|0) echo "fuzz.sh: SECONDS must be a positive integer, got '$seconds'" >&2; exit 2 ;; esac
targets=(grid profile results dataset scores error_list filter_log filter_diagnosis reported)
if [ -n "${DSPBENCH_FUZZ_ONLY:-}" ]; then targets=("$DSPBENCH_FUZZ_ONLY"); fi

if [ ! -f "$build/CMakeCache.txt" ]; then
  command -v clang++ >/dev/null || { echo "fuzz.sh: clang++ not found (apt-get install clang libclang-rt-14-dev)" >&2; exit 2; }
  CXX=clang++ cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DDSPBENCH_FUZZ=ON -DBUILD_TESTING=OFF >/dev/null
fi
cmake --build "$build" -j "$(nproc)" --target $(printf 'fuzz_%s ' "${targets[@]}")

mkdir -p "$build/fuzz-artifacts"
failed=()
for t in "${targets[@]}"; do
  mkdir -p "$build/fuzz-corpus/$t"
  log="$build/fuzz-artifacts/$t.log"
  start=$(date +%s)
  if "$build/fuzz/fuzz_$t" -seed="${DSPBENCH_FUZZ_SEED:-1}" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=16384 \
       -artifact_prefix="$build/fuzz-artifacts/$t-" -print_final_stats=1 \
       "$build/fuzz-corpus/$t" "fuzz/corpus/$t" >"$log" 2>&1; then
    runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo '?')
    echo "fuzz: $t: $runs inputs in $(( $(date +%s) - start ))s, no crash (corpus $build/fuzz-corpus/$t)"
  else
    echo "fuzz: $t: FAILED, see $log:" >&2
    grep -E 'ERROR|SUMMARY|Test unit written' "$log" | head -5 >&2 || tail -20 "$log" >&2
    failed+=("$t")
  fi
done
if [ ${#failed[@]} -gt 0 ]; then echo "fuzz: crashes in ${failed[*]}" >&2; exit 1; fi
