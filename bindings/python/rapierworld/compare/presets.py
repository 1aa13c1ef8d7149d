"""The studies the comparison knows, and their cost on this project's 2-core machine.

Every preset names its protocol ("single": every agent trains each task on its own; "sequence": HASAC and the
curriculum ablation train once over the tasks in the paper's order, the others each task from scratch), its tasks,
agents, seeds, the env-step budget per run and task, the evaluation grid, the SAC hyperparameters shared by every
agent (stable-baselines3's defaults plus these overrides) and HASAC's curriculum overrides (module fractions: every
module budget must be a multiple of eval_every). docs/compare.md lists them with their measured cost."""

from __future__ import annotations

import json

from .schema import AGENT_KINDS, AGENTS, TASKS

ALL_AGENTS = list(AGENTS)
SMALL = dict(hidden=64, layers=2)

PRESETS: dict[str, dict] = {
    # the pipeline end to end in about a minute (tests)
    "smoke": dict(protocol="single", tasks=["drawer-open"], agents=ALL_AGENTS, seeds=2, steps=2000, eval_every=500,
                  eval_episodes=2, sac=dict(SMALL, learning_starts=200, batch_size=64)),
    # the sequence protocol end to end on tiny budgets (tests)
    "sequence-smoke": dict(protocol="sequence", tasks=list(TASKS), agents=ALL_AGENTS, seeds=2, steps=400,
                           eval_every=100, eval_episodes=1, sac=dict(SMALL, learning_starts=50, batch_size=32)),
    # the README's main job: SAC learns drawer-close, side by side with stable-baselines3 (docs/compare.md)
    "demo": dict(protocol="single", tasks=["drawer-close"], agents=["sb3", "sac"], seeds=2, steps=30_000,
                 eval_every=2500, eval_episodes=10, sac=dict(SMALL, learning_starts=1000)),
    # the single-task study of docs/results.md (drawer-open, stable-baselines3's networks)
    "quick": dict(protocol="single", tasks=["drawer-open"], agents=["sb3", "sac", "hasac"], seeds=3, steps=20_000,
                  eval_every=2500, eval_episodes=10, sac=dict(hidden=256, layers=2, learning_starts=1000)),
    # the paper's protocol at a budget this machine runs in about 75 minutes with 2 jobs (docs/results.md); module
    # fractions from the pilot of docs/hasac.md: reach is the slowest module, so it gets the most
    "sequence-quick": dict(protocol="sequence", tasks=list(TASKS), agents=ALL_AGENTS, seeds=3, steps=60_000,
                           eval_every=2500, eval_episodes=10, sac=dict(SMALL, learning_starts=1000),
                           hasac=dict(reach_fraction=0.375, pull_fraction=0.25)),
    # the paper-scale study: the paper's networks, 5 seeds (docs/distributed.md for a cluster)
    "paper": dict(protocol="sequence", tasks=list(TASKS), agents=ALL_AGENTS, seeds=5, steps=500_000,
                  eval_every=10_000, eval_episodes=10, sac=dict(hidden=256, layers=3, learning_starts=10_000),
                  hasac=dict(reach_fraction=0.2, pull_fraction=0.2)),
}

# Training env steps/s of one run with one thread on this project's 2-core machine while another job runs beside it
# (evaluations included), per engine and network shape (layers, hidden), for the cost estimate printed before a
# study starts. 2 x 64: the sequence-quick study of 2026-12-14 (docs/results.md: per-run env steps/s);
# 2 x 256: the quick study (docs/results.md); 3 x 256: make bench-train's ratios applied to the 2 x 256 rates.
RATES = {
    ("sac", 2, 64): 1180.0, ("hasac", 2, 64): 816.0, ("sb3", 2, 64): 160.0,
    ("sac", 2, 256): 179.0, ("hasac", 2, 256): 128.0, ("sb3", 2, 256): 73.0,
    ("sac", 3, 256): 100.0, ("hasac", 3, 256): 70.0, ("sb3", 3, 256): 45.0,
}


def preset(name: str) -> dict:
    if name not in PRESETS:
        raise KeyError(f"unknown preset {name!r}: expected one of {sorted(PRESETS)}")
    cfg = json.loads(json.dumps(PRESETS[name]))
    cfg["preset"] = name
    cfg.setdefault("hasac", {})
    return cfg


def hasac_overrides(agent: str, hasac: dict) -> dict:
    """HASAC's config overrides for an agent: the curriculum ablation is HASAC without hyper-actors."""
    out = dict(hasac)
    if agent == "curriculum":
        out["hyper_actors"] = False
    return out


def rate(engine: str, sac: dict) -> float:
    return RATES.get((engine, sac.get("layers", 2), sac.get("hidden", 256)), 50.0)


def estimate_hours(cfg: dict, jobs: int, todo: list[dict]) -> float:
    """Wall-clock hours of the runs ``todo`` with ``jobs`` in parallel, from RATES."""
    seconds = sum(j["steps"] * len(j["tasks"]) / rate(AGENT_KINDS[j["agent"]].engine, cfg["sac"]) for j in todo)
    return seconds / max(jobs, 1) / 3600
