#!/usr/bin/env bash
# The main job (`make demo`): text -> motion with the shipped model (resources/models/default), for
# a person, a four-legged species of the table and a species the model never saw (the okapi: its
# skeleton comes from the CGAE prior). Writes out/NAME.glb (glTF 2.0), out/NAME.bvh, out/NAME.npy
# (joint positions, 20 fps) and out/NAME.gif (a preview), and prints what it wrote and how long
# each generation took.
#
# usage: scripts/demo.sh [BUILD]   (environment: XMOGEN=binary, default BUILD/app/xmogen;
#        XMOGEN_DEMO_OUT=output folder, default out; XMOGEN_DEMO_MODEL=bundle, default the shipped
#        one; XMOGEN_DEMO_THREADS=LibTorch threads, default all cores)
set -euo pipefail
build=${1:-build}
cd "$(dirname "$0")/.."
xmogen=${XMOGEN:-$build/app/xmogen}
out=${XMOGEN_DEMO_OUT:-out}
model=${XMOGEN_DEMO_MODEL:-resources/models/default}
threads=${XMOGEN_DEMO_THREADS:-$(nproc)}

if [ ! -f "$model/manifest.json" ]; then
  echo "demo: no model bundle at $model (the repository ships resources/models/default;" \
    "\`make model\` trains it again)" >&2
  exit 1
fi
mkdir -p "$out"

# name | species | seed | prompt. The seeds are fixed so the demo writes the same files each
# run; tests/app/demo_test.cpp checks that each motion does what its prompt says.
motions=(
  "person|human_adult_man|1|a person jumps twice and waves"
  "tiger|tiger|1|a tiger walks forward then turns left"
  "okapi|okapi|1|an okapi walks forward"
)

echo "demo: model $model ($(du -sh "$model" | cut -f1)), $threads threads"
total=0
for m in "${motions[@]}"; do
  IFS='|' read -r name species seed prompt <<<"$m"
  outs=()
  for ext in npy glb bvh gif; do outs+=(--out "$out/$name.$ext"); done
  log=$("$xmogen" generate "$prompt" --species "$species" --seed "$seed" --model "$model" \
    --threads "$threads" "${outs[@]}" 2>&1) || {
    echo "$log" >&2
    echo "demo: generating \"$prompt\" failed" >&2
    exit 1
  }
  seconds=$(sed -n 's/^generated 1 motion in \([0-9.]*\) s$/\1/p' <<<"$log")
  what=$(grep -o '[0-9]* frames ([0-9.]* s) of [^ ]*' <<<"$log" | head -1)
  printf 'demo: "%s" -> %s, %s; generated in %s s\n' "$prompt" "$name" "$what" "$seconds"
  total=$(awk -v a="$total" -v b="$seconds" 'BEGIN { print a + b }')
done
echo "demo: wrote"
for m in "${motions[@]}"; do
  name=${m%%|*}
  for ext in glb bvh gif npy; do
    printf '  %-24s %8s bytes\n' "$out/$name.$ext" "$(stat -c %s "$out/$name.$ext")"
  done
done
echo "demo: ${#motions[@]} motions generated in $total s in all (open the .glb in Blender or" \
  "three.js, the .bvh in any BVH player)"
