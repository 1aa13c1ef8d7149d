#!/bin/bash
# Module pilot (issue 23): Rust SAC from scratch on each task's reach module (MODULE=pull-lever for the
# other one), the studies' settings (2 x 64, stable-baselines3's defaults, learning_starts 1000), STEPS
# (50 000) env steps, pilot seeds 100-104 (no study uses them), evaluation every EVAL_EVERY (5 000) steps
# with 20 deterministic episodes.
# Usage: [TASKS=...] [SEEDS=...] docs/data/pilot/reach_pilot.sh LABEL [BINARY]   (LABEL names the reach
# definition the binary was built with; docs/rewards.md, "Why a 5 cm ball", lists them)
# Raw metrics land in docs/data/pilot/MODULE/LABEL/TASK-sSEED/ (metrics.csv, summary.json, config.json).
set -euo pipefail
cd "$(dirname "$0")/../../.."   # the repository root
LABEL=$1
B=${2:-target/release/rapierworld}
MODULE=${MODULE:-reach}
STEPS=${STEPS:-50000}
EVAL_EVERY=${EVAL_EVERY:-5000}
OUT=docs/data/pilot/$MODULE/$LABEL
JOBS=${JOBS:-2}
SEEDS=${SEEDS:-100 101 102 103 104}
TASKS=${TASKS:-window-open window-close drawer-open drawer-close}
jobs_list() {
  for seed in $SEEDS; do
    for task in $TASKS; do echo "$task $seed"; done
  done
}
one() { # task seed
  local dir=$OUT/$1-s$2
  [ -f "$dir/summary.json" ] && return 0
  rm -rf "$dir.tmp"
  RAYON_NUM_THREADS=1 "$B" train --agent sac --task "$1" --module "$MODULE" --steps "$STEPS" --seed "$2" \
    --out "$dir.tmp" --net-arch 64,64 --learning-starts 1000 --eval-every "$EVAL_EVERY" --eval-episodes 20 \
    --checkpoint-every "$STEPS" --quiet || { echo "$(date +%T) FAILED $1 seed $2 (left in $dir.tmp)"; return 1; }
  rm -f "$dir.tmp"/*.safetensors
  mv "$dir.tmp" "$dir"
  echo "$(date +%T) done $1 seed $2"
}
export -f one; export OUT B MODULE STEPS EVAL_EVERY
jobs_list | xargs -P "$JOBS" -L 1 bash -c 'one $0 $1'
