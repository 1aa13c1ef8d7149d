"""How often uniformly random actions (what SAC does for its first learning_starts steps, and close to what its
high-entropy policy does after) move the window or drawer, on RapierWorld/MT1 and Meta-World/MT1 (MuJoCo): the same
task vectors (seed 0) and the same action sequences (docs/studies/fidelity.md, "Tracing the window-open gap").

    python docs/data/fidelity/random_exploration.py [TASK ...]   # markdown table; writes random_exploration.csv
"""

import csv
import pathlib
import sys
import warnings

import numpy as np

from rapierworld.compare.baseline import make_envs

# RapierWorld's finger model of the committed numbers (the default until 2026-12-24)
KINEMATIC = "kinematic"

warnings.filterwarnings("ignore")
EPISODES = 50
AXIS = {"window-open": 0, "window-close": 0, "drawer-open": 1, "drawer-close": 1}  # the object point's slide axis


def run(simulator, task):
    _, env, reset = make_envs(simulator, "mt1", task, 0, EPISODES, KINEMATIC if simulator == "rapier" else None)
    moved, rets, nearest = [], [], []
    for k in range(EPISODES):
        rng = np.random.default_rng(k)
        obs = reset(k)
        q0, ret, near, most = obs[4 + AXIS[task]], 0.0, np.inf, 0.0
        for _ in range(500):
            obs, r, term, trunc, _ = env.step(rng.uniform(-1, 1, 4).astype(np.float32))
            ret += float(r)
            near = min(near, float(np.linalg.norm(obs[:3] - obs[4:7])))
            most = max(most, abs(float(obs[4 + AXIS[task]] - q0)))
            if term or trunc:
                break
        moved.append(most)
        rets.append(ret)
        nearest.append(near)
    return np.array(moved), np.array(rets), np.array(nearest)


rows = []
print("| task | simulator | episodes moving the object > 1 mm | > 1 cm | mean max displacement (mm) | "
      "mean closest hand-object distance (cm) | mean return |")
print("|---|---|---|---|---|---|---|")
for task in sys.argv[1:] or ["window-open", "drawer-close"]:
    for simulator in ("rapier", "mujoco"):
        moved, rets, near = run(simulator, task)
        row = dict(task=task, simulator=simulator, moved_1mm=float(np.mean(moved > 1e-3)),
                   moved_1cm=float(np.mean(moved > 1e-2)), mean_max_mm=1000 * float(moved.mean()),
                   mean_nearest_cm=100 * float(near.mean()), mean_return=float(rets.mean()))
        rows.append(row)
        print(f"| {task} | {simulator} | {row['moved_1mm']:.2f} | {row['moved_1cm']:.2f} | {row['mean_max_mm']:.1f} | "
              f"{row['mean_nearest_cm']:.1f} | {row['mean_return']:.0f} |", flush=True)
with open(pathlib.Path(__file__).with_name("random_exploration.csv"), "w", newline="") as f:
    w = csv.DictWriter(f, fieldnames=list(rows[0]))
    w.writeheader()
    w.writerows(rows)
