#!/bin/sh
# tools/setup.sh — install every build and test dependency on Debian 12 (idempotent), then
# configure and build into ./build. Used by both README commands and by .ci/run.
set -eu
cd "$(dirname "$0")/.."
PKGS="build-essential cmake pkg-config git clang clang-format libclang-rt-14-dev
  libvulkan-dev libvulkan-volk-dev mesa-vulkan-drivers vulkan-validationlayers vulkan-tools
  glslang-tools spirv-tools
  libmicrohttpd-dev libpng-dev libturbojpeg0-dev libopenexr-dev openexr libcjson-dev
  libcurl4-openssl-dev curl python3 ca-certificates libmeshoptimizer-dev"
missing=""
for p in $PKGS; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" ||
    missing="$missing $p"
done
if [ -n "$missing" ]; then
  SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  echo "setup: installing$missing"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends $missing
fi
BUILD_TYPE="${NC_BUILD_TYPE:-RelWithDebInfo}"
cmake -S . -B build -DCMAKE_BUILD_TYPE="$BUILD_TYPE" -DNC_WERROR=ON ${NC_CMAKE_ARGS:-} >/dev/null
cmake --build build -j"$(nproc)"
