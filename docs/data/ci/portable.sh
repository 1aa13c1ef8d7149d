#!/bin/bash
# The golden tests on a CPU without AVX or FMA, where gemm takes its portable kernels: the agents' golden runs (no record
# for that instruction set: compared within the stated tolerance with the x86-64-v3 record) and the env's golden
# trajectories (exact everywhere), run under Debian's qemu-user emulating an Intel Nehalem (`apt-get install
# qemu-user`; about 130 times slower than natively, which is why the learning tests are not run this way). Writes the
# test output and what ran it to docs/data/ci/portable.log.
#   docs/data/ci/portable.sh
set -euo pipefail
cd "$(dirname "$0")/../../.."   # the repository root
LOG=docs/data/ci/portable.log
cargo test --release -p rapierworld-agents -p rapierworld-env --test golden --no-run 2>/dev/null
export CARGO_TARGET_X86_64_UNKNOWN_LINUX_GNU_RUNNER="qemu-x86_64 -cpu Nehalem"
{
  echo "commit $(git rev-parse --short HEAD); host $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)" \
    "(family $(grep -m1 'cpu family' /proc/cpuinfo | cut -d: -f2 | xargs)); $(qemu-x86_64 --version | head -1), -cpu Nehalem"
  start=$(date +%s)
  cargo test --release -p rapierworld-agents -p rapierworld-env --test golden -- --nocapture 2>&1 |
    grep -E "^test |^test result|Running|no golden record"
  echo "wall $(( $(date +%s) - start )) s"
} > "$LOG"
cat "$LOG"
