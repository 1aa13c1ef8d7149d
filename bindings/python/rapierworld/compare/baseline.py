"""The stable-baselines3 SAC arm: the Rust SAC's hyperparameters, the same env, the same evaluation, the same
metrics.csv schema (written by a callback)."""

from __future__ import annotations

import csv
import math
import pathlib
import time

import numpy as np

from .schema import CSV_COLUMNS, EVAL_SEED, fmt


def evaluate(model, env, episodes: int) -> tuple[float, float, float]:
    """Deterministic episodes from the common seeds: (mean return, success rate, mean first-success step)."""
    rets, firsts = [], []
    for k in range(episodes):
        obs, _ = env.reset(seed=EVAL_SEED + k)
        ret, first = 0.0, None
        for t in range(1, 10**6):
            a, _ = model.predict(obs, deterministic=True)
            obs, r, term, trunc, info = env.step(a)
            ret += r
            if info["success"] and first is None:
                first = t
            if term or trunc:
                break
        rets.append(ret)
        firsts.append(first)
    ok = [x for x in firsts if x is not None]
    return float(np.mean(rets)), len(ok) / episodes, float(np.mean(ok)) if ok else math.nan


def sb3_train(task: str, seed: int, steps: int, sac: dict, eval_every: int, eval_episodes: int,
              out: pathlib.Path) -> dict:
    """Trains stable-baselines3 SAC on ``task`` and writes ``out/metrics.csv`` and ``out/sb3_model.zip``."""
    import gymnasium as gym
    from stable_baselines3 import SAC
    from stable_baselines3.common.callbacks import BaseCallback

    import rapierworld

    env = gym.make(rapierworld.env_id(task))
    eval_env = rapierworld.RapierWorldEnv(task)
    start = time.perf_counter()
    f = open(out / "metrics.csv", "w", newline="")
    writer = csv.writer(f)
    writer.writerow(CSV_COLUMNS)

    class Log(BaseCallback):
        def __init__(self):
            super().__init__()
            self.episodes, self.recent, self.ret = 0, [], 0.0

        def row(self, step):
            ret, succ, first = evaluate(self.model, eval_env, eval_episodes)
            train = float(np.mean(self.recent)) if self.recent else math.nan
            writer.writerow([step, f"{time.perf_counter() - start:.3f}", self.episodes, fmt(train), fmt(ret),
                             fmt(succ), fmt(first), "sb3", task, "task", "agent"])
            f.flush()

        def _on_training_start(self):
            self.row(0)

        def _on_step(self):
            self.ret += float(self.locals["rewards"][0])
            if self.locals["dones"][0]:
                self.episodes += 1
                self.recent = (self.recent + [self.ret])[-10:]
                self.ret = 0.0
            if self.num_timesteps % eval_every == 0 or self.num_timesteps == steps:
                self.row(self.num_timesteps)
            return True

    model = SAC("MlpPolicy", env, learning_rate=sac["learning_rate"], buffer_size=sac["buffer_size"],
                learning_starts=sac["learning_starts"], batch_size=sac["batch_size"], tau=sac["tau"],
                gamma=sac["gamma"], train_freq=sac["train_freq"], gradient_steps=sac["gradient_steps"],
                ent_coef="auto", target_update_interval=sac["target_update_interval"], target_entropy="auto",
                policy_kwargs=dict(net_arch=[sac["hidden"]] * sac["layers"]), seed=seed, device="cpu", verbose=0)
    try:
        model.learn(total_timesteps=steps, callback=Log())
    finally:
        f.close()
    model.save(out / "sb3_model.zip")
    return dict(wall_s=time.perf_counter() - start)
