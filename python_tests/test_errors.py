"""Bad input raises a clear ValueError/RuntimeError (Gymnasium error types) and changes nothing."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from conftest import make, random_actions

import rapierworld
from rapierworld import _native


def fresh_pair(task="drawer-open"):
    a, b = make(task).unwrapped, make(task).unwrapped
    a.reset(seed=3)
    b.reset(seed=3)
    return a, b


BAD_ACTIONS = [
    (np.zeros(3, np.float32), "shape"),
    (np.zeros(5), "shape"),
    (np.zeros((1, 4), np.float32), "shape"),
    (np.float32(0.5), "shape"),
    (np.array([0, np.nan, 0, 0], np.float32), "not finite"),
    (np.array([np.inf, 0, 0, 0]), "not finite"),
    ([0.0, 0.0, -np.inf, 0.0], "not finite"),
    (["a", "b", "c", "d"], "array of numbers"),
    (None, "shape"),
]


@pytest.mark.parametrize(("action", "message"), BAD_ACTIONS)
def test_bad_actions_raise_and_change_nothing(action, message):
    env, ref = fresh_pair()
    with pytest.raises(rapierworld.InvalidAction, match=message) as e:
        env.step(action)
    assert isinstance(e.value, ValueError) and isinstance(e.value, gym.error.InvalidAction)
    assert env.elapsed_steps == 0
    for a in random_actions(20, seed=1):
        assert env.step(a)[0].tobytes() == ref.step(a)[0].tobytes()


def test_action_types_other_than_float32_arrays_are_accepted():
    env, ref = fresh_pair()
    a = random_actions(1, seed=2)[0]
    o1 = env.step(a.astype(np.float64))[0]   # float64 array
    o2 = ref.step(list(map(float, a)))[0]    # list of floats
    assert o1.tobytes() == o2.tobytes()
    strided = np.zeros((4, 2), np.float32)[:, 0]  # non-contiguous view
    env.step(strided)


def test_step_before_reset():
    env = rapierworld.RapierWorldEnv("window-open")
    with pytest.raises(rapierworld.ResetNeeded, match="before reset") as e:
        env.step(np.zeros(4, np.float32))
    assert isinstance(e.value, RuntimeError) and isinstance(e.value, gym.error.ResetNeeded)
    # through gymnasium.make the OrderEnforcing wrapper already refuses
    with pytest.raises(gym.error.ResetNeeded):
        make("window-open").step(np.zeros(4, np.float32))


def test_step_past_the_horizon_raises_and_moves_nothing():
    env = rapierworld.RapierWorldEnv("drawer-close", horizon=5)
    env.reset(seed=0)
    for _ in range(5):
        obs, _, _, truncated, _ = env.step(np.ones(4, np.float32))
    assert truncated
    with pytest.raises(rapierworld.EpisodeOver, match="episode is over") as e:
        env.step(np.ones(4, np.float32))
    assert isinstance(e.value, RuntimeError)
    assert env.elapsed_steps == 5
    env.reset()  # and the env is usable again
    env.step(np.ones(4, np.float32))


def test_step_after_termination_raises():
    env = rapierworld.RapierWorldEnv("drawer-open", terminate_on_success=True)
    obs, _ = env.reset(seed=0)
    terminated = False
    while not terminated:
        obs, _, terminated, truncated, _ = env.step(rapierworld.scripted_action("drawer-open", obs))
        assert not truncated
    with pytest.raises(rapierworld.EpisodeOver):
        env.step(np.zeros(4, np.float32))


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        (dict(task="door-open"), "unknown task"),
        (dict(task="drawer-open", module="grasp"), "unknown module"),
        (dict(task="drawer-open", reward_mode="sparse"), "unknown reward mode"),
        (dict(task="drawer-open", fingers="soft"),
         "unknown finger model 'soft': expected one of kinematic, contact-driven, compliant, kinematic-claws, "
         "compliant-claws"),
        (dict(task="drawer-open", module="reach", reward_mode="modular"), "invalid configuration"),
        (dict(task="drawer-open", horizon=0), "horizon"),
        (dict(task="drawer-open", render_mode="depth_array"), "render_mode"),
    ],
)
def test_bad_arguments_raise_value_errors(kwargs, message):
    with pytest.raises(rapierworld.InvalidArgument, match=message) as e:
        rapierworld.RapierWorldEnv(**kwargs)
    assert isinstance(e.value, ValueError)


def test_unknown_ids_and_kwargs_through_gymnasium():
    with pytest.raises(gym.error.Error):
        gym.make("RapierWorld/door-open-v0")
    with pytest.raises(TypeError):
        make("drawer-open", colour="red")
    with pytest.raises(ValueError, match="unknown module"):
        make("drawer-open", module="lift")


def test_bad_reset_arguments():
    env = make("window-close").unwrapped
    for bad in (-1, 2**64, 1.5, "3"):
        with pytest.raises(rapierworld.InvalidArgument, match="reset seed must be None or an integer"):
            env.reset(seed=bad)
    with pytest.raises(ValueError, match="unknown reset option"):
        env.reset(options={"task_index": 3})
    with pytest.raises(ValueError):
        env.set_task_vector((5.0, 0.0, 0.0))  # outside the task's sampling box
    env.set_task_vector(None)
    env.reset(seed=0)


def test_a_rust_panic_becomes_internal_error_not_panic_exception():
    with pytest.raises(rapierworld.InternalError, match="deliberate panic") as e:
        _native._panic_for_test()
    assert isinstance(e.value, RuntimeError)
    assert type(e.value).__name__ != "PanicException"
    # the module still works afterwards
    env = rapierworld.RapierWorldEnv("drawer-open")
    env.reset(seed=0)
    env.step(np.zeros(4, np.float32))


def test_native_functions_validate_their_inputs():
    with pytest.raises(ValueError):
        _native.mt1_task_vectors_for("door-open", 0)
    with pytest.raises(ValueError, match="shape"):
        rapierworld.scripted_action("drawer-open", np.zeros(10, np.float32))
    with pytest.raises(ValueError, match="shape"):
        _native.rollout("drawer-open", 0, np.zeros((3, 5), np.float32))
    with pytest.raises(ValueError, match="not finite"):
        _native.rollout("drawer-open", 0, np.full((3, 4), np.nan, np.float32))


def test_the_native_config_takes_the_task_then_keywords_with_the_env_crates_defaults():
    env = _native.Env(_native.EnvConfig("drawer-open"))
    assert (env.task, env.module, env.fingers, env.module_version) == \
        ("drawer-open", None, rapierworld.DEFAULT_FINGERS, rapierworld.DEFAULT_MODULE_VERSION)
    with pytest.raises(TypeError):
        _native.EnvConfig("drawer-open", "reach")  # a setting by position: which one would be ambiguous
    with pytest.raises(rapierworld.InvalidArgument, match="horizon"):
        _native.EnvConfig("drawer-open", horizon=0)
