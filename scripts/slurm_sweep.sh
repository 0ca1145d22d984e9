#!/usr/bin/env bash
# Submit a dspbench sweep to Slurm: one job-array task per shard, all writing into one shared
# results directory, then a collect job that merges every finished cell into results.csv and
# writes the artefacts (it runs after the array, whatever its outcome: afterany).
#
#   scripts/slurm_sweep.sh --shards N --results DIR [--profile P] [--grid paper|FILE] [--only ARTEFACT]
#                          [--dspbench PATH] [--wait] [-- extra sbatch arguments]
#
# DIR must be on a file system every node sees. A shard that is killed or preempted loses at
# most the cell it was computing: resubmitting the same command skips every finished cell.
# Without Slurm, GNU parallel does the same on one or more machines:
#   parallel -j 2 dspbench sweep --grid paper --profile quick --results DIR --jobs 1 --quiet --shard {}/8 ::: $(seq 8)
#   dspbench sweep --grid paper --profile quick --results DIR --collect
set -euo pipefail

shards="" results="" profile="quick" grid="paper" only="" wait_flag="" dspbench=""
extra=()
while [ $# -gt 0 ]; do
  case "$1" in
    --shards) shards="$2"; shift 2 ;;
    --results) results="$2"; shift 2 ;;
    --profile) profile="$2"; shift 2 ;;
    --grid) grid="$2"; shift 2 ;;
    --only) only="$2"; shift 2 ;;
    --dspbench) dspbench="$2"; shift 2 ;;
    --wait) wait_flag="--wait"; shift ;;
    --) shift; extra=("$@"); break ;;
    -h|--help) sed -n '2,16p' "$0"; exit 0 ;;
    *) echo "slurm_sweep.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
[ -n "$shards" ] && [ "$shards" -ge 1 ] 2>/dev/null || { echo "slurm_sweep.sh: --shards N (N >= 1) is required" >&2; exit 2; }
[ -n "$results" ] || { echo "slurm_sweep.sh: --results DIR is required" >&2; exit 2; }
if [ -z "$dspbench" ]; then
  here="$(cd "$(dirname "$0")/.." && pwd)"
  dspbench="${DSPBENCH:-$here/build/dspbench}"
fi
[ -x "$dspbench" ] || { echo "slurm_sweep.sh: no dspbench executable at '$dspbench' (use --dspbench PATH)" >&2; exit 2; }
command -v sbatch >/dev/null || { echo "slurm_sweep.sh: sbatch not found (install slurm-client, or use GNU parallel, see --help)" >&2; exit 2; }

mkdir -p "$results/slurm"
results="$(cd "$results" && pwd)"
common=(--grid "$grid" --profile "$profile" --results "$results")
[ -n "$only" ] && common+=(--only "$only")
printf -v common_text '%q ' "${common[@]}"

array_id=$(sbatch --parsable --job-name=dspbench-sweep --array="1-$shards" --ntasks=1 --cpus-per-task=1 \
  --output="$results/slurm/shard_%a.out" "${extra[@]}" \
  --wrap "exec $(printf %q "$dspbench") sweep $common_text --jobs 1 --quiet --shard \${SLURM_ARRAY_TASK_ID}/$shards")
array_id="${array_id%%;*}"
echo "slurm_sweep: array job $array_id ($shards shards), results in $results"
collect_status=0
collect_id=$(sbatch --parsable --job-name=dspbench-collect --dependency="afterany:$array_id" --ntasks=1 \
  --cpus-per-task=1 --output="$results/slurm/collect.out" $wait_flag "${extra[@]}" \
  --wrap "exec $(printf %q "$dspbench") sweep $common_text --collect --quiet") || collect_status=$?
collect_id="${collect_id%%;*}"
echo "slurm_sweep: collect job $collect_id (after $array_id); log $results/slurm/collect.out"
if [ -n "$wait_flag" ]; then
  cat "$results/slurm/collect.out" 2>/dev/null || true
  exit "$collect_status"  # the collect step's status: 0, or 3 when finished cells are missing
fi
exit "$collect_status"
