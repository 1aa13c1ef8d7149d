"""Where the vector env's time goes: 8 envs on 2 threads against one env, on the same episodes, through each layer.

    python benches/vec_scaling.py [--envs 8] [--threads 2] [--runs 5]

One env: `gymnasium.make(env_id(task))`, episodes with reset seeds 0 .. N-1 one after the other, 500 random steps each
(the registered TimeLimit's length). The vector env: `gymnasium.make_vec(..., vectorization_mode="vector_entry_point")`
with N sub-envs reset with seed 0 (sub-env i gets seed i, so the same episodes) and 500 batches of the same actions,
timed three ways: through `env.step` (what a Gymnasium user calls), through the native step alone
(`env.unwrapped._venv.step`, without the Python info dict), and with one thread. Env steps per second, the median of
--runs repetitions, the layers interleaved within each; ratios against the one env of the same repetition set.
"""

import argparse
import statistics
import time

import gymnasium as gym
import numpy as np

import rapierworld

HORIZON = 500


def actions(n: int) -> np.ndarray:
    return np.random.default_rng(0).uniform(-1, 1, (n, HORIZON, 4)).astype(np.float32)


def one_env(task: str, n: int) -> float:
    env, acts = gym.make(rapierworld.env_id(task)), actions(n)
    t = time.perf_counter()
    for i in range(n):
        env.reset(seed=i)
        for a in acts[i]:
            env.step(a)
    rate = n * HORIZON / (time.perf_counter() - t)
    env.close()
    return rate


def vector_env(task: str, n: int, threads: int, layer: str) -> float:
    env = gym.make_vec(rapierworld.env_id(task), num_envs=n, vectorization_mode="vector_entry_point",
                       num_threads=threads)
    acts = actions(n)
    env.reset(seed=0)
    step = env.unwrapped._venv.step if layer == "native" else env.step
    t = time.perf_counter()
    for k in range(HORIZON):
        step(acts[:, k])
    rate = n * HORIZON / (time.perf_counter() - t)
    env.close()
    return rate


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--envs", type=int, default=8)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--runs", type=int, default=5)
    args = p.parse_args()
    layers = {"Gymnasium step": ("full", args.threads), "native step": ("native", args.threads),
              "Gymnasium step, 1 thread": ("full", 1)}
    print(f"{args.envs} envs, {args.threads} threads, {HORIZON} steps per episode, median of {args.runs}\n")
    print("| task | one env (gymnasium.make) | " + " | ".join(layers) + " |")
    print("|---|---|" + "---|" * len(layers))
    for task in rapierworld.TASKS:
        rates: dict[str, list[float]] = {"one": [], **{name: [] for name in layers}}
        for _ in range(args.runs):
            rates["one"].append(one_env(task, args.envs))
            for name, (layer, threads) in layers.items():
                rates[name].append(vector_env(task, args.envs, threads, layer))
        one = statistics.median(rates["one"])
        cells = [f"{statistics.median(rates[name]):,.0f} ({statistics.median(rates[name]) / one:.2f}x)" for name in layers]
        print(f"| {task} | {one:,.0f} | " + " | ".join(cells) + " |", flush=True)


if __name__ == "__main__":
    main()
