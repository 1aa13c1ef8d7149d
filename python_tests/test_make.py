"""Registration, spaces, metadata, info contents and the Gymnasium/SB3 env checkers."""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest
from conftest import MODULES, TASKS, make, random_actions
from gymnasium.utils.env_checker import check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import rapierworld
from rapierworld.errors import InvalidArgument

INFO_FLOATS = (
    "success", "near_object", "grasp_success", "grasp_reward", "in_place_reward", "obj_to_target",
    "unscaled_reward", "task_success", "reach_reward", "pull_reward", "reach_success",
)


def test_every_id_is_registered():
    for task in TASKS:
        spec = gym.spec(rapierworld.env_id(task))
        assert spec.max_episode_steps == 500
        assert spec.vector_entry_point is not None
    assert gym.spec("RapierWorld/MT1").max_episode_steps == 500


def test_reach_point_is_where_the_reach_module_counts_success(task):
    # the scripted reach controller drives the hand to r: reach_success is ||hand - r|| <= 5 cm at every step (module
    # version v2, whose episode runs on; v3's reach point is v2's)
    env = make(task, module="reach", module_version="v2")
    obs, _ = env.reset(seed=3)
    hits, first_hit = 0, None
    for t in range(120):
        obs, _, terminated, truncated, info = env.step(rapierworld.scripted_action(task, obs, "reach", "v2"))
        d = np.linalg.norm(obs[:3].astype(np.float64) - rapierworld.reach_point(task, obs[4:7], "v2"))
        if abs(d - 0.05) > 1e-5:  # float32 observations: skip steps on the ball's edge
            assert bool(info["reach_success"]) == (d <= 0.05), (d, info["reach_success"])
        hits += bool(info["reach_success"])
        first_hit = t if first_hit is None and info["reach_success"] else first_hit
        assert not terminated
    assert hits > 20
    assert np.array_equal(rapierworld.reach_point(task, obs[4:7]), rapierworld.reach_point(task, obs[4:7], "v2"))
    # the default (v3): the same steps, each reward R_reach - 1, and the episode terminated at the first success
    env = make(task, module="reach")
    obs, _ = env.reset(seed=3)
    for t in range(first_hit + 1):
        obs, reward, terminated, truncated, info = env.step(rapierworld.scripted_action(task, obs, "reach"))
        assert reward == info["reach_reward"] - 1.0 and terminated == (t == first_hit) and not truncated, t
    with pytest.raises(rapierworld.EpisodeOver):
        env.step(np.zeros(4, np.float32))
    with pytest.raises(rapierworld.InvalidArgument, match="finite"):
        rapierworld.reach_point(task, [0.0, np.nan, 0.1])
    with pytest.raises(rapierworld.InvalidAction, match="shape"):
        rapierworld.reach_point(task, [0.0, 0.1])
    with pytest.raises(rapierworld.InvalidArgument, match="unknown task"):
        rapierworld.reach_point("door-open", [0.0, 0.7, 0.1])


@pytest.mark.parametrize("module", MODULES)
def test_make_every_task_and_module(task, module):
    env = make(task, module=module)
    u = env.unwrapped
    assert isinstance(u, rapierworld.RapierWorldEnv)
    assert (u.task, u.module) == (task, module)
    assert u.metadata["render_modes"] == ["rgb_array"] and u.metadata["render_fps"] == 80
    assert env.observation_space.shape == (39,) and env.observation_space.dtype == np.float32
    assert np.all(np.isfinite(env.observation_space.low)) and np.all(np.isfinite(env.observation_space.high))
    assert env.action_space == gym.spaces.Box(-1, 1, (4,), np.float32)
    obs, info = env.reset(seed=3)
    assert obs.dtype == np.float32 and obs.shape == (39,) and info == {}
    assert env.observation_space.contains(obs)
    # random actions at twice the bounds (clipped by the env) keep observations inside the space
    for a in random_actions(200, seed=4, scale=2.0):
        obs, reward, terminated, truncated, info = env.step(a)
        assert env.observation_space.contains(obs), obs
        assert type(reward) is float and type(terminated) is bool and type(truncated) is bool
        assert set(info) == set(INFO_FLOATS) | {"active_module"}
        assert all(type(info[k]) is float for k in INFO_FLOATS)
        assert info["active_module"] in ("reach", "pull-lever")
        if module == "reach":
            # module version v3's reach pays R_reach - 1 and ends at its first success
            assert info["active_module"] == module and reward == info["reach_reward"] - 1.0
        elif module is not None:
            assert info["active_module"] == module and 0.0 <= reward <= 1.0
        else:
            assert 0.0 <= reward <= 10.0 and reward == info["unscaled_reward"]
        if terminated or truncated:
            break


def test_episode_is_truncated_at_500_steps(task):
    env = make(task)
    env.reset(seed=0)
    a = np.zeros(4, np.float32)
    for t in range(1, 501):
        _, _, terminated, truncated, _ = env.step(a)
        assert not terminated
        assert truncated == (t == 500)


