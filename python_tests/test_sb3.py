"""stable-baselines3 SAC trains on a RapierWorld env (a short run: the integration, not learning)."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from conftest import make
from stable_baselines3 import SAC
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.monitor import Monitor


@pytest.mark.slow
def test_sac_learn_runs_on_rapierworld(tmp_path):
    torch.set_num_threads(1)
    env = make("drawer-open", module="reach")
    model = SAC("MlpPolicy", env, learning_starts=500, batch_size=64, train_freq=2, gradient_steps=1,
                policy_kwargs=dict(net_arch=[64, 64]), seed=0, device="cpu", verbose=0)
    model.learn(total_timesteps=2500)
    assert model.num_timesteps == 2500
    assert model.replay_buffer.size() == 2500
    # rewards the buffer saw are reach-module rewards, R_reach - 1 in [-1, 0] (module version v3), observations stayed
    # inside the space
    rewards = model.replay_buffer.rewards[:2500]
    assert np.all((rewards >= -1) & (rewards <= 0))
    obs = model.replay_buffer.observations[:2500, 0]
    assert np.all(obs >= env.observation_space.low) and np.all(obs <= env.observation_space.high)
    model.save(tmp_path / "sac")
    loaded = SAC.load(tmp_path / "sac", env=env, device="cpu")
    mean, _ = evaluate_policy(loaded, Monitor(make("drawer-open", module="reach")), n_eval_episodes=1, deterministic=True)
    assert np.isfinite(mean)
