#!/usr/bin/env bash
# The layering check passes on the tree and fails on each forbidden include.
set -uo pipefail
src=$1
check=$src/tools/check_layering.sh
"$check" "$src" || { echo "FAIL: the repository itself breaks the layering"; exit 1; }

tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
fails=0
expect_rejected() {  # lib file include
  rm -rf "$tmp/tree"; mkdir -p "$(dirname "$tmp/tree/$1/$2")"
  printf '#include "%s"\n' "$3" > "$tmp/tree/$1/$2"
  if "$check" "$tmp/tree" 2>/dev/null; then echo "FAIL: $1/$2 including $3 was accepted"; fails=$((fails+1));
  else echo "ok: $1 including $3 rejected"; fi
}
expect_accepted() {
  rm -rf "$tmp/tree"; mkdir -p "$(dirname "$tmp/tree/$1/$2")"
  printf '#include "%s"\n' "$3" > "$tmp/tree/$1/$2"
  if "$check" "$tmp/tree" >/dev/null 2>&1; then echo "ok: $1 including $3 accepted";
  else echo "FAIL: $1/$2 including $3 was rejected"; fails=$((fails+1)); fi
}
expect_rejected controller decide.cpp engine/world.h
expect_rejected controller decide.cpp fluid/fluid.h
expect_rejected controller decide.h scenes/phantom.h
expect_rejected robot kinematics.cpp engine/world.h
expect_rejected robot kinematics.cpp controller/controller.h
expect_rejected fluid solver.cpp scenes/phantom.h
expect_rejected fluid solver.cpp robot/ctcr_model.h
expect_rejected scenes phantom.cpp fluid/fluid.h
expect_rejected engine world.cpp controller/controller.h
expect_rejected engine world.cpp experiments/trial.h
expect_rejected robot kinematics.h btBulletDynamicsCommon.h
expect_rejected fluid fluid.h opencv2/core.hpp
expect_rejected controller vision.cpp fcl/fcl.h
expect_accepted controller vision.cpp robot/hybrid_ik.h
expect_accepted engine world.cpp fluid/fluid.h
expect_accepted robot tools/ctcr_fk.cpp tools/config/config.h
expect_rejected robot ik.cpp tools/config/config.h
echo "$fails layering cases failed"
[ "$fails" = 0 ]
