"""Single-core env throughput of RapierWorld (Rust) against its anchors, Meta-World (MuJoCo) and envpool's C++
MetaWorld v3, in one run on this machine. Prints a table of medians and ratios (markdown, for docs/studies/benchmarks.md).

    make bench-anchors          # or:
    python benches/env_anchors.py --rust target/release/examples/speed

Protocol (docs/reference/metaworld.md, Speed protocol): process pinned to one core, 2000 steps of pre-sampled uniform random
actions after an untimed first reset, automatic resets every 500 steps inside the timed loop, median of 5 runs.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import time
import warnings

import numpy as np

TASKS = ["drawer-open", "drawer-close", "window-open", "window-close"]
ENVPOOL_IDS = {
    "drawer-open": "MetaWorld/DrawerOpen-v3",
    "drawer-close": "MetaWorld/DrawerClose-v3",
    "window-open": "MetaWorld/WindowOpen-v3",
    "window-close": "MetaWorld/WindowClose-v3",
}


def time_loop(step, reset, actions, horizon=500):
    reset()
    t0 = time.perf_counter()
    for i, a in enumerate(actions):
        step(a)
        if (i + 1) % horizon == 0:
            reset()
    return len(actions) / (time.perf_counter() - t0)


def metaworld_rate(task, actions):
    import gymnasium as gym
    import metaworld  # noqa: F401  (registers the ids)

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        env = gym.make("Meta-World/MT1", env_name=f"{task}-v3", seed=0)
        return time_loop(env.step, env.reset, actions)


def envpool_rate(task, actions):
    import envpool

    env = envpool.make_gymnasium(ENVPOOL_IDS[task], num_envs=1, batch_size=1, num_threads=1, seed=0)
    batch = actions[:, None, :]
    # envpool auto-resets by itself at the horizon
    return time_loop(env.step, env.reset, batch, horizon=10**9)


def rust_rates(binary, steps, runs, fingers=None):
    """The speed binary's rates per task, on the finger model ``fingers`` (None: the default model)."""
    model = [] if fingers is None else ["--fingers", fingers]
    out = subprocess.run(
        ["taskset", "-c", str(os.sched_getaffinity(0).__iter__().__next__()), binary, "--json", *model, str(steps), str(runs)],
        check=True, capture_output=True, text=True,
    ).stdout
    return json.loads(out)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--rust", default="target/release/examples/speed", help="RapierWorld speed binary")
    p.add_argument("--steps", type=int, default=2000)
    p.add_argument("--runs", type=int, default=5)
    p.add_argument("--core", type=int, default=1, help="CPU core to pin to")
    args = p.parse_args()
    os.sched_setaffinity(0, {args.core})
    for v in ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS"):
        os.environ[v] = "1"
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1, 1, size=(args.steps, 4)).astype(np.float32)
    rust = rust_rates(args.rust, args.steps, args.runs)
    # the kinematic finger model, the default until 2026-12-24 (every earlier table's): what the compliant one costs
    kinematic = rust_rates(args.rust, args.steps, args.runs, "kinematic")
    rows = []
    for task in TASKS:
        mw = statistics.median(metaworld_rate(task, actions) for _ in range(args.runs))
        try:
            ep = statistics.median(envpool_rate(task, actions) for _ in range(args.runs))
        except Exception as e:  # envpool missing or broken: say so, do not invent a number
            print(f"envpool {task}: {e}", file=sys.stderr)
            ep = float("nan")
        rw = rust[task]["steps_per_s"]
        rows.append((task, mw, ep, rw, rust[task]["reset_ms"], kinematic[task]["steps_per_s"]))
    print(f"core {args.core}, {args.steps} steps x {args.runs} runs, medians (steps/s incl. resets)\n")
    print("| task | Meta-World (MuJoCo) | envpool (C++) | RapierWorld (Rust) | vs Meta-World | vs envpool | RapierWorld reset "
          "| RapierWorld, kinematic model | default / kinematic |")
    print("|---|---|---|---|---|---|---|---|---|")
    for task, mw, ep, rw, reset_ms, kin in rows:
        print(f"| {task} | {mw:,.0f} | {ep:,.0f} | {rw:,.0f} | {rw / mw:.1f}x | {rw / ep:.1f}x | {reset_ms * 1000:.1f} µs "
              f"| {kin:,.0f} | {rw / kin:.2f} |")


if __name__ == "__main__":
    main()
