#!/usr/bin/env bash
# Installs relray's build and test dependencies from Debian bookworm's packages.
# Run as root (or with sudo available). Safe to run again: apt-get skips what is there.
set -euo pipefail
packages=(
  build-essential cmake pkg-config
  libembree-dev libtbb-dev libglm-dev nlohmann-json3-dev libcli11-dev
  libopenimageio-dev libopenexr-dev libopencolorio-dev
  libgtest-dev libbenchmark-dev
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
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
