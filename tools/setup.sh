#!/usr/bin/env bash
# Installs every Debian package Strata's build, demo and tests need.
# Idempotent: packages already present are skipped by apt. This script is the
# single source of truth for what a machine needs (README command 1, .ci/run).
set -euo pipefail

PACKAGES=(
  # toolchain
  build-essential cmake ninja-build ccache pkg-config git
  clang libclang-rt-14-dev            # libFuzzer target
  # design-card libraries
  libtet1.5-dev                        # TetGen
  libcgal-dev libgmp-dev libmpfr-dev   # CGAL (AABB tree, convex hull, Mesh_3 bench)
  libopenvdb-dev libboost-iostreams-dev libblosc-dev  # OpenVDB
  libceres-dev                         # Ceres (template fitting)
  libglm-dev                           # GLM
  libopenmesh-dev                      # OpenMesh (mesh I/O)
  libeigen3-dev libsuitesparse-dev libtbb-dev
  libgtest-dev libgmock-dev
  zlib1g-dev                           # PNG writer for the demo picture
  # real readers used by the round-trip tests
  python3 python3-vtk9 python3-openvdb gmsh tetgen
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#PACKAGES[@]} packages present"
  exit 0
fi
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
echo "setup: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "setup: done"
