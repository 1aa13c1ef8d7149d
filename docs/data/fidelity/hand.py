"""The hand controller the fidelity trace scripts share: drive the hand to a target point."""

import numpy as np


def go(env, obs, target, grip=-1.0, steps=150, tol=0.004):
    """Moves the hand (obs 0-2) toward ``target`` with proportional actions, fingers at ``grip`` (-1 open, +1 closed),
    until it is within ``tol`` m or ``steps`` env steps have passed; returns the last observation."""
    for _ in range(steps):
        d = target - obs[:3]
        if np.linalg.norm(d) < tol:
            break
        obs, *_ = env.step(np.append(np.clip(d * 25, -1, 1), grip).astype(np.float32))
    return obs
