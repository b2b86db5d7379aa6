#!/usr/bin/env bash
# The recipe of the shipped models (`make model`, issue 6): synthesises the procedural zoo
# (20,000 clips, every species and action, the five held-out species only in test_unseen), trains
# every stage of the `default` config and the evaluator, and installs the bundles as
# resources/models/default and resources/models/evaluator.
#
# The stages run in two lanes of one LibTorch thread each, because on a 2-core machine two
# one-thread jobs do more than one two-thread job (bench train gen: 61 samples/s at 1 thread,
# 38 at 2) and the stages below need none of each other's parts until gen:
#   lane 1: textenc -> cgae -> evaluator        lane 2: ae -> mcm
#   then:   gen (needs textenc, ae, mcm) as two data-parallel ranks of one thread each, which
#           run 2.1x the steps per second of one process (docs/PERFORMANCE.md) and are how the
#           shipped generator was trained (its manifest's stages.gen.ranks)
# Stages write into one bundle; each re-reads it under a lock when it writes (stage_training.cpp).
#
# Rerunning continues where it stopped: a finished stage (its part in the bundle) is skipped,
# an interrupted one resumes from its last checkpoint. Every bundle's manifest records the exact
# command, seed and git commit of each stage.
#
# usage: scripts/train_default_model.sh [BUILD]   (environment: XMOGEN_MODEL_WORK=work folder,
#        default work/model; XMOGEN=binary, default BUILD/app/xmogen; XMOGEN_NO_INSTALL=1 to stop
#        before copying into resources/models; XMOGEN_MODEL_CONFIG and XMOGEN_MODEL_CLIPS, default
#        `default` and 20000, so that a test can run the whole recipe with `tiny` on a small zoo)
set -euo pipefail
build=${1:-build}
cd "$(dirname "$0")/.."
# shellcheck source=scripts/lib/ranks.sh
source scripts/lib/ranks.sh
repo=$PWD
xmogen=$(realpath "${XMOGEN:-$build/app/xmogen}")
work=${XMOGEN_MODEL_WORK:-work/model}
config=${XMOGEN_MODEL_CONFIG:-default}
clips=${XMOGEN_MODEL_CLIPS:-20000}
mkdir -p "$work/logs"
work=$(realpath "$work")
zoo=$work/zoo20k
bundle=$work/default
evaluator=$work/evaluator
logs=$work/logs

commit=$(git rev-parse HEAD 2>/dev/null || true)
if [ -n "$commit" ] && [ -n "$(git status --porcelain --untracked-files=no 2>/dev/null)" ]; then
  echo "model: the checkout has uncommitted changes; the manifests will name $commit anyway" >&2
fi
export XMOGEN_GIT_COMMIT=${XMOGEN_GIT_COMMIT:-$commit}
start=$(date +%s)
say() { echo "model: [$(($(date +%s) - start)) s] $*"; }

if [ ! -f "$zoo/species.json" ]; then
  say "synthesising the zoo into $zoo"
  "$xmogen" data synth --out "$zoo" --clips "$clips" --seed 7 >"$logs/synth.log" 2>&1
fi

# train STAGE SEED [two]: one stage into the bundle, skipped when its part is there, resumed when
# its run folder has a checkpoint. With `two`, as two data-parallel ranks (README, "Training"):
# rank 0 writes the bundle and $logs/STAGE.log, rank 1 logs to STAGE.rank1.log, each rank keeps
# its own checkpoint so --resume works the same way; XMOGEN_MODEL_PORT picks the loopback port
# they meet on (default 29500).
train() {
  local stage=$1 seed=$2 ranks=1 resume=() logs_of=()
  [ "${3:-}" = two ] && ranks=2
  if [ -f "$bundle/$stage.safetensors" ]; then
    say "$stage: already trained, skipped"
    return
  fi
  [ -f "$bundle.runs/$stage/checkpoint.safetensors" ] && resume=(--resume)
  mapfile -t logs_of < <(rank_logs $ranks "$logs/$stage")
  say "$stage: training${3:+ as two ranks} (log ${logs_of[*]})"
  run_ranks $ranks "${XMOGEN_MODEL_PORT:-29500}" "$logs/$stage" \
    "$xmogen" train "$stage" --data "$zoo" --out "$bundle" --config "$config" --seed "$seed" \
    --threads 1 "${resume[@]}" || {
    say "$stage: FAILED (the tail of ${logs_of[*]} is above)"
    return 1
  }
  say "$stage: done"
}

train_evaluator() {
  local resume=()
  if [ -f "$evaluator/evaluator.safetensors" ]; then
    say "evaluator: already trained, skipped"
    return
  fi
  [ -f "$evaluator.runs/evaluator/checkpoint.safetensors" ] && resume=(--resume)
  say "evaluator: training (log $logs/evaluator.log)"
  run_ranks 1 "" "$logs/evaluator" "$xmogen" train evaluator --data "$zoo" --out "$evaluator" \
    --config "$config" --seed 11 --threads 1 "${resume[@]}" || {
    say "evaluator: FAILED (the tail of $logs/evaluator.log is above)"
    return 1
  }
  say "evaluator: done"
}

lane1() { train textenc 7 && train cgae 7 && train_evaluator; }
lane2() { train ae 7 && train mcm 7; }
lane1 &
pid1=$!
lane2 &
pid2=$!
status=0
wait $pid2 || status=1
if [ $status -eq 0 ]; then
  # gen needs textenc: wait for lane 1 to get past it (the evaluator may still be training).
  while [ ! -f "$bundle/textenc.safetensors" ] && kill -0 $pid1 2>/dev/null; do sleep 10; done
  if [ -f "$bundle/textenc.safetensors" ]; then train gen 7 two || status=1; else status=1; fi
fi
wait $pid1 || status=1
if [ $status -ne 0 ]; then
  echo "model: a stage failed; see $logs/*.log, then run this again to continue" >&2
  exit 1
fi
say "trained: $bundle and $evaluator"

[ "${XMOGEN_NO_INSTALL:-0}" = 1 ] && exit 0
if [ "$config" != default ]; then
  say "not installed: resources/models holds the \`default\` config's bundles, these are \`$config\`"
  exit 0
fi
# Install: copy next to the target, then swap, so resources/models never holds half a bundle.
install_bundle() {
  local from=$1 to=$2
  rm -rf "$to.new"
  mkdir -p "$(dirname "$to")"
  cp -r "$from" "$to.new"
  rm -rf "$to.old"
  [ -e "$to" ] && mv "$to" "$to.old"
  mv "$to.new" "$to"
  rm -rf "$to.old"
}
install_bundle "$bundle" "$repo/resources/models/default"
install_bundle "$evaluator" "$repo/resources/models/evaluator"
say "installed: resources/models/default ($(du -sh "$repo/resources/models/default" | cut -f1))," \
  "resources/models/evaluator ($(du -sh "$repo/resources/models/evaluator" | cut -f1))"
