"""Training throughput, side by side in one run: stable-baselines3 SAC (PyTorch), sbx SAC (JAX), Rust SAC in fp32
and Rust SAC in bf16 on the same env, env steps per second with one gradient step per env step.

    make bench-train            # or: python benches/train_throughput.py [--net-arch 256,256,256 --agents sb3,rust]
    python benches/train_throughput.py --env mt1 --net-arch 64,64 --agents sb3,rust   # on MuJoCo Meta-World (MT1)

--env rapierworld (the default): the RapierWorld task, Rust SAC through `rapierworld.agents.train`. --env mt1:
Meta-World's own MuJoCo task through Gymnasium (`Meta-World/MT1`, the metaworld package), Rust SAC through
`rapierworld.agents.SAC` (the Rust side steps the Python env, holding the GIL only for its steps).

All: batch 256, networks of --net-arch (default: 64,64, 256,256 and 256,256,256, each a table), Adam, automatic
entropy, RapierWorld drawer-open (the same Rust dynamics), one gradient step per env step, 2 threads
(torch.set_num_threads(2); JAX's CPU client uses the machine's cores; Rust: rayon's pool of 2 plus the critic
threads). sbx runs with its own defaults but the same net_arch and batch. The rate is measured after W random steps
(learning_starts) and S learning ones (sbx compiles its update at the first): stable-baselines3 and sbx between env
steps W + S and W + S + N with a callback; Rust as N / (T(W + S + N) - T(W + S)) from two runs with the same seed (the
start-up and the evaluation at step 0 cancel).
Median of --runs repetitions, the agents interleaved within each.

The roofline: before each repetition the core's fp32 peak is measured (`rapierworld._native.fp32_peak`: the widest
FMA the CPU has on 12 independent registers, the best of five slices), and every agent's rate is also given in GFLOP/s
(its env steps/s times the FLOPs of one SAC gradient step at that shape, `_native.sac_step_flops`: the matrix products
of the step, which every agent computes) and as a fraction of the peak of the cores it runs on (--threads of them).
--threads 1 runs every agent on one thread: torch.set_num_threads(1), XLA's CPU client on one thread, and rayon's
pool of one (RAYON_NUM_THREADS, so Rust's critics run one after the other).
"""
import argparse
import os
import statistics
import tempfile
import time
import warnings

import gymnasium as gym
import torch
from stable_baselines3 import SAC
from stable_baselines3.common.callbacks import BaseCallback

import rapierworld
from rapierworld import _native, agents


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


def sb3_rate(env, task, warmup, settle, n, net_arch, seed, sbx=False):
    env = make_env(env, task)
    if sbx:  # its own defaults otherwise; its update is one jit-compiled function (compiled at the first update)
        from sbx import SAC as SbxSAC

        algo, kwargs = SbxSAC, {}
    else:
        algo, kwargs = SAC, dict(device="cpu")
    model = algo("MlpPolicy", env, batch_size=256, learning_starts=warmup, seed=seed, verbose=0,
                 policy_kwargs=dict(net_arch=list(net_arch)), **kwargs)
    start = warmup + settle
    clock = Clock(start, start + n)
    model.learn(total_timesteps=start + n, callback=clock)
    return n / (clock.t[start + n] - clock.t[start])


def rust_time(env, task, steps, warmup, net_arch, seed, precision):
    with tempfile.TemporaryDirectory() as out:
        if env == "mt1":
            model = agents.SAC("MlpPolicy", make_env(env, task), eval_env=make_env(env, task), net_arch=list(net_arch),
                               learning_starts=warmup, seed=seed, precision=precision, eval_freq=10**9,
                               n_eval_episodes=1, checkpoint_every=10**9, out=out)
            t = time.perf_counter()
            model.learn(steps)
            return time.perf_counter() - t
        t = time.perf_counter()
        sac = dict(net_arch=list(net_arch), learning_starts=warmup, precision=precision)
        agents.train("sac", task, steps, seed, out, sac=sac, eval_every=10**9, eval_episodes=1,
                     checkpoint_every=10**9, progress=False)
        return time.perf_counter() - t


def rust_rate(env, task, warmup, settle, n, net_arch, seed, precision="fp32"):
    def t(steps):
        return rust_time(env, task, steps, warmup, net_arch, seed, precision)

    return n / (t(warmup + settle + n) - t(warmup + settle))


AGENTS = {  # name: (label, rate(env, task, warmup, settle, n, net_arch, seed))
    "sb3": ("stable-baselines3 SAC (PyTorch)", sb3_rate),
    "sbx": ("sbx SAC (JAX)", lambda *a: sb3_rate(*a, sbx=True)),
    "rust": ("RapierWorld SAC (Rust, fp32)", rust_rate),
    "rust-bf16": ("RapierWorld SAC (Rust, bf16)", lambda *a: rust_rate(*a, precision="bf16")),
}


