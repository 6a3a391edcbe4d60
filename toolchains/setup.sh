#!/usr/bin/env bash
# Installs every Debian package motionflow needs. Idempotent: packages already present are skipped.
set -euo pipefail
PKGS=(
  build-essential cmake ninja-build pkg-config git
  libeigen3-dev catch2 libcli11-dev liburdfdom-dev liburdfdom-headers-dev
  cyclonedds-dev cyclonedds-tools openssl libssl-dev
  g++-aarch64-linux-gnu g++-arm-linux-gnueabihf
  gcc-arm-none-eabi libstdc++-arm-none-eabi-newlib libnewlib-arm-none-eabi
  qemu-user
  clang libclang-rt-14-dev valgrind gnuplot-nox ccache
)
PKGS_NORECOMMENDS=(qemu-system-arm)
missing=()
for p in "${PKGS[@]}" "${PKGS_NORECOMMENDS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#PKGS[@]}+${#PKGS_NORECOMMENDS[@]} packages present"
  exit 0
fi
echo "setup: installing ${missing[*]}"
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "setup: done"
