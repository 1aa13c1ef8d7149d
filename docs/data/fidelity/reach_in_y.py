"""How far toward the window the hand gets
(docs/studies/fidelity.md, "Tracing the window-open gap"): the hand goes to x = handle x +
DX at height z, then moves +y at full speed for 60 env steps; the table is the y it ends at, minus the handle's y, on
RapierWorld/MT1 and Meta-World/MT1 (MuJoCo), task vector 0 of seed 0.

    python docs/data/fidelity/reach_in_y.py [TASK] [GRIPPER] [FINGERS]
    # GRIPPER -1: fingers open (default), +1: closed; FINGERS: RapierWorld's finger model, kinematic (default),
    # contact-driven or compliant (docs/design/physics.md)
    python docs/data/fidelity/reach_in_y.py --mujoco-csv docs/data/fidelity/reach_in_y-mujoco.csv
    # MuJoCo's cells alone, both grippers, window-open, as the CSV env/tests/fingers.rs checks RapierWorld against
"""

import sys
import warnings

import numpy as np
from hand import go  # this folder: the scripts run as python docs/data/fidelity/<script>.py

from rapierworld.compare.baseline import make_envs

warnings.filterwarnings("ignore")
CSV = sys.argv[2] if sys.argv[1:2] == ["--mujoco-csv"] else None
if CSV:
    sys.argv[1:3] = []
TASK = sys.argv[1] if len(sys.argv) > 1 else "window-open"
GRIPPER = float(sys.argv[2]) if len(sys.argv) > 2 else -1.0
FINGERS = sys.argv[3] if len(sys.argv) > 3 else "kinematic"
Z = (0.10, 0.16, 0.20, 0.25, 0.30, 0.35, 0.40)
DX = (-0.10, -0.05, 0.0, 0.05)


def reach(simulator, dx, z):
    _, env, reset = make_envs(simulator, "mt1", TASK, 0, 1, **({"fingers": FINGERS} if simulator == "rapier" else {}))
    obs = reset(0)
    handle = obs[4:7].copy()
    obs = go(env, obs, np.array([handle[0] + dx, obs[1], z]), GRIPPER)
    for _ in range(60):
        obs, *_ = env.step(np.array([0, 1, 0, GRIPPER], dtype=np.float32))
    return obs[1] - handle[1], obs[3]


if CSV:
    with open(CSV, "w") as f:
        f.write("gripper,z,dx,y_cm\n")
        for grip in (-1.0, 1.0):
            GRIPPER = grip
            for z in Z:
                for dx in DX:
                    f.write(f"{grip:+.0f},{z:.2f},{dx:+.2f},{100 * reach('mujoco', dx, z)[0]:.1f}\n")
    sys.exit(0)
print(f"{TASK}, gripper action {GRIPPER:+.0f}: hand y reached minus handle y (cm), RapierWorld ({FINGERS} fingers) / "
      f"MuJoCo; handle at z = "
      f"{make_envs('rapier', 'mt1', TASK, 0, 1, FINGERS)[2](0)[6]:.3f}")
print("| z \\ x − handle x | " + " | ".join(f"{dx:+.2f}" for dx in DX) + " |")
print("|---" * (len(DX) + 1) + "|")
for z in Z:
    cells = []
    for dx in DX:
        (r, gr), (m, gm) = reach("rapier", dx, z), reach("mujoco", dx, z)
        cells.append(f"{100 * r:.1f} / {100 * m:.1f} (opening {gr:.2f} / {gm:.2f})")
    print(f"| {z:.2f} | " + " | ".join(cells) + " |", flush=True)
