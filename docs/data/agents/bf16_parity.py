"""The bf16 learning-parity table of docs/reference/agents.md ("bf16"), recomputed from the committed runs of
docs/data/agents/bf16_parity.sh.

    python docs/data/agents/bf16_parity.py [NETxNET]     # default 256x256

Per task: final success and mean curve return (the mean of the evaluation returns over the curve, steps > 0) of each
seed in fp32 and in bf16, and the difference bf16 − fp32 of their means with its 95 % bootstrap interval and exact
permutation p (rapierworld.compare.stats.difference, the comparison's own statistics); and the training env steps/s.
"""

import csv
import json
import pathlib
import sys

from rapierworld.compare.stats import difference

HERE = pathlib.Path(__file__).parent / "bf16-parity"


def run_values(run: pathlib.Path) -> tuple[float, float, float]:
    with open(run / "metrics.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    curve = [float(r["eval_return"]) for r in rows if int(r["step"]) > 0]
    rate = json.loads((run / "summary.json").read_text())["train_steps_per_s"]
    return float(rows[-1]["eval_success_rate"]), sum(curve) / len(curve), rate


def main() -> None:
    root = HERE / (sys.argv[1] if len(sys.argv) > 1 else "256x256")
    tasks = sorted({p.name.rsplit("-s", 1)[0] for p in root.glob("*/*-s*") if (p / "summary.json").exists()})
    print("| task | measure | fp32, per seed | bf16, per seed | bf16 − fp32 [95 % interval], p |")
    print("|---|---|---|---|---|")
    for task in tasks:
        per = {}
        for precision in ("fp32", "bf16"):
            runs = sorted(p for p in (root / precision).glob(f"{task}-s*") if (p / "summary.json").exists())
            per[precision] = {p.name.rsplit("-s", 1)[1]: run_values(p) for p in runs}
        seeds = sorted(set(per["fp32"]) & set(per["bf16"]))
        for i, name in enumerate(("final success", "mean curve return", "train env steps/s")):
            a = [per["bf16"][s][i] for s in seeds]
            b = [per["fp32"][s][i] for s in seeds]
            digits = 2 if i == 0 else 0
            d = difference(a, b)
            print(f"| {task} | {name} | {', '.join(f'{v:.{digits}f}' for v in b)} | "
                  f"{', '.join(f'{v:.{digits}f}' for v in a)} | {d.fmt(digits)} |")
    print(f"\nseeds: those with both precisions finished, in {root}")


if __name__ == "__main__":
    main()
