#!/usr/bin/env bash
# Installs every Debian package the build and the tests need. Idempotent: packages already present
# are skipped, so a second run costs one dpkg query and no network.
set -euo pipefail

packages=(
  build-essential cmake ninja-build ccache pkg-config
  catch2 nlohmann-json3-dev
  wordnet-base wordnet-dev
  # glTF export (core/gltf_export.cpp); Debian ships it as a shared library.
  libtinygltf-dev
  # The models (LibTorch, CPU build). It links libblas.so.3; without OpenBLAS it falls back to
  # reference BLAS, ten times slower.
  libtorch-dev libopenblas0
  # Writes the tiny TorchScript text tower the models tests load (tests/tools/make_text_tower.py,
  # run with Debian's /usr/bin/python3); those tests skip with a warning without it.
  python3-torch
  # c10d Gloo for data-parallel training (models/distributed.cpp): LibTorch's c10d headers
  # include <gloo/...>; without it training is single-process only.
  libgloo-dev
  # render/ (offscreen OpenGL previews): EGL's device platform with Mesa's llvmpipe driver, OSMesa
  # as the fallback, the GL 3.3 core header and glm. Without them previews are the software stick
  # figure.
  libegl-dev libegl-mesa0 libgl1-mesa-dri libosmesa6-dev libgl-dev libglm-dev
  # The studio (ui/, app/xmogen-studio): Dear ImGui 1.86 with its GLFW and OpenGL3 backends (it
  # links stb), GLFW 3, and Xvfb for the test that screenshots the real window.
  libimgui-dev libstb-dev libglfw3-dev xvfb xauth
  # The export tests import the .glb and .bvh files into Blender itself (tests/tools/
  # blender_pose.py, run headless); they skip with a warning without it.
  blender
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

# The Khronos glTF validator for the export tests runs on node; take Debian's nodejs/npm only
# when no node is installed (a nodesource node already brings its own npm).
if ! command -v node >/dev/null 2>&1; then
  missing+=(nodejs)
fi
if ! command -v npm >/dev/null 2>&1; then
  missing+=(npm)
fi

if [ "$(id -u)" -ne 0 ]; then
  SUDO=sudo
else
  SUDO=
fi
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
else
  echo "install-deps: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# npm gltf-validator and three (pinned in tests/tools/package-lock.json) into
# tests/tools/node_modules, where tests/tools/validate_gltf.mjs and threejs_pose.mjs find them.
# Skipped when both are installed; the glTF tests skip with a warning when they are absent, so a
# machine without network still runs every other test.
tools_dir="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)/tests/tools"
if [ -d "$tools_dir/node_modules/gltf-validator" ] && [ -d "$tools_dir/node_modules/three" ]; then
  echo "install-deps: gltf-validator and three present"
elif command -v npm >/dev/null 2>&1; then
  echo "install-deps: npm ci gltf-validator and three into $tools_dir/node_modules"
  npm ci --prefix "$tools_dir" --no-audit --no-fund || echo "install-deps: warning: npm ci failed; the glTF validation and three.js tests will be skipped"
fi
