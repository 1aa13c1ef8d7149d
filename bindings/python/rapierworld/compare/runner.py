"""Planning and running a study: one job per run (a from-scratch run of one task, or one sequence run), each in its
own directory with run.json, executed by a backend (a local process pool, or Ray: docs/reference/distributed.md) through one job
loop with one progress display. Complete runs are skipped and incomplete ones resume from their checkpoints, so a
stopped study goes on where it stopped."""

from __future__ import annotations

import json
import multiprocessing
import os
import pathlib
import time
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait

from .curves import is_complete
from .jobs import RunHeld, check, holder, one_run, progress_fraction, resume_step
from .presets import agent_tasks, budget_text, estimate_hours, rate, task_steps
from .schema import AGENT_KINDS, RUN_FILES, RUN_RECORD, SEQUENCE_DIR


def run_dir(out: pathlib.Path, agent: str, seed: int, task: str | None) -> pathlib.Path:
    """``out/<task>/<agent>/seed<k>``, or ``out/sequence/<agent>/seed<k>`` for a sequence run (task None)."""
    return out / (task or SEQUENCE_DIR) / agent / f"seed{seed}"


def plan(cfg: dict, out: pathlib.Path) -> list[dict]:
    """Every run of a study: in the sequence protocol the sequential agents (HASAC, the curriculum ablation) run
    once per seed over all tasks, the others once per task and seed; in the single protocol every agent runs once
    per task and seed."""
    jobs = []
    for agent in cfg["agents"]:
        kind = AGENT_KINDS[agent]
        sequence = cfg["protocol"] == "sequence" and kind.sequential
        for seed in range(cfg["seeds"]):
            for task in ([None] if sequence else agent_tasks(cfg, agent)):
                d = run_dir(out, agent, seed, task)
                fingers = (kind.fingers or cfg["fingers"]) if kind.simulator == "rapier" else None
                module_version = cfg["module_version"] if kind.simulator == "rapier" else None
                jobs.append(dict(agent=agent, engine=kind.engine, simulator=kind.simulator, fingers=fingers,
                                 module_version=module_version,
                                 entry=cfg["entry"],
                                 task=task, tasks=cfg["tasks"] if task is None else [task], seed=seed,
                                 backend=cfg.get("backend", "local"),
                                 steps=task_steps(cfg, task), eval_every=cfg["eval_every"],
                                 eval_episodes=cfg["eval_episodes"], sac=cfg["sac"], hasac=cfg.get("hasac", {}),
                                 checkpoints=cfg.get("checkpoints", 4), dir=str(d), done=is_complete(d)))
    # seed by seed, so that the runs of one seed (every arm's) run close together, on the machine of one session: the
    # CPU, whose instruction set moves a run as much as a seed does (docs/studies/sequence-learned.md, the module
    # pilot), then varies between seeds, not between arms; within a seed longest first, so that the pool is not left
    # waiting for one long sequence run at the end
    jobs.sort(key=lambda j: (j["seed"], -len(j["tasks"])))
    return jobs


def check_setup(cfg: dict, out: pathlib.Path) -> list[str]:
    """What the Rust agents would refuse in any run of the study (configs, budgets off the evaluation grid with the
    nearest valid ones named), found before any run starts: one line per distinct problem, with the runs it hits."""
    problems: dict[str, list[str]] = {}
    for j in plan(cfg, out):
        why = check(j)
        if why:
            problems.setdefault(why, []).append(f"{j['task'] or 'sequence'}/{j['agent']}/seed{j['seed']}")
    return [f"{why} (runs {', '.join(runs[:3])}{', ...' if len(runs) > 3 else ''})" for why, runs in problems.items()]


