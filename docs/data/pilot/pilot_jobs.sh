# Shared by the pilot scripts (sourced): runs `train_one TASK SEED DIR` (the script's own function, training into
# DIR) for every task x seed, JOBS at a time. A run that finished (DIR/summary.json) is skipped; a run trains into
# DIR.tmp and is moved into place only when it succeeds, without its checkpoints (moved to $CHECKPOINTS/RUN/ where
# CHECKPOINTS is set: the hand-off check loads them).
# Needs OUT, JOBS, SEEDS, TASKS and an exported train_one.
one() { # task seed
  local dir=$OUT/$1-s$2
  [ -f "$dir/summary.json" ] && return 0
  rm -rf "$dir.tmp"
  train_one "$1" "$2" "$dir.tmp" || { echo "$(date +%T) FAILED $1 seed $2 (left in $dir.tmp)"; return 1; }
  if [ -n "${CHECKPOINTS:-}" ]; then
    mkdir -p "$CHECKPOINTS/$(basename "$dir")" && mv "$dir.tmp"/*.safetensors "$CHECKPOINTS/$(basename "$dir")/"
  fi
  rm -f "$dir.tmp"/*.safetensors
  mv "$dir.tmp" "$dir"
  echo "$(date +%T) done $1 seed $2"
}
run_jobs() {
  export -f one train_one
  export OUT CHECKPOINTS
  for seed in $SEEDS; do
    for task in $TASKS; do echo "$task $seed"; done
  done | xargs -P "$JOBS" -L 1 bash -c 'one $0 $1'
}
