"""Every final model of a fidelity study evaluated on both simulators
(docs/studies/fidelity.md, "Tracing the window-open gap"): a policy
trained on MuJoCo that also solves RapierWorld (and the reverse) says the two tasks reward and allow the same
behaviour, so a gap in learning comes from what the agent meets while it explores, not from what solves the task.

    python docs/data/fidelity/cross_eval.py results/fidelity   # prints a markdown table, writes cross_eval.csv here
"""

import csv
import pathlib
import sys
import warnings

from stable_baselines3 import SAC

from rapierworld.compare.baseline import evaluate, make_envs

# RapierWorld's finger model of the committed numbers (the default until 2026-12-24)
KINEMATIC = "kinematic"

warnings.filterwarnings("ignore")
EPISODES = 10
out = pathlib.Path(sys.argv[1])
rows = []
print("| task | trained on | seed | success on RapierWorld | success on MuJoCo | return on RapierWorld | return on MuJoCo |")
print("|---|---|---|---|---|---|---|")
for model_path in sorted(out.glob("*/sb3*/seed*/sb3_model.zip")):
    task, agent, seed = model_path.parts[-4], model_path.parts[-3], int(model_path.parts[-2][4:])
    model = SAC.load(model_path, device="cpu")
    res = {}
    for simulator in ("rapier", "mujoco"):
        _, env, reset = make_envs(simulator, "mt1", task, seed, EPISODES, KINEMATIC if simulator == "rapier" else None)
        res[simulator] = evaluate(model, env, reset, EPISODES)
    trained = "MuJoCo" if agent == "sb3-mujoco" else "RapierWorld"
    print(f"| {task} | {trained} | {seed} | {res['rapier'][1]:.1f} | {res['mujoco'][1]:.1f} | {res['rapier'][0]:.0f} | "
          f"{res['mujoco'][0]:.0f} |", flush=True)
    rows.append(dict(task=task, trained_on=trained, seed=seed, rapier_success=res["rapier"][1],
                     mujoco_success=res["mujoco"][1], rapier_return=res["rapier"][0], mujoco_return=res["mujoco"][0]))
with open(pathlib.Path(__file__).with_name("cross_eval.csv"), "w", newline="") as f:
    w = csv.DictWriter(f, fieldnames=list(rows[0]))
    w.writeheader()
    w.writerows(rows)
