#!/bin/bash
# Training speed of two builds of the CLI, interleaved A/B (A B A B ...), so that the machine's drift hits both alike:
# Rust SAC on drawer-close, one rayon thread, networks 2 x 64 (8 000 env steps) and 3 x 256 (2 500), learning_starts
# 500, one evaluation. Prints each run's training env steps/s (summary.json's train_steps_per_s) and the medians.
#   benches/ab_train.sh BINARY_A BINARY_B [RUNS]     # e.g. a build of the previous commit and of this one
set -euo pipefail
A=$1 B=$2 RUNS=${3:-3}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for arch in 64,64 256,256,256; do
  steps=$([ "$arch" = 64,64 ] && echo 8000 || echo 2500)
  for r in $(seq "$RUNS"); do
    for side in A B; do
      bin=$([ $side = A ] && echo "$A" || echo "$B")
      d=$tmp/$side-$arch-$r
      RAYON_NUM_THREADS=1 "$bin" train --agent sac --task drawer-close --steps "$steps" --seed 0 --out "$d" \
        --net-arch "$arch" --learning-starts 500 --eval-every "$steps" --eval-episodes 1 --checkpoint-every "$steps" \
        >/dev/null 2>&1
      echo "$arch $side $r $(python3 -c "import json,sys; print(round(json.load(open(sys.argv[1]))['train_steps_per_s'], 1))" "$d/summary.json")"
    done
  done
done | tee "$tmp/runs.txt"
python3 - "$tmp/runs.txt" <<'PY'
import statistics, sys
rows = [l.split() for l in open(sys.argv[1])]
for arch in dict.fromkeys(r[0] for r in rows):
    med = {s: statistics.median(float(r[3]) for r in rows if r[0] == arch and r[1] == s) for s in "AB"}
    print(f"{arch}: median A {med['A']:.1f}, B {med['B']:.1f} env steps/s, B/A {med['B'] / med['A']:.3f}")
PY
