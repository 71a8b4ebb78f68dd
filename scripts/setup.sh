#!/usr/bin/env bash
# Installs what emovae needs from Debian's packages (only what is missing), then configures and
# builds it in build/. Safe to run again.
#   scripts/setup.sh              Release build in build/
#   EMOVAE_WERROR=ON scripts/setup.sh   warnings are errors (CI)
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(cmake ninja-build g++ pkg-config libvulkan-dev libvulkan1 mesa-vulkan-drivers vulkan-validationlayers
          glslang-tools libglm-dev libeigen3-dev libgtest-dev libgmock-dev libbenchmark-dev libcli11-dev
          nlohmann-json3-dev libstb-dev libcairo2-dev fonts-dejavu-core chromium libopenblas0-pthread
          python3-dev pybind11-dev python3-numpy python3-pytest python3-pip python3-venv)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "installing: ${missing[*]}"
  sudo_cmd=""
  [ "$(id -u)" -ne 0 ] && sudo_cmd="sudo"
  $sudo_cmd apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DEMOVAE_WERROR="${EMOVAE_WERROR:-OFF}"
cmake --build build -j "$(nproc)"
