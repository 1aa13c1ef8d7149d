"""Summary of pilot 2 (docs/design/hasac.md, "Pilot"): per variant and task, each module's own success at the end of its
phase, the task stage's first and last evaluation (task actor) and its time-averaged return.

    .venv/bin/python docs/data/pilot/summarize_transfer_pilot.py docs/data/pilot/hasac-transfer
"""
import csv
import pathlib
import sys

import numpy as np

root = pathlib.Path(sys.argv[1])
print("| variant | task | reach end | pull-lever end | task stage start (success / return) | task stage end | "
      "task-stage mean return |")
print("|---|---|---|---|---|---|---|")
for d in sorted(p for p in root.iterdir() if (p / "metrics.csv").exists()):
    rows = list(csv.DictReader(open(d / "metrics.csv")))
    means = []
    for task in dict.fromkeys(r["task"] for r in rows):
        t = [r for r in rows if r["task"] == task]
        end = {m: [r for r in t if r["phase"] == f"module:{m}" and r["policy"] == "module_actor"] for m in
               ("reach", "pull-lever")}
        ts = [r for r in t if r["phase"] == "task" and r["policy"] == "task_actor"]
        if not ts:
            continue
        ret = np.array([float(r["eval_return"]) for r in ts])
        means.append(ret.mean())
        print(f"| {d.name} | {task} | {end['reach'][-1]['eval_success_rate']} | "
              f"{end['pull-lever'][-1]['eval_success_rate']} | {ts[0]['eval_success_rate']} / "
              f"{float(ts[0]['eval_return']):.0f} | {ts[-1]['eval_success_rate']} / {float(ts[-1]['eval_return']):.0f} | "
              f"{ret.mean():.0f} |")
    print(f"| {d.name} | mean over tasks | | | | | {np.mean(means):.0f} |")
