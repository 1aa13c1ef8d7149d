"""The studies the comparison knows, and their cost on this project's 2-core machine.

Every preset names its protocol ("single": every agent trains each task on its own; "sequence": HASAC and the
curriculum ablation train once over the tasks in the paper's order, the others each task from scratch), its tasks,
agents, seeds, the env-step budget per run and task, the evaluation grid, the SAC hyperparameters shared by every
agent (stable-baselines3's defaults plus these overrides) and HASAC's curriculum overrides (module fractions: every
module budget must be a multiple of eval_every). Optional: ``task_steps`` (a budget per task), ``agent_tasks`` (an arm
that runs on some of the tasks only) and ``checkpoints`` (per run, default 4; 1 makes a stopped run start again, so
that a study over several sittings is as if run in one go) and ``fingers`` (RapierWorld's finger model of every arm that
does not name its own, default ``rapierworld.DEFAULT_FINGERS``; the presets of the studies docs/ reports name
"kinematic", the model they ran on) and ``module_version`` (of every RapierWorld arm's module envs, default
``rapierworld.DEFAULT_MODULE_VERSION``; the reported studies' presets name "v1"). docs/reference/compare.md lists
them with their measured cost."""

from __future__ import annotations

import json

from .. import _native
from .schema import AGENT_KINDS, AGENTS, ENTRIES, MT1_TASKS, TASKS, net_arch, shape_label

# the agents of the main studies: every one on the study's finger model
ALL_AGENTS = [a for a in AGENTS if AGENT_KINDS[a].simulator == "rapier" and AGENT_KINDS[a].fingers is None]
# The finger model and module version of the studies reported in docs/ that ran before either was a choice: their
# presets name them, so that they reproduce their committed data
REPORTED = dict(fingers="kinematic", module_version="v1")
SMALL = dict(net_arch=[64, 64])
# The fidelity preset's budgets, from its pilot (docs/studies/fidelity.md, "The first study", "Protocol"; raw data in
# docs/data/pilot/fidelity-budget, seed 100): stable-baselines3 SAC 2 x 64 on MuJoCo's MT1 first reaches 100 % success
# on window-open at 95 000 env steps (learning rate 3e-4; 1e-3 is no faster: 90 % at 90 000), and drawer-close at
# 5 000. Its rate (env steps/s of one run beside another, evaluations included) is the pilot's.
FIDELITY_TASK_STEPS = {"drawer-close": 20_000, "window-open": 100_000}
# The fidelity-full preset's budgets, from its pilot (docs/studies/fidelity.md, "Protocol", the budget pilot; raw data in
# docs/data/pilot/fidelity-full, seeds 100-101): Rust SAC 2 x 64 on MuJoCo's MT1 first reaches 0.9 on window-open at
# 130 000-150 000 (0.98 at 300 000 in both seeds) and on drawer-close at 10 000-30 000 (1.00 to the end); window-close
# swings (at 500 000: seed 100 holds >= 0.98 from 390 000, seed 101 swings to the end), so it gets the most the preset
# affords, and drawer-open (0.04 at most in 300 000), which no budget here solves, as much as window-open.
FIDELITY_FULL_STEPS = {"window-open": 300_000, "window-close": 500_000, "drawer-open": 300_000, "drawer-close": 100_000}
SB3_MUJOCO_RATE = 113.0

