#!/usr/bin/env bash
# The main job at this stage of the project: synthesise a small procedural-zoo dataset and print
# its summary. Later stages replace this with generation from the shipped model.
set -euo pipefail
build=${1:-build}
cd "$(dirname "$0")/.."
out=out/zoo-demo
mkdir -p out
"$build/app/xmogen" data synth --out "$out" --clips 300 --seed 1 --force
"$build/app/xmogen" data stats "$out"
echo
echo "demo: dataset in $out (joints/*.npy are float32 (T,25,3) positions, texts/*.txt captions)"
echo "demo: first captions:"
for f in "$out"/texts/00000{0,1,2}.txt; do sed -n 1p "$f"; done