def measured_rates(jobs: list[dict]) -> dict[str, float]:
    """Env steps/s per agent, and per engine (``"engine:<name>"``, every agent of it), of this study's complete runs
    (their run.json's wall clock, so the machine and the load they ran under): what a sitting's deadline is planned
    with."""
    totals: dict[str, list[float]] = {}
    for j in jobs:
        if not j["done"]:
            continue
        try:
            wall = float(json.loads((pathlib.Path(j["dir"]) / RUN_RECORD).read_text())["wall_s"])
        except (OSError, ValueError, KeyError, TypeError):
            continue
        if wall > 0:
            for key in (j["agent"], f"engine:{j['engine']}"):
                t = totals.setdefault(key, [0.0, 0.0])
                t[0] += j["steps"] * len(j["tasks"])
                t[1] += wall
    return {key: steps / wall for key, (steps, wall) in totals.items()}


def job_rate(job: dict, cfg: dict, rates: dict[str, float]) -> float:
    """The env steps/s ``job`` should train at: its agent's measured rate in this study (`measured_rates`), else its
    engine's (the curriculum ablation's is HASAC's), else the machine's rate from presets.RATES."""
    return rates.get(job["agent"]) or rates.get(f"engine:{job['engine']}") or rate(job["agent"], cfg["sac"])


def expected_seconds(job: dict, cfg: dict, rates: dict[str, float]) -> float:
    """How long the rest of ``job`` should take: what it has left (a resumed run counts what its metrics.csv holds)
    at `job_rate`."""
    left = job["steps"] * len(job["tasks"]) * (1.0 - progress_fraction(job, pathlib.Path(job["dir"])))
    return left / job_rate(job, cfg, rates)


# --stop-by starts a run only if this many times its expected time fits: this machine's speed varies by ±15 % from
# one minute to the next (docs/studies/benchmarks.md), more when the load beside a study changes.
STOP_BY_MARGIN = 1.2


def next_run(queue: list[dict], cfg: dict, rates: dict[str, float], stop_by: float | None,
             now: float | None = None) -> dict | None:
    """The queued run to start next: without a deadline the first in plan order; with ``stop_by``, of those expected
    to finish by then with a margin of STOP_BY_MARGIN, the longest of the lowest seed (seed by seed as the plan, and
    longest first packs a session best: the short runs fill what is left at its end), None if none fits."""
    if stop_by is None:
        return queue[0] if queue else None
    now = time.time() if now is None else now
    fitting = [(expected_seconds(j, cfg, rates), k, j) for k, j in enumerate(queue)]
    fitting = [(s, k, j) for s, k, j in fitting if now + STOP_BY_MARGIN * s <= stop_by]
    return max(fitting, key=lambda x: (-x[2].get("seed", 0), x[0], -x[1]))[2] if fitting else None

# Seconds between the progress lines printed while runs are in flight.
PROGRESS_EVERY_S = 30.0


class LocalBackend:
    """Runs jobs in a pool of spawned processes on this machine; each worker writes its run's files (run.json
    last) into the study's directory itself."""

    name = "local"

    def __init__(self, jobs_in_parallel: int) -> None:
        # spawned, not forked, workers: a forked child inherits the parent's Rust thread pools without their
        # threads (rayon's global pool exists once per process) and would block on its first join when the caller
        # has trained in-process before (python_tests do)
        self.pool = ProcessPoolExecutor(max_workers=jobs_in_parallel, mp_context=multiprocessing.get_context("spawn"))
        self.slots = jobs_in_parallel

    def submit(self, job: dict) -> Future:
        return self.pool.submit(one_run, job)

    def fractions(self, jobs: list[dict]) -> list[float]:
        """How far each of these runs in flight has got (its metrics.csv)."""
        return [progress_fraction(j, pathlib.Path(j["dir"])) for j in jobs]

    def started(self, fractions: list[float]) -> int:
        """How many of the unfinished runs (their fractions done) have started: the pool keeps its slots busy while
        any run is left (its futures' running() would also count the queued ones)."""
        return min(len(fractions), self.slots)

    def finished(self, job: dict, record: dict | None) -> str:
        """What the loop reports of a finished run (its worker wrote run.json already)."""
        return ""

    def close(self) -> None:
        self.pool.shutdown(wait=True, cancel_futures=True)


