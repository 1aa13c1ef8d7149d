"""What turns MuJoCo Meta-World's hand (docs/design/differences.md, item 2): could a rotational spring between the hand
and its mocap target stand in for the arm? Two measurements on reach-v3 (nothing in the way):

1. The hand's orientation stiffness: the mocap target held still at (0, 0.65, 0.1), a torque about x applied to the
   hand body (``xfrc_applied``) for 60 env steps; the table gives the tilt of its down axis toward y over time.
2. Moving +y at a constant action, in free air (z 0.25) and dragged along the mocap box's floor (a_z = -1): over
   the last 13 of 25 steps, the mean speed, the tilt toward y (and at rest before the move), and the contact force
   and torque (about the hand body's origin) that the table exerts on the hand and fingers.

3. What tilts it: the same full-speed move (a_y = 1) with the arm's joint damping (Meta-World's 10 N·m·s/rad on
   each of the 7 joints) or gravity set to 0 in the loaded model.

If the arm acted as a spring on the hand's orientation, the floor's torque about x would tilt the hand by
torque / stiffness, in the torque's direction.

    python docs/data/fidelity/hand_roll.py   # output in hand_roll.out.md
"""

import mujoco
import numpy as np
from hand import hold, mujoco_reach  # this folder: the scripts run as python docs/data/fidelity/<script>.py

env, u, HAND = mujoco_reach()
m, d = u.model, u.data


def in_hand(body: int) -> bool:
    """Whether ``body`` is the hand or below it in the kinematic tree (the fingers)."""
    while body > 0:
        if body == HAND:
            return True
        body = m.body_parentid[body]
    return False


def tip_y() -> float:
    """The tilt (degrees) of the hand's down axis (its body x axis) toward +y."""
    return float(np.degrees(np.arcsin(np.clip(d.xmat[HAND].reshape(3, 3)[1, 0], -1, 1))))


def contact_on_hand() -> tuple[np.ndarray, np.ndarray]:
    """The total force (N, world) and torque (N·m, about the hand body's origin) of every contact between the hand's
    subtree and anything else."""
    force, torque, f6 = np.zeros(3), np.zeros(3), np.zeros(6)
    for i in range(d.ncon):
        c = d.contact[i]
        first, second = in_hand(m.geom_bodyid[c.geom1]), in_hand(m.geom_bodyid[c.geom2])
        if first == second:
            continue
        mujoco.mj_contactForce(m, d, i, f6)
        f = c.frame.reshape(3, 3).T @ f6[:3]  # in world axes; the force geom1 exerts on geom2
        f = f if second else -f
        force += f
        torque += np.cross(c.pos - d.xpos[HAND], f)
    return force, torque


print("## 1. Orientation stiffness: torque about x on the hand, mocap target held at (0, 0.65, 0.1)\n")
print("| torque (N·m) | tilt toward y after 1 step (°) | 6 | 11 | 21 | 41 | 60 | N·m per degree at 60 |")
print("|---|---|---|---|---|---|---|---|")
for torque in (5.0, 10.0, 20.0, 40.0):
    env.reset()
    hold(env, (0, 0.65, 0.1), 60)
    rest = tip_y()
    d.xfrc_applied[HAND, 3] = torque
    tilt = []
    for _ in range(60):
        d.mocap_pos[0] = (0, 0.65, 0.1)
        env.step(np.zeros(4, np.float32))
        tilt.append(tip_y() - rest)
    d.xfrc_applied[HAND] = 0
    cells = " | ".join(f"{tilt[t]:+.2f}" for t in (0, 5, 10, 20, 40, 59))
    print(f"| {torque:.0f} | {cells} | {torque / tilt[59]:.0f} |")



def move_y(a_y: float, z: float, a_z: float):
    """From rest at (0, 0.45, ``z``), 25 steps of the action (0, ``a_y``, ``a_z``, 0); returns the tilt toward y at rest
    before it and the means over the last 13 steps of: the speed along y, the tilt toward y, the TCP's z, the contact
    force on the hand and its torque (as ``contact_on_hand``)."""
    env.reset()
    obs = hold(env, (0, 0.45, z), 60, a_z)
    rest = tip_y()
    prev, rows = obs[:3].copy(), []
    for t in range(25):
        obs, *_ = env.step(np.array([0, a_y, a_z, 0], np.float32))
        if t >= 12:
            force, torque = contact_on_hand()
            rows.append([(obs[1] - prev[1]) / u.dt, tip_y(), obs[2], *force, *torque])
        prev = obs[:3].copy()
    r = np.mean(rows, axis=0)
    return rest, r[0], r[1], r[2], r[3:6], r[6:9]


WHERE = (("free air", 0.25, 0.0), ("floor", 0.05, -1.0))
print("\n## 2. Moving +y: in free air and dragged along the floor\n")
print(
    "| where | a_y | speed (m/s) | tilt toward y at rest before (°) | moving (°) | TCP z (m) | "
    "contact force on the hand (N) | its torque about the hand (N·m) |"
)
print("|---|---|---|---|---|---|---|---|")
for where, z, a_z in WHERE:
    for a_y in (0.25, 0.5, 1.0):
        rest, speed, tilt, tcp_z, force, torque = move_y(a_y, z, a_z)
        f = ", ".join(f"{x:+.0f}" for x in force)
        tq = ", ".join(f"{x:+.1f}" for x in torque)
        print(f"| {where} | {a_y} | {speed:+.2f} | {rest:+.2f} | {tilt:+.2f} | {tcp_z:.3f} | ({f}) | ({tq}) |", flush=True)

print("\n## 3. What tilts it: the arm's joint damping and gravity, a_y = 1\n")
print("| model | free air: speed (m/s) | tilt at rest (°) | moving (°) | floor: speed (m/s) | tilt at rest (°) | moving (°) |")
print("|---|---|---|---|---|---|---|")
ARM = [m.joint(f"right_j{i}").dofadr[0] for i in range(7)]
DAMPING, GRAVITY = m.dof_damping[ARM].copy(), m.opt.gravity.copy()
for label, damping, gravity in (
    (f"as loaded (joint damping {DAMPING[0]:.0f}, gravity {GRAVITY[2]:.2f})", 1.0, 1.0),
    ("arm joint damping 0", 0.0, 1.0),
    ("gravity 0", 1.0, 0.0),
    ("both 0", 0.0, 0.0),
):
    m.dof_damping[ARM], m.opt.gravity[:] = DAMPING * damping, GRAVITY * gravity
    cells = []
    for _, z, a_z in WHERE:
        rest, speed, tilt, *_ = move_y(1.0, z, a_z)
        cells += [f"{speed:+.2f}", f"{rest:+.2f}", f"{tilt:+.2f}"]
    print(f"| {label} | " + " | ".join(cells) + " |", flush=True)
m.dof_damping[ARM], m.opt.gravity[:] = DAMPING, GRAVITY
