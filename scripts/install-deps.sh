#!/usr/bin/env bash
# Installs every Debian package the build and the tests need. Idempotent: packages already present
# are skipped, so a second run costs one dpkg query and no network.
set -euo pipefail

packages=(
  build-essential cmake ninja-build ccache pkg-config
  catch2 nlohmann-json3-dev
  wordnet-base wordnet-dev
  # Debian's LibTorch links libblas.so.3; without OpenBLAS it falls back to reference BLAS (10x slower).
  libopenblas0
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

if [ "$(id -u)" -ne 0 ]; then
  SUDO=sudo
else
  SUDO=
fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
