"""The floor the Sawyer arm sets under MuJoCo Meta-World's hand (docs/design/differences.md, item 2): on reach-v3 (no
object in the way), the mocap target is held at (x, y, 0.15), then at the mocap box's floor (x, y, 0.05); printed:
the hand's (TCP's) height it comes to rest at. RapierWorld has no arm: its hand rests at z 0.046 (the
coupling's sag under gravity) everywhere in the box.

    python docs/data/fidelity/arm_floor.py   # output in arm_floor.out.md
"""

import numpy as np
from hand import hold, mujoco_reach  # this folder: the scripts run as python docs/data/fidelity/<script>.py

XS = (-0.3, -0.15, 0.0, 0.15, 0.3)
env, u, _ = mujoco_reach()


print(f"MuJoCo's hand height (m) at rest with the mocap target at z 0.05 (mocap box {u.mocap_low} to {u.mocap_high})\n")
print("| y \\ x | " + " | ".join(f"{x:+.2f}" for x in XS) + " |")
print("|---" * (len(XS) + 1) + "|")
for y in (0.5, 0.6, 0.7, 0.75, 0.8, 0.85, 0.9):
    cells = []
    for x in XS:
        env.reset()
        hold(env, np.array([x, y, 0.15]), 40)
        cells.append(f"{hold(env, np.array([x, y, 0.05]), 60)[2]:.3f}")
    print(f"| {y:.2f} | " + " | ".join(cells) + " |", flush=True)
