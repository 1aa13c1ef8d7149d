"""Rust SAC on any Gymnasium env (``rapierworld.agents.SAC``): learning on Gymnasium's own Pendulum, Meta-World's MT1
end to end, save/load, and every bad input with its error (issue 19, item 1)."""

from __future__ import annotations

import csv
import json
import os

import gymnasium as gym
import numpy as np
import pytest
from conftest import GIL_STALL_S, longest_main_thread_stall, requirement
from gymnasium import spaces

import rapierworld
from rapierworld.agents import SAC
from rapierworld.errors import InvalidArgument


class Toy(gym.Env):
    """A 1-D point pushed by a force in [-2, 2] toward 0 over 50-step episodes, with faults on request: raise at an
    env step (once), return NaN or a wrong-shaped observation, return a NaN reward."""

    def __init__(self, raise_at=None, nan_obs_at=None, wrong_shape_at=None, nan_reward_at=None):
        self.observation_space = spaces.Box(-10.0, 10.0, (3,), np.float32)
        self.action_space = spaces.Box(-2.0, 2.0, (1,), np.float32)
        self.faults = dict(raise_at=raise_at, nan_obs_at=nan_obs_at, wrong_shape_at=wrong_shape_at,
                           nan_reward_at=nan_reward_at)
        self.steps = 0
        self.actions = []

    def reset(self, seed=None, options=None):
        super().reset(seed=seed)
        self.x, self.v, self.t = float(self.np_random.uniform(-1, 1)), 0.0, 0
        return self._obs(), {}

    def _obs(self):
        return np.array([self.x, self.v, self.t / 50], dtype=np.float32)

    def step(self, action):
        self.steps += 1
        self.actions.append(np.array(action))
        f = self.faults
        if f["raise_at"] == self.steps:
            f["raise_at"] = None  # fails once: a retry goes on
            raise RuntimeError(f"the toy env broke at step {self.steps}")
        self.v = 0.9 * self.v + 0.05 * float(action[0])
        self.x = float(np.clip(self.x + self.v, -10, 10))
        self.t += 1
        obs, reward = self._obs(), -self.x**2
        if f["nan_obs_at"] == self.steps:
            obs[1] = np.nan
        if f["wrong_shape_at"] == self.steps:
            obs = obs[:2]
        if f["nan_reward_at"] == self.steps:
            reward = float("nan")
        return obs, reward, False, self.t >= 50, {"is_success": float(abs(self.x) < 0.05)}


def small(env, tmp_path, name="run", **kw):
    args = dict(net_arch=[16, 16], batch_size=16, learning_starts=50, eval_freq=100, n_eval_episodes=2,
                checkpoint_every=100, seed=3, out=tmp_path / name)
    args.update(kw)
    return SAC("MlpPolicy", env, **args)


def rows(out):
    with open(os.path.join(out, "metrics.csv")) as f:
        return list(csv.DictReader(f))


@pytest.mark.slow
def test_sac_learns_pendulum_with_the_zoo_settings(tmp_path):
    # rl-baselines3-zoo's hyperparams/sac.yml for Pendulum-v1 (learning rate 1e-3, the rest stable-baselines3's
    # defaults: net_arch [256, 256], batch 256, learning_starts 100), for 8 000 of the zoo's 20 000 steps: in the
    # measured curves (docs/data/tests/pendulum/, seeds 0-3) every evaluation from 6 000 steps on is at -160 or above,
    # so 8 000 leaves a margin of 2 000 steps over the -300 asserted below; one seed, since all four meet it
    model = SAC("MlpPolicy", "Pendulum-v1", learning_rate=1e-3, seed=0, eval_freq=8_000, out=tmp_path / "p")
    model.learn(8_000)
    env = gym.make("Pendulum-v1")
    returns = []
    for k in range(10):
        obs, _ = env.reset(seed=10_000 + k)
        done, ret = False, 0.0
        while not done:
            action, _ = model.predict(obs, deterministic=True)
            obs, r, term, trunc, _ = env.step(action)
            ret, done = ret + r, term or trunc
        returns.append(ret)
    print(f"Pendulum-v1 seed 0: mean return {np.mean(returns):.1f} over 10 deterministic episodes")
    assert np.mean(returns) > -300, f"seed 0: mean return {np.mean(returns):.0f} over 10 episodes: {returns}"


