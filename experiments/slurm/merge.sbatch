#!/bin/bash
# The merge after an array job of table2.sbatch (submit.sh submits it with
# --dependency=afterok:<array job>, so it runs once every task has ended well):
# CTCR_OUT/shard-*/ -> CTCR_OUT/merged/ (trials.csv, summary.json, collisions.csv,
# report.txt and run.json with every shard's invocation). Environment as table2.sbatch;
# CTCR_SHARDS (the task count) makes it refuse to merge fewer shard folders.
#SBATCH --job-name=ctcr-merge
#SBATCH --cpus-per-task=1
#SBATCH --output=slurm-%x-%j.out
set -euo pipefail

out=${CTCR_OUT:-out/table2_slurm}
bin=${CTCR_BIN:-build/experiments/ctcr-suction}
shopt -s nullglob
shards=("$out"/shard-*/)
if [ ${#shards[@]} -eq 0 ] || { [ -n "${CTCR_SHARDS:-}" ] && [ ${#shards[@]} -ne "$CTCR_SHARDS" ]; }; then
  echo "merge.sbatch: ${#shards[@]} shard folders in $out, expected ${CTCR_SHARDS:-at least 1}" >&2
  exit 1
fi
exec "$bin" merge "$out/merged" "${shards[@]}"
