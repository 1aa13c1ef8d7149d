"""Same seed and actions give bit-identical trajectories through Python, equal to the Rust crate's."""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest
from conftest import GOLDEN, MODULES, Fnv, golden_action, make, random_actions

import rapierworld
from rapierworld import _native


def rollout_python(task, seed, actions, **kwargs):
    env = make(task, **kwargs)
    obs, _ = env.reset(seed=seed)
    observations, rewards, infos = [obs], [], []
    for a in actions:
        obs, reward, terminated, truncated, info = env.step(a)
        observations.append(obs)
        rewards.append(reward)
        infos.append(info)
    return np.array(observations), np.array(rewards), infos


@pytest.mark.parametrize("module", MODULES)
def test_same_seed_same_actions_is_bit_identical(task, module):
    actions = random_actions(300, seed=1)
    o1, r1, i1 = rollout_python(task, 42, actions, module=module)
    o2, r2, i2 = rollout_python(task, 42, actions, module=module)
    assert o1.tobytes() == o2.tobytes()
    assert r1.tobytes() == r2.tobytes()
    assert i1 == i2
    o3, _, _ = rollout_python(task, 43, actions, module=module)
    assert o1.tobytes() != o3.tobytes()


@pytest.mark.parametrize("fingers", [f for f in rapierworld.FINGER_MODELS if f != "kinematic"])
def test_the_other_finger_models_are_deterministic_and_change_what_the_gripper_touches(fingers):
    # drawer-open's scripted policy closes the fingers on the handle: there the finger models part from the kinematic one
    task = "drawer-open"
    env = make(task, fingers=fingers)
    assert env.unwrapped.fingers == fingers and make(task).unwrapped.fingers == rapierworld.DEFAULT_FINGERS == "compliant"
    obs, _ = env.reset(seed=5)
    actions = []
    for _ in range(300):
        actions.append(rapierworld.scripted_action(task, obs))
        obs, *_ = env.step(actions[-1])
    actions = np.array(actions, np.float32)
    other = [rollout_python(task, 5, actions, fingers=fingers)[0] for _ in range(2)]
    kinematic, _, _ = rollout_python(task, 5, actions, fingers="kinematic")
    assert other[0].tobytes() == other[1].tobytes()
    assert not np.array_equal(other[0], kinematic)
    # the same start: the models differ only once a finger touches something
    assert other[0][0].tobytes() == kinematic[0].tobytes()
    # MT1 and the vector env take the same argument
    mt1 = gym.make("RapierWorld/MT1", env_name="drawer-open-v3", seed=0, fingers=fingers)
    assert mt1.unwrapped.fingers == fingers
    venv = rapierworld.RapierWorldVectorEnv(2, task=task, fingers=fingers)
    assert venv.reset(seed=5)[0][0].tobytes() == other[0][0].tobytes()


@pytest.mark.parametrize("module", MODULES)
def test_python_env_equals_the_rust_rollout(task, module):
    # mix random and scripted actions so that the hand reaches and moves the object
    actions = random_actions(400, seed=2)
    env = make(task, module=module)
    obs, _ = env.reset(seed=8)
    for t in range(len(actions)):
        if t % 4:
            actions[t] = rapierworld.scripted_action(task, obs, module)
        obs, _, terminated, truncated, _ = env.step(actions[t])
        if terminated or truncated:  # module version v3's reach ends at its first success
            actions = actions[: t + 1]
            break
    o_py, r_py, _ = rollout_python(task, 8, actions, module=module)
    o_rs, r_rs, term, trunc = _native.rollout(task, 8, actions, module=module)
    assert o_rs.shape == (len(actions) + 1, 39) and o_rs.dtype == np.float32
    assert o_py.tobytes() == o_rs.tobytes()
    assert r_py.tobytes() == r_rs.tobytes()
    # the scripted reach gets there: only the reach module's episode ends, at its last step
    assert not trunc.any() and not term[:-1].any() and term[-1] == (module == "reach")


def test_python_reproduces_the_rust_crates_golden_trajectories():
    """env/tests/golden.rs checks the same file against the Rust crate compiled on its own: every task and finger
    model, under the fixed action sequence and under Meta-World's scripted controller."""
    lines = [line.split() for line in GOLDEN.read_text().splitlines() if not line.startswith("#")]
    assert len(lines) == 4 * len(rapierworld.FINGER_MODELS) * 2
    for task, fingers, policy, seed, steps, obs_hash, rew_hash, ret in lines:
        env = make(task, fingers=fingers)
        obs_h, rew_h = Fnv(), Fnv()
        obs, _ = env.reset(seed=int(seed))
        obs_h.eat(obs.tobytes())
        total = 0.0
        for t in range(int(steps)):
            action = rapierworld.scripted_action(task, obs) if policy == "scripted" else golden_action(t)
            obs, reward, *_ = env.step(action)
            obs_h.eat(obs.tobytes())
            rew_h.eat(np.float64(reward).tobytes())
            total += reward
        where = f"{task}, {fingers}, {policy}"
        assert f"{obs_h.h:016x}" == obs_hash, where
        assert f"{rew_h.h:016x}" == rew_hash, where
        assert f"{total:.12f}" == ret, where


