"""The facts every part of the comparison shares: agents, tasks, the metrics.csv schema, evaluation seeds, and which
policy is each agent's curve in each stage (docs/reference/compare.md)."""

from __future__ import annotations

import csv
import math
import os
import pathlib
from dataclasses import dataclass

from .. import _native

# The finger model a job without one ran on: every job planned before the model was a choice (its default then)
LEGACY_FINGERS = "kinematic"
# The module version of a study.json or job that names none (every one planned before it was a choice)
LEGACY_MODULE_VERSION = "v1"

# The facts the Rust agents define, read from them (bindings/src/lib.rs): evaluation episodes start from seeds
# EVAL_SEED + k for every agent; metrics.csv's columns; the paper's task order (HASAC's default sequence: window-open,
# window-close, drawer-open, drawer-close).
EVAL_SEED: int = _native.EVAL_SEED
CSV_COLUMNS: list[str] = _native.CSV_HEADER.split(",")
# A run's files, as the agents crate names them (agents/src/run/files.rs), by what each holds; the sb3 arm writes the
# same ones (metrics, config, summary)
RUN_FILES: dict[str, str] = _native.RUN_FILES
# The comparison's own records: a run's run.json (written last: a run that has it is complete) and a study's study.json
RUN_RECORD = "run.json"
STUDY_RECORD = "study.json"
TASKS: tuple[str, ...] = tuple(_native.HASAC_TASKS)
PRIMARY_TASK = "drawer-close"  # the paper's claim is strongest on the last task of the sequence
PROTOCOLS = ("single", "sequence")
# How the SAC arms (sb3 and Rust) meet a task (baseline.py): "task" = RapierWorld/<task>-v3 (with the run's fingers);
# "mt1" = the MT1 entry point of each simulator (RapierWorld/MT1, Meta-World/MT1), whose MT1_TASKS task vectors per seed
# are the same on both.
ENTRIES = ("task", "mt1")
MT1_TASKS: int = _native.MT1_TASKS


@dataclass(frozen=True)
class AgentKind:
    """How an agent of the comparison is trained."""
    name: str
    engine: str        # "sb3" (Python), "sac" or "hasac" (Rust: rapierworld.agents.train; SAC on an MT1 entry
                       # point rapierworld.agents.SAC, over the Gymnasium env)
    sequential: bool   # trains once over the task sequence in the "sequence" protocol
    description: str
    simulator: str = "rapier"  # "mujoco": MuJoCo Meta-World v3 (the fidelity arm; the mt1 entry point only)
    # RapierWorld's finger model (the env's ``fingers``; docs/design/physics.md) where the arm is about one model:
    # "contact-driven" is the drawer-close fix, "compliant" adds the window-open one (a gripper base that yields); None:
    # the study's own (its preset's ``fingers``), the MuJoCo arms' too (MuJoCo's fingers are its own)
    fingers: str | None = None
    # HASAC's engine only: whether the curriculum trains its hyper-actors (the curriculum ablation does not)
    hyper_actors: bool = False


AGENT_KINDS = {a.name: a for a in (
    AgentKind("sb3", "sb3", False, "stable-baselines3 SAC, each task from scratch"),
    AgentKind("sb3-mujoco", "sb3", False, "stable-baselines3 SAC on MuJoCo Meta-World v3 (the fidelity arm), each "
              "task from scratch", simulator="mujoco"),
    AgentKind("sac", "sac", False, "Rust SAC (stable-baselines3's algorithm), each task from scratch"),
    AgentKind("sac-mujoco", "sac", False, "Rust SAC on MuJoCo Meta-World v3 (the fidelity arm, through "
              "rapierworld.agents.SAC), each task from scratch", simulator="mujoco"),
    AgentKind("sac-contact", "sac", False, "Rust SAC on RapierWorld with contact-driven fingers (the drawer-close "
              "fix, docs/design/physics.md), each task from scratch", fingers="contact-driven"),
    AgentKind("sac-compliant", "sac", False, "Rust SAC on RapierWorld with contact-driven fingers on a compliant "
              "gripper base (the drawer-close and window-open fixes, docs/design/physics.md), each task from scratch",
              fingers="compliant"),
    AgentKind("sac-claws", "sac", False, "Rust SAC on RapierWorld with each finger split into claw and pad (the claws' "
              "friction 1: the candidate fix of the window-close jam, docs/design/physics.md), each task from scratch",
              fingers="kinematic-claws"),
    AgentKind("sac-compliant-claws", "sac", False, "Rust SAC on RapierWorld with the compliant model's fingers and base, "
              "each finger split into claw and pad (docs/design/physics.md), each task from scratch",
              fingers="compliant-claws"),
    AgentKind("sac-elite", "sac", False, "ablation: Rust SAC with HASAC's elite replay only, each task from scratch"),
    AgentKind("curriculum", "hasac", True, "ablation: HASAC's module curriculum and transfer, no hyper-actors"),
    AgentKind("hasac-single", "hasac", False, "ablation: HASAC's modules and task stage on each task alone, from "
              "scratch (same-task modules, no transfer from earlier tasks)", hyper_actors=True),
    AgentKind("hasac", "hasac", True, "HASAC: modules, transfer, hyper-actors, elite replay", hyper_actors=True),
)}
AGENTS = tuple(AGENT_KINDS)
SEQUENCE_DIR = "sequence"  # out/sequence/<agent>/seed<k>: one run over all tasks


