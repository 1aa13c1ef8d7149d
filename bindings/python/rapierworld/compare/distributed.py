"""The Ray backend of the comparison (docs/reference/distributed.md): every run of a study is one Ray task with ``num_cpus`` = its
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
import tempfile
import threading
import time

from .jobs import MARKERS, complete_record, one_run, progress_fraction, resume_step
from .schema import RUN_RECORD, atomic_write

RAY_MISSING = ('the ray backend needs Ray: pip install "./bindings[ray]" (or pip install "ray>=2.9" tqdm) on the '
               "driver and on every node")
MAX_RETRIES = 3        # Ray retries of a run whose worker died
SYNC_S = 1.0           # how often a run's changed files are shipped to the driver
FINAL = RUN_RECORD     # written last by the driver: complete runs are skipped
ATTEMPTS = "attempts.jsonl"  # the store's log of a run's attempts
DRIVER_OWNED = (FINAL, ATTEMPTS)  # never shipped from a worker


def require_ray(local: bool = False):
    """Ray, imported; with ``local`` for a private instance on this machine bound to loopback (127.0.0.1), which
    is Ray's choice when its cluster switch ``RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER`` is off: read once, when Ray is
    imported, and left as the caller set it if set."""
    if local:
        os.environ.setdefault("RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER", "0")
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
        self.current: dict[str, int] = {}       # run -> number of its current attempt

    def fetch(self, run: str) -> dict[str, bytes]:
        d = self.out / run
        return {rel: (d / rel).read_bytes() for rel in _files(d) if rel not in DRIVER_OWNED} if d.is_dir() else {}

    def put(self, run: str, attempt: int, files: dict[str, bytes], progress: float | None = None) -> bool:
        """Writes files of ``run`` from its attempt ``attempt``; refused (False, nothing written) unless that is the
        run's current attempt: a worker cut off from Ray but still alive must not interleave its writes with those
        of the retry that replaced it."""
        if self.current.get(run) != attempt:
            return False
        for rel, data in files.items():
            atomic_write(self.out / run / rel, data)
        if progress is not None:
            self.progress[run] = progress
        return True

    def attempt(self, run: str, info: dict) -> int:
        """Logs an attempt of ``run``; returns its number (1 for the first)."""
        path = self.out / run / ATTEMPTS
        path.parent.mkdir(parents=True, exist_ok=True)
        n = len(path.read_text().splitlines()) + 1 if path.exists() else 1
        with open(path, "a") as f:
            f.write(json.dumps(dict(info, attempt=n)) + "\n")
        self.running[run] = info["pid"]
        self.current[run] = n
        return n

    def finished(self, run: str) -> None:
        self.running.pop(run, None)
        self.current.pop(run, None)
        self.progress[run] = 1.0

    def status(self) -> tuple[dict[str, float], dict[str, int]]:
        return dict(self.progress), dict(self.running)


class _Sync(threading.Thread):
    """Ships a run's changed files to the store every SYNC_S seconds: the marker first, then the rest."""

    def __init__(self, store, run: str, attempt: int, local: pathlib.Path, marker: str, progress) -> None:
        super().__init__(daemon=True)
        self.store, self.run_name, self.attempt, self.local = store, run, attempt, local
        self.marker, self.progress = marker, progress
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
        if (files or final) and not ray.get(self.store.put.remote(self.run_name, self.attempt, files, self.progress())):
            raise RuntimeError(f"{self.run_name}: attempt {self.attempt} was superseded by a retry; its files are "
                               "not the run's any more")

    def run(self) -> None:
        while not self.stop.wait(SYNC_S):
            try:
                self.ship()
            except BaseException as e:  # noqa: BLE001 - reported when the run ends
                self.error = e
                return


