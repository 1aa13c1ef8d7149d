"""Side-by-side comparison on identical dynamics: stable-baselines3 SAC, Rust SAC and Rust HASAC.

    python -m rapierworld.compare run --preset smoke --out results/smoke     # train (parallel jobs, resumable)
    python -m rapierworld.compare report results/smoke                      # plots + report.md

Every run trains on the same RapierWorld env configuration with the same seeds and is evaluated on the same schedule
(every ``eval_every`` env steps and at step 0, K deterministic episodes from start seeds 1 000 000 + k) and logs the
same metrics.csv schema. HASAC's module steps count against its budget: every agent gets ``steps`` env steps per task.
Each run's directory records versions, seeds, hyperparameters and the machine (run.json); finished runs are skipped,
so an interrupted ``run`` resumes where it stopped.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import pathlib
import platform
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from typing import Any

import numpy as np

EVAL_SEED = 1_000_000
CSV_COLUMNS = ["step", "wall_s", "episodes", "train_return", "eval_return", "eval_success_rate", "eval_first_success",
               "agent", "task", "phase", "policy"]
AGENTS = ("sb3", "sac", "hasac")
TASKS = ("drawer-open", "drawer-close", "window-open", "window-close")

PRESETS: dict[str, dict[str, Any]] = {
    # the whole pipeline in well under 3 minutes (tests, the README's main job)
    "smoke": dict(tasks=["drawer-open"], agents=list(AGENTS), seeds=2, steps=1500, eval_every=500, eval_episodes=2,
                  sac=dict(hidden=64, layers=2, learning_starts=200, batch_size=64)),
    # a meaningful result in well under an hour on 2 cores (14.8 min measured, docs/results.md)
    "quick": dict(tasks=["drawer-open"], agents=list(AGENTS), seeds=3, steps=20_000, eval_every=2000,
                  eval_episodes=10, sac=dict(hidden=256, layers=2, learning_starts=1000, batch_size=256)),
    # the paper-scale study (the paper's networks, all four tasks, 5 seeds)
    "full": dict(tasks=list(TASKS), agents=list(AGENTS), seeds=5, steps=500_000, eval_every=10_000,
                 eval_episodes=10, sac=dict(hidden=256, layers=3, learning_starts=10_000, batch_size=256)),
}
# Training env steps/s per network shape on this project's 2-core machine with one job per core, averaged over the
# three agents (2 x 256: the quick study, 9 x 20 000 steps in 14.8 min on 2 jobs, docs/results.md; 3 x 256 scaled by
# the FLOP ratio), for the cost estimate printed before a run starts.
RATES = {(2, 64): 250.0, (2, 256): 100.0, (3, 256): 55.0}


# ------------------------------------------------------------------------------------------------ running

def run_dir(out: pathlib.Path, task: str, agent: str, seed: int) -> pathlib.Path:
    return out / task / agent / f"seed{seed}"


def is_complete(d: pathlib.Path) -> bool:
    try:
        return json.loads((d / "run.json").read_text()).get("complete", False)
    except (OSError, ValueError):
        return False


def machine() -> dict:
    import gymnasium
    import rapierworld

    info = dict(python=platform.python_version(), platform=platform.platform(), processor=platform.processor(),
                cpus=os.cpu_count(), rapierworld=rapierworld.__version__, gymnasium=gymnasium.__version__,
                numpy=np.__version__)
    try:
        import stable_baselines3
        import torch

        info.update(stable_baselines3=stable_baselines3.__version__, torch=torch.__version__)
    except ImportError:
        pass
    return info


def sb3_train(task: str, seed: int, steps: int, sac: dict, eval_every: int, eval_episodes: int,
              out: pathlib.Path) -> dict:
    """stable-baselines3 SAC with the Rust SAC's hyperparameters, logging the same metrics.csv."""
    import gymnasium as gym
    from stable_baselines3 import SAC
    from stable_baselines3.common.callbacks import BaseCallback

    import rapierworld

    env = gym.make(rapierworld.env_id(task))
    eval_env = rapierworld.RapierWorldEnv(task)
    start = time.perf_counter()
    f = open(out / "metrics.csv", "w", newline="")
    writer = csv.writer(f)
    writer.writerow(CSV_COLUMNS)

    def evaluate(model) -> tuple[float, float, float]:
        rets, firsts = [], []
        for k in range(eval_episodes):
            obs, _ = eval_env.reset(seed=EVAL_SEED + k)
            ret, first = 0.0, None
            for t in range(1, 10**6):
                a, _ = model.predict(obs, deterministic=True)
                obs, r, term, trunc, info = eval_env.step(a)
                ret += r
                if info["success"] and first is None:
                    first = t
                if term or trunc:
                    break
            rets.append(ret)
            firsts.append(first)
        ok = [x for x in firsts if x is not None]
        return float(np.mean(rets)), len(ok) / eval_episodes, float(np.mean(ok)) if ok else math.nan

    class Log(BaseCallback):
        def __init__(self):
            super().__init__()
            self.episodes, self.recent, self.ret = 0, [], 0.0

        def row(self, step):
            ret, succ, first = evaluate(self.model)
            train = float(np.mean(self.recent)) if self.recent else math.nan
            writer.writerow([step, f"{time.perf_counter() - start:.3f}", self.episodes, fmt(train), fmt(ret),
                             fmt(succ), fmt(first), "sb3", task, "task", "agent"])
            f.flush()

        def _on_training_start(self):
            self.row(0)

        def _on_step(self):
            self.ret += float(self.locals["rewards"][0])
            if self.locals["dones"][0]:
                self.episodes += 1
                self.recent = (self.recent + [self.ret])[-10:]
                self.ret = 0.0
            if self.num_timesteps % eval_every == 0 or self.num_timesteps == steps:
                self.row(self.num_timesteps)
            return True

    model = SAC("MlpPolicy", env, learning_rate=sac["learning_rate"], buffer_size=sac["buffer_size"],
                learning_starts=sac["learning_starts"], batch_size=sac["batch_size"], tau=sac["tau"],
                gamma=sac["gamma"], train_freq=sac["train_freq"], gradient_steps=sac["gradient_steps"],
                ent_coef="auto", target_update_interval=sac["target_update_interval"], target_entropy="auto",
                policy_kwargs=dict(net_arch=[sac["hidden"]] * sac["layers"]), seed=seed, device="cpu", verbose=0)
    model.learn(total_timesteps=steps, callback=Log())
    f.close()
    model.save(out / "sb3_model.zip")
    return dict(wall_s=time.perf_counter() - start)