def curve_policy(agent: str, phase: str) -> str:
    """The policy whose evaluations are the agent's learning curve in `phase`: SAC agents their own actor; HASAC's
    engine as the Rust side's hasac::curve_policy says (rho^{M_i} on the task during the module stages; the
    curriculum ablation, without hyper-actors, the module's actor on the task; then the task actor)."""
    kind = AGENT_KINDS[agent]
    if kind.engine != "hasac":
        return "agent"
    return _native.curve_policy(phase, kind.hyper_actors)


def study_setup(record: dict) -> dict:
    """A study.json's setup with what a file from before a key existed meant: a file that records no finger model or
    module version ran the kinematic model and v1."""
    return {"fingers": LEGACY_FINGERS, "module_version": LEGACY_MODULE_VERSION, **record}


def job_fingers(job: dict) -> str | None:
    """RapierWorld's finger model of a planned run (None for a MuJoCo run); a job planned before the model was a
    choice carries none and ran on the kinematic model."""
    return job.get("fingers", LEGACY_FINGERS) if job["simulator"] == "rapier" else None


def job_module_version(job: dict) -> str | None:
    """RapierWorld's module version of a planned run (None for a MuJoCo run); a job planned before the version was a
    choice carries none and ran on v1."""
    return job.get("module_version", LEGACY_MODULE_VERSION) if job["simulator"] == "rapier" else None


def atomic_write(path: pathlib.Path, data: bytes | str) -> None:
    """Writes ``path`` through a temporary name and a rename, so that a crash or a reader never sees half a file."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.part")
    tmp.write_bytes(data.encode() if isinstance(data, str) else data)
    os.replace(tmp, path)


def read_csv(path: pathlib.Path) -> list[dict]:
    with open(path, newline="") as f:
        r = csv.DictReader(f)
        if r.fieldnames != CSV_COLUMNS:
            raise ValueError(f"{path}: columns {r.fieldnames} are not the metrics.csv schema {CSV_COLUMNS}")
        return list(r)


def num(s: str) -> float:
    return float(s) if s != "" else math.nan


def fmt(x: float | None) -> str:
    """A CSV number: empty for missing or non-finite values."""
    return "" if x is None or (isinstance(x, float) and not math.isfinite(x)) else repr(float(x))


def net_arch(sac: dict) -> tuple[int, ...]:
    """The hidden-layer widths of a SAC config: its ``net_arch``, or ``[hidden] * layers`` in results written
    before net_arch existed (so that every committed study still reports); stable-baselines3's [256, 256] if
    neither is given."""
    if "net_arch" in sac:
        return tuple(int(w) for w in sac["net_arch"])
    if "hidden" in sac or "layers" in sac:
        return (int(sac.get("hidden", 256)),) * int(sac.get("layers", 2))
    return (256, 256)


def shape_label(sac: dict) -> str:
    """A SAC config's networks for tables: "2 x 64", "400-300"."""
    arch = net_arch(sac)
    return f"{len(arch)} x {arch[0]}" if len(set(arch)) == 1 else "-".join(map(str, arch))

