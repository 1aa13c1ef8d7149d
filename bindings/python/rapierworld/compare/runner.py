"""Planning and running a study: one job per run (a from-scratch run of one task, or one sequence run), run in a
process pool, each in its own directory with run.json; complete runs are skipped, so a stopped study resumes."""

from __future__ import annotations

import json
import multiprocessing
import os
import pathlib
import platform
import time
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

import numpy as np

from .curves import is_complete
from .presets import estimate_hours, hasac_overrides, rate, task_steps
from .schema import AGENT_KINDS, SEQUENCE_DIR, atomic_write


def run_dir(out: pathlib.Path, agent: str, seed: int, task: str | None) -> pathlib.Path:
    """``out/<task>/<agent>/seed<k>``, or ``out/sequence/<agent>/seed<k>`` for a sequence run (task None)."""
    return out / (task or SEQUENCE_DIR) / agent / f"seed{seed}"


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


def plan(cfg: dict, out: pathlib.Path) -> list[dict]:
    """Every run of a study: in the sequence protocol the sequential agents (HASAC, the curriculum ablation) run
    once per seed over all tasks, the others once per task and seed; in the single protocol every agent runs once
    per task and seed."""
    jobs = []
    for agent in cfg["agents"]:
        kind = AGENT_KINDS[agent]
        sequence = cfg["protocol"] == "sequence" and kind.sequential
        for seed in range(cfg["seeds"]):
            for task in ([None] if sequence else cfg["tasks"]):
                d = run_dir(out, agent, seed, task)
                jobs.append(dict(agent=agent, engine=kind.engine, simulator=kind.simulator, entry=cfg["entry"],
                                 task=task, tasks=cfg["tasks"] if task is None else [task], seed=seed,
                                 backend=cfg.get("backend", "local"),
                                 steps=task_steps(cfg, task), eval_every=cfg["eval_every"],
                                 eval_episodes=cfg["eval_episodes"], sac=cfg["sac"], hasac=cfg.get("hasac", {}),
                                 dir=str(d), done=is_complete(d)))
    # longest first, so that the pool is not left waiting for one long sequence run at the end
    jobs.sort(key=lambda j: -len(j["tasks"]))
    return jobs


def progress_fraction(job: dict, d: pathlib.Path) -> float:
    """The fraction of a run's env steps done, from the last row of its metrics.csv in ``d`` (0 when none)."""
    try:
        with open(d / "metrics.csv", "rb") as f:
            f.seek(max(0, f.seek(0, 2) - 4096))
            last = f.read().decode(errors="replace").strip().splitlines()[-1].split(",")
        i = job["tasks"].index(last[8]) if last[8] in job["tasks"] else 0
        return min(1.0, (i * job["steps"] + int(last[0])) / (job["steps"] * len(job["tasks"])))
    except (OSError, IndexError, ValueError):
        return 0.0


