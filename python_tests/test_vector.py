"""The native vector env: make_vec, NEXT_STEP autoreset, equality with SyncVectorEnv of single envs."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from conftest import MODULES, random_actions
from gymnasium.vector import AutoresetMode, SyncVectorEnv

import rapierworld


def test_make_vec_returns_the_native_vector_env():
    venv = gym.make_vec("RapierWorld/drawer-open-v3", num_envs=3, vectorization_mode="vector_entry_point")
    assert isinstance(venv, gym.vector.VectorEnv)
    assert isinstance(venv.unwrapped, rapierworld.RapierWorldVectorEnv)
    assert venv.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    assert venv.num_envs == 3 and venv.observation_space.shape == (3, 39) and venv.action_space.shape == (3, 4)
    assert venv.single_observation_space.dtype == np.float32
    obs, info = venv.reset(seed=0)
    assert obs.shape == (3, 39) and obs.dtype == np.float32 and info == {}
    obs, rew, term, trunc, info = venv.step(venv.action_space.sample())
    assert rew.dtype == np.float64 and term.dtype == np.bool_ and trunc.dtype == np.bool_
    assert info["success"].shape == (3,) and info["_success"].all()
    assert venv.single_observation_space.contains(obs[0])
    venv.close()


def assert_infos_equal(a: dict, b: dict):
    assert set(a) == set(b)
    for k in a:
        assert a[k].dtype == b[k].dtype, k
        assert list(a[k]) == list(b[k]), k


@pytest.mark.parametrize("module", MODULES)
@pytest.mark.parametrize("terminate_on_success", [False, True])
def test_vector_env_equals_sync_vector_env_of_single_envs(task, module, terminate_on_success):
    n, horizon = 5, 60
    kwargs = dict(task=task, module=module, terminate_on_success=terminate_on_success)
    native = rapierworld.RapierWorldVectorEnv(num_envs=n, max_episode_steps=horizon, num_threads=2, **kwargs)
    sync = SyncVectorEnv([lambda: rapierworld.RapierWorldEnv(horizon=horizon, **kwargs) for _ in range(n)])
    assert native.num_threads == 2
    o1, i1 = native.reset(seed=10)
    o2, i2 = sync.reset(seed=10)
    assert o1.tobytes() == o2.tobytes() and i1 == i2 == {}
    actions = random_actions(3 * horizon + 7, seed=5)
    resets = 0
    obs = o1
    for t, a in enumerate(actions):
        # scripted actions on most steps, so that terminate_on_success really terminates
        batch = np.stack([rapierworld.scripted_action(task, obs[i], module) if (t + i) % 3 else a for i in range(n)])
        r1 = native.step(batch)
        r2 = sync.step(batch)
        for x, y in zip(r1[:4], r2[:4]):
            assert x.dtype == y.dtype and x.tobytes() == y.tobytes()
        assert_infos_equal(r1[4], r2[4])
        resets += n if "_success" not in r1[4] else int((~r1[4]["_success"]).sum())
        obs = r1[0]
    assert resets >= n  # autoresets happened (at least once per sub-env)
    native.close()


def test_reset_with_a_list_of_seeds_and_seed_int_convention():
    venv = rapierworld.RapierWorldVectorEnv(num_envs=3, task="window-close")
    obs, _ = venv.reset(seed=[4, None, 4])
    single = rapierworld.RapierWorldEnv("window-close")
    ref, _ = single.reset(seed=4)
    assert obs[0].tobytes() == ref.tobytes() == obs[2].tobytes()
    obs, _ = venv.reset(seed=20)
    for i in range(3):
        ref, _ = single.reset(seed=20 + i)
        assert obs[i].tobytes() == ref.tobytes()
    with pytest.raises(ValueError):
        venv.reset(seed=[1, 2])
    with pytest.raises(ValueError):
        venv.reset(seed=[1, -2, 3])


def test_autoreset_semantics_next_step():
    venv = rapierworld.RapierWorldVectorEnv(num_envs=2, task="drawer-close", max_episode_steps=3)
    venv.reset(seed=0)
    zeros = np.zeros((2, 4), np.float32)
    for _t in range(3):
        obs, rew, term, trunc, info = venv.step(zeros)
    assert trunc.all() and not term.any()
    # next step: both sub-envs reset; reward 0, flags false, no info entries, elapsed steps 0
    obs, rew, term, trunc, info = venv.step(zeros)
    assert (rew == 0).all() and not trunc.any() and not term.any() and info == {}
    assert list(venv.elapsed_steps()) == [0, 0]
    obs, rew, term, trunc, info = venv.step(zeros)
    assert list(venv.elapsed_steps()) == [1, 1] and info["_success"].all()


def test_vector_errors_change_nothing():
    venv = rapierworld.RapierWorldVectorEnv(num_envs=2, task="window-open")
    with pytest.raises(rapierworld.ResetNeeded):
        venv.step(np.zeros((2, 4), np.float32))
    venv.reset(seed=1)
    ref = rapierworld.RapierWorldVectorEnv(num_envs=2, task="window-open")
    ref.reset(seed=1)
    for bad in (np.zeros((3, 4)), np.zeros(8), np.array([[0, 0, np.nan, 0], [0, 0, 0, 0]]), [["a"] * 4] * 2):
        with pytest.raises(ValueError):
            venv.step(bad)
    a = random_actions(2, seed=0)
    assert venv.step(a)[0].tobytes() == ref.step(a)[0].tobytes()
    with pytest.raises(ValueError):
        rapierworld.RapierWorldVectorEnv(num_envs=0)
    with pytest.raises(ValueError):
        rapierworld.RapierWorldVectorEnv(num_envs=2, task="door-open")
    with pytest.raises(ValueError):
        venv.reset(options={"reset_mask": np.ones(2, bool)})


def test_vector_render_returns_one_image_per_env():
    venv = rapierworld.RapierWorldVectorEnv(num_envs=2, task="drawer-open", render_mode="rgb_array", width=40, height=30)
    venv.reset(seed=0)
    frames = venv.render()
    assert len(frames) == 2 and all(f.shape == (30, 40, 3) and f.dtype == np.uint8 for f in frames)


def test_vector_spaces_match_the_single_env_for_every_option():
    # the vector env reads its spaces from its own sub-envs (goal_observable changes the bounds)
    for kw in (dict(), dict(goal_observable=False), dict(module="reach")):
        venv = rapierworld.RapierWorldVectorEnv(num_envs=2, task="window-open", **kw)
        single = rapierworld.RapierWorldEnv("window-open", **kw)
        assert venv.single_observation_space == single.observation_space, kw
        assert (venv.task, venv.module) == ("window-open", kw.get("module"))
