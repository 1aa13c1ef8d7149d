"""The modules chained on the whole task (issue 23): does a learned pull-lever policy finish what a learned reach
policy hands over?

    python docs/data/pilot/reach/handoff.py TASK OUT.json --reach R1 R2 ... --pull P1 P2 ... [--episodes 20]

R*, P*: run folders of `rapierworld train --module reach` / `--module pull-lever` (their policy.safetensors). For every
pair (R, P) and evaluation start k (seeds 1 000 000 + k, the training evaluations' starts), the whole task (default
fingers) runs deterministically: R acts until the hand is in the reach success ball (info["reach_success"]: ‖hand − r‖ ≤ 0.05, r =
`rapierworld.reach_point`), with a4 held at the task's gripper state as the reach module held it (closed, +1, for the
windows and drawer-close; open, -1, for drawer-open), then P acts for the rest of the 500 steps. Recorded: whether and
when the hand-off happened, the hand's speed then, task success at any step. Controls: each P from the task's own
start (no reach), Meta-World's scripted reach controller handing over to each P, and each R handing over to
Meta-World's scripted controller (P = "scripted", which isolates R's hand-off). Prints a markdown table and writes
every episode to OUT.json.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

import rapierworld
from rapierworld import agents

EVAL_SEED = 1_000_000
# the task's gripper state, the one the reach module holds (Rust's Task::gripper_effort, not exposed to Python)
GRIP = {"drawer-open": -1.0, "drawer-close": 1.0, "window-open": 1.0, "window-close": 1.0}


def episode(task: str, reach, pull, seed: int, module_version: str) -> dict:
    """One whole-task episode: `reach` ("scripted", a policy, or None for no reach) until the hand-off, then `pull`;
    the hand-off point is `module_version`'s reach point."""
    env = rapierworld.RapierWorldEnv(task, module_version=module_version)
    dt = 1.0 / env.metadata["render_fps"]  # one env step (s)
    obs, _ = env.reset(seed=seed)
    handoff, speed, success_at = (0, 0.0, None) if reach is None else (None, None, None)
    for t in range(1, rapierworld.MAX_EPISODE_STEPS + 1):
        reaching = handoff is None
        if reaching:
            a = (rapierworld.scripted_action(task, obs, "reach", module_version) if reach == "scripted"
                 else reach.act(obs)).astype(np.float32)
            a[3] = GRIP[task]
        else:
            a = (rapierworld.scripted_action(task, obs, "pull-lever", module_version) if pull == "scripted"
                 else pull.act(obs))
        obs, _, terminated, truncated, info = env.step(a)
        if reaching and info["reach_success"]:  # the reach module's own test, ‖hand − r‖ ≤ 0.05
            handoff = t
            speed = float(np.linalg.norm(obs[0:3] - obs[18:21]) / dt)
        if info["success"] and success_at is None:
            success_at = t
        if terminated or truncated:
            break
    return {"seed": seed, "handoff": handoff, "handoff_speed": speed, "success": success_at is not None,
            "success_at": success_at}


def summarize(label: str, eps: list[dict], reach) -> str:
    ok = sum(e["success"] for e in eps)
    if reach is None:  # pull-lever from the task's start: no hand-off
        return f"| {label} | — | — | {ok}/{len(eps)} | — |"
    handed = [e for e in eps if e["handoff"] is not None]
    speeds = sorted(e["handoff_speed"] for e in handed)
    speed = f"{100 * speeds[len(speeds) // 2]:.0f}" if speeds else "—"
    ok_handed = sum(e["success"] for e in handed)
    return f"| {label} | {len(handed)}/{len(eps)} | {speed} | {ok}/{len(eps)} | {ok_handed}/{len(handed)} |"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("task")
    ap.add_argument("out", type=Path)
    ap.add_argument("--reach", nargs="+", required=True)
    ap.add_argument("--pull", nargs="+", required=True)
    ap.add_argument("--episodes", type=int, default=20)
    ap.add_argument("--module-version", default=rapierworld.DEFAULT_MODULE_VERSION,
                    help="the module version the policies trained on (its reach point is the hand-off)")
    a = ap.parse_args()
    seeds = [EVAL_SEED + k for k in range(a.episodes)]
    reach = {Path(r).name: agents.load_policy(Path(r) / "policy.safetensors") for r in a.reach}
    pull = {Path(p).name: agents.load_policy(Path(p) / "policy.safetensors") for p in a.pull}
    pull["scripted"] = "scripted"  # Meta-World's scripted controller from the hand-off: the reach's hand-off alone
    rows, raw = [], {}
    for pname, p in pull.items():
        for rname, r in [("none (task start)", None), ("scripted", "scripted"), *reach.items()]:
            eps = [episode(a.task, r, p, s, a.module_version) for s in seeds]
            raw[f"{rname} -> {pname}"] = eps
            rows.append(summarize(f"{rname} → {pname}", eps, r))
    print(f"{a.task}, module version {a.module_version}, {a.episodes} evaluation starts per pair\n")
    print("| reach → pull-lever | handed over | median hand speed at hand-off (cm/s) | task success | success after a hand-off |")
    print("|---|---|---|---|---|")
    print("\n".join(rows))
    a.out.write_text(json.dumps(raw, indent=1))


if __name__ == "__main__":
    main()
