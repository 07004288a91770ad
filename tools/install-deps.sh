#!/usr/bin/env bash
# Installs everything envlight needs to build, test, fuzz and benchmark (`envlight bench`), from Debian 12
# packages only. Idempotent: packages already present are skipped, so a second run is fast.
set -euo pipefail

PKGS=(
  build-essential cmake ninja-build pkg-config git
  libvulkan-dev vulkan-validationlayers mesa-vulkan-drivers vulkan-tools glslang-tools
  libglfw3-dev libglm-dev libopenexr-dev libstb-dev nlohmann-json3-dev libcli11-dev
  libimgui-dev xvfb xauth
  libgtest-dev libgmock-dev
  libembree-dev
  libtinyobjloader-dev libtinygltf-dev
  libeigen3-dev
  python3-venv
  clang libclang-rt-14-dev
  python3 python3-venv python3-dev
)

missing=()
for p in "${PKGS[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PKGS[@]} packages present"
else
  echo "install-deps: installing ${missing[*]}"
  $SUDO apt-get update
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y --no-install-recommends "${missing[@]}"
fi

# The viewer compiles Dear ImGui's GLFW and Vulkan backends from the sources libimgui-dev ships
# under /usr/share/doc. Slim Debian images exclude /usr/share/doc from dpkg; bring them back.
b=/usr/share/doc/libimgui-dev/examples/backends/imgui_impl_vulkan.cpp
if [ ! -e "$b" ] && [ ! -e "$b.gz" ]; then
  echo "install-deps: restoring the Dear ImGui backend sources excluded from /usr/share/doc"
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y --reinstall \
    -o Dpkg::Options::="--path-include=/usr/share/doc/libimgui-dev/*" libimgui-dev
fi

# OpenUSD's own reader for the USD export's test (src/app/lights_cli_test.cpp runs
# tools/check_usd.py with it): usd-core from PyPI in a virtual environment under build/.
USD_VENV="$(cd "$(dirname "$0")/.." && pwd)/build/usd-venv"
if ! "$USD_VENV/bin/python3" -c "import pxr.Usd" 2>/dev/null; then
  echo "install-deps: usd-core into $USD_VENV"
  python3 -m venv "$USD_VENV"
  "$USD_VENV/bin/pip" install --quiet usd-core
fi
