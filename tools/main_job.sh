#!/usr/bin/env bash
# The main job behind `make run`: the paper's Table II at a setting that
# finishes in minutes on a 2-core machine -- one trial per scenario
# (placement 0, seed 1) of experiments/table2_quick.yaml (1 mm fluid particles,
# 60 s sim-time cap) -- then the report and the notebook.
# Arguments: BUILD_DIR OUT_DIR. The full 32-trial plan: see README.md.
set -euo pipefail
build=${1:-build}
out=${2:-out}
runner="$build/experiments/ctcr-suction"
mkdir -p "$out"
echo "== robot: tip poses of the reference joint rows (ctcr_fk; x y z mm, quaternion w x y z)"
"$build/robot/ctcr_fk" robot/data/reference_rows.txt | tee "$out/reference_tips.txt"
echo
echo "== Table II, quick setting: one closed-loop trial per scenario"
"$runner" run experiments/table2_quick.yaml --trials '*-p0-s1' --out "$out/table2_quick" \
  --jobs 2 --resume --progress auto --notebook
echo
echo "results: $out/table2_quick (trials.csv, summary.json, collisions.csv, report.txt, notebook.html)"
