"""Whether a learned task stays learned (docs/studies/fidelity.md, fidelity-full results): per run, the evaluation at
which success first reaches 0.9 and the fraction of the later evaluations that are at 0.9 or more; then the difference
between two arms with its bootstrap interval and exact permutation p (the report's statistics). A reading added after
the study's endpoints were fixed, to say what the mean success over the curve measures where the steps to 90 % agree.

    python docs/data/fidelity/holds_success.py [TASK] [ARM] [OTHER ARM] [STUDY DIR]
    # defaults: window-close sac sac-mujoco docs/data/fidelity-full
"""

import csv
import pathlib
import sys

from rapierworld.compare import stats

DEFAULTS = ["window-close", "sac", "sac-mujoco", "docs/data/fidelity-full"]
TASK, ARM, OTHER, STUDY = sys.argv[1:5] + DEFAULTS[len(sys.argv[1:5]):]


def holds(arm: str) -> list[float]:
    fractions = []
    for f in sorted(pathlib.Path(STUDY, TASK, arm).glob("seed*/metrics.csv")):
        rows = list(csv.DictReader(f.open()))
        s = [float(r["eval_success_rate"]) for r in rows]
        first = next((i for i, x in enumerate(s) if x >= 0.9), None)
        if first is None:
            print(f"{arm} {f.parent.name}: never at 0.9")
            continue
        after = s[first + 1:]
        fractions.append(sum(x >= 0.9 for x in after) / len(after) if after else float("nan"))
        print(f"{arm} {f.parent.name}: first >= 0.9 at {rows[first]['step']}, then {fractions[-1]:.2f} of the "
              f"{len(after)} later evaluations >= 0.9")
    return fractions


a, b = holds(ARM), holds(OTHER)
print(f"{TASK}: fraction of later evaluations >= 0.9, {ARM} {sum(a) / len(a):.2f} against {OTHER} {sum(b) / len(b):.2f}; "
      f"difference {stats.difference(a, b).fmt()}")
