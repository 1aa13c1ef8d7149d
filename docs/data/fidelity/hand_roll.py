"""What turns MuJoCo Meta-World's hand (docs/design/differences.md, item 2): could a rotational spring between the hand
and its mocap target stand in for the arm? Two measurements on reach-v3 (nothing in the way):

1. The hand's orientation stiffness: the mocap target held still at (0, 0.65, 0.1), a torque about x applied to the
   hand body (``xfrc_applied``) for 60 env steps; the table gives the tilt of its down axis toward y over time.
2. Moving +y at a constant action, in free air (z 0.25) and dragged along the mocap box's floor (a_z = -1): over
   the last 13 of 25 steps, the mean speed, the tilt toward y (and at rest before the move), and the contact force
   and torque (about the hand body's origin) that the table exerts on the hand and fingers.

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

print("\n## 2. Moving +y: in free air and dragged along the floor\n")
print(
    "| where | a_y | speed (m/s) | tilt toward y at rest before (°) | moving (°) | TCP z (m) | "
    "contact force on the hand (N) | its torque about the hand (N·m) |"
)
print("|---|---|---|---|---|---|---|---|")
for where, z, a_z in (("free air", 0.25, 0.0), ("floor", 0.05, -1.0)):
    for a_y in (0.25, 0.5, 1.0):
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
        f = ", ".join(f"{x:+.0f}" for x in r[3:6])
        tq = ", ".join(f"{x:+.1f}" for x in r[6:9])
        print(f"| {where} | {a_y} | {r[0]:+.2f} | {rest:+.2f} | {r[1]:+.2f} | {r[2]:.3f} | ({f}) | ({tq}) |", flush=True)
