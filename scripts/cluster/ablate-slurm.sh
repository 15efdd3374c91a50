#!/usr/bin/env bash
# Runs an ablation grid on a Slurm cluster: a job array with one shard per task, then a merge
# job that waits for the whole array (afterany: a failed task leaves its episodes missing, and
# the table says so). Resubmitting the same command resumes: every shard skips the episodes its
# folder already holds.
#
#   scripts/cluster/ablate-slurm.sh GRID OUT SHARDS [CPUS_PER_TASK] [-- EXTRA ablate OPTIONS]
#   e.g. scripts/cluster/ablate-slurm.sh data/ablations/design.yaml /scratch/design 40 4
#
# Environment: SPATIALCHAIN (the binary; default build/release/apps/spatialchain),
# SBATCH_ARGS (extra sbatch options, e.g. "--partition=cpu --time=04:00:00"), SBATCH (the
# sbatch command, e.g. a stand-in that prints its arguments and a job id).
set -euo pipefail

if [[ $# -lt 3 ]]; then
  sed -n '2,13p' "$0" | sed 's/^# \{0,1\}//'
  exit 2
fi
grid=$1 out=$2 shards=$3
cpus=${4:-1}
shift $(( $# >= 4 ? 4 : 3 ))
[[ ${1:-} == "--" ]] && shift
extra=("$@")
bin=${SPATIALCHAIN:-build/release/apps/spatialchain}
sbatch=${SBATCH:-sbatch}
read -r -a sbatch_args <<< "${SBATCH_ARGS:-}"

[[ $shards =~ ^[1-9][0-9]*$ ]] || { echo "SHARDS must be a positive integer, got '$shards'" >&2; exit 2; }
[[ $cpus =~ ^[1-9][0-9]*$ ]] || { echo "CPUS_PER_TASK must be a positive integer, got '$cpus'" >&2; exit 2; }
[[ -f $grid ]] || { echo "no grid file '$grid'" >&2; exit 2; }
# Fail here, not in 40 tasks: the grid and its overrides are checked before anything is queued.
"$bin" ablate --grid "$grid" --out "$out/shard-1" --check "${extra[@]}"
mkdir -p "$out/logs"

q() { local s; s=$(printf '%q ' "$@"); printf '%s' "${s% }"; }
array_cmd="$(q "$bin" ablate --grid "$grid" --jobs "$cpus" "${extra[@]}") --shard \${SLURM_ARRAY_TASK_ID}/$shards --out $(q "$out")/shard-\${SLURM_ARRAY_TASK_ID}"
array_id=$("$sbatch" --parsable "${sbatch_args[@]}" --job-name=sc-ablate --array=1-"$shards" \
  --cpus-per-task="$cpus" --output="$out/logs/shard-%a.log" --wrap="$array_cmd")
array_id=${array_id%%;*}  # --parsable prints "id[;cluster]"
merge_cmd="$(q "$bin" merge) $(q "$out")/shard-* $(q --out "$out/merged" --json)"
merge_id=$("$sbatch" --parsable "${sbatch_args[@]}" --job-name=sc-ablate-merge \
  --dependency=afterany:"$array_id" --output="$out/logs/merge.log" --wrap="$merge_cmd")
echo "submitted shards as job $array_id (1-$shards), merge as job ${merge_id%%;*}: $out/merged/table.md"
