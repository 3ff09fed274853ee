#!/usr/bin/env bash
# Installs, with apt-get, exactly the Debian 12 packages that the build and the
# tests need -- only those missing. Silent when everything is present.
set -euo pipefail

PACKAGES=(
  # toolchain
  cmake g++ make pkg-config
  # libraries named by the design
  libeigen3-dev libbullet-dev libfcl-dev libosmesa6-dev
  libopencv-core-dev libopencv-imgproc-dev libopencv-imgcodecs-dev
  # configuration, CLI, tests, benchmarks
  libyaml-cpp-dev nlohmann-json3-dev libcli11-dev libgtest-dev libbenchmark-dev
  # trial videos (ffmpeg CLI; its ffprobe checks them in the tests)
  ffmpeg
  # notebooks (run under Debian's own python3)
  python3 python3-nbformat python3-nbconvert jupyter-nbconvert python3-ipykernel
  python3-matplotlib python3-pandas
  # the Slurm array job's test (tests/experiments/test_slurm.sh starts its own daemons)
  slurmctld slurmd munge slurm-client
  # the outputs' JSON Schemas, checked under Debian's python3 (tests/experiments/test_schemas.py)
  python3-jsonschema
  # the libFuzzer targets of tests/fuzz/ (clang's -fsanitize=fuzzer; its runtime is a
  # package of its own, which --no-install-recommends leaves out)
  clang-14 libclang-rt-14-dev
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
[ ${#missing[@]} -eq 0 ] && exit 0

echo "bootstrap: installing ${missing[*]}"
SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "bootstrap: done"
