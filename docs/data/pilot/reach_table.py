"""Reach-module pilot table (issue 23): success at 10k, ..., 50k env steps for every task and seed of
one or more pilot variants, and the count of seeds at >= 0.9 by 50 000 steps (final evaluation).

    python docs/data/pilot/reach_table.py before ball5 ...
"""

import csv
import sys
from pathlib import Path

ROOT = Path(__file__).parent / "reach"
TASKS = ["window-open", "window-close", "drawer-open", "drawer-close"]
STEPS = [10_000, 20_000, 30_000, 40_000, 50_000]


def curve(run: Path) -> dict[int, tuple[float, float]]:
    with open(run / "metrics.csv") as f:
        return {int(r["step"]): (float(r["eval_success_rate"]), float(r["eval_return"])) for r in csv.DictReader(f)}


def main(labels: list[str]) -> None:
    for label in labels:
        print(f"\n### {label}\n")
        print("| task | seed | success at 10k, 20k, 30k, 40k, 50k | return at 50k | first ≥ 0.9 |")
        print("|---|---|---|---|---|")
        summary = []
        for task in TASKS:
            solved = 0
            runs = sorted((ROOT / label).glob(f"{task}-s*[0-9]"))
            for run in runs:
                c = curve(run)
                first = next((s for s in sorted(c) if c[s][0] >= 0.9), None)
                solved += c[STEPS[-1]][0] >= 0.9
                cells = ", ".join(f"{c[s][0]:.2f}" for s in STEPS)
                print(f"| {task} | {run.name.split('-s')[-1]} | {cells} | {c[STEPS[-1]][1]:.0f} | {first or '—'} |")
            summary.append(f"{task} {solved}/{len(runs)}")
        print("\nseeds at ≥ 0.9 at 50 000 steps: " + ", ".join(summary))


if __name__ == "__main__":
    main(sys.argv[1:] or ["before"])
