"""What keeps MuJoCo's hand from jamming at the window frame's base where RapierWorld's jams (docs/design/rewards.md,
"The window-close jam"): jam_probe.py's basin (BASIN random constant actions toward the window and down, then +z)
counted again with one factor changed at a time.

    python docs/data/pilot/reach/jam_factors.py mujoco
        MuJoCo Meta-World with, in every combination: the arm's joint damping as loaded (10 N·m·s/rad, what tilts the
        hand: docs/data/fidelity/hand_roll.py) or 0; its soft friction (elliptic cones, impratio 1, no noslip
        iterations: contacts creep while inside the friction cone) or a hard one (impratio 10, 20 noslip
        iterations); its soft contacts (Meta-World's solref and solimp) or stiff ones (solref time constant 0.005, the
        least its 2.5 ms timestep allows, solimp 0.99).
    PYTHONPATH=PILOT RW_PILOT_FINGER_FRICTION=F python docs/data/pilot/reach/jam_factors.py rapier
        RapierWorld's finger models, with the fingers' friction F (2, the committed model's; MuJoCo's claws have 1,
        its pads 2; a contact takes the larger of its two colliders' coefficients, and the static geometry's is 1, so
        F < 1 acts as 1 on it) in a pilot build PILOT with docs/data/fidelity/window-close/finger-friction.patch applied
        (`pip install --no-deps --target PILOT ./bindings`); without the patch the variable is ignored.

Output in jam_factors.out.md.
"""

import itertools
import os
import sys

from jam_probe import BASIN, BASIN_TITLE, TASK, jammed  # this folder: run as python docs/data/pilot/reach/<script>.py

from rapierworld.compare.baseline import make_envs


def mujoco() -> None:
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


def rapier() -> None:
    friction = os.environ.get("RW_PILOT_FINGER_FRICTION", "2 (the committed model)")
    print(f"RapierWorld, finger friction {friction}, {BASIN_TITLE}\n")
    print("| fingers | jammed |")
    print("|---|---|")
    for fingers in ("kinematic", "compliant"):
        _, env, reset = make_envs("rapier", "mt1", TASK, 0, 10, fingers=fingers)
        print(f"| {fingers} | {jammed(env, reset)} of {BASIN} |", flush=True)


{"mujoco": mujoco, "rapier": rapier}[sys.argv[1]]()
