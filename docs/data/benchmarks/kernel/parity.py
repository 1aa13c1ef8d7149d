"""Learning parity of the two builds parity.sh ran (before and after the kernel change): per setting, each seed's
success curve, and before against after on three endpoints: the mean success over the last three evaluations, the
mean over the whole curve, and the env steps to the first evaluation at >= 0.9 (runs that never get there count at
the budget). Differences of means with a 95 % bootstrap interval and the exact permutation p
(`rapierworld.compare.stats.difference`, as the study reports use).

    .venv/bin/python docs/data/benchmarks/kernel/parity.py
"""

import csv
from pathlib import Path

from rapierworld.compare import stats

ROOT = Path(__file__).parent
PILOT = ROOT.parent.parent / "pilot"
# setting: (runs before, runs after, task, budget, seeds); the reach module's runs are the module pilot's on each build
# (docs/data/pilot/reach/v2-cost-terminal, which the build before the change reproduces bit for bit, and v3-vmath)
SETTINGS = {
    "drawer-close, task, 30 000 steps": (ROOT / "before/task", ROOT / "after/task", "drawer-close", 30_000, range(100, 110)),
    **{f"{task}, reach module v3, 50 000 steps": (PILOT / "reach/v2-cost-terminal", PILOT / "reach/v3-vmath", task, 50_000,
                                                  range(100, 120 if task == "window-close" else 110))
       for task in ("window-open", "window-close", "drawer-open", "drawer-close")},
}


def curve(run: Path, budget: int) -> list[tuple[int, float]]:
    with open(run / "metrics.csv") as f:
        points = [(int(r["step"]), float(r["eval_success_rate"])) for r in csv.DictReader(f) if r["eval_success_rate"]]
    return [(s, v) for s, v in points if s <= budget]


def endpoints(points: list[tuple[int, float]], budget: int) -> dict[str, float]:
    values = [v for _, v in points]
    first = next((s for s, v in points if v >= 0.9), budget)
    return {"last evaluation": values[-1], "last three": sum(values[-3:]) / 3, "whole curve": sum(values) / len(values),
            "steps to 0.9": first}


def main():
    for name, (before, after, task, budget, seeds) in SETTINGS.items():
        print(f"## {name}\n")
        ends = {"before": [], "after": []}
        for label, root in (("before", before), ("after", after)):
            for seed in seeds:
                points = curve(root / f"{task}-s{seed}", budget)
                ends[label].append(endpoints(points, budget))
                print(f"{label} seed {seed}: " + " ".join(f"{v:.2f}" for _, v in points))
        print("\n| endpoint | before (mean) | after (mean) | after - before [95 % CI] | p |\n|---|---|---|---|---|")
        for key in ends["before"][0]:
            a = [e[key] for e in ends["after"]]
            b = [e[key] for e in ends["before"]]
            d = stats.difference(a, b)
            digits = 0 if key == "steps to 0.9" else 2
            print(f"| {key} | {sum(b) / len(b):.{digits}f} | {sum(a) / len(a):.{digits}f} | "
                  f"{d.value:+.{digits}f} [{d.lo:+.{digits}f}, {d.hi:+.{digits}f}] | {d.p:.2f} |")
        print()


if __name__ == "__main__":
    main()