def test_actions_are_rescaled_to_the_env_bounds_and_truncation_is_a_time_limit(tmp_path):
    env = Toy()
    model = small(env, tmp_path, eval_env=Toy()).learn(300)
    acts = np.concatenate(env.actions)
    # SAC acts in [-1, 1]; the env sees [-2, 2] (uniform warm-up actions span it)
    assert acts.min() < -1.5 and acts.max() > 1.5 and np.all(np.abs(acts) <= 2.0)
    action, _ = model.predict(np.zeros(3, np.float32), deterministic=True)
    assert action.shape == (1,) and -2.0 <= action[0] <= 2.0
    batch, _ = model.predict(np.zeros((5, 3), np.float32), deterministic=True)
    assert batch.shape == (5, 1)
    s = model.summary
    assert s["env_steps"] == 300 and s["phases"][0]["episodes"] == 6  # 50-step episodes, truncated each


@pytest.mark.mujoco
def test_mt1_trains_and_evaluates_end_to_end_into_the_common_schema(tmp_path):
    requirement("metaworld")  # registers Meta-World/MT1
    env = gym.make("Meta-World/MT1", env_name="drawer-close-v3", seed=5)
    model = small(env, tmp_path, eval_freq=200).learn(400)
    got = rows(model.out)
    with open(os.path.join(model.out, "metrics.csv")) as f:
        assert f.readline().strip() == rapierworld._native.CSV_HEADER
    assert [int(r["step"]) for r in got] == [0, 200, 400]
    assert {r["agent"] for r in got} == {"sac"} and {r["task"] for r in got} == {"Meta-World/MT1:drawer-close-v3"}
    assert all(0.0 <= float(r["eval_success_rate"]) <= 1.0 for r in got)
    for name in ("summary.json", "config.json", "checkpoint.safetensors", "policy.safetensors"):
        assert os.path.exists(os.path.join(model.out, name)), name


def test_a_run_on_rapierworlds_gymnasium_env_records_its_finger_model(tmp_path):
    # the checkpoints name the env's model, so that Policy.evaluate (which builds RapierWorld's env again from the
    # header) meets the physics the agent trained on; the kinematic model is named nowhere, as in every earlier file
    for fingers in ("compliant", "kinematic"):
        train_env, eval_env = (gym.make("RapierWorld/MT1", env_name="drawer-close-v3", seed=5, fingers=fingers)
                               for _ in range(2))
        model = small(train_env, tmp_path / fingers, eval_env=eval_env, eval_freq=200).learn(200)
        header = model._policy.header
        assert header.get("fingers") == (None if fingers == "kinematic" else fingers)
        spec = json.loads(open(os.path.join(model.out, "config.json")).read())["spec"]
        assert spec.get("fingers") == header.get("fingers")
        assert 0.0 <= model._policy.evaluate(task="drawer-close", episodes=1)["success_rate"] <= 1.0
    with pytest.raises(InvalidArgument, match="finger model"):
        small(gym.make("RapierWorld/drawer-close-v3"), tmp_path / "mixed",
              eval_env=gym.make("RapierWorld/drawer-close-v3", fingers="kinematic"))
    # a module env evaluated on the other module version is refused too
    with pytest.raises(InvalidArgument, match="module version v1 of the reach module"):
        small(gym.make("RapierWorld/window-close-v3", module="reach"), tmp_path / "mixed-modules",
              eval_env=gym.make("RapierWorld/window-close-v3", module="reach", module_version="v1"))


def test_save_and_load_round_trip_the_same_actions(tmp_path):
    model = small(Toy(), tmp_path, eval_env=Toy()).learn(200)
    model.save(tmp_path / "toy.safetensors")
    back = SAC.load(tmp_path / "toy.safetensors")
    for obs in np.random.default_rng(0).uniform(-1, 1, (20, 3)).astype(np.float32):
        np.testing.assert_array_equal(model.predict(obs, deterministic=True)[0],
                                      back.predict(obs, deterministic=True)[0])
    # without an env it predicts and saves (the same file) but refuses to train, by name
    back.save(tmp_path / "again.safetensors")
    assert (tmp_path / "again.safetensors").read_bytes() == (tmp_path / "toy.safetensors").read_bytes()
    with pytest.raises(InvalidArgument, match="loaded without an env"):
        back.learn(10)
    with pytest.raises(InvalidArgument, match="takes no training arguments"):
        SAC.load(tmp_path / "toy.safetensors", out=tmp_path / "x")
    # with an env it learns on from the file's weights, into a new run directory
    more = SAC.load(tmp_path / "toy.safetensors", env=Toy(), eval_env=Toy(), out=tmp_path / "more")
    more.learn(100)
    assert more.num_timesteps == 300 and [int(r["step"]) for r in rows(more.out)] == [300]


@pytest.mark.parametrize(("make_env", "words"), [
    (lambda: gym.make("CartPole-v1"), "action space is Discrete"),
    (lambda: gym.wrappers.TransformObservation(
        Toy(), lambda o: {"o": o}, spaces.Dict({"o": spaces.Box(-10, 10, (3,))})), "observation space is Dict"),
])
def test_spaces_that_are_not_boxes_are_refused_by_name(make_env, words):
    with pytest.raises(InvalidArgument, match=words):
        SAC("MlpPolicy", make_env(), eval_env=make_env())


