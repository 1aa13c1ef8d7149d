"""How far MuJoCo Meta-World's hand tilts in free motion (docs/studies/fidelity.md, "What remains", the hand's roll):
on reach-v3 (nothing in the way) the hand rests at a start point, then moves at a constant action along one axis; over
the last 13 of 25 steps the table gives its mean speed along that axis and how far its down axis (the fingers'
direction) has tipped toward x, y and z (asin of that component's change, in degrees). RapierWorld's hand does not
rotate: 0 everywhere.

    python docs/data/fidelity/hand_tilt.py   # output in hand_tilt.out.md
"""

import numpy as np
from hand import hold, mujoco_reach  # this folder: the scripts run as python docs/data/fidelity/<script>.py

env, u, HAND = mujoco_reach()
d = u.data
# (axis, sign, start): each move starts where it has room to run 25 steps at full speed
MOVES = ((1, 1, (0, 0.45, 0.25)), (1, -1, (0, 0.85, 0.25)), (0, 1, (-0.35, 0.65, 0.25)), (0, -1, (0.35, 0.65, 0.25)),
         (2, -1, (0, 0.65, 0.45)), (2, 1, (0, 0.65, 0.1)))


def down() -> np.ndarray:
    return d.xmat[HAND].reshape(3, 3)[:, 0].copy()  # the hand body's x axis points along the fingers


print("| move | action | speed (m/s) | tip toward x (°) | toward y (°) | toward z (°) |")
print("|---|---|---|---|---|---|")
for axis, sign, start in MOVES:
    for size in (0.25, 0.5, 1.0):
        env.reset()
        obs = hold(env, start, 60)
        rest = down()
        action = np.zeros(4, np.float32)
        action[axis] = sign * size
        prev, speed, tip = obs[:3].copy(), [], []
        for t in range(25):
            obs, *_ = env.step(action)
            if t >= 12:
                speed.append((obs[axis] - prev[axis]) / u.dt)
                tip.append(np.degrees(np.arcsin(np.clip(down() - rest, -1, 1))))
            prev = obs[:3].copy()
        tx, ty, tz = np.mean(tip, axis=0)
        print(f"| {'+' if sign > 0 else '-'}{'xyz'[axis]} from {start} | {size} | {np.mean(speed):+.2f} | {tx:+.1f} | "
              f"{ty:+.1f} | {tz:+.1f} |", flush=True)
