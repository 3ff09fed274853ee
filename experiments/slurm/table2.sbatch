#!/bin/bash
# One task of an array job: shard $SLURM_ARRAY_TASK_ID of $SLURM_ARRAY_TASK_COUNT of a
# plan (Table II by default), into a folder of its own under CTCR_OUT. submit.sh submits
# it with the merge job (merge.sbatch) that waits for every task.
#
#   sbatch --array=0-7 experiments/slurm/table2.sbatch          # by hand, from the repo root
#   experiments/slurm/submit.sh experiments/table2.yaml out/t2 8  # with the merge
#
# Environment (sbatch passes the submitting shell's): CTCR_PLAN (plan files, space-
# separated; default experiments/table2.yaml), CTCR_OUT (default out/table2_slurm),
# CTCR_BIN (default build/experiments/ctcr-suction), CTCR_JOBS (trials side by side in
# a task; default 1), CTCR_COSTS_FROM (an earlier finished run directory whose wall times
# split the trials; every task must see the same one). Relative paths are from the
# folder the job was submitted in (Slurm's working directory).
#
# A task that is requeued or resubmitted goes on with --resume: the trials its folder
# already holds are not run again. The lookup-table cache (.cache/ctcr/) is relative to
# the working directory: on a cluster keep it on the shared file system.
#SBATCH --job-name=ctcr-shard
#SBATCH --cpus-per-task=2
#SBATCH --output=slurm-%x-%A_%a.out
set -euo pipefail

: "${SLURM_ARRAY_TASK_ID:?submit this script as an array job (sbatch --array=0-N)}"
: "${SLURM_ARRAY_TASK_COUNT:?submit this script as an array job (sbatch --array=0-N)}"
# Tasks numbered from 0 to COUNT-1 (an --array=0-N-1 without gaps or steps) make the
# shard index and count; anything else would leave trials out.
if [ "${SLURM_ARRAY_TASK_MIN:-0}" != 0 ] ||
   [ "${SLURM_ARRAY_TASK_MAX:-$((SLURM_ARRAY_TASK_COUNT - 1))}" != $((SLURM_ARRAY_TASK_COUNT - 1)) ]; then
  echo "table2.sbatch: submit with --array=0-$((SLURM_ARRAY_TASK_COUNT - 1)) (tasks 0..N-1)" >&2
  exit 2
fi

read -r -a plans <<<"${CTCR_PLAN:-experiments/table2.yaml}"
out=${CTCR_OUT:-out/table2_slurm}
bin=${CTCR_BIN:-build/experiments/ctcr-suction}
costs=()
[ -z "${CTCR_COSTS_FROM:-}" ] || costs=(--costs-from "$CTCR_COSTS_FROM")

k=$SLURM_ARRAY_TASK_ID
n=$SLURM_ARRAY_TASK_COUNT
echo "ctcr-shard: task $k of $n on $(hostname), job ${SLURM_ARRAY_JOB_ID:-?}: ${plans[*]} -> $out/shard-$k"
exec "$bin" run "${plans[@]}" --out "$out/shard-$k" --shard "$k/$n" --jobs "${CTCR_JOBS:-1}" \
  "${costs[@]}" --resume --progress lines