PRESETS: dict[str, dict] = {
    # the pipeline end to end in about a minute (tests)
    "smoke": dict(protocol="single", tasks=["drawer-open"], agents=ALL_AGENTS, seeds=2, steps=2000, eval_every=500,
                  eval_episodes=2, sac=dict(SMALL, learning_starts=200, batch_size=64)),
    # the sequence protocol end to end on tiny budgets (tests)
    "sequence-smoke": dict(protocol="sequence", tasks=list(TASKS), agents=ALL_AGENTS, seeds=2, steps=400,
                           eval_every=100, eval_episodes=1, sac=dict(SMALL, learning_starts=50, batch_size=32),
                           final_window=2, comparisons=[["hasac", "sac"], ["hasac", "hasac-single"]]),
    # the README's main job: SAC learns drawer-close, side by side with stable-baselines3 (docs/reference/compare.md)
    "demo": dict(protocol="single", tasks=["drawer-close"], agents=["sb3", "sac"], seeds=2, steps=30_000,
                 eval_every=2500, eval_episodes=10, sac=dict(SMALL, learning_starts=1000)),
    # the single-task study of docs/studies/results.md (drawer-open, stable-baselines3's networks)
    "quick": dict(protocol="single", tasks=["drawer-open"], agents=["sb3", "sac", "hasac"], seeds=3, steps=20_000,
                  eval_every=2500, eval_episodes=10, sac=dict(net_arch=[256, 256], learning_starts=1000), **REPORTED),
    # the paper's protocol at a budget this machine runs in about 75 minutes with 2 jobs (docs/studies/results.md); module
    # fractions from the pilot of docs/design/hasac.md: reach is the slowest module, so it gets the most
    "sequence-quick": dict(protocol="sequence", tasks=list(TASKS),
                           agents=["sb3", "sac", "sac-elite", "curriculum", "hasac"], seeds=3, steps=60_000,
                           eval_every=2500, eval_episodes=10, sac=dict(SMALL, learning_starts=1000),
                           hasac=dict(reach_fraction=0.375, pull_fraction=0.25), **REPORTED),
    # fidelity (docs/studies/fidelity.md): stable-baselines3 SAC on RapierWorld and on MuJoCo Meta-World v3, both through
    # their MT1 entry points; budgets per task from the pilot of docs/studies/fidelity.md, sized to about an hour with 2 jobs
    "fidelity": dict(protocol="single", entry="mt1", tasks=["drawer-close", "window-open"], agents=["sb3", "sb3-mujoco"],
                     seeds=3, steps=max(FIDELITY_TASK_STEPS.values()), task_steps=FIDELITY_TASK_STEPS,
                     eval_every=2500, eval_episodes=10, sac=dict(SMALL, learning_starts=1000), **REPORTED),
    # the fidelity protocol end to end on a tiny budget, both pairs, on fidelity-full's finger models (tests)
    "fidelity-smoke": dict(protocol="single", entry="mt1", tasks=["drawer-close"],
                           agents=["sb3", "sb3-mujoco", "sac", "sac-mujoco", "sac-contact", "sac-compliant",
                                   "sac-claws", "sac-compliant-claws"],
                           seeds=1, steps=600, eval_every=300, eval_episodes=2,
                           sac=dict(SMALL, learning_starts=100, batch_size=64), fingers="kinematic"),
    # the paper's protocol where SAC from scratch solves the tasks (docs/studies/results.md; budget, networks and module
    # fractions from the budget pilot of docs/reference/compare.md, seeds 200-201 and 100-104, which this study does not
    # use): 500 000 env steps per task, 2 x 64, HASAC's modules 50 000 each; stable-baselines3 is left out (its
    # learning parity with Rust SAC: docs/reference/agents.md); one checkpoint per run, so that a run a session's end
    # stops starts again and every run is as if trained in one go (HASAC resumes at its phases, exactly)
    "sequence-solved": dict(protocol="sequence", tasks=list(TASKS), agents=["sac", "sac-elite", "hasac", "curriculum"],
                            seeds=5, steps=500_000, eval_every=10_000, eval_episodes=10,
                            sac=dict(SMALL, learning_starts=1000), hasac=dict(reach_fraction=0.1, pull_fraction=0.1),
                            checkpoints=1, **REPORTED),
    # fidelity where it can decide (docs/studies/fidelity.md): Rust SAC on RapierWorld and on MuJoCo Meta-World v3, both
    # through their MT1 entry points (the same 50 task vectors per seed), all four tasks at the pilot's budgets, 5
    # seeds; the stable-baselines3 pair on drawer-close alone, the bridge to the earlier fidelity results; and, on
    # drawer-close, Rust SAC with contact-driven fingers (sac-contact, added after 28 of the first 50 runs: the fix of
    # the drawer-close gap those runs measure, docs/studies/fidelity.md); on window-open and drawer-close, Rust SAC with
    # those fingers on a compliant gripper base (sac-compliant, added after 40 of 55 runs: the fix of the window-open gap
    # they measure, and whether it keeps drawer-close's; window-close added after 53 of 65 runs, when the complete MuJoCo
    # arm showed a gap there in mean success over the curve); on window-close, the compliant model with each finger
    # split into claw and pad (sac-compliant-claws, added after 67 of 70 runs: the candidate fix of the contact that
    # gap was traced to, docs/design/physics.md, "Claws and pads"). One checkpoint per run, as sequence-solved.
    "fidelity-full": dict(protocol="single", entry="mt1", tasks=list(FIDELITY_FULL_STEPS),
                          agents=["sac", "sac-mujoco", "sb3", "sb3-mujoco", "sac-contact", "sac-compliant",
                                  "sac-compliant-claws"],
                          agent_tasks={"sb3": ["drawer-close"], "sb3-mujoco": ["drawer-close"],
                                       "sac-contact": ["drawer-close"],
                                       "sac-compliant": ["window-open", "window-close", "drawer-close"],
                                       "sac-compliant-claws": ["window-close"]},
                          seeds=5, steps=max(FIDELITY_FULL_STEPS.values()), task_steps=FIDELITY_FULL_STEPS,
                          eval_every=10_000, eval_episodes=20, sac=dict(SMALL, learning_starts=1000), checkpoints=1,
                          **REPORTED),
    # the paper's question where the modules are learned (docs/studies/sequence-learned.md, whose endpoints and
    # comparisons are fixed before the first run): the compliant model and module version v4, on which the module pilot
    # (seeds 100-119, which this study does not use) learns the reach module within 100 000 env steps and pull-lever
    # within 50 000; sequence-solved's budget (500 000 env steps per task, HASAC's modules included); every part of
    # HASAC separated (hasac-single: its modules and task stage on each task alone); 20 evaluation episodes; one
    # checkpoint per run, so that a run a session's end stops starts again and every run is as if trained in one go;
    # 20 seeds, what about 30 hours of this machine's two cores allow (`compare cost`). The primary endpoint is the mean
    # success over each task's last `final_window` evaluations, `comparisons` the primary family (Holm-corrected)
    "sequence-learned": dict(protocol="sequence", tasks=list(TASKS),
                             agents=["sac", "sac-elite", "hasac", "hasac-single", "curriculum"], seeds=20,
                             steps=500_000, eval_every=10_000, eval_episodes=20, sac=dict(SMALL, learning_starts=1000),
                             hasac=dict(reach_fraction=0.2, pull_fraction=0.1), checkpoints=1,
                             fingers="compliant", module_version="v4", final_window=5,
                             comparisons=[["hasac", "sac"], ["hasac", "hasac-single"], ["hasac", "curriculum"],
                                          ["sac-elite", "sac"], ["hasac-single", "sac"]]),
    # the paper-scale study: the paper's networks, 5 seeds (docs/reference/distributed.md for a cluster)
    "paper": dict(protocol="sequence", tasks=list(TASKS), agents=["sb3", "sac", "sac-elite", "curriculum", "hasac"],
                  seeds=5, steps=500_000,
                  eval_every=10_000, eval_episodes=10, sac=dict(net_arch=[256, 256, 256], learning_starts=10_000),
                  hasac=dict(reach_fraction=0.2, pull_fraction=0.2)),
}