def checkpoint_every(job: dict) -> int:
    """Every run checkpoints four times (a resume redoes at most a quarter of a run, or of a HASAC phase)."""
    return max(job["steps"] // 4, 1)


def complete_record(d: pathlib.Path, record: dict) -> None:
    """Writes the run's run.json with ``complete: true``, atomically: the last file of a run, so that a run is
    skipped only when everything else of it is on disk."""
    atomic_write(d / "run.json", json.dumps(dict(record, complete=True), indent=2))


def one_run(job: dict) -> dict:
    """A single training run (in a worker process); with ``job["resume"]`` it continues from the checkpoint in its
    directory (the Ray backend's retries, docs/distributed.md)."""
    threads = job["threads"]
    resume = bool(job.get("resume"))
    os.environ["RAYON_NUM_THREADS"] = str(threads)
    d = pathlib.Path(job["dir"])
    d.mkdir(parents=True, exist_ok=True)
    from rapierworld import agents

    sac = agents.sac_config("sb3", **job["sac"])
    record = dict(agent=job["agent"], task=job["task"] or "all", tasks=job["tasks"], seed=job["seed"],
                  simulator=job["simulator"], entry=job["entry"], steps=job["steps"], eval_every=job["eval_every"],
                  eval_episodes=job["eval_episodes"], sac=sac,
                  threads=threads, machine=machine(), started=time.strftime("%Y-%m-%dT%H:%M:%S"), complete=False,
                  backend=job.get("backend", "local"))
    hasac = None
    if job["engine"] == "hasac":
        hasac = agents.hasac_config(**hasac_overrides(job["agent"], job["hasac"]), tasks=job["tasks"])
        record["hasac"] = hasac
    elite = agents.hasac_config()["elite"] if job["agent"] == "sac-elite" else None
    if elite:
        record["elite"] = elite
    (d / "run.json").write_text(json.dumps(record, indent=2))
    t = time.perf_counter()
    if job["engine"] == "sb3":
        import torch

        from .baseline import sb3_train

        torch.set_num_threads(threads)
        result = sb3_train(job["task"], job["seed"], job["steps"], sac, job["eval_every"], job["eval_episodes"], d,
                           agent=job["agent"], simulator=job["simulator"], entry=job["entry"],
                           checkpoint_every=checkpoint_every(job), resume=resume)
    else:
        # the study owns its run directories: a run that is not resumed starts again from scratch (overwrite)
        result = agents.train(job["engine"], job["task"] or "all", job["steps"], job["seed"], d, sac=sac,
                              hasac=hasac, elite=elite, eval_every=job["eval_every"],
                              eval_episodes=job["eval_episodes"], checkpoint_every=checkpoint_every(job),
                              resume=resume, overwrite=not resume, progress=False)
    # a resumed run's wall clock includes its earlier attempts (as its metrics.csv's wall_s does)
    record.update(wall_s=result["wall_s"] if resume else time.perf_counter() - t)
    complete_record(d, record)
    return dict(record, complete=True)


def budget_text(cfg: dict) -> str:
    per_task = cfg.get("task_steps") or {}
    if not per_task:
        return f"{cfg['steps']} env steps per run and task"
    return "env steps per run: " + ", ".join(f"{t} {task_steps(cfg, t)}" for t in cfg["tasks"])


# Seconds between the progress lines printed while runs are in flight.
PROGRESS_EVERY_S = 30.0


def run_all(cfg: dict, out: pathlib.Path, jobs_in_parallel: int, log=print, backend: str = "local",
            address: str | None = None, threads: int | None = None) -> int:
    """Runs every incomplete job of the study; prints progress (runs done, env steps/s, ETA). Returns the number of
    failed runs. ``backend`` "ray" runs them as Ray tasks (docs/distributed.md); "local" in a process pool."""
    jobs = plan(dict(cfg, backend=backend), out)
    todo = [j for j in jobs if not j["done"]]
    if backend == "ray":
        from .distributed import run_ray

        log(f"{cfg['preset']} ({cfg['protocol']} protocol): {len(jobs)} runs ({len(jobs) - len(todo)} already "
            f"complete), {budget_text(cfg)}, on Ray ({address or 'a local instance on 127.0.0.1'}), {threads or 1} "
            f"thread(s) per run; {estimate_hours(cfg, 1, todo):.2f} core-hours at this machine's rates")
        return run_ray(todo, out, address, threads or 1, log=log)
    threads = max(1, (os.cpu_count() or 2) // jobs_in_parallel)
    for j in todo:
        j["threads"] = threads
    hours = estimate_hours(cfg, jobs_in_parallel, todo)
    log(f"{cfg['preset']} ({cfg['protocol']} protocol): {len(jobs)} runs ({len(jobs) - len(todo)} already complete), "
        f"{budget_text(cfg)}, {jobs_in_parallel} parallel jobs; estimated {hours:.2f} h on this machine")
    def expected_s(j: dict) -> float:  # from the measured rates; runs of different engines differ 8x in speed
        return j["steps"] * len(j["tasks"]) / rate(j["agent"], cfg["sac"])

    remaining = sum(expected_s(j) for j in todo)
    start = time.perf_counter()
    failed, done_steps, done_expected = 0, 0, 0.0

    def rate_and_eta(futures: dict) -> tuple[float, float, float]:
        """(env steps/s over all jobs, elapsed s, ETA s). The runs still training count with the part they have
        done (their metrics.csv), so that the ETA is not inflated by the work in flight; the ETA is the expected
        cost of what is left, scaled by how this study's runs compare with the measured rates."""
        el = time.perf_counter() - start
        unfinished = [u for f, u in futures.items() if not f.done()]
        fractions = [progress_fraction(u, pathlib.Path(u["dir"])) for u in unfinished]
        flight_steps = sum(u["steps"] * len(u["tasks"]) * x for u, x in zip(unfinished, fractions))
        flight_expected = sum(expected_s(u) * x for u, x in zip(unfinished, fractions))
        done_so_far = done_expected + flight_expected
        eta = max(0.0, (remaining - flight_expected) * el / done_so_far) if done_so_far > 0 else float("nan")
        return (done_steps + flight_steps) / max(el, 1e-9), el, eta

    # spawned, not forked, workers: a forked child inherits the parent's Rust thread pools without their threads
    # (rayon's global pool exists once per process) and would block on its first join when the caller has trained
    # in-process before (python_tests do)
    with ProcessPoolExecutor(max_workers=jobs_in_parallel, mp_context=multiprocessing.get_context("spawn")) as pool:
        futures = {pool.submit(one_run, j): j for j in todo}
        pending, n, last_line = set(futures), 0, time.perf_counter()
        while pending:
            finished, pending = wait(pending, timeout=PROGRESS_EVERY_S, return_when=FIRST_COMPLETED)
            for fut in finished:
                n += 1
                j = futures[fut]
                try:
                    fut.result()
                    status = "done"
                except Exception as e:  # noqa: BLE001 - one failed run must not stop the study; it is reported
                    failed += 1
                    status = f"FAILED: {e}"
                done_steps += j["steps"] * len(j["tasks"])
                done_expected += expected_s(j)
                remaining -= expected_s(j)
                speed, el, eta = rate_and_eta(futures)
                log(f"[{n}/{len(todo)}] {j['task'] or 'sequence'} {j['agent']} seed {j['seed']}: {status} "
                    f"({speed:.0f} env steps/s over all jobs, elapsed {el / 60:.1f} min, ETA {eta / 60:.1f} min)")
                last_line = time.perf_counter()
            if pending and time.perf_counter() - last_line >= PROGRESS_EVERY_S:
                # long runs finish rarely: a line at a steady interval in between
                speed, el, eta = rate_and_eta(futures)
                log(f"[{n}/{len(todo)} done, {len(pending)} running] {speed:.0f} env steps/s over all jobs, "
                    f"elapsed {el / 60:.1f} min, ETA {eta / 60:.1f} min")
                last_line = time.perf_counter()
    return failed
