"""The floor the Sawyer arm sets under MuJoCo Meta-World's hand (docs/design/differences.md, item 2): on reach-v3 (no
object in the way), the mocap target is held at (x, y, 0.15), then at the mocap box's floor (x, y, 0.05); printed:
the hand's (TCP's) height it comes to rest at. RapierWorld has no arm: its hand rests at z 0.046 (the
coupling's sag under gravity) everywhere in the box.

    python docs/data/fidelity/arm_floor.py   # output in arm_floor.out.md
"""

import warnings

import gymnasium as gym
import numpy as np

from rapierworld.compare.baseline import require_metaworld

warnings.filterwarnings("ignore")
require_metaworld()
XS = (-0.3, -0.15, 0.0, 0.15, 0.3)
env = gym.make("Meta-World/MT1", env_name="reach-v3", seed=0)
u = env.unwrapped


def rest_at(target, steps: int):
    """Holds the mocap target at ``target`` for ``steps`` env steps (a zero action keeps it there)."""
    obs = None
    for _ in range(steps):
        u.data.mocap_pos[0] = target
        obs, *_ = env.step(np.zeros(4, np.float32))
    return obs


print(f"MuJoCo's hand height (m) at rest with the mocap target at z 0.05 (mocap box {u.mocap_low} to {u.mocap_high})\n")
print("| y \\ x | " + " | ".join(f"{x:+.2f}" for x in XS) + " |")
print("|---" * (len(XS) + 1) + "|")
for y in (0.5, 0.6, 0.7, 0.75, 0.8, 0.85, 0.9):
    cells = []
    for x in XS:
        env.reset()
        rest_at(np.array([x, y, 0.15]), 40)
        cells.append(f"{rest_at(np.array([x, y, 0.05]), 60)[2]:.3f}")
    print(f"| {y:.2f} | " + " | ".join(cells) + " |", flush=True)
