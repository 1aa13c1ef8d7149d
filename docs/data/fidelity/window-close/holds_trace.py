"""One window-close policy saved by holds_probe.py, traced on both simulators (docs/studies/fidelity.md, "What remains"):
for task vector K, every EVERY steps, the hand relative to the handle (cm), the handle's x (how far the window has
closed) and whether the episode has succeeded, on RapierWorld and on MuJoCo Meta-World, the same deterministic policy.
With --contacts T,... MuJoCo's contacts at those steps too: the geoms, penetration and normal force of each.

    python docs/data/fidelity/window-close/holds_trace.py POLICY [K ...] [--fingers MODEL] [--contacts T,...]
"""

import argparse
import warnings

import mujoco
import numpy as np

from rapierworld.agents import SAC
from rapierworld.compare.baseline import make_envs

warnings.filterwarnings("ignore")
p = argparse.ArgumentParser()
p.add_argument("policy")
p.add_argument("vectors", nargs="*", type=int, default=[0])
p.add_argument("--fingers", default="kinematic")
p.add_argument("--every", type=int, default=25)
p.add_argument("--contacts", default="", help="steps at which to list MuJoCo's contacts")
args = p.parse_args()
contact_steps = {int(t) for t in args.contacts.split(",") if t}


def contacts(env) -> list[str]:
    """MuJoCo's contacts now: geom (body) | geom (body), penetration (mm), normal force (N)."""
    m, d = env.unwrapped.model, env.unwrapped.data
    out, force = [], np.zeros(6)
    for i in range(d.ncon):
        c = d.contact[i]
        mujoco.mj_contactForce(m, d, i, force)
        names = [f"{m.geom(g).name or f'geom {g}'} ({m.body(m.geom_bodyid[g]).name or m.geom_bodyid[g]})"
                 for g in (c.geom1, c.geom2)]
        out.append(f"{names[0]} | {names[1]}: {1000 * c.dist:+.1f} mm, {force[0]:.0f} N")
    return out


model = SAC.load(args.policy)
for k in args.vectors:
    for sim in ("rapier", "mujoco"):
        _, env, reset = make_envs(sim, "mt1", "window-close", 0, max(k + 1, 1),
                                  fingers=args.fingers if sim == "rapier" else None)
        obs = reset(k)
        line, first = [], None
        for t in range(500):
            a, _ = model.predict(obs, deterministic=True)
            obs, _, term, trunc, info = env.step(a)
            if first is None and info.get("success"):
                first = t + 1
            if (t + 1) % args.every == 0:
                d = 100 * (obs[:3] - obs[4:7])
                act = ",".join(f"{v:+.1f}" for v in a[:3])
                line.append(f"{t + 1}: ({d[0]:+.0f},{d[1]:+.0f},{d[2]:+.0f}) x={obs[4]:.3f} a=({act})")
            if sim == "mujoco" and t + 1 in contact_steps:
                line.append(f"{t + 1}: hand {np.round(obs[:3], 4).tolist()}, mocap "
                            f"{np.round(env.unwrapped.data.mocap_pos[0], 3).tolist()}; contacts: " + "; ".join(contacts(env)))
            if term or trunc:
                break
        print(f"task vector {k}, {sim}: first success {first}")
        print("  " + "\n  ".join(line))
