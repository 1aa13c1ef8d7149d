#!/bin/bash
# bf16's learning parity (issue 20, docs/reference/agents.md, "bf16"): Rust SAC in fp32 and in bf16, the same seeds and
# settings otherwise, on drawer-close (whole task) and on window-open's pull-lever module, 30 000 env steps each,
# NET networks (default 256,256: the smallest shape where bf16 is faster here), stable-baselines3's defaults with
# learning_starts 1000, seeds 100-104 (no study uses them), evaluation every 2 500 steps with 20 episodes.
# Usage: [NET=256,256] [SEEDS=...] [JOBS=1] docs/data/agents/bf16_parity.sh [BINARY]
# Raw metrics land in docs/data/agents/bf16-parity/NETxNET/PRECISION/TASK-sSEED/; the table is
# `python docs/data/agents/bf16_parity.py`.
set -euo pipefail
cd "$(dirname "$0")/../../.."   # the repository root
B=${1:-target/release/rapierworld}
NET=${NET:-256,256}
OUT=docs/data/agents/bf16-parity/${NET//,/x}
JOBS=${JOBS:-1}
SEEDS=${SEEDS:-100 101 102 103 104}
TASKS=${TASKS:-drawer-close window-open.pull-lever}   # TASK or TASK.MODULE
train_one() { # task[.module] seed dir
  local task=${1%%.*} module=()
  [[ $1 == *.* ]] && module=(--module "${1#*.}")
  mkdir -p "$3"
  RAYON_NUM_THREADS=1 "$B" train --agent sac --task "$task" "${module[@]}" --steps 30000 --seed "$2" --out "$3" \
    --net-arch "$NET" --learning-starts 1000 --eval-every 2500 --eval-episodes 20 --checkpoint-every 30000 \
    --precision "$PRECISION" --fingers kinematic 2> "$3/progress.log"
}
export B NET
source docs/data/pilot/pilot_jobs.sh
ROOT=$OUT
for PRECISION in fp32 bf16; do
  export PRECISION OUT=$ROOT/$PRECISION
  run_jobs
done
