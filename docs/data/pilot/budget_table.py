"""Tables of the SAC budget pilot (issue 18; docs/reference/compare.md, "Budget pilot"), from the runs'
docs/data/pilot/sac-budget/<label>/<task>-s<seed>/metrics.csv and progress.log.

    python docs/data/pilot/budget_table.py            # every label, every finished run
    python docs/data/pilot/budget_table.py 64x64      # one label

Per run: success at 300 000, 400 000 and 500 000 env steps (the final success), the first step with success ≥ 0.9,
how many of the last 6 evaluations (400 000-500 000) are ≥ 0.9, the largest drop between consecutive evaluations
after the first ≥ 0.9, and the entropy coefficient α at 250 000 and 500 000 (summary.json's per-evaluation α, or
progress.log for older runs)."""

from __future__ import annotations

import csv
import json
import pathlib
import re
import sys

ROOT = pathlib.Path(__file__).parent / "sac-budget"
TASKS = ("window-open", "window-close", "drawer-open", "drawer-close")


def curve(run: pathlib.Path) -> list[tuple[int, float]]:
    with open(run / "metrics.csv", newline="") as f:
        return [(int(r["step"]), float(r["eval_success_rate"])) for r in csv.DictReader(f)]


def alphas(run: pathlib.Path) -> list[tuple[int, float]]:
    """(step, α): at each evaluation from summary.json where the run recorded it (runs since 2026-12-15, 12:45 UTC),
    else from the progress lines, where the run kept them."""
    phases = json.loads((run / "summary.json").read_text()).get("phases", [])
    if phases and phases[0].get("ent_coef"):
        return [(int(s), float(a)) for s, a in phases[0]["ent_coef"]]
    log = run / "progress.log"
    if not log.exists():
        return []
    out = []
    for m in re.finditer(r"(\d+)/\d+ steps, .*?α ([0-9.]+)", log.read_text()):
        out.append((int(m.group(1)), float(m.group(2))))
    return out


def at(points: list[tuple[int, float]], step: int) -> float | None:
    """The value of the last point at or before ``step``."""
    before = [v for s, v in points if s <= step]
    return before[-1] if before else None


def fmt(v: float | None, digits: int = 2) -> str:
    return "-" if v is None else f"{v:.{digits}f}"


def row(label: str, run: pathlib.Path) -> str:
    c = curve(run)
    first = next((s for s, v in c if v >= 0.9), None)
    last6 = [v for s, v in c if s >= 400_000]
    after = [v for s, v in c if first is not None and s >= first]
    drop = max((a - b for a, b in zip(after, after[1:])), default=None) if len(after) > 1 else None
    a = alphas(run)
    return (f"| {label} | {run.name} | {fmt(at(c, 300_000))} | {fmt(at(c, 400_000))} | **{fmt(c[-1][1])}** | "
            f"{first if first is not None else 'never'} | {sum(v >= 0.9 for v in last6)}/{len(last6)} | "
            f"{fmt(drop)} | {fmt(at(a, 250_000), 3)} | {fmt(at(a, 500_000), 3)} |")


def main(labels: list[str]) -> None:
    labels = labels or sorted(p.name for p in ROOT.iterdir() if p.is_dir())
    print("| setting | run | success at 300k | 400k | 500k (final) | first ≥ 0.9 | last 6 ≥ 0.9 | largest drop "
          "after it | α at 250k | α at 500k |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for label in labels:
        runs = sorted((p for p in (ROOT / label).iterdir() if (p / "summary.json").exists()),
                      key=lambda p: (p.name.rsplit("-s", 1)[1], TASKS.index(p.name.rsplit("-s", 1)[0])))
        for run in runs:
            print(row(label, run))


if __name__ == "__main__":
    main(sys.argv[1:])
