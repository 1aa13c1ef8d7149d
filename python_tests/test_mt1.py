"""RapierWorld/MT1: Meta-World's 50 task vectors and per-reset task choice (docs/reference/metaworld.md, MT1)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from conftest import DATA

import rapierworld

# docs/reference/metaworld.md, MT1: the first 20 task indices Meta-World/MT1 draws for seed 0
MW_FIRST_INDICES_SEED0 = [42, 31, 25, 13, 15, 2, 3, 0, 8, 40, 32, 45, 25, 30, 48, 36, 31, 27, 27, 46]


def appendix_a():
    rows = [line.split() for line in (DATA / "mt1_seed0_appendix_a.txt").read_text().splitlines() if not line.startswith("#")]
    return [np.array([float(x) for x in r]) for r in rows]


def expected_vectors(task):
    px, wy_open, wy_close = appendix_a()
    z = np.zeros(50)
    return {
        "drawer-open": np.stack([px, z + 0.9, z], 1),
        "drawer-close": np.stack([px, z + 0.9, z], 1),
        "window-open": np.stack([px, wy_open, z + 0.16], 1),
        "window-close": np.stack([z, wy_close, z + 0.2], 1),
    }[task]


def test_seed0_task_vectors_equal_appendix_a(task):
    env = gym.make("RapierWorld/MT1", env_name=f"{task}-v3", seed=0)
    tasks = env.unwrapped.tasks
    assert tasks.shape == (50, 3)
    np.testing.assert_allclose(tasks, expected_vectors(task), atol=5e-7, rtol=0)
    assert len({tuple(v) for v in tasks}) == 50
    np.testing.assert_array_equal(tasks, rapierworld.mt1_task_vectors(task, 0))


def test_task_choice_matches_metaworld_for_seed0():
    env = gym.make("RapierWorld/MT1", env_name="drawer-open-v3", seed=0)
    drawn = []
    for _ in range(20):
        obs, info = env.reset()
        k = info["task_index"]
        drawn.append(k)
        # the episode runs the drawn task: the object sits at its task vector, the goal is visible
        assert env.unwrapped.task_vector == tuple(env.unwrapped.tasks[k])
        assert obs[4] == pytest.approx(env.unwrapped.tasks[k][0], abs=1e-6)
        assert np.any(obs[36:] != 0)
    assert drawn == MW_FIRST_INDICES_SEED0


def test_reset_observation_of_task_42_matches_the_spec():
    # Appendix A's sample reset observations (object point obs[4:7] and goal obs[36:39]); the
    # window-close object point uses the true handle position (0.21), not Meta-World's stale 0.01.
    expected = {
        "drawer-open": ((-0.083316, 0.73, 0.09), (-0.083316, 0.54, 0.09)),
        "drawer-close": ((-0.083316, 0.58, 0.14), (-0.083316, 0.74, 0.09)),
        "window-open": ((-0.123316, 0.715438, 0.16), (0.116684, 0.810438, 0.16)),
        "window-close": ((0.21, 0.737829, 0.2), (0.0, 0.832829, 0.2)),
    }
    for task, (obj, goal) in expected.items():
        env = gym.make("RapierWorld/MT1", env_name=f"{task}-v3", seed=0)
        obs, info = env.reset(options={"task_index": 42})
        assert info["task_index"] == 42
        np.testing.assert_allclose(obs[4:7], obj, atol=2e-6)
        np.testing.assert_allclose(obs[36:39], goal, atol=2e-6)


def test_reset_seed_makes_the_task_sequence_reproducible():
    a = gym.make("RapierWorld/MT1", env_name="window-close-v3", seed=3)
    b = gym.make("RapierWorld/MT1", env_name="window-close-v3", seed=3)
    seq_a = [a.reset(seed=100 if i == 0 else None)[1]["task_index"] for i in range(10)]
    seq_b = [b.reset(seed=100 if i == 0 else None)[1]["task_index"] for i in range(10)]
    assert seq_a == seq_b
    # reset(seed=S) on a seed-S env replays the constructor's sequence from the start
    c = gym.make("RapierWorld/MT1", env_name="window-close-v3", seed=0)
    assert [c.reset(seed=0 if i == 0 else None)[1]["task_index"] for i in range(5)] == MW_FIRST_INDICES_SEED0[:5]


def test_different_seeds_give_different_tasks_and_bad_arguments_raise():
    t0 = gym.make("RapierWorld/MT1", env_name="drawer-open-v3", seed=0).unwrapped.tasks
    t1 = gym.make("RapierWorld/MT1", env_name="drawer-open-v3", seed=1).unwrapped.tasks
    assert not np.array_equal(t0, t1)
    with pytest.raises(ValueError):
        gym.make("RapierWorld/MT1", env_name="door-open-v3", seed=0)
    with pytest.raises(ValueError):
        gym.make("RapierWorld/MT1", env_name="drawer-open-v3", seed=-1)
    env = gym.make("RapierWorld/MT1", env_name="drawer-open-v3", seed=0)
    with pytest.raises(ValueError):
        env.reset(options={"task_index": 50})
    with pytest.raises(ValueError):
        env.reset(options={"task": 3})


def test_metaworld_style_episodes_are_solved_by_the_scripted_policy():
    env = gym.make("RapierWorld/MT1", env_name="window-open-v3", seed=0)
    for _ in range(3):
        obs, _ = env.reset()
        success = False
        for _ in range(500):
            obs, _, _, truncated, info = env.step(rapierworld.scripted_action("window-open", obs))
            success |= info["success"] == 1.0
        assert truncated and success
