#!/usr/bin/env bash
# slurm-bake.sh - a sharded bake as a Slurm job array: N array tasks, each baking shard
# SLURM_ARRAY_TASK_ID of SLURM_ARRAY_TASK_COUNT, then a merge job that runs once they all
# succeeded (--dependency=afterok). The nodes need maskbake and the inputs under the same paths.
#
#   scripts/slurm-bake.sh [--dry-run] -n N --parts DIR --out DIR [--sbatch "ARGS"] -- BAKE_ARGS...
#
# --dry-run prints the sbatch commands and each array task's and the merge's maskbake command,
# and submits nothing. --sbatch passes more options to both sbatch calls (e.g. "-p farm -c 8").
# MASKBAKE names the binary (default: maskbake on PATH). Exit: 0 ok, 2 usage, else sbatch's.
# Inside a task the script runs itself with --task (SLURM_ARRAY_TASK_ID, _COUNT from Slurm).
set -euo pipefail
usage() { sed -n '2,12p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2; }
dry=0 task=0 n="" parts="" out="" extra=""
while [ $# -gt 0 ]; do
  case "$1" in
    --dry-run) dry=1; shift ;;
    --task) task=1; shift ;;
    -n) n="${2:-}"; shift 2 ;;
    --parts) parts="${2:-}"; shift 2 ;;
    --out) out="${2:-}"; shift 2 ;;
    --sbatch) extra="${2:-}"; shift 2 ;;
    --) shift; break ;;
    *) usage ;;
  esac
done
mb="${MASKBAKE:-maskbake}"

shard_command() { # K N
  printf '%q ' "$mb" bake "${bake_args[@]}" --out "$parts" --quiet --shard "$1/$2"; echo
}
merge_command() { # N
  local list=()
  for k in $(seq 1 "$1"); do list+=("$parts/part-$k-of-$1.json"); done
  printf '%q ' "$mb" merge "${list[@]}" --out "$out" --quiet; echo
}
bake_args=("$@")

if [ $task -eq 1 ]; then
  : "${SLURM_ARRAY_TASK_ID:?not inside a Slurm array task}" "${SLURM_ARRAY_TASK_COUNT:?}"
  [ -n "$parts" ] || usage
  if [ "${SLURM_ARRAY_TASK_ID}" = merge ]; then eval "$(merge_command "$SLURM_ARRAY_TASK_COUNT")"; exit; fi
  eval "$(shard_command "$SLURM_ARRAY_TASK_ID" "$SLURM_ARRAY_TASK_COUNT")"
  exit
fi

[[ "$n" =~ ^[1-9][0-9]*$ ]] && [ -n "$parts" ] && [ -n "$out" ] && [ $# -gt 0 ] || usage
self=$(cd "$(dirname "$0")" && pwd)/$(basename "$0")
# The array's tasks run this script again in task mode; the merge job sets the two variables
# itself, as a one-task "array" named merge.
array=(sbatch --parsable $extra --array="1-$n" --job-name=maskbake-shard --chdir="$PWD"
       --export="ALL,MASKBAKE=$mb" "$self" --task --parts "$parts" -- "$@")
merge=(sbatch --parsable $extra --dependency=afterok:JOBID --job-name=maskbake-merge --chdir="$PWD"
       --export="ALL,MASKBAKE=$mb,SLURM_ARRAY_TASK_ID=merge,SLURM_ARRAY_TASK_COUNT=$n"
       "$self" --task --parts "$parts" --out "$out" -- "$@")
if [ $dry -eq 1 ]; then
  printf '%q ' "${array[@]}"; echo
  for k in $(seq 1 "$n"); do printf 'task %d: ' "$k"; shard_command "$k" "$n"; done
  printf '%q ' "${merge[@]}"; echo
  printf 'merge: '; merge_command "$n"
  exit 0
fi
mkdir -p "$parts"
job=$("${array[@]}")
job=${job%%;*}
merge=("${merge[@]/afterok:JOBID/afterok:$job}")
"${merge[@]}"
