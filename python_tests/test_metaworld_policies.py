"""Meta-World's own scripted policy classes (``metaworld.policies``) drive RapierWorld through Gymnasium as they drive
MuJoCo Meta-World: on the first 20 MT1 task vectors of seed 0 each task succeeds at least 19 times in 20 on
RapierWorld, and in every episode both simulators solve, RapierWorld's first success lies within 15 env steps of
MuJoCo's (docs/studies/fidelity.md, "Meta-World's scripted policies on RapierWorld"), on the default finger model and
on the kinematic one (the default until 2026-12-24)."""

from __future__ import annotations

import functools

import numpy as np
import pytest
from conftest import requirement

import rapierworld  # noqa: F401  (registers RapierWorld/MT1)

metaworld = requirement("metaworld")
from metaworld import policies  # noqa: E402

from rapierworld.compare.baseline import make_envs  # noqa: E402

# Meta-World's own warnings: its observations leave its declared bounds (docs/design/differences.md), and its policies'
# gains exceed the action range (the env clips; so does first_successes)
pytestmark = [pytest.mark.mujoco, pytest.mark.filterwarnings("ignore:.*WARN:"), pytest.mark.filterwarnings("ignore:Constant")]

EPISODES = 20
MIN_SUCCESSES = 19
FIRST_SUCCESS_TOLERANCE = 15  # env steps
POLICIES = {
    "drawer-open": policies.SawyerDrawerOpenV3Policy,
    "drawer-close": policies.SawyerDrawerCloseV3Policy,
    "window-open": policies.SawyerWindowOpenV3Policy,
    "window-close": policies.SawyerWindowCloseV3Policy,
}


@functools.cache
def first_successes(simulator: str, task: str, fingers: str | None = None) -> list[int | None]:
    """The first success step of the scripted policy on MT1 (seed 0) task vectors 0..EPISODES-1 (on RapierWorld with
    the finger model ``fingers``)."""
    _, env, reset = make_envs(simulator, "mt1", task, 0, EPISODES, fingers)
    policy = POLICIES[task]()
    out = []
    for k in range(EPISODES):
        obs, first = reset(k), None
        for t in range(1, 501):
            obs, _, term, trunc, info = env.step(np.clip(policy.get_action(obs), -1, 1).astype(np.float32))
            if info["success"]:
                first = t
                break
            if term or trunc:
                break
        out.append(first)
    return out


@pytest.mark.parametrize("fingers", sorted({rapierworld.DEFAULT_FINGERS, "kinematic"}))
@pytest.mark.parametrize("task", list(POLICIES))
def test_metaworld_scripted_policies_succeed_on_rapierworld_as_on_mujoco(task, fingers):
    ours, theirs = first_successes("rapier", task, fingers), first_successes("mujoco", task)
    assert sum(f is not None for f in ours) >= MIN_SUCCESSES, (task, ours)
    both = [(a, b) for a, b in zip(ours, theirs) if a is not None and b is not None]
    assert len(both) >= MIN_SUCCESSES - 1, (task, ours, theirs)
    worst = max(abs(a - b) for a, b in both)
    assert worst <= FIRST_SUCCESS_TOLERANCE, (task, list(zip(ours, theirs)))
