"""One run of a study, as a worker executes it (in a local process or a Ray task): its setup record (run.json), the
training call for its engine, resume from the checkpoint its directory holds, and how far it has got."""

from __future__ import annotations

import contextlib
import json
import os
import pathlib
import platform
import socket
import time

import numpy as np

from .baseline import STATE as SB3_STATE
from .curves import is_complete
from .presets import hasac_overrides
from .schema import RUN_FILES, RUN_RECORD, atomic_write, job_fingers, job_module_version

# The file whose presence says a run can resume, by engine; each is written after the files it depends on.
MARKERS = {"sac": RUN_FILES["checkpoint"], "hasac": f"{RUN_FILES['hasac_dir']}/{RUN_FILES['hasac_progress']}",
           "sb3": SB3_STATE}


# The instruction sets that pick gemm's fp32 kernels (AVX2 + FMA or AVX-512, which round differently) and the bf16
# path's (AVX-512-BF16, AMX), as /proc/cpuinfo names them.
SIMD_FLAGS = ("avx2", "fma", "avx512f", "avx512_bf16", "amx_bf16", "amx_tile")


def _cpuinfo() -> dict[str, str]:
    """The first processor's fields of /proc/cpuinfo (empty where there is none)."""
    fields: dict[str, str] = {}
    try:
        text = pathlib.Path("/proc/cpuinfo").read_text()
    except OSError:
        return fields
    for line in text.split("\n\n", 1)[0].splitlines():
        key, sep, value = line.partition(":")
        if sep:
            fields.setdefault(key.strip(), value.strip())
    return fields


def cpu_model(info: dict[str, str] | None = None) -> str:
    """The CPU's model name (/proc/cpuinfo on Linux, or its fields ``info`` already read; ``platform.processor()``,
    empty on Linux, elsewhere): the instruction set decides gemm's kernels and so the exact numbers of a run, and the
    model its speed."""
    return (_cpuinfo() if info is None else info).get("model name") or platform.processor()


def cpu_id(info: dict[str, str] | None = None) -> dict:
    """The CPU's family and model numbers and its SIMD instruction sets (of :data:`SIMD_FLAGS`): a virtual machine may
    name its CPU only "AMD EPYC", where family 25 (Zen 3, AVX2) and 26 (Zen 5, AVX-512) train the same seed
    differently and at different speeds. Empty where /proc/cpuinfo is missing."""
    info = _cpuinfo() if info is None else info
    if not info:
        return {}
    flags = set(info.get("flags", "").split())
    return {"family": info.get("cpu family"), "model": info.get("model"), "simd": [f for f in SIMD_FLAGS if f in flags]}


def machine() -> dict:
    import gymnasium

    import rapierworld

    cpu = _cpuinfo()  # read once for both fields
    info = dict(python=platform.python_version(), platform=platform.platform(), processor=cpu_model(cpu),
                cpu=cpu_id(cpu), cpus=os.cpu_count(), rapierworld=rapierworld.__version__, code=rapierworld.BUILD,
                gymnasium=gymnasium.__version__, numpy=np.__version__)
    try:
        import stable_baselines3
        import torch

        info.update(stable_baselines3=stable_baselines3.__version__, torch=torch.__version__)
    except ImportError:
        pass
    return info


def progress_fraction(job: dict, d: pathlib.Path) -> float:
    """The fraction of a run's env steps done, from the last row of its metrics.csv in ``d`` (0 when none): its step
    within its task, and for a sequence run the tasks before it."""
    try:
        with open(d / RUN_FILES["metrics"], "rb") as f:
            header = f.readline().decode().strip().split(",")
            f.seek(max(0, f.seek(0, 2) - 4096))
            last = dict(zip(header, f.read().decode(errors="replace").strip().splitlines()[-1].split(",")))
        i = job["tasks"].index(last["task"]) if last.get("task") in job["tasks"] else 0
        return min(1.0, (i * job["steps"] + int(last["step"])) / (job["steps"] * len(job["tasks"])))
    except (OSError, IndexError, ValueError, KeyError):
        return 0.0