@pytest.mark.parametrize(("fault", "words"), [
    (dict(nan_obs_at=120), "non-finite observation from step\\(\\) \\(env step 120\\): component 1 is nan"),
    (dict(wrong_shape_at=130), "observation of shape \\(2,\\) from step\\(\\) \\(env step 130\\)"),
    (dict(nan_reward_at=140), "non-finite reward \\(nan\\) from step\\(\\) \\(env step 140\\)"),
])
def test_bad_values_from_the_env_stop_the_run_with_their_step(tmp_path, fault, words):
    model = small(Toy(**fault), tmp_path, eval_env=Toy())
    with pytest.raises(InvalidArgument, match=words):
        model.learn(300)
    assert os.path.exists(tmp_path / "run" / "checkpoint.safetensors"), "the step-100 checkpoint is kept"


def test_an_env_exception_reaches_the_caller_and_the_run_resumes_to_the_same_rows(tmp_path):
    whole = small(Toy(), tmp_path, "whole", eval_env=Toy()).learn(600)
    broken = small(Toy(raise_at=450), tmp_path, "broken", eval_env=Toy())
    with pytest.raises(RuntimeError, match="the toy env broke at step 450"):
        broken.learn(600)
    ck = tmp_path / "broken" / "checkpoint.safetensors"
    assert rapierworld.agents.load_policy(ck).header["run_step"] == 400, "the last checkpoint is intact"
    broken.learn(600)  # the same call again: continues from the step-400 checkpoint
    a, b = rows(whole.out), rows(broken.out)
    key = ("step", "agent", "task", "phase", "policy")
    assert [tuple(r[k] for k in key) for r in a] == [tuple(r[k] for k in key) for r in b]
    # up to the checkpoint the runs are the same run; after it the resumed one refills its replay buffer
    same = [k for k in rapierworld._native.CSV_HEADER.split(",") if k != "wall_s"]
    assert [[r[k] for k in same] for r in a if int(r["step"]) <= 400] == \
        [[r[k] for k in same] for r in b if int(r["step"]) <= 400]


@pytest.mark.slow
def test_training_takes_the_gil_only_while_the_python_env_steps(tmp_path):
    # learning with the GIL held would stall this thread for the whole call; taking it for each env step only
    # leaves it running (the negative control is test_agents.py's). This spinning thread gives the GIL up only at
    # Python's switch interval (5 ms), so each env step waits for it: 1 000 steps take seconds here, not a second
    # as without a spinner
    model = small(Toy(), tmp_path, eval_env=Toy(), net_arch=[64, 64], batch_size=256, eval_freq=1_000)
    duration, stall = longest_main_thread_stall(lambda: model.learn(1_000))
    assert model.num_timesteps == 1_000
    assert duration > 4 * GIL_STALL_S, f"the call ({duration:.2f} s) is too short to tell"
    assert stall < GIL_STALL_S, f"the main thread stalled {stall:.3f} s during a {duration:.2f} s training call"


def test_bad_arguments_are_refused_at_construction(tmp_path):
    with pytest.raises(InvalidArgument, match="ent_coef"):
        SAC("MlpPolicy", Toy(), eval_env=Toy(), ent_coef="sometimes")
    # ent_coef's text reads as the CLI's --ent-coef (the agents crate's parser): a learned α must start above 0
    with pytest.raises(InvalidArgument, match="ent_coef 'auto_-1': expected auto, auto_<init> or a positive number"):
        SAC("MlpPolicy", Toy(), eval_env=Toy(), ent_coef="auto_-1")
    m = SAC("MlpPolicy", Toy(), eval_env=Toy(), ent_coef="auto_0.2")
    assert (m.sac["auto_entropy"], m.sac["ent_coef_init"]) == (True, 0.2)
    with pytest.raises(InvalidArgument, match="no spec"):
        SAC("MlpPolicy", Toy())
    env = Toy()
    with pytest.raises(InvalidArgument, match="another env"):
        SAC("MlpPolicy", env, eval_env=env)
    with pytest.raises(InvalidArgument, match="before learn"):
        small(Toy(), tmp_path, eval_env=Toy()).predict(np.zeros(3))
    with pytest.raises(InvalidArgument, match="total_timesteps"):
        small(Toy(), tmp_path, eval_env=Toy()).learn(0)


