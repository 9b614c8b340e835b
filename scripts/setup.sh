#!/usr/bin/env bash
# Installs every Debian package maskbake needs to build, test and benchmark, and the npm
# packages of its test tools (the Khronos glTF validator). Idempotent: quick when all is there.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  build-essential cmake pkg-config git python3
  libembree-dev libopenmesh-dev libopenimageio-dev openimageio-tools
  libtinygltf-dev nlohmann-json3-dev libmeshoptimizer-dev libjansson-dev libcmocka-dev
  fonts-dejavu-core
)

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
# Node.js and npm run the glTF validator; any working node >= 18 will do.
need_node=0
command -v node >/dev/null 2>&1 && command -v npm >/dev/null 2>&1 || need_node=1

if [ ${#missing[@]} -gt 0 ] || [ $need_node -eq 1 ]; then
  [ $need_node -eq 1 ] && missing+=(nodejs npm)
  echo "setup: installing ${missing[*]}"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

if [ -f scripts/node/package.json ]; then
  if [ ! -d scripts/node/node_modules/gltf-validator ]; then
    echo "setup: installing the glTF validator (npm)"
    npm ci --prefix scripts/node --no-audit --no-fund --loglevel=error >/dev/null
  fi
fi
echo "setup: all dependencies present"