def checkpoint_every(job: dict) -> int:
    """A run checkpoints ``checkpoints`` times (the preset's; default four: a resume redoes at most a quarter of a run,
    or of a HASAC phase). With one, a run's only checkpoint is its last step: an interrupted Rust SAC or
    stable-baselines3 run then starts again from step 0 and is what it would have been in one go (a mid-run resume
    starts a new replay buffer), and HASAC resumes at its phase boundaries as always."""
    return max(job["steps"] // job.get("checkpoints", 4), 1)


# The file a run in flight holds in its directory: two runners of one study (a second core freed part-way through a
# sitting, a narrowed runner beside the main one) never train the same run at once.
LOCK = "runner.lock"


class RunHeld(RuntimeError):
    """The run is in flight in another runner of the same study: this runner leaves it alone (not a failure)."""


def _started(pid: int) -> str | None:
    """When process ``pid`` started, in clock ticks since boot (/proc/<pid>/stat's 22nd field; None where there is
    no /proc or no such process): with the pid it names one process, so a lock whose pid was reused is seen as
    stale."""
    try:
        stat = pathlib.Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    return stat.rsplit(")", 1)[1].split()[19]  # fields after the command name, which may hold spaces


def _alive(pid: int, started: str | None) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's process: alive
        pass
    now = _started(pid)
    return started is None or now is None or now == started


def holder(d: pathlib.Path) -> str | None:
    """Who holds the run in ``d`` ("pid N on HOST since T"), or None when no process does: no lock, an unreadable
    one, or one whose process on this host has ended (a runner killed with its worker, a session that ended; a pid
    since reused by another process counts as ended). A holder on another host cannot be checked from here and
    counts as alive."""
    try:
        info = json.loads((d / LOCK).read_text())
        pid, host = int(info["pid"]), str(info["host"])
    except (OSError, ValueError, KeyError, TypeError):
        return None
    if host == socket.gethostname() and not _alive(pid, info.get("started")):
        return None
    return f"pid {pid} on {host} since {info.get('since', '?')}"


@contextlib.contextmanager
def run_lock(d: pathlib.Path):
    """Holds the run in ``d`` for this process while the block runs; raises RunHeld if another live process holds it.
    A lock left by a process that has ended is taken over (the files it left resume as always)."""
    d.mkdir(parents=True, exist_ok=True)
    info = json.dumps(dict(pid=os.getpid(), started=_started(os.getpid()), host=socket.gethostname(),
                           since=time.strftime("%Y-%m-%dT%H:%M:%S")))
    for _ in range(2):
        try:
            fd = os.open(d / LOCK, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
        except FileExistsError:
            who = holder(d)
            if who is not None:
                raise RunHeld(f"in flight in another runner ({who})") from None
            (d / LOCK).unlink(missing_ok=True)  # stale: the next try takes it
            continue
        with os.fdopen(fd, "w") as f:
            f.write(info)
        break
    else:  # another runner took the stale lock between our two tries
        raise RunHeld(f"in flight in another runner ({holder(d) or 'just taken'})")
    try:
        yield
    finally:
        (d / LOCK).unlink(missing_ok=True)


def complete_record(d: pathlib.Path, record: dict) -> None:
    """Writes the run's run.json with ``complete: true``, atomically: the last file of a run, so that a run is
    skipped only when everything else of it is on disk."""
    atomic_write(d / RUN_RECORD, json.dumps(dict(record, complete=True), indent=2))


def one_run(job: dict) -> dict:
    """A single training run (in a worker process); with ``job["resume"]`` it continues from the checkpoint in its
    directory (the Ray backend's retries, docs/reference/distributed.md)."""
    d = pathlib.Path(job["dir"])
    if is_complete(d):
        # finished since the study was planned (by another runner of a narrowed study, or copied in): a study run
        # over several sittings keeps it as it is rather than training it again over its files
        return json.loads((d / RUN_RECORD).read_text())
    with run_lock(d):
        if is_complete(d):  # finished by the runner that held it until now
            return json.loads((d / RUN_RECORD).read_text())
        if not job.get("resume"):
            # another runner may have got part-way since this one planned the run: go on from its checkpoint
            step = resume_step(job, d)
            job = dict(job, resume=step is not None, resumed_from=step)
        return _train(job, d)


def _train(job: dict, d: pathlib.Path) -> dict:
    """`one_run`'s training, with the run's directory held."""
    threads = job["threads"]
    resume = bool(job.get("resume"))
    os.environ["RAYON_NUM_THREADS"] = str(threads)
    from rapierworld import agents

    configs = agent_configs(job)
    sac = configs["sac"]
    record = dict(agent=job["agent"], task=job["task"] or "all", tasks=job["tasks"], seed=job["seed"],
                  simulator=job["simulator"], entry=job["entry"], steps=job["steps"], eval_every=job["eval_every"],
                  eval_episodes=job["eval_episodes"], sac=sac,
                  threads=threads, machine=machine(), started=time.strftime("%Y-%m-%dT%H:%M:%S"), complete=False,
                  backend=job.get("backend", "local"), resumed_from=job.get("resumed_from"))
    if job["simulator"] == "rapier":
        record["fingers"] = job_fingers(job)
        record["module_version"] = job_module_version(job)
    record.update({k: v for k, v in configs.items() if k != "sac" and v is not None})
    (d / RUN_RECORD).write_text(json.dumps(record, indent=2))
    t, cpu = time.perf_counter(), time.process_time()
    if job["engine"] == "sb3":
        import torch

        from .baseline import sb3_train

        torch.set_num_threads(threads)
        result = sb3_train(job["task"], job["seed"], job["steps"], sac, job["eval_every"], job["eval_episodes"], d,
                           agent=job["agent"], simulator=job["simulator"], entry=job["entry"],
                           checkpoint_every=checkpoint_every(job), resume=resume, fingers=job_fingers(job))
    elif job["entry"] == "mt1":
        result = rust_mt1_train(job, d, resume)
    else:
        # the study owns its run directories: a run that is not resumed starts again from scratch (overwrite)
        args, kwargs = rust_run(job, d)
        result = agents.train(*args, resume=resume, overwrite=not resume, **kwargs)
    # a resumed run's wall clock includes its earlier attempts (as its metrics.csv's wall_s does)
    # CPU time of this process (every thread: Rust's, torch's, MuJoCo's) over this attempt alone; with a load beside
    # the study, wall_s measures the load as much as the run, cpu_s the run
    record.update(wall_s=result["wall_s"] if resume else time.perf_counter() - t, cpu_s=time.process_time() - cpu)
    complete_record(d, record)
    return dict(record, complete=True)


def agent_configs(job: dict) -> dict:
    """The configs a run trains with: SAC's (every engine), HASAC's curriculum (HASAC's engine), the elite buffer
    (the sac-elite ablation); None where the run has none."""
    from rapierworld import agents

    sac = agents.sac_config("sb3", **job["sac"])
    # HASAC trains its networks with the run's SAC config (the agents crate sets its `sac` to the spec's), so its
    # record holds that one, not HASAC's default
    hasac = (dict(agents.hasac_config(**hasac_overrides(job["agent"], job["hasac"]), tasks=job["tasks"]), sac=sac)
             if job["engine"] == "hasac" else None)
    elite = agents.hasac_config()["elite"] if job["agent"] == "sac-elite" else None
    return dict(sac=sac, hasac=hasac, elite=elite)


def rust_run(job: dict, d: pathlib.Path) -> tuple[tuple, dict]:
    """``agents.train``'s arguments for the Rust run of ``job`` into ``d``: its configs and schedule (resume and
    overwrite are the caller's)."""
    args = (job["engine"], job["task"] or "all", job["steps"], job["seed"], d)
    # label: metrics.csv's agent column names the arm (hasac-single trains HASAC's engine, whose own name is "hasac")
    return args, dict(eval_every=job["eval_every"], eval_episodes=job["eval_episodes"],
                      checkpoint_every=checkpoint_every(job), progress=False, fingers=job_fingers(job),
                      module_version=job_module_version(job), label=job["agent"], **agent_configs(job))


def rust_mt1_train(job: dict, d: pathlib.Path, resume: bool) -> dict:
    """Rust SAC on an MT1 entry point (``rapierworld.agents.SAC`` over the Gymnasium env): the sb3 arms' training env
    and evaluation episodes (baseline.make_envs), the Rust runs' files; returns the summary."""
    from rapierworld import agents

    from .baseline import eval_by_index, make_envs

    env, eval_env, reset_eval = make_envs(job["simulator"], "mt1", job["task"], job["seed"], job["eval_episodes"],
                                          fingers=job_fingers(job))
    model = agents.SAC("MlpPolicy", env, eval_env=eval_by_index(eval_env, reset_eval),
                       **agents.sac_kwargs(agent_configs(job)["sac"]), seed=job["seed"], eval_freq=job["eval_every"],
                       n_eval_episodes=job["eval_episodes"], checkpoint_every=checkpoint_every(job), out=d,
                       name=job["task"], label=job["agent"], overwrite=not resume)
    return model.learn(job["steps"]).summary


def check(job: dict) -> str | None:
    """What ``agents.train`` would refuse in this job before its first step (a Rust run's config and budgets), or
    None; stable-baselines3 runs have no such check."""
    if job["engine"] == "sb3":
        return None
    from rapierworld import agents
    from rapierworld.errors import InvalidArgument

    args, kwargs = rust_run(job, pathlib.Path(job["dir"]))
    try:
        agents.check(*args, **kwargs)
    except InvalidArgument as e:
        return str(e)
    return None


def resume_step(job: dict, d: pathlib.Path) -> int | None:
    """Where the run in ``d`` resumes (env steps; HASAC: phases done), or None when it must start afresh (no
    checkpoint). A checkpoint at the run's last step (stopped after it, before the run's final files) resumes too:
    the run is finished from it without training."""
    engine = job["engine"]
    marker = d / MARKERS[engine]
    if not marker.exists():
        return None
    if engine == "hasac":
        return len(json.loads(marker.read_text()).get("done", []))
    if engine == "sb3":
        step = int(json.loads(marker.read_text())["step"])
    else:
        from rapierworld import agents

        step = int(agents.load_policy(marker).header["run_step"])  # the checkpoint's header, read by the bindings
    return step if step <= job["steps"] else None
