#!/usr/bin/env bash
# The main job behind `make run`: the most complete end-to-end program the
# project has. Arguments: BUILD_DIR OUT_DIR.
set -euo pipefail
build=${1:-build}
out=${2:-out}
mkdir -p "$out"
if [ -x "$build/robot/ctcr_fk" ]; then
  echo "== ctcr_fk: tip poses of the reference joint rows (robot/data/reference_rows.txt)"
  echo "   columns: tip x y z [mm], quaternion w x y z"
  "$build/robot/ctcr_fk" robot/data/reference_rows.txt | tee "$out/reference_tips.txt"
  echo "wrote $out/reference_tips.txt"
else
  echo "main_job: no end-to-end program is built yet" >&2
  exit 1
fi
