"""Module pilot tables (issue 23), recomputed from the committed metrics.

    python docs/data/pilot/reach_table.py reach/before reach/peak ...     per-run tables (success at 10k ... 50k)
    python docs/data/pilot/reach_table.py --summary reach/before ...      one row per variant: final success per seed
    python docs/data/pilot/reach_table.py --versus reach/A reach/B        per task over the seeds both ran: runs first
                                                                           at >= 0.9, at >= 0.9 at the end, and the
                                                                           mean success at each fifth of the budget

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


def versus(before: str, after: str) -> None:
    print("| task | seeds | variant | first ≥ 0.9 | ≥ 0.9 at the end | mean success at each fifth of the budget |")
    print("|---|---|---|---|---|---|")
    for task in TASKS:
        by_seed = [{r.name: curve(r) for r in runs(v, task)} for v in (before, after)]
        seeds = sorted(set(by_seed[0]) & set(by_seed[1]))
        if not seeds:
            continue
        for variant, curves in zip((before, after), by_seed):
            cs = [curves[s] for s in seeds]
            first = sum(any(c[s][0] >= 0.9 for s in c) for c in cs)
            end = sum(c[max(c)][0] >= 0.9 for c in cs)
            means = [sum(c[s][0] for c in cs) / len(cs) for s in grid(cs[0])]
            label = f"{seeds[0].split('-s')[-1]}–{seeds[-1].split('-s')[-1]}"
            cells = ", ".join(f"{m:.2f}" for m in means)
            print(f"| {task} | {label} | `{variant}` | {first}/{len(cs)} | {end}/{len(cs)} | {cells} |")


if __name__ == "__main__":
    args = sys.argv[1:]
    if args and args[0] == "--summary":
        summary(args[1:])
    elif args and args[0] == "--versus":
        versus(*args[1:3])
    else:
        for v in args or ["reach/before"]:
            table(v)
