"""The Ray backend of the comparison (docs/distributed.md): every run of a study is one Ray task with ``num_cpus`` = its
threads, on whatever node Ray picks; no filesystem is shared.

- A run trains in a scratch directory of its node. A thread beside it ships every file that changes (checkpoints,
  metrics.csv, ...) to :class:`RunStore`, a Ray actor pinned to the driver's node, which writes them atomically into
  the driver's ``--out``. The driver's copy is therefore never older than the run's last checkpoint.
- A worker that dies (node lost, process killed, out of memory) is retried by Ray (``MAX_RETRIES``). The retry fetches
  the run's files from the store and resumes from its last checkpoint: Rust SAC and stable-baselines3 at step
  granularity (at most ``checkpoint_every`` env steps redone), HASAC at phase granularity. metrics.csv is cut back to
  the checkpoint by the resume, so every evaluation is in it exactly once, in order.
- ``run.json`` with ``complete: true`` is written last, by the driver, after every other file of the run has arrived;
  a study stopped with Ctrl-C and started again skips complete runs and resumes the others from their checkpoints.
- Each attempt is logged in the run's ``attempts.jsonl`` (pid, host, node, the step it resumed from).
"""

from __future__ import annotations

import json
import os
import pathlib
import shutil
import socket
import sys
import tempfile
import threading
import time

from .schema import atomic_write

RAY_MISSING = ('the ray backend needs Ray: pip install "./bindings[ray]" (or pip install "ray>=2.9" tqdm) on the '
               "driver and on every node")
MAX_RETRIES = 3        # Ray retries of a run whose worker died
SYNC_S = 1.0           # how often a run's changed files are shipped to the driver
PROGRESS_S = 2.0       # how often the driver redraws its progress
LOG_EVERY_S = 30.0     # progress line interval when stderr is not a terminal
# Files whose presence says a run can resume, by engine; each is written after the files it depends on, so it is read
# first and the rest after it (a snapshot is never older than its marker).
MARKERS = {"sac": "checkpoint.safetensors", "hasac": "hasac/progress.json", "sb3": "sb3_state.json"}
FINAL = "run.json"     # written last by the driver: complete runs are skipped
ATTEMPTS = "attempts.jsonl"  # the store's log of a run's attempts
DRIVER_OWNED = (FINAL, ATTEMPTS)  # never shipped from a worker


def require_ray():
    try:
        import ray
    except ImportError as e:
        raise RuntimeError(RAY_MISSING) from e
    return ray


def _files(d: pathlib.Path) -> dict[str, tuple[int, int]]:
    """Relative path -> (mtime_ns, size) of every file under d (temporary '.<name>.part' files left out)."""
    out = {}
    for p in d.rglob("*"):
        if p.is_file() and not p.name.startswith("."):  # ".name.part...": a file still being written
            st = p.stat()
            out[p.relative_to(d).as_posix()] = (st.st_mtime_ns, st.st_size)
    return out


class RunStore:
    """The driver-side copy of every run (a Ray actor on the driver's node): files in, files out, attempts and
    progress. Paths are relative to the study's --out."""

    def __init__(self, out: str) -> None:
        self.out = pathlib.Path(out)
        self.progress: dict[str, float] = {}    # run -> fraction of its env steps done
        self.running: dict[str, int] = {}       # run -> pid of its current attempt

    def fetch(self, run: str) -> dict[str, bytes]:
        d = self.out / run
        return {rel: (d / rel).read_bytes() for rel in _files(d) if rel not in DRIVER_OWNED} if d.is_dir() else {}

    def put(self, run: str, files: dict[str, bytes], progress: float | None = None) -> None:
        for rel, data in files.items():
            atomic_write(self.out / run / rel, data)
        if progress is not None:
            self.progress[run] = progress

    def attempt(self, run: str, info: dict) -> int:
        """Logs an attempt of ``run``; returns its number (1 for the first)."""
        path = self.out / run / ATTEMPTS
        path.parent.mkdir(parents=True, exist_ok=True)
        n = len(path.read_text().splitlines()) + 1 if path.exists() else 1
        with open(path, "a") as f:
            f.write(json.dumps(dict(info, attempt=n)) + "\n")
        self.running[run] = info["pid"]
        return n

    def finished(self, run: str) -> None:
        self.running.pop(run, None)
        self.progress[run] = 1.0

    def status(self) -> tuple[dict[str, float], dict[str, int]]:
        return dict(self.progress), dict(self.running)