def test_stable_baselines3s_readme_example_runs_as_written(tmp_path, monkeypatch, capfd):
    # stable-baselines3's README example for SAC (Pendulum-v1), with the import and the step count changed: the
    # policy string, verbose, learn's log_interval, save/load by a name without suffix, predict's (action, state)
    monkeypatch.chdir(tmp_path)
    env = gym.make("Pendulum-v1")
    model = SAC("MlpPolicy", env, verbose=1, policy_kwargs=dict(net_arch=[16, 16]), learning_starts=50,
                batch_size=16, eval_freq=200, n_eval_episodes=1)
    model.learn(total_timesteps=200, log_interval=4)
    assert "200/200 steps" in capfd.readouterr().err, "verbose=1 prints the progress line"
    model.save("sac_pendulum")
    assert (tmp_path / "sac_pendulum.safetensors").exists()
    del model
    model = SAC.load("sac_pendulum")
    obs, info = env.reset()
    action, _states = model.predict(obs, deterministic=True)
    assert action.shape == (1,) and _states is None
    obs, reward, terminated, truncated, info = env.step(action)


def test_predict_samples_unless_deterministic_as_in_stable_baselines3(tmp_path):
    model = small(Toy(), tmp_path, eval_env=Toy()).learn(200)
    obs = np.zeros(3, np.float32)
    sampled = {float(model.predict(obs)[0][0]) for _ in range(20)}
    mean = {float(model.predict(obs, deterministic=True)[0][0]) for _ in range(20)}
    assert len(sampled) > 1 and len(mean) == 1, (sampled, mean)
    # state and episode_start (recurrent policies') pass through
    assert model.predict(obs, state="s", episode_start=np.array([True]))[1] == "s"


def test_seed_none_draws_a_seed_that_config_json_keeps(tmp_path):
    a = small(Toy(), tmp_path, "a", eval_env=Toy(), seed=None)
    b = small(Toy(), tmp_path, "b", eval_env=Toy(), seed=None)
    assert isinstance(a.seed, int) and a.seed >= 0 and a.seed != b.seed
    a.learn(100)
    assert json.loads((tmp_path / "a" / "config.json").read_text())["spec"]["seed"] == a.seed


def test_without_out_the_run_lives_in_a_temporary_directory_deleted_with_the_model(tmp_path, monkeypatch):
    import tempfile

    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    with pytest.raises(InvalidArgument, match="eval_every"):
        SAC("MlpPolicy", Toy(), eval_env=Toy(), eval_freq=0)
    model = SAC("MlpPolicy", Toy(), eval_env=Toy(), policy_kwargs={"net_arch": [8]}, learning_starts=20,
                batch_size=8, eval_freq=100, n_eval_episodes=1, checkpoint_every=100)
    assert list(tmp_path.iterdir()) == [], "nothing is written before learn, nor by a constructor that fails"
    model.learn(100)
    out = model.out
    assert os.path.exists(os.path.join(out, "metrics.csv"))
    del model
    import gc

    gc.collect()
    assert not os.path.exists(out) and list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(("kwargs", "words"), [
    (dict(policy="CnnPolicy"), "policy 'CnnPolicy' is not supported"),
    (dict(policy="Pendulum-v1"), "first argument is the policy, 'MlpPolicy'"),
    (dict(use_sde=True), "use_sde=True is not supported"),
    (dict(action_noise=object()), "action_noise=.* is not supported"),
    (dict(tensorboard_log="tb"), "tensorboard_log='tb' is not supported"),
    (dict(device="cuda"), "device='cuda' is not supported"),
    (dict(train_freq=(1, "episode")), "train_freq=\\(1, 'episode'\\) is not supported"),
    (dict(learning_rate=lambda progress: 1e-3 * progress), "schedule"),
])
def test_stable_baselines3_arguments_without_a_counterpart_are_refused_by_name(kwargs, words):
    kwargs = dict(kwargs)
    policy = kwargs.pop("policy", "MlpPolicy")
    with pytest.raises(InvalidArgument, match=words):
        SAC(policy, Toy(), eval_env=Toy(), **kwargs)
    # their defaults, spelled out as stable-baselines3 code may, are accepted; (n, "step") is train_freq n
    SAC("MlpPolicy", Toy(), eval_env=Toy(), action_noise=None, use_sde=False, sde_sample_freq=-1, device="cpu",
        tensorboard_log=None, train_freq=(1, "step"), n_steps=1, optimize_memory_usage=False)


def test_vector_envs_are_refused_with_the_fix(tmp_path):
    for venv in (gym.make_vec("RapierWorld/drawer-open-v3", num_envs=2),
                 gym.make_vec("Pendulum-v1", num_envs=2, vectorization_mode="sync")):
        with pytest.raises(InvalidArgument, match="vector env of 2 envs.*pass one env"):
            SAC("MlpPolicy", venv)


def test_learn_refuses_a_callback(tmp_path):
    with pytest.raises(InvalidArgument, match="callback is not supported"):
        small(Toy(), tmp_path, eval_env=Toy()).learn(100, callback=lambda *a: True)
    assert not (tmp_path / "run").exists()
