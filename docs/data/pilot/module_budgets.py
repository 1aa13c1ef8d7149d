"""The module-budget table of docs/studies/sequence-learned.md, from the committed pilot runs: per module, task and
variant, the mean over seeds of the success at the budget's last evaluation and how many runs are at >= 0.8 there.

    python docs/data/pilot/module_budgets.py
"""

import csv
from pathlib import Path

ROOT = Path(__file__).parent
# (module, task, the variants pooled, budget)
ROWS = [
    ("reach", "window-open", ["reach/v2-cost-terminal"], 50_000),
    ("reach", "window-open", ["reach/v3-avx512"], 50_000),
    ("reach", "window-close", ["reach/v2-cost-terminal"], 50_000),
    ("reach", "window-close", ["reach/v3-avx512"], 50_000),
    ("reach", "window-close", ["reach/v3-100k"], 100_000),
    ("reach", "drawer-open", ["reach/v2-cost-terminal"], 50_000),
    ("reach", "drawer-open", ["reach/v3-avx512"], 50_000),
    ("reach", "drawer-close", ["reach/v2-cost-terminal"], 50_000),
    ("reach", "drawer-close", ["reach/v3-avx512"], 50_000),
    ("pull-lever", "window-open", ["pull-lever/v3-handoff"], 50_000),
    ("pull-lever", "window-close", ["pull-lever/v3-handoff"], 50_000),
    ("pull-lever", "drawer-close", ["pull-lever/v3-handoff"], 50_000),
    ("pull-lever", "drawer-open", ["pull-lever/v3-handoff"], 50_000),
    ("pull-lever", "drawer-open", ["pull-lever/v3-200k", "pull-lever/v3-200k-avx2"], 200_000),
    ("reach", "drawer-open", ["reach/v4"], 50_000),
    ("pull-lever", "drawer-open", ["pull-lever/v4"], 50_000),
    # the build with the vectorized squash and the ziggurat noise (the study's)
    ("reach", "window-open", ["reach/v3-vmath"], 50_000),
    ("reach", "window-close", ["reach/v3-vmath"], 50_000),
    ("reach", "window-close", ["reach/v3-vmath-100k"], 100_000),
    ("reach", "drawer-open", ["reach/v3-vmath"], 50_000),
    ("reach", "drawer-close", ["reach/v3-vmath"], 50_000),
]


def success_at(run: Path, step: int) -> float:
    with open(run / "metrics.csv") as f:
        return next(float(r["eval_success_rate"]) for r in csv.DictReader(f) if int(r["step"]) == step)


print("| module, task | runs | budget | mean final success | runs ≥ 0.8 at the end |\n|---|---|---|---|---|")
for module, task, variants, budget in ROWS:
    runs = [p for v in variants for p in sorted((ROOT / v).glob(f"{task}-s*")) if (p / "summary.json").exists()]
    finals = [success_at(p, budget) for p in runs]
    names = ", ".join(f"`{v}`" for v in variants)
    print(f"| {module}, {task} | {names} | {budget} | {sum(finals) / len(finals):.2f} | "
          f"{sum(s >= 0.8 for s in finals)}/{len(finals)} |")
