#!/usr/bin/env bash
# The ablation table of issue 6 (`make ablations`): each part of X-MoGen switched off in turn,
# trained from the shipped bundle's other parts (`xmogen train --variant NAME --from BUNDLE`,
# models/variant_training.h), then `xmogen eval --table ablations` on the zoo's test and
# test_unseen splits.
#
#   lane 1: [full] -> no_cgae -> no_mcm -> no_words   (generator only)
#   lane 2: no_morph (ae -> mcm -> gen)
#
# no_morph's autoencoder trains the config's 16,000 steps whatever GEN_STEPS is, so its lane gets
# one generator and the other lane the rest: the two lanes then end close together.
#
# Two lanes of one LibTorch thread each, as in scripts/train_default_model.sh. Measured on the
# 2-core CI machine with both lanes busy: a generator step takes ~2.5 s (0.37-0.42 steps/s), an
# autoencoder step ~0.4 s, so at the config's generator budget (5,000 steps) lane 1's four
# generators take about 14 h. GEN_STEPS=N trains every row's generator N steps instead, the
# full model's too (its other parts are the shipped ones), so the rows still differ only in the
# part switched off: GEN_STEPS=1000 trains lane 1 in about 2 h 10 min with no_words (42 min) left out;
# lane 2 then takes longest (about 2 h 30 min: the AE below, then mcm and one generator), and
# the table's evaluation takes about 20 min more. To leave a row out, touch its marker
# (work/ablations/NAME.done.gen). The autoencoder of no_morph always trains the config's steps
# (16,000: about 1 h 45 min at ~0.4 s per step, twice the 53 min that 8,000 took), like the
# shipped one it is compared with.
#
# A rerun continues where it stopped: a finished stage is skipped (a marker beside its bundle),
# an interrupted one resumes from its last checkpoint. Every bundle's manifest records the exact
# command, seed and git commit of each stage.
#
# usage: scripts/train_ablations.sh [BUILD]   (environment: XMOGEN_ABLATION_WORK=work folder,
#        default work/ablations; XMOGEN_DATA=zoo folder, default work/model/zoo20k, synthesised
#        as the recipe does when missing; GEN_STEPS=generator steps, default the config's;
#        XMOGEN=binary, default BUILD/app/xmogen)
set -euo pipefail
build=${1:-build}
cd "$(dirname "$0")/.."
repo=$PWD
xmogen=$(realpath "${XMOGEN:-$build/app/xmogen}")
work=${XMOGEN_ABLATION_WORK:-work/ablations}
mkdir -p "$work/logs"
work=$(realpath "$work")
logs=$work/logs
zoo=${XMOGEN_DATA:-work/model/zoo20k}
shipped=$repo/resources/models/default
evaluator=$repo/resources/models/evaluator
gen_steps=${GEN_STEPS:-}
steps=()
[ -n "$gen_steps" ] && steps=(--steps "$gen_steps")

export XMOGEN_GIT_COMMIT=${XMOGEN_GIT_COMMIT:-$(git rev-parse HEAD 2>/dev/null || true)}
start=$(date +%s)
say() { echo "ablations: [$(($(date +%s) - start)) s] $*"; }

if [ ! -f "$zoo/species.json" ]; then
  say "synthesising the zoo into $zoo (the shipped model's: 20,000 clips, seed 7)"
  mkdir -p "$(dirname "$zoo")"
  "$xmogen" data synth --out "$zoo" --clips 20000 --seed 7 >"$logs/synth.log" 2>&1
fi
zoo=$(realpath "$zoo")

# train NAME STAGE [ARGS...]: one stage into $work/NAME, skipped when done, resumed when its run
# folder has a checkpoint.
train() {
  local name=$1 stage=$2 resume=()
  shift 2
  local out=$work/$name
  if [ -f "$out.done.$stage" ]; then
    say "$name $stage: done already, skipped"
    return
  fi
  [ -f "$out.runs/$stage/checkpoint.safetensors" ] && resume=(--resume)
  say "$name $stage: training (log $logs/$name.log)"
  "$xmogen" train "$stage" --data "$zoo" --out "$out" --config default --seed 7 --threads 1 \
    "${resume[@]}" "$@" >>"$logs/$name.log" 2>&1 || {
    say "$name $stage: FAILED (tail of $logs/$name.log:)"
    tail -5 "$logs/$name.log" >&2
    return 1
  }
  touch "$out.done.$stage"
  say "$name $stage: done"
}

variant() {  # variant NAME STAGE [ARGS...]
  local name=$1 stage=$2
  shift 2
  train "$name" "$stage" --variant "$name" --from "$shipped" "$@"
}

lane1() {
  if [ -n "$gen_steps" ]; then
    # The full model at the same generator budget: the shipped parts, its generator trained again.
    [ -d "$work/full" ] || cp -r "$shipped" "$work/full"
    train full gen "${steps[@]}"
  fi
  variant no_cgae gen "${steps[@]}" && variant no_mcm gen "${steps[@]}" &&
    variant no_words gen "${steps[@]}"
}
lane2() {
  variant no_morph ae && variant no_morph mcm && variant no_morph gen "${steps[@]}"
}
lane1 &
pid1=$!
lane2 &
pid2=$!
status=0
wait $pid1 || status=1
wait $pid2 || status=1
if [ $status -ne 0 ]; then
  echo "ablations: a stage failed; see $logs/*.log, then run this again to continue" >&2
  exit 1
fi

# The table: the full row is the shipped model, or its retrained twin at GEN_STEPS.
model=$shipped
[ -n "$gen_steps" ] && model=$work/full
evaluate() {  # evaluate SPLIT: the table as text and JSON, each written whole or not at all
  local split=$1 table=$work/ablations_$1.md
  "$xmogen" eval --table ablations --model "$model" --variants "$work" --evaluator "$evaluator" \
    --data "$zoo" --split "$split" --repeats 10 --max-texts 128 --threads 1 \
    --json "$work/ablations_$split.json" >"$table.tmp" 2>"$logs/eval_$split.log" &&
    mv "$table.tmp" "$table"
}
say "eval test and test_unseen (10 repeats, 128 texts, one thread each)"
evaluate test &
pid1=$!
evaluate test_unseen &
pid2=$!
wait $pid1 || status=1
wait $pid2 || status=1
if [ $status -ne 0 ]; then
  echo "ablations: an evaluation failed; see $logs/eval_*.log" >&2
  exit 1
fi
say "tables: $work/ablations_test.md, $work/ablations_test_unseen.md (and .json)"
