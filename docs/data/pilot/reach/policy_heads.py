"""What a learned reach policy's Gaussian head outputs along its own deterministic episodes (issue 23).

    python docs/data/pilot/reach/policy_heads.py POLICY.safetensors TASK [FIRST_SEED COUNT]

Reads the actor's flat parameter vector from a RapierWorld policy file (2 hidden ReLU layers; the layout of
agents/src/nn/layout.rs: each layer's weight [out, in] row-major then its bias; the mean head, then the log σ
head), replays COUNT deterministic episodes of TASK's reach module from reset seeds FIRST_SEED, FIRST_SEED + 1, ...
(the evaluation starts are 1 000 000 onward), and prints per episode where the hand ends relative to the reach point,
the pre-tanh mean μ and log σ of the last step, and for each action component the probability that the stochastic
policy samples the opposite sign of its mean there, Φ(−|μ|/σ): how often training still explores the other way.
"""

import json
import math
import struct
import sys

import gymnasium as gym
import numpy as np

import rapierworld  # registers the envs; the reach point


def read_policy(path: str) -> tuple[dict, np.ndarray]:
    """The policy file's RapierWorld metadata and its actor's flat parameter vector (float64)."""
    raw = open(path, "rb").read()
    n = struct.unpack("<Q", raw[:8])[0]
    header = json.loads(raw[8:8 + n])
    start, end = header["actor"]["data_offsets"]
    params = np.frombuffer(raw[8 + n + start:8 + n + end], dtype=np.float32).astype(np.float64)
    return json.loads(header["__metadata__"]["rapierworld"]), params


def main() -> None:
    path, task = sys.argv[1], sys.argv[2]
    first, count = (int(sys.argv[3]), int(sys.argv[4])) if len(sys.argv) > 4 else (1_000_000, 20)
    meta, p = read_policy(path)
    sizes = [39, *meta["config"]["net_arch"]]
    at = 0

    def take(rows, cols=None):
        nonlocal at
        k = rows * (cols or 1)
        v = p[at:at + k].reshape((rows, cols) if cols else (rows,))
        at += k
        return v

    trunk = [(take(o, i), take(o)) for i, o in zip(sizes[:-1], sizes[1:])]
    wm, bm, ws, bs = take(4, sizes[-1]), take(4), take(4, sizes[-1]), take(4)
    assert at == len(p), "the file's actor is not a 2-head MLP of the configured net_arch"

    def head(x):
        for w, b in trunk:
            x = np.maximum(w @ x + b, 0.0)
        return wm @ x + bm, np.clip(ws @ x + bs, -20.0, 2.0)

    env = gym.make(f"RapierWorld/{task}-v0", module="reach", fingers="kinematic")  # the pilot's model
    print(f"{path}: {task} reach, step {meta['run_step']}, {count} deterministic episodes from seed {first}")
    print("seed     success  final hand - r (cm)          last mu (pre-tanh)            last log sigma               "
          "P(other sign) x, y, z")
    for seed in range(first, first + count):
        obs, _ = env.reset(seed=seed)
        success = False
        for _ in range(500):
            mu, ls = head(obs.astype(np.float64))
            obs, _, term, trunc, info = env.step(np.tanh(mu).astype(np.float32))
            success |= bool(info["reach_success"])
            if term or trunc:
                break
        off = 100 * (obs[:3].astype(np.float64) - rapierworld.reach_point(task, obs[4:7]))
        other = [0.5 * math.erfc(abs(m) / math.exp(s) / math.sqrt(2)) for m, s in zip(mu[:3], ls[:3])]
        print(f"{seed}  {str(success):7}  ({off[0]:+6.2f}, {off[1]:+6.2f}, {off[2]:+6.2f})   "
              f"{np.round(mu, 2).tolist()!s:28}  {np.round(ls, 2).tolist()!s:28} "
              + ", ".join(f"{q:.4f}" for q in other))


if __name__ == "__main__":
    main()