class _Sync(threading.Thread):
    """Ships a run's changed files to the store every SYNC_S seconds: the marker first, then the rest."""

    def __init__(self, store, run: str, local: pathlib.Path, marker: str, progress) -> None:
        super().__init__(daemon=True)
        self.store, self.run_name, self.local, self.marker, self.progress = store, run, local, marker, progress
        self.seen = _files(local)  # what the store already has (fetched for a resume)
        self.stop = threading.Event()
        self.error: BaseException | None = None

    def ship(self, final: bool = False) -> None:
        import ray

        files: dict[str, bytes] = {}
        marker = self.local / self.marker
        if marker.exists():
            st = marker.stat()
            if self.seen.get(self.marker) != (st.st_mtime_ns, st.st_size):
                files[self.marker] = marker.read_bytes()
                self.seen[self.marker] = (st.st_mtime_ns, st.st_size)
        for rel, sig in _files(self.local).items():  # listed after the marker was read: never older than it
            if rel == self.marker or rel in DRIVER_OWNED or self.seen.get(rel) == sig:
                continue
            try:
                files[rel] = (self.local / rel).read_bytes()
            except FileNotFoundError:  # replaced between listing and reading: the next round ships it
                continue
            self.seen[rel] = sig
        if files or final:
            ray.get(self.store.put.remote(self.run_name, files, self.progress()))

    def run(self) -> None:
        while not self.stop.wait(SYNC_S):
            try:
                self.ship()
            except BaseException as e:  # noqa: BLE001 - reported when the run ends
                self.error = e
                return


def resume_step(engine: str, local: pathlib.Path) -> int | None:
    """The step a run resumes from (HASAC: the number of phases done), or None when it starts afresh."""
    marker = local / MARKERS[engine]
    if not marker.exists():
        return None
    if engine == "sb3":
        return int(json.loads(marker.read_text())["step"])
    if engine == "hasac":
        return len(json.loads(marker.read_text()).get("done", []))
    # a safetensors file: an 8-byte little-endian header length, then the JSON header; the checkpoint's own header
    # (agents/src/checkpoint.rs) is the metadata entry "rapierworld"
    with open(marker, "rb") as f:
        header = json.loads(f.read(int.from_bytes(f.read(8), "little")))
    return int(json.loads(header["__metadata__"]["rapierworld"])["run_step"])


def run_on_worker(job: dict, store) -> dict:
    """One run as a Ray task: fetch the run's files from the store, resume if they hold a checkpoint, train in a
    scratch directory while shipping changed files, return the run's record (the driver writes run.json)."""
    import ray

    import rapierworld

    from .runner import one_run, progress_fraction

    if rapierworld.__version__ != job["version"]:
        raise RuntimeError(f"rapierworld {rapierworld.__version__} on {socket.gethostname()}, the driver has "
                           f"{job['version']}: install the same version on every node")
    local = pathlib.Path(tempfile.mkdtemp(prefix="rapierworld-run-"))
    try:
        for rel, data in ray.get(store.fetch.remote(job["run"])).items():
            atomic_write(local / rel, data)
        step = resume_step(job["engine"], local)
        if step is not None and job["engine"] != "hasac" and step >= job["steps"]:
            step = None  # killed between its last checkpoint and its end: the last phase is rerun from scratch
        if step is None:
            shutil.rmtree(local)
            local.mkdir()
        info = dict(pid=os.getpid(), host=socket.gethostname(), node=ray.get_runtime_context().get_node_id(),
                    resumed_from=step, unit="phases done" if job["engine"] == "hasac" else "env steps",
                    started=time.strftime("%Y-%m-%dT%H:%M:%S"))
        n = ray.get(store.attempt.remote(job["run"], info))
        what = "from scratch" if step is None else f"resuming from its checkpoint at {step} {info['unit']}"
        print(f"{job['run']}: attempt {n} on {info['host']} (pid {info['pid']}), {what}", flush=True)
        sync = _Sync(store, job["run"], local, MARKERS[job["engine"]], lambda: progress_fraction(job, local))
        sync.start()
        try:
            record = one_run(dict(job, dir=str(local), resume=step is not None))
        finally:
            sync.stop.set()
            sync.join()
        if sync.error is not None:
            raise RuntimeError(f"shipping {job['run']}'s files to the driver failed: {sync.error}") from sync.error
        sync.ship(final=True)
        record.update(attempts=n, resumed_from=step)
        return record
    finally:
        shutil.rmtree(local, ignore_errors=True)


