"""What keeps MuJoCo's hand from jamming at the window frame's base where RapierWorld's jams (docs/design/rewards.md,
"The window-close jam"): jam_probe.py's basin (BASIN random constant actions toward the window and down, then +z)
counted again with one factor changed at a time.

    python docs/data/pilot/reach/jam_factors.py mujoco
        MuJoCo Meta-World with, in every combination: the arm's joint damping as loaded (10 N·m·s/rad, what tilts the
        hand: docs/data/fidelity/hand_roll.py) or 0; its soft friction (elliptic cones, impratio 1, no noslip
        iterations: contacts creep while inside the friction cone) or a hard one (impratio 10, 20 noslip
        iterations); its soft contacts (Meta-World's solref and solimp) or stiff ones (solref time constant 0.005, the
        least its 2.5 ms timestep allows, solimp 0.99).
    python docs/data/pilot/reach/jam_factors.py climb
        MuJoCo with the arm's joint damping 0 (so its hand does not roll), task vector 0, jam_probe.py's jammed-policy
        action: every other step, the TCP, the mocap target, the total contact force on the fingers and, per finger
        contact, its friction force over its normal force (each geom's friction: claws 1, pads 2).
    PYTHONPATH=PILOT RW_PILOT_FINGER_FRICTION=F python docs/data/pilot/reach/jam_factors.py rapier
        RapierWorld's finger models, with the fingers' friction F (2, the committed model's; MuJoCo's claws have 1,
        its pads 2; a contact takes the larger of its two colliders' coefficients, and the static geometry's is 1, so
        F < 1 acts as 1 on it) in a pilot build PILOT with docs/data/fidelity/window-close/finger-friction.patch applied
        (`pip install --no-deps --target PILOT ./bindings`); without the patch the variable is ignored.
    python docs/data/pilot/reach/jam_factors.py rapier kinematic-claws compliant-claws
        The same count on the committed model with the fingers split into claw (friction 1) and pad (2), or any other
        finger models named (docs/design/physics.md, "Claws and pads").

Output in jam_factors.out.md.
"""

import itertools
import os
import sys

import mujoco
import numpy as np
from jam_probe import A_JAM, BASIN, BASIN_TITLE, TASK, jammed  # this folder: run as python docs/data/pilot/reach/<script>.py

from rapierworld.compare.baseline import make_envs


def basin_mujoco() -> None:
    print(f"MuJoCo, {BASIN_TITLE}\n")
    print("| arm joint damping | friction | contacts | jammed |")
    print("|---|---|---|---|")
    _, env, reset = make_envs("mujoco", "mt1", TASK, 0, 10)
    m = env.unwrapped.model
    arm = [m.joint(f"right_j{i}").dofadr[0] for i in range(7)]
    damping, solref, solimp = m.dof_damping[arm].copy(), m.geom_solref.copy(), m.geom_solimp.copy()
    for damped, hard, stiff in itertools.product((True, False), (False, True), (False, True)):
        m.dof_damping[arm] = damping if damped else 0.0
        m.opt.noslip_iterations, m.opt.impratio = (20, 10.0) if hard else (0, 1.0)
        m.geom_solref[:], m.geom_solimp[:] = solref, solimp
        if stiff:
            m.geom_solref[:, 0] = 0.005
            m.geom_solimp[:, :2] = 0.99
        cells = (f"{damping[0]:.0f}" if damped else "0", "hard" if hard else "soft (as loaded)",
                 "stiff" if stiff else "soft (as loaded)")
        print(f"| {' | '.join(cells)} | {jammed(env, reset)} of {BASIN} |", flush=True)


def climb() -> None:
    _, env, reset = make_envs("mujoco", "mt1", TASK, 0, 1)
    m, d = env.unwrapped.model, env.unwrapped.data
    m.dof_damping[[m.joint(f"right_j{i}").dofadr[0] for i in range(7)]] = 0.0
    fingers = {m.geom(n).id: n for n in ("leftclaw_it", "leftpad_geom", "rightclaw_it", "rightpad_geom")}
    action = ", ".join(f"{a:+.2f}" for a in A_JAM)
    print(f"MuJoCo, the arm's joint damping 0, task vector 0, the jammed policy's action ({action})\n")
    print("| step | TCP (x, y, z) | mocap target | contact force on the fingers (N) | friction / normal per contact |")
    print("|---|---|---|---|---|")
    reset(0)
    env.step(np.array([0, 0, 0, A_JAM[3]], dtype=np.float32))
    f6 = np.zeros(6)
    for t in range(1, 67):
        obs, *_ = env.step(A_JAM)
        if t < 34 or t % 2:
            continue
        total, ratios = np.zeros(3), []
        for i in range(d.ncon):
            c = d.contact[i]
            if (c.geom1 in fingers) == (c.geom2 in fingers):
                continue
            mujoco.mj_contactForce(m, d, i, f6)
            f = c.frame.reshape(3, 3).T @ f6[:3]  # the force geom1 exerts on geom2, world axes
            total += f if c.geom2 in fingers else -f
            name = fingers[c.geom1 if c.geom1 in fingers else c.geom2]
            ratios.append(f"{name} {np.hypot(f6[1], f6[2]) / max(f6[0], 1e-9):.2f}")
        tcp, mocap = ", ".join(f"{v:.4f}" for v in obs[:3]), ", ".join(f"{v:.3f}" for v in d.mocap_pos[0])
        force = ", ".join(f"{v:+.0f}" for v in total)
        print(f"| {t} | ({tcp}) | ({mocap}) | ({force}) | {'; '.join(sorted(ratios)) or '-'} |", flush=True)


def basin_rapier() -> None:
    friction = os.environ.get("RW_PILOT_FINGER_FRICTION", "as committed")
    print(f"RapierWorld, finger friction {friction}, {BASIN_TITLE}\n")
    print("| fingers | jammed |")
    print("|---|---|")
    for fingers in sys.argv[2:] or ("kinematic", "compliant"):
        _, env, reset = make_envs("rapier", "mt1", TASK, 0, 10, fingers=fingers)
        print(f"| {fingers} | {jammed(env, reset)} of {BASIN} |", flush=True)


{"mujoco": basin_mujoco, "climb": climb, "rapier": basin_rapier}[sys.argv[1]]()
