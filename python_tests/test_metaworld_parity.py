"""RapierWorld/MT1 against the real Meta-World/MT1 (MuJoCo), side by side: same task vectors, bit
for bit, and the same per-reset task choice, for several constructor seeds."""

from __future__ import annotations

import pickle
import warnings

import gymnasium as gym
import numpy as np
import pytest
from conftest import requirement

pytestmark = [pytest.mark.mujoco]

metaworld = requirement("metaworld")


def metaworld_mt1(task: str, seed: int):
    with warnings.catch_warnings():
        # Meta-World's own out-of-bounds observation warnings (docs/reference/metaworld.md, Observation)
        warnings.simplefilter("ignore")
        env = gym.make("Meta-World/MT1", env_name=f"{task}-v3", seed=seed, disable_env_checker=True)
    w = env
    while not hasattr(w, "tasks"):
        w = w.env
    vectors = np.array([pickle.loads(t.data)["rand_vec"] for t in w.tasks])
    return env, vectors


@pytest.mark.parametrize("seed", [0, 1, 2**31 + 5])
def test_task_vectors_and_task_choice_equal_metaworld(task, seed):
    mw, mw_vectors = metaworld_mt1(task, seed)
    ours = gym.make("RapierWorld/MT1", env_name=f"{task}-v3", seed=seed)
    assert np.array_equal(ours.unwrapped.tasks, mw_vectors)
    for _ in range(15):
        mw.reset()
        _, info = ours.reset()
        k = info["task_index"]
        assert np.array_equal(mw.unwrapped._last_rand_vec, mw_vectors[k])
