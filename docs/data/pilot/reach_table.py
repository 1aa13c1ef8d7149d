"""Module pilot tables (issue 23), recomputed from the committed metrics.

    python docs/data/pilot/reach_table.py reach/before reach/peak ...     per-run tables (success at 10k ... 50k)
    python docs/data/pilot/reach_table.py --summary reach/before ...      one row per variant: final success per seed

A variant is a folder docs/data/pilot/MODULE/LABEL holding TASK-sSEED runs (reach_pilot.sh writes them).
"""

import csv
import sys
from pathlib import Path

ROOT = Path(__file__).parent
TASKS = ["window-open", "window-close", "drawer-open", "drawer-close"]


def curve(run: Path) -> dict[int, tuple[float, float]]:
    with open(run / "metrics.csv") as f:
        return {int(r["step"]): (float(r["eval_success_rate"]), float(r["eval_return"])) for r in csv.DictReader(f)}


def runs(variant: str, task: str) -> list[Path]:
    return sorted(p for p in (ROOT / variant).glob(f"{task}-s*") if (p / "summary.json").exists())


def grid(c: dict) -> list[int]:
    last = max(c)
    return [s for s in sorted(c) if s > 0 and s % (last // 5) == 0] if last >= 5 else sorted(c)


def table(variant: str) -> None:
    print(f"\n### {variant}\n")
    print("| task | seed | success at each fifth of the budget | final return | first ≥ 0.9 |")
    print("|---|---|---|---|---|")
    counts = []
    for task in TASKS:
        rs = runs(variant, task)
        solved = 0
        for run in rs:
            c = curve(run)
            first = next((s for s in sorted(c) if c[s][0] >= 0.9), None)
            solved += c[max(c)][0] >= 0.9
            cells = ", ".join(f"{c[s][0]:.2f}" for s in grid(c))
            print(f"| {task} | {run.name.split('-s')[-1]} | {cells} | {c[max(c)][1]:.0f} | {first or '—'} |")
        if rs:
            counts.append(f"{task} {solved}/{len(rs)}")
    print("\nseeds at ≥ 0.9 at the end: " + ", ".join(counts))


def summary(variants: list[str]) -> None:
    print("| variant | " + " | ".join(TASKS) + " | runs at ≥ 0.9 at the end |")
    print("|---|" + "---|" * (len(TASKS) + 1))
    for variant in variants:
        cells, solved, total = [], 0, 0
        for task in TASKS:
            finals = [curve(r)[max(curve(r))][0] for r in runs(variant, task)]
            solved += sum(f >= 0.9 for f in finals)
            total += len(finals)
            cells.append(", ".join(f"{f:.2f}" for f in finals) or "—")
        print(f"| {variant} | " + " | ".join(cells) + f" | {solved}/{total} |")


if __name__ == "__main__":
    args = sys.argv[1:]
    if args and args[0] == "--summary":
        summary(args[1:])
    else:
        for v in args or ["reach/before"]:
            table(v)
