"""The table behind agents/tests/learning.rs's reach assertions: per task and CI budget, the lowest best success by
that budget over each pilot's runs (every run's best evaluation at or before the budget, then the minimum over seeds).

    python docs/data/pilot/reach/ci_thresholds.py
"""

import csv
from pathlib import Path

ROOT = Path(__file__).parent
# the pilots (the builds and instruction sets their READMEs name)
PILOTS = {"v2-cost-terminal": "AVX2, earlier kernels", "v3-avx512": "AVX-512, earlier kernels",
          "v3-vmath": "AVX2, vmath and ziggurat"}
BUDGETS = {"window-open": 40_000, "window-close": 20_000, "drawer-open": 50_000, "drawer-close": 40_000}


def best_by(run: Path, budget: int) -> float:
    with open(run / "metrics.csv") as f:
        return max(float(r["eval_success_rate"]) for r in csv.DictReader(f)
                   if r["eval_success_rate"] and int(r["step"]) <= budget)


print("| task | budget | " + " | ".join(f"{p} ({what})" for p, what in PILOTS.items()) + " |")
print("|---|---|" + "---|" * len(PILOTS))
for task, budget in BUDGETS.items():
    cells = []
    for pilot in PILOTS:
        runs = sorted(r for r in (ROOT / pilot).glob(f"{task}-s*") if (r / "summary.json").exists())
        cells.append(f"{min(best_by(r, budget) for r in runs):.2f} ({len(runs)} runs)" if runs else "-")
    print(f"| {task} | {budget:,} | " + " | ".join(cells) + " |")
