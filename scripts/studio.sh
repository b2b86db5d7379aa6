#!/usr/bin/env bash
# `make studio`: opens xmogen-studio with the shipped model. Without a display (no DISPLAY or
# WAYLAND_DISPLAY: a server, CI) it runs headless instead: scripts/studio-first-run.script
# generates one motion and out/studio.png is a screenshot of the app.
#
# usage: scripts/studio.sh [BUILD] [xmogen-studio options...]
set -euo pipefail
build=${1:-build}
shift || true
cd "$(dirname "$0")/.."
studio=$build/app/xmogen-studio
if [ ! -x "$studio" ]; then
  echo "studio: $studio was not built (its libraries: scripts/install-deps.sh; then make build)" >&2
  exit 1
fi
if [ -n "${DISPLAY:-}" ] || [ -n "${WAYLAND_DISPLAY:-}" ]; then
  exec "$studio" "$@"
fi
mkdir -p out
echo "studio: no display; running headless (scripts/studio-first-run.script)"
# Its own project (out/studio.json), so a desktop session's autosave in the current folder
# is never touched.
"$studio" --headless --script scripts/studio-first-run.script --frames 30 \
  --project out/studio.json --screenshot out/studio.png "$@"
echo "studio: wrote out/studio.png (a screenshot) and out/studio.json (the project);" \
  "open the project in the app on a desktop: $studio --project out/studio.json"
