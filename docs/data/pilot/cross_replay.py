"""One trained policy on both simulators at the same start states (issue 19, docs/studies/fidelity.md, "What remains"):
each policy acts deterministically on task vectors 0..K-1 of RapierWorld/MT1 and of Meta-World/MT1 (the same 50
vectors per seed on both), and the table says where it succeeds on each and how far the object got.

    python docs/data/pilot/cross_replay.py TASK SEED POLICY [POLICY ...] [--episodes K]
    python docs/data/pilot/cross_replay.py TASK SEED POLICY --trace K     # hand and object, steps 0-60 of vector K

A policy that succeeds on one simulator and not the other from the same start state, acting on the same
observations' layout, meets different dynamics there; one that fails on both fails by itself.
"""

import argparse

import numpy as np


def episode(env, reset, policy, k: int) -> tuple[bool, np.ndarray, np.ndarray]:
    """(success at any step, the object point at the start, at the end) of evaluation episode k."""
    obs = reset(k)
    start, success = np.array(obs[4:7]), False
    for _ in range(500):
        obs, _, terminated, truncated, info = env.step(np.asarray(policy.act(obs, deterministic=True), np.float32))
        success = success or bool(info.get("success"))
        if terminated or truncated:
            break
    return success, start, np.array(obs[4:7])


def trace(envs: dict, policy, k: int, steps: int = 60) -> None:
    """The hand and the object point every 2 steps of vector k's episode, on each simulator."""
    for sim, (env, reset) in envs.items():
        obs = reset(k)
        print(f"{sim}, vector {k}: step, hand (x, y, z), object (x, y, z)")
        for t in range(steps + 1):
            if t % 2 == 0:
                print(f"  {t:3d} ({obs[0]:+.3f}, {obs[1]:.3f}, {obs[2]:.3f}) ({obs[4]:+.3f}, {obs[5]:.3f}, {obs[6]:.3f})")
            obs = env.step(np.asarray(policy.act(obs, deterministic=True), np.float32))[0]


def main() -> None:
    from rapierworld.agents import load_policy
    from rapierworld.compare.baseline import make_envs

    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("task")
    ap.add_argument("seed", type=int, help="the MT1 seed whose task vectors both simulators use")
    ap.add_argument("policies", nargs="+")
    ap.add_argument("--episodes", type=int, default=50)
    ap.add_argument("--trace", type=int, metavar="K", help="print the first 60 steps of vector K instead")
    a = ap.parse_args()
    # RapierWorld on the kinematic finger model, the committed numbers' (the default until 2026-12-24)
    envs = {sim: make_envs(sim, "mt1", a.task, a.seed, a.episodes, "kinematic" if sim == "rapier" else None)[1:]
            for sim in ("rapier", "mujoco")}
    if a.trace is not None:
        return trace(envs, load_policy(a.policies[0]), a.trace)
    print("| policy | vector | object at start | RapierWorld: success, object moved (m) | MuJoCo: success, object "
          "moved (m) |")
    print("|---|---|---|---|---|")
    totals = {}
    for path in a.policies:
        policy = load_policy(path)
        for k in range(a.episodes):
            cells = []
            for sim, (env, reset) in envs.items():
                ok, start, end = episode(env, reset, policy, k)
                totals.setdefault((path, sim), []).append(ok)
                cells.append(f"{'yes' if ok else 'no'}, {np.linalg.norm(end - start):.3f}")
            print(f"| {path} | {k} | ({start[0]:+.3f}, {start[1]:.3f}, {start[2]:.3f}) | {cells[0]} | {cells[1]} |")
    print()
    for (path, sim), oks in totals.items():
        print(f"{path} on {sim}: {sum(oks)}/{len(oks)} successes")


if __name__ == "__main__":
    main()