def _init(ray, address: str | None) -> None:
    os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
    try:
        if address:
            ray.init(address=address, log_to_driver=True)
        else:
            # a private single-machine cluster: every port on loopback, no dashboard (docs/distributed.md, Security)
            ray.init(num_cpus=os.cpu_count(), include_dashboard=False, _node_ip_address="127.0.0.1",
                     log_to_driver=True)
    except Exception as e:  # noqa: BLE001 - Ray's connection and authentication errors, said plainly
        where = f"join the Ray cluster at {address}" if address else "start a local Ray instance"
        raise RuntimeError(f"could not {where}: {type(e).__name__}: {e}") from e


class _Progress:
    """Runs done / running / failed, env steps/s over the cluster and the ETA: a tqdm bar on a terminal, a line every
    LOG_EVERY_S seconds otherwise."""

    def __init__(self, total_steps: int, runs: int, log) -> None:
        self.total, self.runs, self.log = total_steps, runs, log
        self.start = time.perf_counter()
        self.last_line = 0.0
        self.bar = None
        if sys.stderr.isatty():
            from tqdm import tqdm

            self.bar = tqdm(total=total_steps, unit="env step", unit_scale=True, dynamic_ncols=True)

    def update(self, done_steps: float, done: int, running: int, failed: int) -> None:
        state = f"runs {done}/{self.runs} done, {running} running, {failed} failed"
        if self.bar is not None:
            self.bar.n = int(done_steps)
            self.bar.set_postfix_str(state, refresh=True)
            return
        now = time.perf_counter() - self.start
        if now - self.last_line >= LOG_EVERY_S or done + failed == self.runs:
            self.last_line = now
            rate = done_steps / now if now > 0 else 0.0
            eta = (self.total - done_steps) / rate if rate > 0 else float("nan")
            self.log(f"{state}; {rate:.0f} env steps/s over the cluster, elapsed {now / 60:.1f} min, "
                     f"ETA {eta / 60:.1f} min")

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def run_ray(todo: list[dict], out: pathlib.Path, address: str | None, threads: int, log=print) -> int:
    """Runs ``todo`` (runner.plan's jobs) as Ray tasks; returns the number of failed runs."""
    ray = require_ray()
    from ray.util.scheduling_strategies import NodeAffinitySchedulingStrategy

    import rapierworld

    from .runner import complete_record

    _init(ray, address)
    try:
        here = ray.get_runtime_context().get_node_id()
        store = ray.remote(RunStore).options(
            num_cpus=0, scheduling_strategy=NodeAffinitySchedulingStrategy(here, soft=False)).remote(str(out.resolve()))
        task = ray.remote(run_on_worker).options(num_cpus=threads, max_retries=MAX_RETRIES, retry_exceptions=False)
        pending = {}
        for j in todo:
            j.update(threads=threads, version=rapierworld.__version__,
                     run=pathlib.Path(j["dir"]).resolve().relative_to(out.resolve()).as_posix())
            pending[task.remote(j, store)] = j
        weights = {j["run"]: j["steps"] * len(j["tasks"]) for j in todo}
        progress = _Progress(sum(weights.values()), len(todo), log)
        done = failed = 0
        try:
            while pending:
                ready, _ = ray.wait(list(pending), num_returns=len(pending), timeout=PROGRESS_S)
                for ref in ready:
                    j = pending.pop(ref)
                    try:
                        record = ray.get(ref)
                        complete_record(pathlib.Path(j["dir"]), record)
                        done += 1
                        status = "done" + (f" (attempt {record['attempts']}, resumed from {record['resumed_from']})"
                                           if record["attempts"] > 1 else "")
                    except Exception as e:  # noqa: BLE001 - one failed run must not stop the study; it is reported
                        failed += 1
                        status = f"FAILED: {e}"
                    ray.get(store.finished.remote(j["run"]))
                    log(f"{j['run']}: {status}")
                fractions, running = ray.get(store.status.remote())
                progress.update(sum(weights[r] * fractions.get(r, 0.0) for r in weights), done, len(running), failed)
        finally:
            progress.close()
        return failed
    finally:
        ray.shutdown()
