#!/bin/bash
# Learning parity of two builds of the agents (a kernel change changes rounding and the noise stream): Rust SAC
# 2 x 64 with stable-baselines3's defaults and learning_starts 1000 on the default model, seeds 100-109 (no study
# uses them), one thread per run, JOBS runs at a time:
#   drawer-close, the whole task, 30 000 env steps, 20 evaluation episodes every 2 500;
#   window-close's reach module (module version v3), 50 000 env steps, 20 episodes every 5 000 (the settings of
#   docs/data/pilot/reach/v2-cost-terminal, whose window-close runs are the committed build's before this change).
# Usage: docs/data/benchmarks/kernel/parity.sh LABEL BINARY   (raw metrics in docs/data/benchmarks/kernel/LABEL/)
# Then: python docs/data/benchmarks/kernel/parity.py
set -euo pipefail
cd "$(dirname "$0")/../../../.."   # the repository root
LABEL=$1
B=$2
JOBS=${JOBS:-2}
SEEDS=${SEEDS:-100 101 102 103 104 105 106 107 108 109}
WHAT=${WHAT:-task reach}
train_one() { # task seed dir
  mkdir -p "$3"
  if [ "$1" = drawer-close ]; then
    RAYON_NUM_THREADS=1 "$B" train --agent sac --task drawer-close --steps 30000 --seed "$2" --out "$3" \
      --net-arch 64,64 --learning-starts 1000 --eval-every 2500 --eval-episodes 20 --checkpoint-every 30000 \
      2> "$3/progress.log"
  else
    RAYON_NUM_THREADS=1 "$B" train --agent sac --task window-close --module reach --module-version v3 \
      --steps 50000 --seed "$2" --out "$3" --net-arch 64,64 --learning-starts 1000 --eval-every 5000 \
      --eval-episodes 20 --checkpoint-every 50000 2> "$3/progress.log"
  fi
}
export B
export -f train_one
for what in $WHAT; do
  if [ "$what" = task ]; then TASKS=drawer-close; OUT=docs/data/benchmarks/kernel/$LABEL/task; fi
  if [ "$what" = reach ]; then TASKS=window-close; OUT=docs/data/benchmarks/kernel/$LABEL/reach; fi
  source docs/data/pilot/pilot_jobs.sh
  run_jobs
done
