#!/bin/bash
# Submits a plan as an array job of N shards (table2.sbatch) and the merge job that
# waits for them (merge.sbatch); prints the two job ids. From the repository root:
#
#   experiments/slurm/submit.sh experiments/table2.yaml out/table2_slurm 16 [sbatch options...]
#
# The options (e.g. --partition=cpu --time=02:00:00) go to both sbatch calls and win over
# the scripts' #SBATCH lines. Results: OUT/merged/; each task's OUT/shard-K/.
set -euo pipefail
if [ $# -lt 3 ]; then
  sed -n '2,9p' "$0" >&2
  exit 2
fi
plan=$1 out=$2 n=$3
shift 3
case $n in '' | *[!0-9]* | 0) echo "submit.sh: N must be a positive integer, got '$n'" >&2; exit 2 ;; esac
here=$(cd "$(dirname "$0")" && pwd)
export CTCR_PLAN=$plan CTCR_OUT=$out CTCR_SHARDS=$n
array=$(sbatch --parsable --array=0-$((n - 1)) "$@" "$here/table2.sbatch")
array=${array%%;*}  # "id;cluster" on a federation
merge=$(sbatch --parsable --dependency=afterok:"$array" --kill-on-invalid-dep=yes "$@" "$here/merge.sbatch")
echo "array job $array ($n tasks), merge job ${merge%%;*}"
