#!/usr/bin/env bash
# Installs the Debian 12 packages tubebed needs, and nothing when all are present.
# Usage: jobs/install-deps.sh [--test]   (--test adds what the test suite needs)
# As a non-root user (a cluster login) it prints the one apt-get line to ask for and exits 1.
set -euo pipefail

packages=(
  build-essential cmake pkg-config
  openmpi-bin libopenmpi-dev
  petsc-dev libhdf5-openmpi-dev libmetis-dev
  libeigen3-dev libyaml-cpp-dev libblas-dev libopenblas0-serial
  python3-numpy python3-h5py python3-matplotlib
)
test_packages=(libgtest-dev python3-pytest shellcheck clang-format paraview python3-paraview
  slurm-wlm munge)

want=("${packages[@]}")
for arg in "$@"; do
  case "$arg" in
    --test) want+=("${test_packages[@]}") ;;
    -h|--help) sed -n '2,4p' "$0"; exit 0 ;;
    *) echo "install-deps.sh: unknown option '$arg' (allowed: --test)" >&2; exit 2 ;;
  esac
done

missing=()
for pkg in "${want[@]}"; do
  status=$(dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null || true)
  [[ "$status" == "install ok installed" ]] || missing+=("$pkg")
done

if [[ ${#missing[@]} -eq 0 ]]; then
  exit 0
fi

line="apt-get install -y --no-install-recommends ${missing[*]}"
if [[ $(id -u) -ne 0 ]]; then
  echo "tubebed needs these Debian packages, which are not installed:" >&2
  echo "  sudo $line" >&2
  echo "(or, on a cluster without Debian, see README.md, 'Building on a cluster')" >&2
  exit 1
fi

echo "installing: ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
# shellcheck disable=SC2086
apt-get install -y -qq --no-install-recommends "${missing[@]}"