def fmt(x: float) -> str:
    return "" if x is None or (isinstance(x, float) and not math.isfinite(x)) else repr(float(x))


def one_run(job: dict) -> dict:
    """A single training run (in a worker process)."""
    threads = job["threads"]
    os.environ["RAYON_NUM_THREADS"] = str(threads)
    d = pathlib.Path(job["dir"])
    d.mkdir(parents=True, exist_ok=True)
    from rapierworld import agents

    sac = agents.sac_config("sb3", **job["sac"])
    record = dict(task=job["task"], agent=job["agent"], seed=job["seed"], steps=job["steps"],
                  eval_every=job["eval_every"], eval_episodes=job["eval_episodes"], sac=sac, threads=threads,
                  machine=machine(), started=time.strftime("%Y-%m-%dT%H:%M:%S"), complete=False)
    if job["agent"] == "hasac":
        record["hasac"] = agents.hasac_config()
    (d / "run.json").write_text(json.dumps(record, indent=2))
    t = time.perf_counter()
    if job["agent"] == "sb3":
        import torch

        torch.set_num_threads(threads)
        sb3_train(job["task"], job["seed"], job["steps"], sac, job["eval_every"], job["eval_episodes"], d)
    else:
        agents.train(job["agent"], job["task"], job["steps"], job["seed"], d, sac=sac, eval_every=job["eval_every"],
                     eval_episodes=job["eval_episodes"], checkpoint_every=max(job["steps"] // 4, 1), progress=False)
    record.update(complete=True, wall_s=time.perf_counter() - t)
    (d / "run.json").write_text(json.dumps(record, indent=2))
    return record


def plan(cfg: dict, out: pathlib.Path) -> list[dict]:
    jobs = []
    for task in cfg["tasks"]:
        for agent in cfg["agents"]:
            for seed in range(cfg["seeds"]):
                d = run_dir(out, task, agent, seed)
                jobs.append(dict(task=task, agent=agent, seed=seed, steps=cfg["steps"], eval_every=cfg["eval_every"],
                                 eval_episodes=cfg["eval_episodes"], sac=cfg["sac"], dir=str(d),
                                 done=is_complete(d)))
    return jobs


def estimate_hours(cfg: dict, jobs: int) -> float:
    s = cfg["sac"]
    rate = RATES.get((s.get("layers", 2), s.get("hidden", 256)), 50.0)
    total = len(cfg["tasks"]) * len(cfg["agents"]) * cfg["seeds"] * cfg["steps"]
    return total / rate / max(jobs, 1) / 3600


def cmd_run(args) -> int:
    cfg = json.loads(json.dumps(PRESETS[args.preset]))
    if args.tasks:
        cfg["tasks"] = args.tasks.split(",")
    if args.agents:
        cfg["agents"] = args.agents.split(",")
    if args.seeds:
        cfg["seeds"] = args.seeds
    if args.steps:
        cfg["steps"] = args.steps
    bad = [a for a in cfg["agents"] if a not in AGENTS] + [t for t in cfg["tasks"] if t not in TASKS]
    if bad:
        print(f"error: unknown agent(s)/task(s) {bad}; agents {AGENTS}, tasks {TASKS}", file=sys.stderr)
        return 2
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "study.json").write_text(json.dumps(dict(preset=args.preset, **cfg, jobs=args.jobs), indent=2))
    jobs = plan(cfg, out)
    todo = [j for j in jobs if not j["done"]]
    threads = max(1, (os.cpu_count() or 2) // args.jobs)
    for j in todo:
        j["threads"] = threads
    hours = estimate_hours(cfg, args.jobs) * len(todo) / max(len(jobs), 1)
    print(f"{args.preset}: {len(jobs)} runs ({len(jobs) - len(todo)} already complete), {cfg['steps']} env steps each, "
          f"{args.jobs} parallel jobs; estimated {hours:.2f} h on this machine", flush=True)
    start = time.perf_counter()
    failed = 0
    with ProcessPoolExecutor(max_workers=args.jobs) as pool:
        futures = {pool.submit(one_run, j): j for j in todo}
        for n, fut in enumerate(as_completed(futures), 1):
            j = futures[fut]
            try:
                fut.result()
                status = "done"
            except Exception as e:  # noqa: BLE001 - one failed run must not stop the study; it is reported
                failed += 1
                status = f"FAILED: {e}"
            el = time.perf_counter() - start
            eta = el / n * (len(todo) - n)
            print(f"[{n}/{len(todo)}] {j['task']} {j['agent']} seed {j['seed']}: {status} "
                  f"(elapsed {el / 60:.1f} min, ETA {eta / 60:.1f} min)", flush=True)
    print(f"runs in {out}; report: python -m rapierworld.compare report {out}")
    return 1 if failed else 0


# ------------------------------------------------------------------------------------------------ report

def read_csv(path: pathlib.Path) -> list[dict]:
    with open(path, newline="") as f:
        r = csv.DictReader(f)
        if r.fieldnames != CSV_COLUMNS:
            raise ValueError(f"{path}: columns {r.fieldnames} are not the metrics.csv schema")
        return list(r)


def num(s: str) -> float:
    return float(s) if s != "" else math.nan


def load(out: pathlib.Path) -> dict:
    """{task: {agent: [run, ...]}} with run = dict(seed, steps, success, ret, first, wall_s, outputs)."""
    data: dict = {}
    for task_dir in sorted(p for p in out.iterdir() if p.is_dir()):
        for agent_dir in sorted(p for p in task_dir.iterdir() if p.is_dir()):
            for seed_dir in sorted(agent_dir.glob("seed*")):
                if not is_complete(seed_dir):
                    continue
                rows = [r for r in read_csv(seed_dir / "metrics.csv") if r["task"] == task_dir.name]
                run = dict(seed=int(seed_dir.name[4:]), steps=np.array([int(r["step"]) for r in rows]),
                           success=np.array([num(r["eval_success_rate"]) for r in rows]),
                           ret=np.array([num(r["eval_return"]) for r in rows]),
                           first=np.array([num(r["eval_first_success"]) for r in rows]),
                           wall_s=num(rows[-1]["wall_s"]), outputs={})
                ev = seed_dir / "evaluations.json"
                if ev.exists():
                    run["outputs"] = {k: v for k, v in json.loads(ev.read_text())}
                data.setdefault(task_dir.name, {}).setdefault(agent_dir.name, []).append(run)
    return data


def bootstrap_ci(values, stat=np.mean, n=2000, seed=0) -> tuple[float, float]:
    v = np.asarray(values, dtype=float)
    if len(v) < 2:
        return (float(stat(v)), float(stat(v))) if len(v) else (math.nan, math.nan)
    rng = np.random.default_rng(seed)
    draws = [stat(v[rng.integers(0, len(v), len(v))]) for _ in range(n)]
    return float(np.percentile(draws, 2.5)), float(np.percentile(draws, 97.5))


def iqm(values) -> float:
    """Interquartile mean (rliable's IQM): the mean of the middle 50 % of the values."""
    v = np.sort(np.asarray(values, dtype=float))
    n = len(v)
    if n == 0:
        return math.nan
    lo, hi = int(np.floor(0.25 * n)), int(np.ceil(0.75 * n))
    return float(v[lo:hi].mean()) if hi > lo else float(v.mean())


def area(x, y) -> float:
    return float(np.sum((x[1:] - x[:-1]) * (y[1:] + y[:-1]) / 2)) if len(x) > 1 else 0.0


def run_metrics(run: dict, base: list[dict] | None, threshold: float = 0.9) -> dict:
    x, s, r = run["steps"], run["success"], run["ret"]
    span = (x[-1] - x[0]) or 1
    m = dict(average_reward=float(np.nanmean(r)), final_success=float(s[-1]), final_return=float(r[-1]),
             asymptotic_success=float(np.mean(s[-3:])), asymptotic_return=float(np.mean(r[-3:])),
             auc_success=area(x, s) / span, auc_return=area(x, r) / span,
             time_to_threshold=next((int(xi) for xi, si in zip(x, s) if si >= threshold), None),
             first_success=float(run["first"][-1]), wall_s=run["wall_s"], steps_per_s=float(x[-1] / run["wall_s"]))
    if base:
        b0 = np.mean([b["ret"][0] for b in base])
        m["jumpstart_return"] = float(r[0] - b0)
        m["jumpstart_success"] = float(s[0] - np.mean([b["success"][0] for b in base]))
        b_area = np.mean([area(b["steps"], b["ret"]) for b in base])
        m["transfer_ratio"] = float(area(x, r) / b_area) if b_area else None
    return m


def mean_band(runs: list[dict], key: str):
    x = runs[0]["steps"]
    ys = np.array([r[key] for r in runs if len(r[key]) == len(x)])
    mean = ys.mean(axis=0)
    lo, hi = zip(*[bootstrap_ci(ys[:, i]) for i in range(ys.shape[1])])
    return x, mean, np.array(lo), np.array(hi)


def plots(data: dict, out: pathlib.Path) -> list[pathlib.Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    pdir = out / "plots"
    pdir.mkdir(exist_ok=True)
    files = []
    for task, by_agent in data.items():
        for key, label in (("success", "evaluation success rate"), ("ret", "evaluation return")):
            fig, ax = plt.subplots(figsize=(6, 4))
            for agent, runs in sorted(by_agent.items()):
                x, m, lo, hi = mean_band(runs, key)
                ax.plot(x, m, label=f"{agent} (n={len(runs)})")
                ax.fill_between(x, lo, hi, alpha=0.2)
            ax.set_xlabel("env steps")
            ax.set_ylabel(label)
            ax.set_title(f"{task}: mean and 95% bootstrap CI over seeds")
            ax.legend()
            fig.tight_layout()
            path = pdir / f"{task}_{'success' if key == 'success' else 'return'}.png"
            fig.savefig(path, dpi=110)
            plt.close(fig)
            files.append(path)
    # final success per task and agent, plus HASAC's multi-task policy rho^T
    fig, ax = plt.subplots(figsize=(7, 4))
    tasks = list(data)
    agents = sorted({a for t in data.values() for a in t})
    groups = agents + (["hasac rho^T"] if "hasac" in agents else [])
    w = 0.8 / len(groups)
    for gi, g in enumerate(groups):
        means, errs = [], []
        for task in tasks:
            if g == "hasac rho^T":
                vals = [r["outputs"].get(f"hyper_actor_task:{task}", {}).get("success_rate", math.nan)
                        for r in data[task].get("hasac", [])]
            else:
                vals = [r["success"][-1] for r in data[task].get(g, [])]
            vals = [v for v in vals if math.isfinite(v)]
            m = float(np.mean(vals)) if vals else 0.0
            lo, hi = bootstrap_ci(vals) if vals else (0.0, 0.0)
            means.append(m)
            errs.append((m - lo, hi - m))
        xs = np.arange(len(tasks)) + gi * w
        ax.bar(xs, means, w, yerr=np.array(errs).T if errs else None, capsize=3, label=g)
    ax.set_xticks(np.arange(len(tasks)) + w * (len(groups) - 1) / 2, tasks)
    ax.set_ylim(0, 1.05)
    ax.set_ylabel("final evaluation success rate")
    ax.set_title("final success (mean, 95% bootstrap CI over seeds)")
    ax.legend()
    fig.tight_layout()
    path = pdir / "success_bars.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    files.append(path)
    return files


def cmd_report(args) -> int:
    out = pathlib.Path(args.results)
    data = load(out)
    if not data:
        print(f"error: no complete runs under {out}", file=sys.stderr)
        return 2
    files = plots(data, out)
    lines = [f"# Comparison report: {out}", "",
             "Generated by `python -m rapierworld.compare report`. Every number below is computed from the runs' "
             "metrics.csv (evaluations: deterministic episodes from the common seeds). Intervals are 95% percentile "
             "bootstrap intervals over seeds; IQM is the interquartile mean over seeds (rliable's estimator, "
             "computed here with the same bootstrap).", ""]
    metrics: dict = {}
    for task, by_agent in data.items():
        base = by_agent.get("sac")
        for agent, runs in by_agent.items():
            metrics.setdefault(task, {})[agent] = [run_metrics(r, base if agent != "sac" else None) for r in runs]
    for task, by_agent in metrics.items():
        lines += [f"## {task}", "", "Average reward (the paper's Table 2 layout: per run, the mean evaluation return "
                  "over all evaluations; then mean, std, max, min over seeds):", "",
                  "| agent | runs | mean | std | max | min |", "|---|---|---|---|---|---|"]
        for agent, ms in sorted(by_agent.items()):
            v = np.array([m["average_reward"] for m in ms])
            lines.append(f"| {agent} | {len(v)} | {v.mean():.2f} | {v.std(ddof=0):.2f} | {v.max():.2f} | {v.min():.2f} |")
        lines += ["", "Final success and task completion:", "",
                  "| agent | final success (mean) | 95% CI | IQM [95% CI] | mean first-success step | asymptotic return | "
                  "time to 90% success | wall-clock s (mean) | env steps/s |", "|---|---|---|---|---|---|---|---|---|"]
        for agent, ms in sorted(by_agent.items()):
            s = [m["final_success"] for m in ms]
            lo, hi = bootstrap_ci(s)
            fs = [m["first_success"] for m in ms if math.isfinite(m["first_success"])]
            ttt = [m["time_to_threshold"] for m in ms if m["time_to_threshold"] is not None]
            first = f"{np.mean(fs):.1f}" if fs else "-"
            ttt_s = f"{np.mean(ttt):.0f} ({len(ttt)}/{len(ms)} runs)" if ttt else "never"
            qlo, qhi = bootstrap_ci(s, stat=iqm)
            lines.append(f"| {agent} | {np.mean(s):.2f} | [{lo:.2f}, {hi:.2f}] | {iqm(s):.2f} [{qlo:.2f}, {qhi:.2f}] | {first} | "
                         f"{np.mean([m['asymptotic_return'] for m in ms]):.1f} | {ttt_s} | "
                         f"{np.mean([m['wall_s'] for m in ms]):.1f} | {np.mean([m['steps_per_s'] for m in ms]):.1f} |")
        if "sac" in by_agent:
            lines += ["", "Transfer metrics against Rust SAC trained from scratch with the same budget (Taylor & Stone "
                      "2009): jumpstart = initial evaluation minus SAC's; transfer ratio = area under the return curve "
                      "divided by SAC's mean area; AUC = time-averaged value (area / span):", "",
                      "| agent | jumpstart (return) | jumpstart (success) | AUC return | AUC success | transfer ratio |",
                      "|---|---|---|---|---|---|"]
            for agent, ms in sorted(by_agent.items()):
                if agent == "sac":
                    continue
                tr = [m["transfer_ratio"] for m in ms if m.get("transfer_ratio") is not None]
                tr_s = f"{np.mean(tr):.3f}" if tr else "-"
                lines.append(f"| {agent} | {np.mean([m['jumpstart_return'] for m in ms]):.2f} | "
                             f"{np.mean([m['jumpstart_success'] for m in ms]):.2f} | "
                             f"{np.mean([m['auc_return'] for m in ms]):.2f} | "
                             f"{np.mean([m['auc_success'] for m in ms]):.3f} | {tr_s} |")
        hasac = data[task].get("hasac", [])
        if hasac and hasac[0]["outputs"]:
            lines += ["", "HASAC's output policies on this task (final evaluations, mean over seeds):", "",
                      "| policy | success | return |", "|---|---|---|"]
            for key in sorted(hasac[0]["outputs"]):
                vals = [r["outputs"][key] for r in hasac if key in r["outputs"]]
                lines.append(f"| {key} | {np.mean([v['success_rate'] for v in vals]):.2f} | "
                             f"{np.mean([v['mean_return'] for v in vals]):.1f} |")
        lines.append("")
    lines += ["## Plots", ""] + [f"![{p.stem}](plots/{p.name})" for p in files] + [""]
    (out / "report.md").write_text("\n".join(lines))
    (out / "report.json").write_text(json.dumps(metrics, indent=1, default=float))
    print(f"wrote {out / 'report.md'} and {len(files)} plots in {out / 'plots'}")
    return 0


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m rapierworld.compare", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", help="train every (task, agent, seed) of a preset; skips complete runs")
    r.add_argument("--preset", choices=sorted(PRESETS), default="smoke")
    r.add_argument("--out", required=True)
    r.add_argument("--tasks", help="comma-separated tasks (default: the preset's)")
    r.add_argument("--agents", help="comma-separated agents among sb3, sac, hasac (default: all)")
    r.add_argument("--seeds", type=int, help="number of seeds (default: the preset's)")
    r.add_argument("--steps", type=int, help="env-step budget per run and task (default: the preset's)")
    r.add_argument("--jobs", type=int, default=2, help="runs in parallel (processes)")
    rep = sub.add_parser("report", help="plots and report.md from a results directory")
    rep.add_argument("results")
    args = p.parse_args(argv)
    return cmd_run(args) if args.command == "run" else cmd_report(args)


if __name__ == "__main__":
    sys.exit(main())
