#!/bin/bash
# Pilot 1: Rust SAC from scratch, 2x64, stable-baselines3's defaults (lr 3e-4), learning_starts 1000,
# seed 100 (pilot seeds are not the study's 0-2). Full tasks at 40k; modules at 20k (reach) and 10k (pull-lever).
cd "$(dirname "$0")/../../.."   # the repository root
OUT=${1:-results/pilot/sac-from-scratch}
B=target/release/rapierworld
run() { # name task steps [module]
  [ -f $OUT/$1/summary.json ] && return
  local m=""; [ -n "$4" ] && m="--module $4"
  RAYON_NUM_THREADS=1 $B train --agent sac --task $2 $m --steps $3 --seed 100 --out $OUT/$1 --hidden 64 --layers 2 \
    --learning-starts 1000 --eval-every 2500 --eval-episodes 10 --fingers kinematic --module-version v1 --quiet
}
for t in window-open window-close drawer-open; do run $t $t 40000; done
for t in window-open window-close drawer-open drawer-close; do run reach-$t $t 20000 reach; done
for t in window-open window-close drawer-open drawer-close; do run pull-$t $t 10000 pull-lever; done
