# shellcheck shell=bash
# Sourced by the training scripts (train_default_model.sh, train_ablations.sh): how one stage is
# launched as N data-parallel ranks on this machine, written once.

# rank_logs N BASE: the log of each rank, one per line: BASE.log for rank 0 (which also writes the
# bundle), BASE.rankR.log for the others.
rank_logs() {
  local ranks=$1 base=$2 r
  echo "$base.log"
  for ((r = 1; r < ranks; r++)); do echo "$base.rank$r.log"; done
}

# run_ranks N PORT BASE COMMAND...: runs COMMAND as N processes, rank R appending to its log of
# `rank_logs N BASE`. With N > 1 each gets RANK, WORLD_SIZE and the loopback MASTER_ADDR:PORT the
# ranks meet on (models/distributed.h); with N = 1 none, so it trains as a single process. Waits for
# all of them and fails if any failed, printing the last lines of every log to stderr. Logs are
# appended, so a resumed stage keeps the record of the run it continues.
run_ranks() {
  local ranks=$1 port=$2 base=$3 r pids=() failed=0 logs_of=()
  shift 3
  mapfile -t logs_of < <(rank_logs "$ranks" "$base")
  for ((r = 0; r < ranks; r++)); do
    local rank_env=()
    ((ranks > 1)) && rank_env=(RANK="$r" WORLD_SIZE="$ranks" MASTER_ADDR=127.0.0.1 MASTER_PORT="$port")
    env "${rank_env[@]}" "$@" >>"${logs_of[$r]}" 2>&1 &
    pids+=($!)
  done
  for r in "${pids[@]}"; do wait "$r" || failed=1; done
  if ((failed)); then
    tail -n 5 "${logs_of[@]}" >&2
    return 1
  fi
}
