"""Why RapierWorld's window-close is learned as fast but held less (docs/studies/fidelity.md, "What remains"): Rust
SAC with the study's settings (2 x 64, stable-baselines3's defaults, learning_starts 1 000) trains on RapierWorld/MT1
window-close; every CHUNK env steps its deterministic policy is evaluated on task vectors 0..EPISODES-1 on RapierWorld
and, the same policy, on MuJoCo Meta-World. Each failure is classed: "stuck" when the hand stays within 2 mm for
JAM_STEPS steps in a row while the action asks it to move (mean |a_xyz| > 0.5), "other" otherwise (a success ends the
episode's count: a hand at rest against a shut window is not stuck). The policy of each evaluation is saved as
POLICY_DIR/step<k>.safetensors when POLICY_DIR is given, to trace it (holds_trace.py).

    python docs/data/fidelity/window-close/holds_probe.py [SEED] [STEPS] [POLICY_DIR]
    # defaults 0 200000; writes holds_probe-sSEED.csv here
"""

import csv
import pathlib
import sys
import time
import warnings

import gymnasium as gym
import numpy as np

import rapierworld  # noqa: F401 - registers RapierWorld/MT1
from rapierworld.agents import SAC
from rapierworld.compare.baseline import make_envs

# RapierWorld's finger model of the committed numbers (the default until 2026-12-24)
KINEMATIC = "kinematic"

warnings.filterwarnings("ignore")
SEED = int(sys.argv[1]) if len(sys.argv) > 1 else 0
STEPS = int(sys.argv[2]) if len(sys.argv) > 2 else 200_000
POLICY_DIR = pathlib.Path(sys.argv[3]) if len(sys.argv) > 3 else None
CHUNK, EPISODES, JAM_STEPS = 10_000, 20, 40
TASK = "window-close"


def episode(policy, env, obs) -> tuple[bool, bool]:
    """(success, stuck before any success) of one deterministic episode from ``obs``."""
    still, jammed, success = 0, False, False
    prev = obs[:3].copy()
    for _ in range(500):
        a, _ = policy.predict(obs, deterministic=True)
        obs, _, term, trunc, info = env.step(a)
        success |= bool(info.get("success", 0.0))
        moving = np.abs(np.clip(a[:3], -1, 1)).mean() > 0.5
        still = still + 1 if (np.linalg.norm(obs[:3] - prev) < 0.002 and moving) else 0
        jammed |= still >= JAM_STEPS and not success
        prev = obs[:3].copy()
        if term or trunc:
            break
    return success, jammed


train_env = gym.make("RapierWorld/MT1", env_name=f"{TASK}-v3", seed=SEED, fingers=KINEMATIC)
model = SAC("MlpPolicy", train_env, net_arch=[64, 64], learning_starts=1000, seed=SEED, eval_freq=10 ** 9,
            checkpoint_every=10 ** 9)
sims = {s: make_envs(s, "mt1", TASK, SEED, EPISODES, KINEMATIC if s == "rapier" else None)[1:] for s in ("rapier", "mujoco")}
out = pathlib.Path(__file__).with_name(f"holds_probe-s{SEED}.csv")
rows, t0 = [], time.time()
for step in range(CHUNK, STEPS + 1, CHUNK):
    model.learn(CHUNK)
    row = dict(step=step)
    for sim, (env, reset) in sims.items():
        results = [episode(model, env, reset(k)) for k in range(EPISODES)]
        row[f"{sim}_success"] = sum(s for s, _ in results) / EPISODES
        row[f"{sim}_stuck_failures"] = sum(j for s, j in results if not s)
        row[f"{sim}_other_failures"] = sum(not j for s, j in results if not s)
    if POLICY_DIR is not None:
        POLICY_DIR.mkdir(parents=True, exist_ok=True)
        model.save(POLICY_DIR / f"step{step}.safetensors")
    rows.append(row)
    print(row, f"({time.time() - t0:.0f} s)", flush=True)
    with open(out, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