def test_terminate_on_success_ends_the_episode_at_the_first_success():
    env = make("drawer-open", terminate_on_success=True)
    obs, _ = env.reset(seed=1)
    for t in range(500):  # noqa: B007 (t is read after the loop)
        obs, _, terminated, truncated, info = env.step(rapierworld.scripted_action("drawer-open", obs))
        assert terminated == (info["success"] == 1.0)
        if terminated:
            break
    assert terminated and t < 200


def test_scripted_controller_solves_every_task_through_gymnasium(task):
    env = make(task)
    obs, _ = env.reset(seed=5)
    first = None
    for t in range(500):
        obs, _, _, _, info = env.step(rapierworld.scripted_action(task, obs))
        if info["success"] and first is None:
            first = t + 1
    assert first is not None and first < 150
    assert info["success"] == 1.0


@pytest.mark.parametrize("module", MODULES)
def test_gymnasium_check_env_without_warnings(task, module):
    env = make(task, module=module).unwrapped
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env)


def test_gymnasium_check_env_rgb_array_and_mt1():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(make("drawer-close", render_mode="rgb_array", width=48, height=32).unwrapped)
        check_env(gym.make("RapierWorld/MT1", env_name="window-open-v3", seed=7).unwrapped)


@pytest.mark.parametrize("module", MODULES)
def test_stable_baselines3_check_env(module):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sb3_check_env(make("window-open", module=module), warn=True)


def test_action_space_seeding_follows_gymnasium():
    env = make("drawer-open")
    env.action_space.seed(11)
    a = env.action_space.sample()
    env.action_space.seed(11)
    assert np.array_equal(a, env.action_space.sample())
    # reset(seed) seeds np_random as gymnasium.Env does
    env.reset(seed=9)
    x = env.unwrapped.np_random.random()
    env.reset(seed=9)
    assert env.unwrapped.np_random.random() == x


def test_reward_modes_and_goal_visibility():
    env = make("window-open", reward_mode="modular")
    obs, _ = env.reset(seed=0)
    _, reward, _, _, info = env.step(np.zeros(4, np.float32))
    assert 0.0 <= reward < 5.0 and reward != info["unscaled_reward"]  # staged: still in the reach stage
    hidden = make("window-open", goal_observable=False)
    obs, _ = hidden.reset(seed=0)
    assert np.all(obs[36:] == 0.0)


def test_max_episode_steps_is_the_one_episode_length():
    # the same setting lengthens and shortens episodes of the single and the vector env alike
    env_id = rapierworld.env_id("drawer-close")
    for n in (600, 100):
        env = gym.make(env_id, max_episode_steps=n)
        env.reset(seed=0)
        for t in range(1, n + 1):
            *_, terminated, truncated, _ = env.step(np.zeros(4, np.float32))
            assert not terminated and truncated == (t == n), (n, t)
        venv = gym.make_vec(env_id, num_envs=2, vectorization_mode="vector_entry_point", max_episode_steps=n)
        venv.reset(seed=0)
        for t in range(1, n + 1):
            *_, truncated, _ = venv.step(np.zeros((2, 4), np.float32))
            assert list(truncated) == [t == n] * 2, (n, t)
    # horizon is direct construction's argument: under make and make_vec the error names the setting to use
    for make_id, kwargs in ((env_id, {}), ("RapierWorld/MT1", dict(env_name="drawer-close-v3"))):
        with pytest.raises(rapierworld.InvalidArgument, match="pass max_episode_steps=600, not horizon=600"):
            gym.make(make_id, horizon=600, **kwargs)  # at make, not at the first reset
    with pytest.raises(rapierworld.InvalidArgument, match="pass max_episode_steps=600, not horizon=600"):
        gym.make_vec(env_id, num_envs=2, vectorization_mode="vector_entry_point", horizon=600)
    assert rapierworld.RapierWorldEnv("drawer-close", horizon=600).reset(seed=0)[0].shape == (39,)



def test_mt1_needs_env_name_as_meta_worlds_does():
    with pytest.raises(InvalidArgument, match="RapierWorld/MT1 needs env_name.*drawer-open-v3"):
        gym.make("RapierWorld/MT1")
    with pytest.raises(TypeError):
        rapierworld.RapierWorldMT1Env()


def test_a_task_keyword_that_contradicts_the_id_is_refused():
    # the id names the task: another task under it would record drawer-open for a window-open env
    with pytest.raises(InvalidArgument, match=r"drawer-open task's, but task='window-open'.*env_id\('window-open'\)"):
        gym.make(rapierworld.env_id("drawer-open"), task="window-open")
    with pytest.raises(InvalidArgument, match="drawer-open task's"):
        gym.make_vec(rapierworld.env_id("drawer-open"), num_envs=2, vectorization_mode="vector_entry_point",
                     task="window-open")
    # the id's own task, by its name or Meta-World's, is the same env
    for name in ("drawer-open", "drawer-open-v3"):
        env = gym.make(rapierworld.env_id("drawer-open"), task=name)
        assert env.unwrapped.task == "drawer-open" and env.spec.id == rapierworld.env_id("drawer-open")
        env.close()
    venv = gym.make_vec(rapierworld.env_id("window-close"), num_envs=2, vectorization_mode="vector_entry_point")
    assert venv.task == "window-close"
    venv.close()
    # built directly, the class takes any task
    assert rapierworld.RapierWorldEnv(task="window-open").task == "window-open"
