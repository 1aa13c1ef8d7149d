"""Training throughput, side by side in one run: Rust SAC (fused kernels) against stable-baselines3 SAC (PyTorch)
on the same env, env steps per second with one gradient step per env step.

    make bench-train            # or: python benches/train_throughput.py [--net-arch 256,256,256 --steps 1500]
    python benches/train_throughput.py --env mt1 --net-arch 64,64   # both on MuJoCo Meta-World (MT1) via Gymnasium

--env rapierworld (the default): the RapierWorld task, Rust SAC through `rapierworld.agents.train`. --env mt1:
Meta-World's own MuJoCo task through Gymnasium (`Meta-World/MT1`, the metaworld package), Rust SAC through
`rapierworld.agents.SAC` (the Rust side steps the Python env, holding the GIL only for its steps).

Both: batch 256, networks of --net-arch (default 256,256,256, the paper's), Adam, automatic entropy, RapierWorld drawer-open
(the same Rust dynamics), 2 threads (torch.set_num_threads(2); Rust: rayon's pool of 2 plus the critic threads).
The rate is measured after the warm-up: stable-baselines3 between env steps W and W + N with a callback; Rust as
N / (T(W + N) - T(W)) from two runs with the same seed (the warm-up and the evaluation at step 0 cancel). Median of
--runs repetitions.
"""
import argparse
import statistics
import tempfile
import time
import warnings

import gymnasium as gym
import torch
from stable_baselines3 import SAC
from stable_baselines3.common.callbacks import BaseCallback

import rapierworld
from rapierworld import agents


class Clock(BaseCallback):
    def __init__(self, start, end):
        super().__init__()
        self.start, self.end, self.t = start, end, {}

    def _on_step(self):
        if self.num_timesteps in (self.start, self.end):
            self.t[self.num_timesteps] = time.perf_counter()
        return True


def make_env(env, task):
    if env == "mt1":
        import metaworld  # noqa: F401  (registers Meta-World/MT1)

        # Meta-World's observations leave its own declared bounds (docs/design/differences.md): not a fault of the run
        warnings.filterwarnings("ignore", message=r".*(not within the observation space|maximum and minimum)")
        return gym.make("Meta-World/MT1", env_name=f"{task}-v3")
    return gym.make(rapierworld.env_id(task))


def sb3_rate(env, task, warmup, n, net_arch, seed):
    env = make_env(env, task)
    model = SAC("MlpPolicy", env, batch_size=256, learning_starts=warmup, seed=seed, device="cpu", verbose=0,
                policy_kwargs=dict(net_arch=list(net_arch)))
    clock = Clock(warmup, warmup + n)
    model.learn(total_timesteps=warmup + n, callback=clock)
    return n / (clock.t[warmup + n] - clock.t[warmup])


def rust_time(env, task, steps, warmup, net_arch, seed):
    with tempfile.TemporaryDirectory() as out:
        if env == "mt1":
            model = agents.SAC(make_env(env, task), eval_env=make_env(env, task), net_arch=list(net_arch),
                               learning_starts=warmup, seed=seed, eval_freq=10**9, n_eval_episodes=1,
                               checkpoint_every=10**9, out=out)
            t = time.perf_counter()
            model.learn(steps)
            return time.perf_counter() - t
        t = time.perf_counter()
        agents.train("sac", task, steps, seed, out, sac=dict(net_arch=list(net_arch), learning_starts=warmup),
                     eval_every=10**9, eval_episodes=1, checkpoint_every=10**9, progress=False)
        return time.perf_counter() - t


def rust_rate(env, task, warmup, n, net_arch, seed):
    return n / (rust_time(env, task, warmup + n, warmup, net_arch, seed) - rust_time(env, task, warmup, warmup, net_arch, seed))


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--env", choices=("rapierworld", "mt1"), default="rapierworld",
                   help="RapierWorld's task, or Meta-World's MuJoCo task (Meta-World/MT1)")
    p.add_argument("--task", default="drawer-open")
    p.add_argument("--net-arch", default="256,256,256", help="hidden-layer widths, e.g. 256,256 or 400,300")
    p.add_argument("--warmup", type=int, default=500)
    p.add_argument("--steps", type=int, default=1500, help="measured env steps (each with one gradient step)")
    p.add_argument("--runs", type=int, default=3)
    p.add_argument("--threads", type=int, default=2)
    args = p.parse_args()
    torch.set_num_threads(args.threads)
    arch = [int(w) for w in args.net_arch.split(",")]
    rs, sb = [], []
    for r in range(args.runs):
        rs.append(rust_rate(args.env, args.task, args.warmup, args.steps, arch, r))
        sb.append(sb3_rate(args.env, args.task, args.warmup, args.steps, arch, r))
    rust, sb3 = statistics.median(rs), statistics.median(sb)
    print(f"env {args.env}, task {args.task}, net_arch {arch}, batch 256, 1 gradient step per env step, "
          f"{args.steps} measured steps after {args.warmup} warm-up, torch {torch.__version__} on {args.threads} threads, "
          f"median of {args.runs}\n")
    print("| agent | env steps/s (median) | runs | vs stable-baselines3 |")
    print("|---|---|---|---|")
    print(f"| stable-baselines3 SAC (PyTorch) | {sb3:.1f} | {', '.join(f'{x:.1f}' for x in sb)} | 1.00x |")
    print(f"| RapierWorld SAC (Rust) | {rust:.1f} | {', '.join(f'{x:.1f}' for x in rs)} | {rust / sb3:.2f}x |")


if __name__ == "__main__":
    main()
