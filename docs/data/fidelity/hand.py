"""What the fidelity probe scripts share: a hand controller that drives the hand to a target point, and MuJoCo
Meta-World's hand alone (reach-v3, nothing in the way) with its mocap target held in place."""

import warnings

import gymnasium as gym
import numpy as np

from rapierworld.compare.baseline import require_metaworld


def go(env, obs, target, grip=-1.0, steps=150, tol=0.004):
    """Moves the hand (obs 0-2) toward ``target`` with proportional actions, fingers at ``grip`` (-1 open, +1 closed),
    until it is within ``tol`` m or ``steps`` env steps have passed; returns the last observation."""
    for _ in range(steps):
        d = target - obs[:3]
        if np.linalg.norm(d) < tol:
            break
        obs, *_ = env.step(np.append(np.clip(d * 25, -1, 1), grip).astype(np.float32))
    return obs


def mujoco_reach():
    """MuJoCo Meta-World's reach-v3, where nothing is in the hand's way: the env, its unwrapped Meta-World env and the
    hand body's id in its model."""
    require_metaworld()
    warnings.filterwarnings("ignore")
    env = gym.make("Meta-World/MT1", env_name="reach-v3", seed=0)
    return env, env.unwrapped, env.unwrapped.model.body("hand").id


def hold(env, target, steps: int, a_z: float = 0.0):
    """Holds the mocap target of ``env`` (a reach-v3 from ``mujoco_reach``) at ``target`` for ``steps`` env steps,
    the action (0, 0, ``a_z``, 0) (a zero action keeps the target where it is; a_z = -1 presses the hand down onto
    the mocap box's floor); returns the last observation."""
    obs = None
    for _ in range(steps):
        env.unwrapped.data.mocap_pos[0] = target
        obs, *_ = env.step(np.array([0, 0, a_z, 0], np.float32))
    return obs
