"""Where a push moves the window
(docs/studies/fidelity.md, "Tracing the window-open gap"): the hand is brought to the handle point plus
an offset (dy, dz) and 5 cm before it in x, then pushes +x at full speed for 40 env steps; the table is the handle's x
displacement on RapierWorld/MT1 and on Meta-World/MT1 (MuJoCo), task vector 0 of seed 0.

    python docs/data/fidelity/push_map.py [TASK] [AXIS_SIGN] [FINGERS]   # window-open pushes +x; window-close -x
    # FINGERS: RapierWorld's finger model (kinematic, contact-driven, compliant); output in push_map[-FINGERS].out.md
"""

import sys
import warnings

import numpy as np
from hand import go  # this folder: the scripts run as python docs/data/fidelity/<script>.py

from rapierworld.compare.baseline import make_envs

warnings.filterwarnings("ignore")
TASK = sys.argv[1] if len(sys.argv) > 1 else "window-open"
SIGN = float(sys.argv[2]) if len(sys.argv) > 2 else 1.0
FINGERS = sys.argv[3] if len(sys.argv) > 3 else "kinematic"
DY = (-0.06, -0.03, 0.0, 0.03, 0.06)
DZ = (-0.12, -0.08, -0.04, 0.0, 0.04)


def push(simulator, dy, dz):
    fingers = FINGERS if simulator == "rapier" else None
    _, env, reset = make_envs(simulator, "mt1", TASK, 0, 1, fingers=fingers)
    obs = reset(0)
    handle = obs[4:7].copy()
    start = handle + np.array([-0.05 * SIGN, dy, dz])
    obs = go(env, obs, start + np.array([0, 0, 0.15]))  # from above, not through the pane
    obs = go(env, obs, start)
    x0 = obs[4]
    for _ in range(40):
        obs, *_ = env.step(np.array([SIGN, 0, 0, -1], dtype=np.float32))
    return (obs[4] - x0) * SIGN, obs[:3] - start


print(f"{TASK}: handle displacement (cm) along the push, RapierWorld ({FINGERS} fingers) / MuJoCo")
print("| dz \\ dy | " + " | ".join(f"{dy:+.2f}" for dy in DY) + " |")
print("|---" * (len(DY) + 1) + "|")
for dz in DZ:
    cells = []
    for dy in DY:
        r, _ = push("rapier", dy, dz)
        m, _ = push("mujoco", dy, dz)
        cells.append(f"{100 * r:.1f} / {100 * m:.1f}")
    print(f"| {dz:+.2f} | " + " | ".join(cells) + " |", flush=True)