# Training env steps/s of one run with one thread on this project's 2-core machine while another job runs beside it
# (evaluations included), per engine and network shape (net_arch), for the cost estimate printed before a
# study starts. 2 x 64: the sequence-quick study (docs/studies/results.md: per-run env steps/s);
# 2 x 256: the quick study (docs/studies/results.md); 3 x 256: make bench-train's ratios applied to the 2 x 256 rates.
# the sb3 arm on MuJoCo Meta-World (sb3-mujoco): MuJoCo's step is slower than rapier's, the learner the same
RATES = {
    ("sac", (64, 64)): 1180.0, ("hasac", (64, 64)): 816.0, ("sb3", (64, 64)): 160.0,
    ("sac", (256, 256)): 179.0, ("hasac", (256, 256)): 128.0, ("sb3", (256, 256)): 73.0,
    ("sac", (256, 256, 256)): 100.0, ("hasac", (256, 256, 256)): 70.0, ("sb3", (256, 256, 256)): 45.0,
    ("sb3-mujoco", (64, 64)): SB3_MUJOCO_RATE,
    # Rust SAC on MuJoCo Meta-World (sac-mujoco): the fidelity-full pilot's window-close seed 100 (one niced thread beside
    # two other runs; evaluations excluded, 50 episodes every 10 000 steps)
    ("sac-mujoco", (64, 64)): 405.0,
}


