#!/bin/bash
# Module pilot (issue 23): Rust SAC from scratch on each task's reach module (MODULE=pull-lever for the
# other one), the studies' settings (2 x 64, stable-baselines3's defaults, learning_starts 1000), STEPS
# (50 000) env steps, pilot seeds 100-104 (no study uses them), evaluation every EVAL_EVERY (5 000) steps
# with 20 deterministic episodes.
# Usage: [TASKS=...] [SEEDS=...] [EXTRA="--target-entropy -2"] docs/data/pilot/reach_pilot.sh LABEL [BINARY]
# (LABEL names the reach definition the binary was built with, and the setting EXTRA departs in;
# docs/design/rewards.md, "Why this reach", lists them)
# Raw metrics land in docs/data/pilot/MODULE/LABEL/TASK-sSEED/ (metrics.csv, summary.json, config.json, and
# progress.log: the progress lines with the last evaluation and the entropy coefficient α).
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
EXTRA=${EXTRA:-}
# the finger model the committed pilots ran on (the default until 2026-12-24; FINGERS=compliant for today's)
FINGERS=${FINGERS:-kinematic}
# the module version most committed pilots ran on (the default until 2026-12-24; MODULE_VERSION=v3 for today's,
# v2 for the runs of peak-low4-holdgrip-compliant and v2-cost-terminal)
MODULE_VERSION=${MODULE_VERSION:-v1}
train_one() { # task seed dir
  mkdir -p "$3"
  RAYON_NUM_THREADS=1 "$B" train --agent sac --task "$1" --module "$MODULE" --steps "$STEPS" --seed "$2" \
    --out "$3" --net-arch 64,64 --learning-starts 1000 --eval-every "$EVAL_EVERY" --eval-episodes 20 \
    --checkpoint-every "$STEPS" --fingers "$FINGERS" --module-version "$MODULE_VERSION" $EXTRA 2> "$3/progress.log"
}
export B MODULE STEPS EVAL_EVERY EXTRA FINGERS MODULE_VERSION
source docs/data/pilot/pilot_jobs.sh
run_jobs
