"""Pilot of the fidelity-full preset (issue 19, docs/studies/fidelity.md): the per-task budget at which Rust SAC reaches
high success on MuJoCo Meta-World v3 (the `sac-mujoco` arm: Rust SAC through rapierworld.agents.SAC on Meta-World/MT1).

The studies' settings (2 x 64, stable-baselines3's defaults, learning_starts 1 000), pilot seeds 100 and 101 (the study
uses 0-4), evaluation every 10 000 env steps on all 50 MT1 task vectors (more than the study will: the budget question
needs the resolution), one thread. Runs that finished are skipped; an interrupted run starts again.

    nice -n 19 python docs/data/pilot/fidelity_full_pilot.py [STEPS] [TASKS...]   # default 300000, all four tasks

Raw metrics land in docs/data/pilot/fidelity-full/<task>-s<seed>/ (metrics.csv, summary.json, config.json; no
checkpoints); runs at another budget than 300 000 in docs/data/pilot/fidelity-full/<budget/1000>k/<task>-s<seed>/.
`python docs/data/pilot/fidelity_full_pilot.py --table` prints the table of docs/studies/fidelity.md.
"""

import csv
import itertools
import json
import os
import pathlib
import shutil
import sys
import time

HERE = pathlib.Path(__file__).parent / "fidelity-full"
SEEDS = (100, 101)
TASKS = ("window-close", "window-open", "drawer-close", "drawer-open")


DEFAULT_STEPS = 300_000


def run_dir(task: str, seed: int, steps: int) -> pathlib.Path:
    return (HERE if steps == DEFAULT_STEPS else HERE / f"{steps // 1000}k") / f"{task}-s{seed}"


def run(task: str, seed: int, steps: int) -> None:
    from rapierworld.compare.jobs import rust_mt1_train

    final = run_dir(task, seed, steps)
    final.parent.mkdir(parents=True, exist_ok=True)
    if (final / "summary.json").exists():
        return
    tmp = final.with_name(final.name + ".tmp")
    shutil.rmtree(tmp, ignore_errors=True)
    job = dict(agent="sac-mujoco", engine="sac", simulator="mujoco", entry="mt1", task=task, tasks=[task], seed=seed,
               steps=steps, eval_every=10_000, eval_episodes=50, sac=dict(net_arch=[64, 64], learning_starts=1000),
               hasac={}, dir=str(tmp))
    t = time.perf_counter()
    summary = rust_mt1_train(job, tmp, resume=False)
    for ck in tmp.glob("*.safetensors"):
        ck.unlink()
    tmp.rename(final)
    print(f"{time.strftime('%H:%M:%S')} {task} seed {seed}: {steps} steps in {time.perf_counter() - t:.0f} s, final "
          f"success {summary['final_eval']['success_rate']:.2f}", flush=True)


def table() -> None:
    print("| task | seed | budget | success at 100k | 200k | 300k | final | first >= 0.9 | evaluations >= 0.9 after it "
          "| train steps/s |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    budgets = [DEFAULT_STEPS] + sorted(int(d.name[:-1]) * 1000 for d in HERE.glob("*k") if d.is_dir())
    for task, seed, steps in itertools.product(TASKS, SEEDS, budgets):
        d = run_dir(task, seed, steps)
        if not (d / "summary.json").exists():
            continue
        with open(d / "metrics.csv", newline="") as f:
            rows = [(int(r["step"]), float(r["eval_success_rate"])) for r in csv.DictReader(f)]
        at = dict(rows)
        first = next((s for s, v in rows if v >= 0.9), None)
        after = [v for s, v in rows if first is not None and s >= first]
        rate = json.loads((d / "summary.json").read_text())["train_steps_per_s"]
        cells = [f"{at[k]:.2f}" if k in at else "-" for k in (100_000, 200_000, 300_000)] + [f"**{rows[-1][1]:.2f}**"]
        held = f"{sum(v >= 0.9 for v in after)}/{len(after)}" if after else "-"
        print(f"| {task} | {seed} | {steps} | {' | '.join(cells)} | {first if first is not None else 'never'} | "
              f"{held} | {rate:.0f} |")


if __name__ == "__main__":
    if sys.argv[1:] == ["--table"]:
        table()
        sys.exit(0)
    os.environ["RAYON_NUM_THREADS"] = "1"  # one core per pilot run, as one job of the study
    steps = int(sys.argv[1]) if len(sys.argv) > 1 else DEFAULT_STEPS
    tasks = sys.argv[2:] or TASKS
    for seed in SEEDS:
        for task in tasks:
            run(task, seed, steps)
