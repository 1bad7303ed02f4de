#!/usr/bin/env bash
# Installs, from Debian's packages, whatever the build and tests need and the machine lacks.
# Idempotent: a package already installed is left alone; nothing runs apt when nothing is missing.
# Usage: toolchain/setup.sh [group...]   groups: core (default), all
set -euo pipefail

core_pkgs=(cmake make g++ libeigen3-dev libyaml-cpp-dev nlohmann-json3-dev libcli11-dev
           libbenchmark-dev rt-tests
           libgtest-dev libgmock-dev python3 python3-matplotlib python3-numpy)
can_pkgs=(clang libclang-rt-14-dev python3-can python3-canmatrix
          user-mode-linux kmod iproute2 can-utils)
# Cortex-M cross build and processor-in-the-loop under QEMU (issue 5); python3-yaml reads the
# scenario YAML when the PIL config header is generated.
mcu_pkgs=(gcc-arm-none-eabi libnewlib-arm-none-eabi libstdc++-arm-none-eabi-newlib qemu-system-arm
          python3-yaml)

want=("${core_pkgs[@]}" "${can_pkgs[@]}" "${mcu_pkgs[@]}")

missing=()
for p in "${want[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#want[@]} packages present"
  exit 0
fi

echo "setup: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
