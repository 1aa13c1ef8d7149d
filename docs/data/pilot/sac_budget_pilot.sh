#!/bin/bash
# Budget pilot (issue 18): Rust SAC from scratch on each whole task (random task vector per reset), the studies'
# settings (stable-baselines3's defaults, learning_starts 1000) with NET (64,64), STEPS (500 000) env steps, pilot
# seeds 200-201 (no study uses them), evaluation every 20 000 steps with 50 deterministic episodes (more than the
# studies' 10: the oscillation question needs the resolution). Runs that finished are skipped; an interrupted run
# starts again from scratch (a resumed run would lose its replay buffer, another experiment).
# Usage: [NET=256,256] [SEEDS=...] [TASKS=...] [LABEL=name EXTRA="--learning-rate 1e-4"] \
#        docs/data/pilot/sac_budget_pilot.sh [BINARY]
# Raw metrics land in docs/data/pilot/sac-budget/LABEL/TASK-sSEED/ (metrics.csv, summary.json, config.json, and
# progress.log: the progress lines, every 10 s, with the last evaluation and the entropy coefficient α). LABEL
# defaults to NETxNET; EXTRA adds train options (the setting a variant departs in).
set -euo pipefail
cd "$(dirname "$0")/../../.."   # the repository root
B=${1:-target/release/rapierworld}
NET=${NET:-64,64}
STEPS=${STEPS:-500000}
LABEL=${LABEL:-${NET//,/x}}
EXTRA=${EXTRA:-}
OUT=docs/data/pilot/sac-budget/$LABEL
JOBS=${JOBS:-1}
SEEDS=${SEEDS:-200 201}
TASKS=${TASKS:-window-close window-open drawer-close drawer-open}
train_one() { # task seed dir
  mkdir -p "$3"
  RAYON_NUM_THREADS=1 "$B" train --agent sac --task "$1" --steps "$STEPS" --seed "$2" --out "$3" \
    --net-arch "$NET" --learning-starts 1000 --eval-every 20000 --eval-episodes 50 --checkpoint-every "$STEPS" \
    --fingers kinematic $EXTRA 2> "$3/progress.log"
}
export B NET STEPS EXTRA
source docs/data/pilot/pilot_jobs.sh
run_jobs