def test_unseeded_reset_continues_the_stream_and_history_does_not_leak():
    env = make("window-open")
    first, _ = env.reset(seed=5)
    second, _ = env.reset()
    env2 = make("window-open")
    env2.reset(seed=5)
    # a different amount of stepping before the unseeded reset does not change it
    for a in random_actions(37, seed=0):
        env2.step(a)
    again, _ = env2.reset()
    assert second.tobytes() == again.tobytes()
    assert first.tobytes() != second.tobytes()


def make_version(task: str, version: int) -> gym.Env:
    """``gymnasium.make`` of a task id's ``version``; Gymnasium tells a user of an older one that it is out of date."""
    if version == rapierworld.ENV_VERSION:
        return gym.make(rapierworld.env_id(task, version))
    with pytest.warns(DeprecationWarning, match="out of date"):
        return gym.make(rapierworld.env_id(task, version))


def test_the_task_ids_are_versioned_by_their_defaults():
    # v0 keeps the kinematic model and module version v1 every run before 2026-12-24 had, v1 the compliant model with
    # module version v1, v2 module version v2; the latest version gives the defaults, so a new default needs a new version
    assert rapierworld.ENV_VERSIONS[rapierworld.ENV_VERSION] == {
        "fingers": rapierworld.DEFAULT_FINGERS, "module_version": rapierworld.DEFAULT_MODULE_VERSION}
    assert rapierworld.env_id("window-open") == f"RapierWorld/window-open-v{rapierworld.ENV_VERSION}"
    for version, defaults in rapierworld.ENV_VERSIONS.items():
        env = make_version("window-open", version)
        assert (env.unwrapped.fingers, env.unwrapped.module_version) == (defaults["fingers"], defaults["module_version"])
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", DeprecationWarning)  # Gymnasium's "out of date" for v0, asserted below
            venv = gym.make_vec(rapierworld.env_id("window-open", version), num_envs=2,
                                vectorization_mode="vector_entry_point")
        assert (venv.unwrapped.fingers, venv.unwrapped.module_version) == (defaults["fingers"], defaults["module_version"])
        venv.close()
    # each compliant version's reach module is the latest id's with its module_version named, bit for bit (observations
    # and rewards), and the module versions differ from each other (v2: window-close's reach point and the held gripper;
    # v3: the reward R_reach - 1)
    actions = random_actions(60, seed=4)

    def reach_run(env):
        obs, _ = env.reset(seed=2)
        steps = [env.step(a) for a in actions]
        return np.array([obs] + [s[0] for s in steps]).tobytes() + np.array([s[1] for s in steps]).tobytes()

    by_version = {}
    for version, defaults in rapierworld.ENV_VERSIONS.items():
        if defaults["fingers"] != rapierworld.DEFAULT_FINGERS:
            continue
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", DeprecationWarning)
            old = reach_run(gym.make(rapierworld.env_id("window-close", version), module="reach"))
        named = reach_run(gym.make(rapierworld.env_id("window-close"), module="reach",
                                   module_version=defaults["module_version"]))
        assert old == named, version
        by_version[defaults["module_version"]] = named
    assert len(set(by_version.values())) == len(by_version)
    # the one module version no id gives yet, v4, is v3 but drawer-open's reach point: window-close's reach module is
    # v3's bit for bit, drawer-open's is not
    assert set(rapierworld.MODULE_VERSIONS) - set(by_version) == {"v4"}
    assert reach_run(gym.make(rapierworld.env_id("window-close"), module="reach", module_version="v4")) == by_version["v3"]
    def first_rewards(version, n=5):
        env = gym.make(rapierworld.env_id("drawer-open"), module="reach", module_version=version)
        env.reset(seed=2)
        return [env.step(a)[1] for a in actions[:n]]  # the lower reach point ends v4's episode sooner: n steps only

    assert first_rewards("v3") != first_rewards("v4")
    with pytest.raises(rapierworld.InvalidArgument, match="unknown module version"):
        rapierworld.RapierWorldEnv("window-close", module="reach", module_version="v7")
    # v0 is v1 with fingers="kinematic", bit for bit (drawer-open's scripted grip is where the models part)
    task, old = "drawer-open", make_version("drawer-open", 0)
    obs, _ = old.reset(seed=3)
    observations, actions = [obs], []
    for _ in range(200):
        actions.append(rapierworld.scripted_action(task, obs))
        obs = old.step(actions[-1])[0]
        observations.append(obs)
    actions = np.array(actions, np.float32)
    assert np.array(observations).tobytes() == rollout_python(task, 3, actions, fingers="kinematic")[0].tobytes()
    assert np.array(observations).tobytes() != rollout_python(task, 3, actions)[0].tobytes()
    with pytest.raises(rapierworld.InvalidArgument, match="unknown version"):
        rapierworld.env_id("window-open", 7)
