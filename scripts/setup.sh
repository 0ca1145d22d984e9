#!/usr/bin/env bash
# The two commands of the README, in one script.
#   scripts/setup.sh            install what is missing, build Release, run the README's NeedlePick
#                               comparison (grids/readme.toml, profile readme; DSPBENCH_ONLY picks
#                               paper artefacts instead) and its report page
#   scripts/setup.sh --test     install what is missing (chromium too, for the browser test), build
#                               with -DDSPBENCH_WERROR=ON, run `ctest -L unit`; then the same unit
#                               tests under ASan+UBSan with DSP_ASSERT armed (build-asan) and a fuzz
#                               smoke run of every parser (build-fuzz, clang++, DSPBENCH_FUZZ_SECONDS
#                               each, default 5); a summary at the end says what did not run
#   scripts/setup.sh --cluster  also install slurm-wlm, munge, parallel; build; run `ctest -L cluster`
# Both are idempotent: installed packages, a configured build and finished cells are skipped.
set -euo pipefail

cd "$(dirname "$0")/.."
mode=main
case "${1:-}" in
  "") ;;
  --test) mode=test ;;
  --cluster) mode=cluster ;;
  -h|--help) sed -n '2,9p' "$0"; exit 0 ;;
  *) echo "setup.sh: unknown argument '$1' (use --test, --cluster or nothing)" >&2; exit 2 ;;
esac

profile="${DSPBENCH_PROFILE:-quick}"
build_dir="${DSPBENCH_BUILD_DIR:-build}"
jobs="$(nproc)"

# Every dependency is a Debian package.
required=(cmake g++ make git pkg-config libbullet-dev libeigen3-dev libgtest-dev libbenchmark-dev
          libcli11-dev libfccp-dev nlohmann-json3-dev libtomlplusplus-dev)
optional=(gnuplot-nox)
if [ "$mode" = cluster ]; then required+=(slurm-wlm munge parallel python3); fi
if [ "$mode" = test ]; then
  required+=(clang libclang-rt-14-dev)  # libFuzzer and its runtime
  optional+=(chromium)                  # tests/report/page_test.cpp opens the page in it
fi

is_installed() { dpkg-query -W -f='${Status}' "$1" 2>/dev/null | grep -q "install ok installed"; }
as_root() { if [ "$(id -u)" -eq 0 ]; then "$@"; else sudo "$@"; fi; }

missing=()
for p in "${required[@]}"; do is_installed "$p" || missing+=("$p"); done
missing_optional=()
for p in "${optional[@]}"; do is_installed "$p" || missing_optional+=("$p"); done
if [ ${#missing[@]} -gt 0 ] || [ ${#missing_optional[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]} ${missing_optional[*]}"
  as_root apt-get update -qq
  if [ ${#missing[@]} -gt 0 ]; then
    as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}"
  fi
  # One at a time, so that one that cannot be installed does not keep the others out.
  for p in "${missing_optional[@]}"; do
    as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "$p" \
      || echo "setup: optional $p could not be installed"
  done
else
  echo "setup: all Debian packages present"
fi
not_installed=()
for p in "${optional[@]}"; do is_installed "$p" || not_installed+=("$p"); done
if ! is_installed gnuplot-nox; then echo "setup: gnuplot-nox is not installed; the report's figures will be skipped"; fi

if [ "$mode" = test ]; then
  # CI: a warning in our code fails the build (re-run every time, so an older build dir gets it too).
  cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE=Release -DDSPBENCH_PROFILE="$profile" -DDSPBENCH_WERROR=ON
elif [ ! -f "$build_dir/CMakeCache.txt" ]; then
  cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE=Release -DDSPBENCH_PROFILE="$profile"
fi
cmake --build "$build_dir" -j "$jobs"

if [ "$mode" = test ]; then
  unit_log="$build_dir/ctest-unit.log"
  ctest --test-dir "$build_dir" -L unit --output-on-failure -j "$jobs" | tee "$unit_log"
  # The same unit tests under AddressSanitizer + UndefinedBehaviorSanitizer (every library, test
  # and the dspbench executable the CLI tests run). Any report fails the run.
  asan_dir="${DSPBENCH_ASAN_BUILD_DIR:-build-asan}"
  t0=$(date +%s)
  if [ ! -f "$asan_dir/CMakeCache.txt" ]; then
    cmake -S . -B "$asan_dir" -DCMAKE_BUILD_TYPE=Release -DDSPBENCH_SANITIZE=ON -DDSPBENCH_PROFILE="$profile"
  fi
  cmake --build "$asan_dir" -j "$jobs"
  ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1" \
  UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1" \
    ctest --test-dir "$asan_dir" -L unit --output-on-failure -j "$jobs"
  echo "setup: sanitizer build and unit tests took $(( $(date +%s) - t0 ))s"
  # A fuzz smoke run of every parser (scripts/fuzz.sh SECONDS for a longer one).
  t0=$(date +%s)
  scripts/fuzz.sh "${DSPBENCH_FUZZ_SECONDS:-5}" "${DSPBENCH_FUZZ_BUILD_DIR:-build-fuzz}"
  echo "setup: fuzz build and smoke run took $(( $(date +%s) - t0 ))s"
  # What did not run, said last so that it is not lost in the logs above.
  echo "setup: summary"
  if grep -q "RendersInHeadlessChromium .*Passed" "$unit_log"; then
    echo "setup:   browser test ReportPage.RendersInHeadlessChromium ran in Chromium and passed"
  elif ! is_installed chromium; then
    echo "setup:   browser test ReportPage.RendersInHeadlessChromium did NOT run: chromium could not be installed"
  else
    echo "setup:   browser test ReportPage.RendersInHeadlessChromium did NOT run (see $unit_log)"
  fi
  for p in "${not_installed[@]}"; do echo "setup:   optional package $p is not installed"; done
elif [ "$mode" = cluster ]; then
  ctest --test-dir "$build_dir" -L cluster --output-on-failure
else
  # The laptop-sized default: NeedlePick, where the methods differ (grids/readme.toml: BC and DSP
  # on 100 clean episodes; Perturbed, DSP and clean only at Gaussian (25,25)) on the readme profile,
  # 17 minutes measured on 2 cores beside another run. DSPBENCH_ONLY=<artefact> runs one artefact of the paper grid on
  # DSPBENCH_PROFILE (default quick), DSPBENCH_ONLY=all every one (`--dry-run` tells the CPU-hours).
  if [ -z "${DSPBENCH_ONLY:-}" ]; then
    grid=readme; run_profile=readme; only_flag=()
  else
    grid=paper; run_profile="$profile"
    if [ "$DSPBENCH_ONLY" = all ]; then only_flag=(); else only_flag=(--only "$DSPBENCH_ONLY"); fi
  fi
  results="results/$run_profile"
  "$build_dir/dspbench" sweep --grid "$grid" "${only_flag[@]}" --profile "$run_profile" --results "$results" --jobs "$jobs"
  "$build_dir/dspbench" page --results "$results" --profile "$run_profile"
  echo "setup: tables are in $results/artefacts/, $results/tables/ and $results/report/tables/ (CSV and LaTeX);"
  echo "setup: the report page is $results/report/report.html; every row is in $results/results.csv"
fi
