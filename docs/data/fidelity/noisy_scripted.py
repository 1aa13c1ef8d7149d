"""Meta-World's scripted policies with Gaussian action noise, on RapierWorld/MT1 and on Meta-World/MT1 (MuJoCo), the
same task vectors (seed 0, tasks 0..N-1) and the same noise sequence: how robust each simulator's task is to the
imprecise pushes a learning agent makes (docs/studies/fidelity.md, "Tracing the window-open gap").

    python docs/data/fidelity/noisy_scripted.py [TASK ...]   # prints a markdown table, writes noisy_scripted.csv
"""

import csv
import pathlib
import sys
import warnings

import numpy as np
from metaworld import policies

from rapierworld.compare.baseline import make_envs

# RapierWorld's finger model of the committed numbers (the default until 2026-12-24)
KINEMATIC = "kinematic"

warnings.filterwarnings("ignore")
POLICIES = {"drawer-close": policies.SawyerDrawerCloseV3Policy, "window-open": policies.SawyerWindowOpenV3Policy,
            "drawer-open": policies.SawyerDrawerOpenV3Policy, "window-close": policies.SawyerWindowCloseV3Policy}
EPISODES = 20
NOISE = (0.0, 0.3, 0.6, 1.0)


def episodes(simulator, task, sigma):
    _, env, reset = make_envs(simulator, "mt1", task, 0, EPISODES, KINEMATIC if simulator == "rapier" else None)
    policy = POLICIES[task]()
    out = []
    for k in range(EPISODES):
        rng = np.random.default_rng(1000 + k)
        obs, ret, first = reset(k), 0.0, None
        for t in range(1, 501):
            a = np.clip(policy.get_action(obs) + sigma * rng.standard_normal(4), -1, 1).astype(np.float32)
            obs, r, term, trunc, info = env.step(a)
            ret += float(r)
            if info["success"] and first is None:
                first = t
            if term or trunc:
                break
        out.append((first, ret))
    return out


rows = []
print("| task | action noise σ | RapierWorld success | MuJoCo success | RapierWorld return | MuJoCo return |")
print("|---|---|---|---|---|---|")
for task in sys.argv[1:] or ["window-open", "drawer-close"]:
    for sigma in NOISE:
        r, m = episodes("rapier", task, sigma), episodes("mujoco", task, sigma)
        sr, sm = (sum(f is not None for f, _ in x) / EPISODES for x in (r, m))
        rr, rm = (np.mean([ret for _, ret in x]) for x in (r, m))
        print(f"| {task} | {sigma} | {sr:.2f} | {sm:.2f} | {rr:.0f} | {rm:.0f} |", flush=True)
        rows.append(dict(task=task, sigma=sigma, rapier_success=sr, mujoco_success=sm, rapier_return=rr,
                         mujoco_return=rm))
with open(pathlib.Path(__file__).with_name("noisy_scripted.csv"), "w", newline="") as f:
    w = csv.DictWriter(f, fieldnames=list(rows[0]))
    w.writeheader()
    w.writerows(rows)