def run_on_worker(job: dict, store) -> dict:
    """One run as a Ray task: fetch the run's files from the store, resume if they hold a checkpoint, train in a
    scratch directory while shipping changed files, return the run's record (the driver writes run.json)."""
    import ray

    import rapierworld

    if rapierworld.__version__ != job["version"]:
        raise RuntimeError(f"rapierworld {rapierworld.__version__} on {socket.gethostname()}, the driver has "
                           f"{job['version']}: install the same version on every node")
    local = pathlib.Path(tempfile.mkdtemp(prefix="rapierworld-run-"))
    try:
        for rel, data in ray.get(store.fetch.remote(job["run"])).items():
            atomic_write(local / rel, data)
        step = resume_step(job, local)
        if step is None:
            shutil.rmtree(local)
            local.mkdir()
        info = dict(pid=os.getpid(), host=socket.gethostname(), node=ray.get_runtime_context().get_node_id(),
                    resumed_from=step, unit="phases done" if job["engine"] == "hasac" else "env steps",
                    started=time.strftime("%Y-%m-%dT%H:%M:%S"))
        n = ray.get(store.attempt.remote(job["run"], info))
        what = "from scratch" if step is None else f"resuming from its checkpoint at {step} {info['unit']}"
        print(f"{job['run']}: attempt {n} on {info['host']} (pid {info['pid']}), {what}", flush=True)
        sync = _Sync(store, job["run"], n, local, MARKERS[job["engine"]], lambda: progress_fraction(job, local))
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


class RayBackend:
    """Runs jobs as Ray tasks (``num_cpus`` = their threads, retried up to MAX_RETRIES times), with the run store on
    this node; ``submit`` returns a concurrent.futures.Future, so the study's one job loop (runner.run_all) drives
    both backends. The driver writes run.json when a run's result arrives."""

    name = "ray"

    def __init__(self, out: pathlib.Path, address: str | None, threads: int) -> None:
        self.ray = ray = require_ray(local=address is None)
        from ray.util.scheduling_strategies import NodeAffinitySchedulingStrategy

        import rapierworld

        self.out, self.version = out.resolve(), rapierworld.__version__
        os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
        try:
            if address:
                ray.init(address=address, log_to_driver=True)
            else:
                # a private single-machine instance: no dashboard, every port on loopback (require_ray(local=True)
                # set Ray's own switch for that before Ray was imported; docs/reference/distributed.md, Security)
                ray.init(num_cpus=os.cpu_count(), include_dashboard=False, log_to_driver=True)
        except Exception as e:  # noqa: BLE001 - Ray's connection and authentication errors, said plainly
            where = f"join the Ray cluster at {address}" if address else "start a local Ray instance"
            raise RuntimeError(f"could not {where}: {type(e).__name__}: {e}") from e
        here = ray.get_runtime_context().get_node_id()
        self.store = ray.remote(RunStore).options(
            num_cpus=0, scheduling_strategy=NodeAffinitySchedulingStrategy(here, soft=False)).remote(str(self.out))
        self.task = ray.remote(run_on_worker).options(num_cpus=threads, max_retries=MAX_RETRIES,
                                                      retry_exceptions=False)

    def submit(self, job: dict):
        job["version"] = self.version
        return self.task.remote(job, self.store).future()

    def fractions(self, jobs: list[dict]) -> list[float]:
        progress, _ = self.ray.get(self.store.status.remote())
        return [progress.get(j["run"], 0.0) for j in jobs]

    def started(self, fractions: list[float]) -> int:
        """How many of the unfinished runs (their fractions done, from the run store) have started: those a worker
        has shipped progress for."""
        return sum(1 for x in fractions if x > 0)

    def finished(self, job: dict, record: dict) -> str:
        """Writes the run's run.json (every other file of it has arrived) and says how many attempts it took."""
        complete_record(pathlib.Path(job["dir"]), record)
        self.ray.get(self.store.finished.remote(job["run"]))
        return f" (attempt {record['attempts']}, resumed from {record['resumed_from']})" if record["attempts"] > 1 else ""

    def close(self) -> None:
        self.ray.shutdown()
