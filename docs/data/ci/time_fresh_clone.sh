#!/bin/bash
# Times the README's two commands on a fresh clone of this repository's HEAD, as a new user runs them (`make compare`,
# then `make test`, which is also CI's `.ci/run`), then `make check` after a one-line change to the env crate (a
# contributor's edit: every crate above it recompiles) and `make check` again with nothing changed. Appends one JSON
# line per command to docs/data/ci/times.jsonl: label, seconds, exit code, commit, CPU, and what the log's test
# summaries say. The logs stay in the clone's parent directory, whose path is printed.
#   docs/data/ci/time_fresh_clone.sh [NOTE]     (NOTE: what else ran on the machine, recorded with every line)
set -uo pipefail
REPO=$(cd "$(dirname "$0")/../../.." && pwd)
OUT=$REPO/docs/data/ci/times.jsonl
NOTE=${1:-}
WORK=$(mktemp -d)
git clone -q "$REPO" "$WORK/fresh"
cd "$WORK/fresh"
COMMIT=$(git rev-parse --short HEAD)
CPU="$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs) (family $(grep -m1 'cpu family' /proc/cpuinfo | cut -d: -f2 | xargs), model $(grep -m1 '^model\s' /proc/cpuinfo | cut -d: -f2 | xargs))"
echo "clone of $COMMIT in $WORK/fresh; logs in $WORK"
timed() { # label command...
  local label=$1; shift
  local t0=$(date +%s.%N)
  "$@" > "$WORK/$label.log" 2>&1
  local rc=$?
  local s=$(echo "$(date +%s.%N) - $t0" | bc)
  local tests=$(grep -E "^test result:|[0-9]+ passed" "$WORK/$label.log" | sed 's/"/\\"/g' | paste -sd ';' -)
  printf '{"label": "%s", "seconds": %.1f, "rc": %d, "commit": "%s", "cpu": "%s", "date": "%s", "note": "%s", "tests": "%s"}\n' \
    "$label" "$s" "$rc" "$COMMIT" "$CPU" "$(date -u +%F)" "$NOTE" "$tests" | tee -a "$OUT"
  return $rc
}
timed compare make compare || exit 1
timed test make test || exit 1
echo "// a contributor's one-line change" >> env/src/lib.rs
timed check-after-a-change make check || exit 1
timed check-again make check