def table(rates, arch, flops, peak, threads):
    """One net_arch's markdown table: medians, the runs, GFLOP/s and the fraction of the cores' measured peak, and the
    ratios to stable-baselines3 and to Rust fp32."""
    med = {a: statistics.median(r) for a, r in rates.items()}
    rows = ["| agent | env steps/s (median) | runs | GFLOP/s | fraction of peak | vs stable-baselines3 | vs Rust fp32 |",
            "|---|---|---|---|---|---|---|"]
    for a, r in rates.items():
        vs_sb3 = f"{med[a] / med['sb3']:.2f}x" if "sb3" in med else "-"
        vs_rust = f"{med[a] / med['rust']:.2f}x" if "rust" in med else "-"
        gflops = med[a] * flops / 1e9
        rows.append(f"| {AGENTS[a][0]} | {med[a]:.1f} | {', '.join(f'{x:.1f}' for x in r)} | {gflops:.1f} | "
                    f"{gflops / (peak * threads):.0%} | {vs_sb3} | {vs_rust} |")
    return f"net_arch {arch} ({flops / 1e6:.1f} MFLOP a gradient step)\n\n" + "\n".join(rows)


def shape_ratios(medians):
    """Rust fp32's smaller networks against its largest: the ratio of env steps/s and of FLOP rates."""
    if len(medians) < 2:
        return ""
    big = max(medians, key=lambda a: medians[a][1])
    lines = []
    for arch, (rate, flops) in medians.items():
        if arch != big:
            big_rate, big_flops = medians[big]
            lines.append(f"Rust fp32, net_arch {arch} against {big}: env steps/s {rate / big_rate:.1f}x, FLOP rate "
                         f"{rate * flops / (big_rate * big_flops):.0%} of it")
    return "\n".join(lines)


def peak_line(peaks):
    gflops = [g for g, _ in peaks]
    return (f"fp32 peak of one core ({peaks[0][1]}): {statistics.median(gflops):.1f} GFLOP/s, median of {len(gflops)} "
            f"measurements interleaved with the runs ({min(gflops):.1f}-{max(gflops):.1f})")


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--env", choices=("rapierworld", "mt1"), default="rapierworld",
                   help="RapierWorld's task, or Meta-World's MuJoCo task (Meta-World/MT1)")
    p.add_argument("--task", default="drawer-open")
    p.add_argument("--net-arch", action="append",
                   help="hidden-layer widths, e.g. 256,256 (repeatable; default: 64,64, 256,256 and 256,256,256)")
    p.add_argument("--agents", default=",".join(AGENTS),
                   help=f"comma-separated, of {', '.join(AGENTS)} (sbx needs `pip install sbx-rl`; rust-bf16 AMX or "
                        "AVX-512-BF16)")
    p.add_argument("--warmup", type=int, default=500)
    p.add_argument("--settle", type=int, default=200,
                   help="env steps with updates before the clock starts (sbx's compile, the first steps' allocations)")
    p.add_argument("--steps", type=int, default=1500, help="measured env steps (each with one gradient step)")
    p.add_argument("--runs", type=int, default=3)
    p.add_argument("--threads", type=int, default=2)
    args = p.parse_args()
    chosen = args.agents.split(",")
    unknown = sorted(set(chosen) - set(AGENTS))
    if unknown:
        p.error(f"unknown agents {unknown}: choose from {', '.join(AGENTS)}")
    # before any Rust training or JAX import: both read their thread counts once
    os.environ["RAYON_NUM_THREADS"] = str(args.threads)
    if args.threads == 1:
        os.environ["XLA_FLAGS"] = "--xla_cpu_multi_thread_eigen=false intra_op_parallelism_threads=1"
    torch.set_num_threads(args.threads)
    archs = [[int(w) for w in a.split(",")] for a in (args.net_arch or ["64,64", "256,256", "256,256,256"])]
    print(f"env {args.env}, task {args.task}, batch 256, 1 gradient step per env step, {args.steps} measured steps "
          f"after {args.warmup} random and {args.settle} learning ones, torch {torch.__version__} on {args.threads} "
          f"threads{versions(chosen)}, median of {args.runs}; repetitions interleave the agents\n", flush=True)
    peaks, rust = [], {}
    for arch in archs:
        rates = {a: [] for a in chosen}
        for r in range(args.runs):
            peaks.append(_native.fp32_peak(0.5))
            for a in chosen:
                rates[a].append(AGENTS[a][1](args.env, args.task, args.warmup, args.settle, args.steps, arch, r))
        flops = _native.sac_step_flops(arch, 256)
        peak = statistics.median(g for g, _ in peaks)
        print(table(rates, arch, flops, peak, args.threads) + "\n", flush=True)
        if "rust" in rates:
            rust[str(arch)] = (statistics.median(rates["rust"]), flops)
    print(peak_line(peaks))
    print(shape_ratios(rust))


def versions(chosen):
    if "sbx" not in chosen:
        return ""
    import jax
    import sbx

    return f", sbx {sbx.__version__} on jax {jax.__version__} ({jax.device_count()} {jax.default_backend()} device)"


if __name__ == "__main__":
    main()