class StudyProgress:
    """The one progress display of a study: a line per finished run and, while runs are in flight, one every
    PROGRESS_EVERY_S seconds, each with runs done, env steps/s over all jobs and the ETA. The runs in flight count
    with the part they have done (their metrics.csv), and the ETA is the expected cost of what is left (the
    rates of each agent, which differ 8x: `job_rate`), scaled by how this study's runs compare with them."""

    def __init__(self, cfg: dict, todo: list[dict], log, rates: dict[str, float]) -> None:
        self.log, self.total = log, len(todo)
        self.expected = {id(j): j["steps"] * len(j["tasks"]) / job_rate(j, cfg, rates) for j in todo}
        self.remaining = sum(self.expected.values())
        self.start = time.perf_counter()
        self.last_line = self.start
        self.done = self.failed = self.skipped = 0
        self.done_steps, self.done_expected = 0, 0.0

    def _rate_and_eta(self, in_flight: list[tuple[dict, float]]) -> str:
        el = time.perf_counter() - self.start
        flight_steps = sum(j["steps"] * len(j["tasks"]) * x for j, x in in_flight)
        flight_expected = sum(self.expected[id(j)] * x for j, x in in_flight)
        so_far = self.done_expected + flight_expected
        eta = max(0.0, (self.remaining - flight_expected) * el / so_far) if so_far > 0 else float("nan")
        return (f"{(self.done_steps + flight_steps) / max(el, 1e-9):.0f} env steps/s over all jobs, elapsed "
                f"{el / 60:.1f} min, ETA {eta / 60:.1f} min")

    def finished(self, job: dict, status: str, outcome: str, in_flight: list[tuple[dict, float]]) -> None:
        """``outcome``: "done", "failed", or "skipped" (in flight in another runner of the study)."""
        self.done += outcome == "done"
        self.failed += outcome == "failed"
        self.skipped += outcome == "skipped"
        self.done_steps += job["steps"] * len(job["tasks"])
        self.done_expected += self.expected[id(job)]
        self.remaining -= self.expected[id(job)]
        self.log(f"[{self.done + self.failed + self.skipped}/{self.total}] {job['run']}: {status} "
                 f"({self._rate_and_eta(in_flight)})")
        self.last_line = time.perf_counter()

    def tick(self, in_flight: list[tuple[dict, float]], running: int) -> None:
        """A progress line every PROGRESS_EVERY_S: ``in_flight`` are the runs not finished (with the fraction done),
        ``running`` how many of them have started (the others wait for a free job)."""
        if in_flight and time.perf_counter() - self.last_line >= PROGRESS_EVERY_S:
            waiting = len(in_flight) - running
            self.log(f"[{self.done + self.failed + self.skipped}/{self.total} done, {running} running, {waiting} waiting] "
                     f"{self._rate_and_eta(in_flight)}")
            self.last_line = time.perf_counter()

    def close(self) -> None:
        skipped = f", {self.skipped} left to another runner" if self.skipped else ""
        self.log(f"runs {self.done}/{self.total} done, 0 running, {self.failed} failed{skipped}")


