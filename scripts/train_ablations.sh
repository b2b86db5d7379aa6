#!/usr/bin/env bash
# The ablation table of issue 6 (`make ablations`): each part of X-MoGen switched off in turn,
# trained from the shipped bundle's other parts (`xmogen train --variant NAME --from BUNDLE`,
# models/variant_training.h), then `xmogen eval --table ablations` on the zoo's test and
# test_unseen splits.
#
#   [full gen] -> no_cgae gen -> no_mcm gen -> no_words gen -> no_morph ae -> mcm -> gen
#
# One stage after another, each as two data-parallel ranks of one LibTorch thread (README,
# "Training"), as `make model` trains its generator. On this 2-core machine two ranks make a
# generator step 1.2 steps/s, where the two one-thread lanes this script used to run made 0.37-0.42
# each: one 1,000-step generator takes ~14 min instead of ~42, and no_morph's autoencoder (the
# config's 16,000 steps whatever GEN_STEPS is, like the shipped one it is compared with) ~42 min.
# At the config's generator budget (5,000 steps) the five generators take about 6 h; GEN_STEPS=N
# trains every row's generator N steps instead, the full model's too (its other parts are the
# shipped ones), so the rows still differ only in the part switched off: GEN_STEPS=1000 trains in
# about 1 h 55 min and evaluates in about 20 min more. To leave a row out, touch its markers
# (work/ablations/NAME.done.STAGE).
#
# A rerun continues where it stopped: a finished stage is skipped (a marker beside its bundle),
# an interrupted one resumes from its last checkpoint (both ranks, same threads). Every bundle's
# manifest records the exact command, seed and git commit of each stage.
#
# usage: scripts/train_ablations.sh [BUILD]   (environment: XMOGEN_ABLATION_WORK=work folder,
#        default work/ablations; XMOGEN_DATA=zoo folder, default work/model/zoo20k, synthesised
#        as the recipe does when missing; GEN_STEPS=generator steps, default the config's;
#        XMOGEN=binary, default BUILD/app/xmogen; XMOGEN_ABLATION_PORT=the ranks' loopback port,
#        default 29510; and, so that a test can run it all with `tiny`: XMOGEN_ABLATION_FROM=the
#        bundle the variants start from and XMOGEN_ABLATION_EVALUATOR, default the shipped ones,
#        XMOGEN_ABLATION_CONFIG, default `default`, XMOGEN_ABLATION_REPEATS and
#        XMOGEN_ABLATION_TEXTS, default 10 and 128)
set -euo pipefail
build=${1:-build}
cd "$(dirname "$0")/.."
# shellcheck source=scripts/lib/ranks.sh
source scripts/lib/ranks.sh
repo=$PWD
xmogen=$(realpath "${XMOGEN:-$build/app/xmogen}")
work=${XMOGEN_ABLATION_WORK:-work/ablations}
mkdir -p "$work/logs"
work=$(realpath "$work")
logs=$work/logs
zoo=${XMOGEN_DATA:-work/model/zoo20k}
shipped=$(realpath "${XMOGEN_ABLATION_FROM:-$repo/resources/models/default}")
evaluator=$(realpath "${XMOGEN_ABLATION_EVALUATOR:-$repo/resources/models/evaluator}")
config=${XMOGEN_ABLATION_CONFIG:-default}
repeats=${XMOGEN_ABLATION_REPEATS:-10}
texts=${XMOGEN_ABLATION_TEXTS:-128}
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

# train NAME STAGE [ARGS...]: one stage into $work/NAME as two ranks, skipped when done, resumed
# when its run folder has a checkpoint. Rank 0 writes the bundle and logs to NAME.log, rank 1 to
# NAME.rank1.log.
train() {
  local name=$1 stage=$2 resume=() logs_of=()
  shift 2
  local out=$work/$name
  if [ -f "$out.done.$stage" ]; then
    say "$name $stage: done already, skipped"
    return
  fi
  [ -f "$out.runs/$stage/checkpoint.safetensors" ] && resume=(--resume)
  mapfile -t logs_of < <(rank_logs 2 "$logs/$name")
  say "$name $stage: training as two ranks (log ${logs_of[*]})"
  run_ranks 2 "${XMOGEN_ABLATION_PORT:-29510}" "$logs/$name" \
    "$xmogen" train "$stage" --data "$zoo" --out "$out" --config "$config" --seed 7 \
    --threads 1 "${resume[@]}" "$@" || {
    say "$name $stage: FAILED (the tail of ${logs_of[*]} is above)"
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

status=0
if [ -n "$gen_steps" ]; then
  # The full model at the same generator budget: the shipped parts, its generator trained again.
  [ -d "$work/full" ] || cp -r "$shipped" "$work/full"
  train full gen "${steps[@]}" || status=1
fi
[ $status -eq 0 ] && variant no_cgae gen "${steps[@]}" && variant no_mcm gen "${steps[@]}" &&
  variant no_words gen "${steps[@]}" && variant no_morph ae && variant no_morph mcm &&
  variant no_morph gen "${steps[@]}" || status=1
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
    --data "$zoo" --split "$split" --repeats "$repeats" --max-texts "$texts" --threads 1 \
    --json "$work/ablations_$split.json" >"$table.tmp" 2>"$logs/eval_$split.log" &&
    mv "$table.tmp" "$table"
}
say "eval test and test_unseen ($repeats repeats, $texts texts, one thread each)"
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
