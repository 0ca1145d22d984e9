#!/usr/bin/env bash
# Nightly dashboard run: see scripts/nightly.cmake for the steps and the environment it reads.
#   scripts/nightly.sh            build, unit tests, nightly sweep, report page, compare with the baseline
#   scripts/nightly.sh --submit   ... and submit to the CDash server of CTestConfig.cmake
set -euo pipefail
cd "$(dirname "$0")/.."
case "${1:-}" in
  "") ;;
  --submit) export DSPBENCH_SUBMIT=1 ;;
  -h|--help) sed -n '2,4p' "$0"; exit 0 ;;
  *) echo "nightly.sh: unknown argument '$1' (use --submit or nothing)" >&2; exit 2 ;;
esac
exec ctest -S scripts/nightly.cmake -VV
