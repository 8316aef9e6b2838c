#!/usr/bin/env bash
# Installs voltune's build and test dependencies from Debian 12 packages.
# Idempotent: packages already present are left as they are.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git
  libvulkan-dev vulkan-tools mesa-vulkan-drivers vulkan-validationlayers
  glslang-tools spirv-cross
  libglfw3-dev libglm-dev
  libzmq3-dev cppzmq-dev
  nlohmann-json3-dev catch2 libcli11-dev
  libteem-dev zlib1g-dev libstb-dev libpng-dev libpugixml-dev
  libimgui-dev xvfb xauth
  python3-numpy python3-matplotlib
  python3-vtk9  # scripts/bench-vs-vtk.py, run by the docs tests (docs/vtk-comparison.md)
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "install-deps: installing ${missing[*]}"
$SUDO apt-get update
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y --no-install-recommends "${missing[@]}"
