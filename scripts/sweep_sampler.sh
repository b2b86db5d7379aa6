#!/usr/bin/env bash
# A sweep of the sampler's settings (classifier-free guidance and its schedule, initial-noise
# temperature, masked-generation iterations) with `xmogen eval` on the zoo's VALIDATION clips:
# the settings a bundle ships with are chosen here, then reported once on test and test_unseen,
# so the test splits never pick them.
#
# Each point is one `xmogen eval --split val` run; its table is written as text and JSON
# (atomically) under the sweep folder, and a rerun skips the points already there. The summary
# at the end lists every point's model row (line 4, under the Real row) beside the Real row.
#
# usage: scripts/sweep_sampler.sh [BUILD]
#   environment (defaults in brackets):
#     XMOGEN_DATA  zoo folder [work/model/zoo20k]      MODEL      bundle [resources/models/default]
#     SWEEP_OUT    results folder [work/sweep]          EVALUATOR  [resources/models/evaluator]
#     GUIDANCE     guidance weights ["1.5 2 3 4"]       TEMPERATURE  noise scales ["1"]
#     ITERATIONS   masked iterations ["10"]             REPEATS [3]   MAX_TEXTS [128]
#     SCHEDULES    guidance schedules ["constant"]      (constant | linear, models/sampler.h)
#     JOBS         points evaluated at once, one thread each [nproc]
set -euo pipefail
build=${1:-build}
cd "$(dirname "$0")/.."
xmogen=$(realpath "${XMOGEN:-$build/app/xmogen}")
zoo=${XMOGEN_DATA:-work/model/zoo20k}
model=${MODEL:-resources/models/default}
evaluator=${EVALUATOR:-resources/models/evaluator}
out=${SWEEP_OUT:-work/sweep}
jobs=${JOBS:-$(nproc)}
repeats=${REPEATS:-3}
max_texts=${MAX_TEXTS:-128}
if [ ! -f "$zoo/species.json" ]; then
  echo "sweep: no dataset at $zoo (xmogen data synth --out $zoo --clips 20000 --seed 7)" >&2
  exit 2
fi
mkdir -p "$out"

point() {  # point G T I S: one evaluation, skipped when its table exists
  local name="g$1_t$2_i$3" table
  [ "$4" = constant ] || name="${name}_$4"  # the constant schedule keeps the older points' names
  table=$out/$name.md
  [ -f "$table" ] && return 0
  "$xmogen" eval --data "$zoo" --model "$model" --evaluator "$evaluator" --split val \
    --repeats "$repeats" --max-texts "$max_texts" --threads 1 \
    --guidance "$1" --temperature "$2" --iterations "$3" --guidance-schedule "$4" \
    --json "$out/$name.json" >"$table.tmp" 2>"$out/$name.log" && mv "$table.tmp" "$table" || {
    echo "sweep: $name FAILED (see $out/$name.log)" >&2
    return 1
  }
  echo "sweep: $name done"
}

status=0
for g in ${GUIDANCE:-1.5 2 3 4}; do
  for t in ${TEMPERATURE:-1}; do
    for i in ${ITERATIONS:-10}; do
      for s in ${SCHEDULES:-constant}; do
        while [ "$(jobs -rp | wc -l)" -ge "$jobs" ]; do wait -n || status=1; done
        point "$g" "$t" "$i" "$s" &
      done
    done
  done
done
while [ "$(jobs -rp | wc -l)" -gt 0 ]; do wait -n || status=1; done

# The summary: the header and Real row once, then each point's model row under its name.
first=$(ls "$out"/*.md 2>/dev/null | head -1)
[ -n "$first" ] || exit 1
sed -n '1,3p' "$first"
for table in "$out"/*.md; do
  printf '%-23s %s\n' "$(basename "$table" .md)" "$(sed -n 4p "$table")"
done
exit $status