def preset(name: str) -> dict:
    if name not in PRESETS:
        raise KeyError(f"unknown preset {name!r}: expected one of {sorted(PRESETS)}")
    cfg = json.loads(json.dumps(PRESETS[name]))
    cfg["preset"] = name
    cfg.setdefault("hasac", {})
    cfg.setdefault("entry", "task")
    cfg.setdefault("fingers", _native.DEFAULT_FINGERS)
    cfg.setdefault("module_version", _native.DEFAULT_MODULE_VERSION)
    return cfg


def task_steps(cfg: dict, task: str | None) -> int:
    """The env-step budget of a run on ``task`` (a sequence run, task None: per task): the preset's per-task budget
    where it has one, else its ``steps``."""
    return (cfg.get("task_steps") or {}).get(task, cfg["steps"])


def agent_tasks(cfg: dict, agent: str) -> list[str]:
    """The tasks ``agent`` trains on in a study: the preset's ``agent_tasks`` entry for it (an arm run on some tasks
    only, such as the fidelity study's stable-baselines3 bridge on drawer-close), else every task, in order."""
    only = (cfg.get("agent_tasks") or {}).get(agent)
    return [t for t in cfg["tasks"] if only is None or t in only]


def budget_text(cfg: dict) -> str:
    """A study's budget in words (the cost line before a run, the report's setup line)."""
    if not cfg.get("task_steps"):
        return f"{cfg.get('steps')} env steps per run and task"
    return "env steps per run: " + ", ".join(f"{t} {task_steps(cfg, t)}" for t in cfg["tasks"])


def validate(cfg: dict) -> list[str]:
    """What is wrong with a study's setup (empty when nothing): unknown names, and agents on an entry point they do
    not support (the MuJoCo arms need mt1; HASAC and the elite ablation train on RapierWorld's task entry; SAC on
    either)."""
    bad = [f"unknown agent {a!r} (agents: {', '.join(AGENTS)})" for a in cfg["agents"] if a not in AGENT_KINDS]
    if cfg["fingers"] not in _native.FINGER_MODELS:
        bad.append(f"unknown finger model {cfg['fingers']!r} (finger models: {', '.join(_native.FINGER_MODELS)})")
    if cfg["module_version"] not in _native.MODULE_VERSIONS:
        bad.append(f"unknown module version {cfg['module_version']!r} (versions: {', '.join(_native.MODULE_VERSIONS)})")
    bad += [f"unknown task {t!r} (tasks: {', '.join(TASKS)})" for t in cfg["tasks"] if t not in TASKS]
    if cfg["entry"] not in ENTRIES:
        bad.append(f"unknown entry point {cfg['entry']!r} (entry points: {', '.join(ENTRIES)})")
    for a in cfg["agents"]:
        kind = AGENT_KINDS.get(a)
        if kind and kind.simulator == "mujoco" and cfg["entry"] != "mt1":
            bad.append(f"agent {a} runs on Meta-World's MT1 only: use entry mt1")
        if kind and kind.engine == "hasac" and cfg["entry"] != "task":
            bad.append(f"agent {a} (HASAC's curriculum) trains on RapierWorld's task entry only, not {cfg['entry']}")
        if a == "sac-elite" and cfg["entry"] != "task":
            bad.append(f"agent {a} (the elite buffer) trains on RapierWorld's task entry only, not {cfg['entry']}")
    for a in cfg.get("agent_tasks") or {}:
        if a not in cfg["agents"]:
            bad.append(f"agent_tasks names {a!r}, which is not one of the study's agents ({', '.join(cfg['agents'])})")
        elif AGENT_KINDS.get(a) and AGENT_KINDS[a].sequential and cfg["protocol"] == "sequence":
            bad.append(f"agent {a} trains once over the whole sequence: agent_tasks cannot restrict it")
        elif not agent_tasks(cfg, a):
            bad.append(f"agent_tasks leaves {a} no task of the study's ({', '.join(cfg['tasks'])})")
    if cfg["entry"] == "mt1" and cfg["eval_episodes"] > MT1_TASKS:
        bad.append(f"the mt1 entry evaluates on its {MT1_TASKS} task vectors: eval_episodes must be <= {MT1_TASKS}")
    return bad


