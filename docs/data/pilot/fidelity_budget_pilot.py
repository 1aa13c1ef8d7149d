"""Pilot of the fidelity preset
(docs/studies/fidelity.md, "The first study", "Protocol"): how many env steps stable-baselines3 SAC needs on MuJoCo
Meta-World v3 (Meta-World/MT1) to reach high success on drawer-close and window-open, and at which learning rate.
Seed 100 (the study uses seeds 0, 1, 2), evaluation as in the study (10 episodes on MT1 task vectors 0..9).

    python docs/data/pilot/fidelity_budget_pilot.py TASK LR STEPS   # writes docs/data/pilot/fidelity-budget/...
"""

import pathlib
import sys

import torch

from rapierworld import agents
from rapierworld.compare.baseline import sb3_train

task, lr, steps = sys.argv[1], float(sys.argv[2]), int(sys.argv[3])
torch.set_num_threads(1)  # one core per pilot run, as one job of the study
out = pathlib.Path(__file__).parent / "fidelity-budget" / f"{task}-lr{lr:g}"
out.mkdir(parents=True, exist_ok=True)
sac = agents.sac_config("sb3", hidden=64, layers=2, learning_starts=1000, learning_rate=lr)
print(sb3_train(task, 100, steps, sac, 5000, 10, out, agent="sb3-mujoco", simulator="mujoco", entry="mt1"))
(out / "sb3_model.zip").unlink()