def run_all(cfg: dict, out: pathlib.Path, jobs_in_parallel: int, log=print, backend: str = "local",
            address: str | None = None, threads: int | None = None, stop_by: float | None = None) -> int:
    """Runs every incomplete job of the study, resuming those whose directory holds a checkpoint; prints progress.
    Returns the number of failed runs. ``backend`` "ray" runs them as Ray tasks (docs/reference/distributed.md); "local" in a
    process pool of ``jobs_in_parallel`` workers. With ``stop_by`` (a time.time() value, the end of a sitting) a run
    starts only if it is expected to finish by then (`expected_seconds`), the longest such run first; the others are
    left for a later invocation, so that no run is cut off part-way and its work lost."""
    jobs = plan(dict(cfg, backend=backend), out)
    todo = [j for j in jobs if not j["done"]]
    for j in todo:
        j["run"] = pathlib.Path(j["dir"]).resolve().relative_to(out.resolve()).as_posix()
    head = (f"{cfg['preset']} ({cfg['protocol']} protocol): {len(jobs)} runs ({len(jobs) - len(todo)} already "
            f"complete), {budget_text(cfg)}")
    if backend == "ray":
        from .distributed import RayBackend

        threads = threads or 1
        log(f"{head}, on Ray ({address or 'a local instance on 127.0.0.1'}), {threads} thread(s) per run; "
            f"{estimate_hours(cfg, 1, todo):.2f} core-hours at the rates measured on the project's 2-core machine")
        runner = RayBackend(out, address, threads)
    else:
        # the cores shared among the jobs, unless told: beside another study a job should take what that one leaves
        # (oversubscribed, a stable-baselines3 run trained at 18 env steps/s against 113-160 alone;
        # docs/reference/compare.md)
        threads = threads or max(1, (os.cpu_count() or 2) // jobs_in_parallel)
        for j in todo:
            # a run stopped part-way (a study stopped, a session ended) goes on from its checkpoint
            step = resume_step(j, pathlib.Path(j["dir"]))
            j.update(resume=step is not None, resumed_from=step)
            who = holder(pathlib.Path(j["dir"]))
            if who is not None:
                log(f"{j['run']}: in flight in another runner ({who}); skipped if it still is when its turn comes")
            elif step is not None:
                unit = "phases done" if j["engine"] == "hasac" else "env steps"
                log(f"{j['run']}: resuming from its checkpoint at {step} {unit}")
            elif (pathlib.Path(j["dir"]) / RUN_FILES["metrics"]).exists():
                log(f"{j['run']}: stopped before its first checkpoint, starts again from step 0")
        log(f"{head}, {jobs_in_parallel} parallel jobs of {threads} thread(s); estimated "
            f"{estimate_hours(cfg, jobs_in_parallel, todo):.2f} h at the rates measured on the project's 2-core machine")
        runner = LocalBackend(jobs_in_parallel)
    for j in todo:
        j["threads"] = threads
    rates = measured_rates(jobs)
    if stop_by is not None:
        log(f"starting only runs expected to finish by {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime(stop_by))}")
    progress = StudyProgress(cfg, todo, log, rates)
    queue = list(todo)
    futures: dict[Future, dict] = {}

    def start_next() -> Future | None:
        """Submits the run `next_run` picks, if any."""
        j = next_run(queue, cfg, rates, stop_by)
        if j is None:
            return None
        queue.remove(j)
        fut = runner.submit(j)
        futures[fut] = j
        return fut

    try:
        slots = len(todo) if stop_by is None or backend == "ray" else jobs_in_parallel
        pending = {f for f in (start_next() for _ in range(slots)) if f is not None}

        def in_flight(fs: set) -> list[tuple[dict, float]]:
            running = [futures[f] for f in fs]
            return list(zip(running, runner.fractions(running)))

        while pending:
            finished, pending = wait(pending, timeout=PROGRESS_EVERY_S, return_when=FIRST_COMPLETED)
            for fut in finished:
                j = futures[fut]
                try:
                    status = "done" + runner.finished(j, fut.result())
                    outcome = "done"
                except RunHeld as e:  # the other runner trains it; this one goes on with the rest
                    status, outcome = f"skipped: {e}", "skipped"
                except Exception as e:  # noqa: BLE001 - one failed run must not stop the study; it is reported
                    status, outcome = f"FAILED: {e}", "failed"
                progress.finished(j, status, outcome, in_flight(pending))
                # a finished run's wall clock is the best measure of the next ones' (the load now, not the last
                # sitting's): the rates are measured again before the next run is chosen
                if stop_by is not None:
                    j["done"] = outcome == "done" and is_complete(pathlib.Path(j["dir"]))
                    rates = measured_rates(jobs)
                    nxt = start_next()
                    if nxt is not None:
                        pending.add(nxt)
            flight = in_flight(pending)
            progress.tick(flight, runner.started([x for _, x in flight]))
    finally:
        runner.close()
    if queue:
        when = time.strftime("%H:%M UTC", time.gmtime(stop_by))
        log(f"{len(queue)} runs left for a later sitting: none of them is expected to finish by {when} "
            f"(this study's measured env steps/s per agent: "
            f"{', '.join(f'{a} {r:.0f}' for a, r in sorted(rates.items()) if ':' not in a) or 'none yet'})")
    progress.close()
    return progress.failed