def hasac_overrides(agent: str, hasac: dict) -> dict:
    """HASAC's config overrides for an agent: the curriculum ablation is HASAC without hyper-actors."""
    out = dict(hasac)
    if not AGENT_KINDS[agent].hyper_actors:
        out["hyper_actors"] = False
    return out


# bf16's speed against fp32 per network shape: training env steps/s of Rust SAC, bf16 over fp32 in one run
# (docs/studies/benchmarks.md, "Training throughput": `make bench-train`, medians of 3, RapierWorld drawer-open,
# 2 threads). A run's env steps/s in bf16 is estimated as its fp32 rate times this; a shape not measured
# counts as fp32's.
BF16_SPEEDUP = {(64, 64): 1.15, (256, 256): 1.88, (256, 256, 256): 1.95}


def rate(agent: str, sac: dict) -> float:
    """Measured env steps/s of one run of ``agent`` (its own entry, else its engine's) with ``sac``'s networks, in
    its precision (the Rust engines' bf16 estimated from fp32's, BF16_SPEEDUP; stable-baselines3 has no bf16)."""
    shape = net_arch(sac)
    fp32 = RATES.get((agent, shape)) or RATES.get((AGENT_KINDS[agent].engine, shape), 50.0)
    if sac.get("precision") == "bf16" and AGENT_KINDS[agent].engine != "sb3":
        return fp32 * BF16_SPEEDUP.get(shape, 1.0)
    return fp32


def estimate_hours(cfg: dict, jobs: int, todo: list[dict]) -> float:
    """Wall-clock hours of the runs ``todo`` with ``jobs`` in parallel, from RATES."""
    seconds = sum(j["steps"] * len(j["tasks"]) / rate(j["agent"], cfg["sac"]) for j in todo)
    return seconds / max(jobs, 1) / 3600


def run_hours(cfg: dict) -> list[tuple[str, float]]:
    """(agent, core-hours) of every run of a study at RATES (measured on the project's 2-core machine), one thread
    per run."""
    out = []
    for agent in cfg["agents"]:
        sequence = cfg["protocol"] == "sequence" and AGENT_KINDS[agent].sequential
        per_seed = [sum(task_steps(cfg, t) for t in cfg["tasks"])] if sequence else \
            [task_steps(cfg, t) for t in agent_tasks(cfg, agent)]
        out += [(agent, steps / rate(agent, cfg["sac"]) / 3600) for steps in per_seed] * cfg["seeds"]
    return out


def wall_hours(hours: list[float], slots: int) -> float:
    """Wall-clock hours of runs of these lengths on ``slots`` cores, longest first onto the least loaded core (runs
    are not split, so the longest run is a floor)."""
    loads = [0.0] * max(slots, 1)
    for h in sorted(hours, reverse=True):
        loads[loads.index(min(loads))] += h
    return max(loads)


def cost_lines(name: str, nodes: list[int], cores: int) -> list[str]:
    """A markdown table of a preset's cost: runs and core-hours per agent, and the wall clock on N nodes of C cores."""
    cfg = preset(name)
    runs = run_hours(cfg)
    shape = shape_label(cfg["sac"])
    lines = [f"{name}: {cfg['protocol']} protocol, {len(cfg['tasks'])} task(s), {cfg['seeds']} seeds, networks {shape}",
             "", "| agent | runs | env steps/s per run (measured) | core-hours |", "|---|---|---|---|"]
    for agent in cfg["agents"]:
        mine = [h for a, h in runs if a == agent]
        lines.append(f"| {agent} | {len(mine)} | {rate(agent, cfg['sac']):.0f} | {sum(mine):.2f} |")
    total = sum(h for _, h in runs)
    lines += [f"| all | {len(runs)} | | {total:.2f} |", "",
              "| nodes x cores | wall clock (h) |", "|---|---|"]
    lines += [f"| {n} x {cores} | {wall_hours([h for _, h in runs], n * cores):.2f} |" for n in nodes]
    return lines
