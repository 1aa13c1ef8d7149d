"""Env throughput through Python, side by side in one run: Meta-World (MuJoCo) `Meta-World/MT1`, envpool's C++
MetaWorld v3 tasks, and RapierWorld's Gymnasium env and native vector env. Prints markdown tables of medians and
ratios (for docs/studies/benchmarks.md).

    make bench-python           # or, in a venv with rapierworld, metaworld and envpool installed:
    python benches/python_anchors.py

Single envs (docs/reference/metaworld.md, Speed protocol): the process pinned to one core, 2000 steps of pre-sampled uniform
random actions after an untimed first reset, a reset every 500 steps inside the timed loop, median of 5 runs.
Meta-World and RapierWorld both go through `gymnasium.make` (so through the same Gymnasium wrappers: TimeLimit, OrderEnforcing,
PassiveEnvChecker). Vector envs: both cores, 16 envs, 500 batches of random actions with autoreset, median of 5 runs;
envpool with num_threads=2 is the anchor there.
"""
import argparse
import os
import platform
import statistics
import sys
import time

import numpy as np
from env_anchors import ENVPOOL_IDS, TASKS, metaworld_rate, time_loop  # same protocol, same code


def median_rate(fn, runs):
    return statistics.median(fn() for _ in range(runs))


def metaworld_single(task, actions, runs):
    return median_rate(lambda: metaworld_rate(task, actions), runs)


def envpool_make(task, num_envs, num_threads):
    import envpool

    return envpool.make_gymnasium(ENVPOOL_IDS[task], num_envs=num_envs, batch_size=num_envs, num_threads=num_threads,
                                  seed=0)


def envpool_single(task, actions, runs):
    env = envpool_make(task, 1, 1)
    batch = actions[:, None, :]
    return median_rate(lambda: time_loop(env.step, env.reset, batch, horizon=10**9), runs)  # it autoresets itself


def rapierworld_single(task, actions, runs, unwrapped=False):
    import gymnasium as gym

    import rapierworld

    env = gym.make(rapierworld.env_id(task))
    if unwrapped:
        env = env.unwrapped
    return median_rate(lambda: time_loop(env.step, env.reset, actions), runs)


def vector_rate(env, batches, seed=0):
    env.reset(seed=seed)
    t0 = time.perf_counter()
    for a in batches:
        env.step(a)
    return batches.shape[0] * batches.shape[1] / (time.perf_counter() - t0)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--steps", type=int, default=2000)
    p.add_argument("--runs", type=int, default=5)
    p.add_argument("--core", type=int, default=1, help="CPU core the single-env runs are pinned to")
    p.add_argument("--num-envs", type=int, default=16)
    p.add_argument("--batches", type=int, default=500)
    args = p.parse_args()
    import gymnasium as gym

    import rapierworld

    all_cores = os.sched_getaffinity(0)
    for v in ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS"):
        os.environ[v] = "1"
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1, 1, size=(args.steps, 4)).astype(np.float32)
    batches = rng.uniform(-1, 1, size=(args.batches, args.num_envs, 4)).astype(np.float32)

    os.sched_setaffinity(0, {args.core})
    single = []
    for task in TASKS:
        mw = metaworld_single(task, actions, args.runs)
        try:
            ep = envpool_single(task, actions, args.runs)
        except Exception as e:  # envpool missing or broken: say so, do not invent a number
            print(f"envpool {task}: {e}", file=sys.stderr)
            ep = float("nan")
        rw = rapierworld_single(task, actions, args.runs)
        raw = rapierworld_single(task, actions, args.runs, unwrapped=True)
        single.append((task, mw, ep, rw, raw))

    os.sched_setaffinity(0, all_cores)
    vector = []
    for task in TASKS:
        venv = gym.make_vec(rapierworld.env_id(task), num_envs=args.num_envs, vectorization_mode="vector_entry_point",
                            num_threads=2)
        rw = median_rate(lambda venv=venv: vector_rate(venv, batches), args.runs)
        sync = gym.make_vec(rapierworld.env_id(task), num_envs=args.num_envs, vectorization_mode="sync")
        rs = median_rate(lambda sync=sync: vector_rate(sync, batches), args.runs)
        try:
            pool = envpool_make(task, args.num_envs, 2)
            ep = median_rate(lambda pool=pool: vector_rate(pool, batches, seed=None), args.runs)  # seeded at make
        except Exception as e:
            print(f"envpool {task}: {e}", file=sys.stderr)
            ep = float("nan")
        vector.append((task, rw, rs, ep))

    print(f"{platform.processor() or platform.machine()}, {len(all_cores)} cores, Python {platform.python_version()}, "
          f"rapierworld {rapierworld.__version__}; medians of {args.runs} runs\n")
    print(f"Single env, one core (core {args.core}), {args.steps} random steps incl. resets, env steps/s:\n")
    print("| task | Meta-World MT1 (gymnasium.make) | envpool (1 env) | RapierWorld (gymnasium.make) | RapierWorld "
          "(unwrapped) | vs Meta-World | vs envpool |")
    print("|---|---|---|---|---|---|---|")
    for task, mw, ep, rw, raw in single:
        print(f"| {task} | {mw:,.0f} | {ep:,.0f} | {rw:,.0f} | {raw:,.0f} | {rw / mw:.1f}x | {rw / ep:.1f}x |")
    print(f"\nVector envs, {args.num_envs} envs, {len(all_cores)} cores, {args.batches} batches of random actions with "
          "autoreset, env steps/s:\n")
    print("| task | RapierWorld native vector env (2 threads) | RapierWorld SyncVectorEnv | envpool (2 threads) | "
          "native vs envpool |")
    print("|---|---|---|---|---|")
    for task, rw, rs, ep in vector:
        print(f"| {task} | {rw:,.0f} | {rs:,.0f} | {ep:,.0f} | {rw / ep:.1f}x |")


if __name__ == "__main__":
    main()
