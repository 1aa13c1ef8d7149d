"""The window-open trace of docs/studies/fidelity.md ("Tracing the window-open gap"), steps 1, 3, 5 and 6: what both simulators do
under the same actions. Prints every figure the doc quotes from it.

    python docs/data/fidelity/trace_gap.py [RESULTS]   # RESULTS: a fidelity study (default results/fidelity) for step 6
"""

import pathlib
import sys
import warnings

import mujoco
import numpy as np
from hand import go  # this folder: the scripts run as python docs/data/fidelity/<script>.py
from metaworld import policies

from rapierworld.compare.baseline import make_envs

# RapierWorld's finger model of the committed numbers (the default until 2026-12-24)
KINEMATIC = "kinematic"

warnings.filterwarnings("ignore")
np.set_printoptions(precision=3, suppress=True, linewidth=160)
TASK = "window-open"



def same_actions():
    """Step 1: the same noisy scripted actions on both; the largest observation gap and both rewards."""
    (_, er, rr), (_, em, rm) = make_envs("rapier", "mt1", TASK, 0, 1, KINEMATIC), make_envs("mujoco", "mt1", TASK, 0, 1)
    o1, o2, pol, rng = rr(0), rm(0), policies.SawyerWindowOpenV3Policy(), np.random.default_rng(0)
    for t in range(1, 121):
        a = np.clip(pol.get_action(o2) + 0.5 * rng.standard_normal(4), -1, 1).astype(np.float32)
        o1, r1, *_ = er.step(a)
        o2, r2, *_ = em.step(a)
        if t in (1, 10, 40, 80, 120):
            print(f"step {t}: max |obs gap| {np.abs(o1 - o2).max():.3f} m, reward {r1:.3f} / {r2:.3f}")
    # the noiseless scripted policy, each on its own observations: the reward terms
    o1, o2 = rr(0), rm(0)
    for t in range(1, 201):
        o1, r1, *_, i1 = er.step(np.clip(pol.get_action(o1), -1, 1).astype(np.float32))
        o2, r2, *_, i2 = em.step(np.clip(pol.get_action(o2), -1, 1).astype(np.float32))
        if t % 25 == 0:
            print(f"scripted step {t}: reward {r1:.2f} / {r2:.2f}, reach {i1['grasp_reward']:.3f} / "
                  f"{i2['grasp_reward']:.3f}, in_place {i1['in_place_reward']:.3f} / {i2['in_place_reward']:.3f}")


def five_step_push():
    """Step 3: hand and pane displacement (cm) under a 5-step full push from the scripted policy's pre-push pose."""
    for sim in ("rapier", "mujoco"):
        _, env, reset = make_envs(sim, "mt1", TASK, 0, 1, KINEMATIC if sim == "rapier" else None)
        obs = reset(0)
        start = obs[4:7] + np.array([-0.03, -0.03, -0.08])
        obs = go(env, go(env, obs, start + np.array([0, 0, 0.15])), start)
        for _ in range(20):
            obs, *_ = env.step(np.array([0, 0, 0, -1], np.float32))
        x0, hx0, line = obs[4], obs[0], []
        for t in range(25):
            obs, *_ = env.step(np.array([1.0 if t < 5 else 0.0, 0, 0, -1], np.float32))
            line.append(f"{100 * (obs[0] - hx0):.1f}/{100 * (obs[4] - x0):.1f}")
        print(sim, "hand/pane cm:", " ".join(line))


def mujoco_contacts():
    """Step 5: MuJoCo's hand pushed +y into the window with the gripper closed; contacts and their distances."""
    _, env, reset = make_envs("mujoco", "mt1", TASK, 0, 1)
    obs = reset(0)
    h = obs[4:7].copy()
    m, d = env.unwrapped.model, env.unwrapped.data
    obs = go(env, obs, np.array([h[0] - 0.05, obs[1], 0.20]), 1.0)
    for _ in range(60):
        obs, *_ = env.step(np.array([0, 1, 0, 1], np.float32))
    print(f"MuJoCo: hand {obs[1] - h[1]:.4f} m past the handle's y, mocap {d.mocap_pos[0][1] - obs[1]:.3f} m ahead")
    for i in range(d.ncon):
        c = d.contact[i]
        b1, b2 = (mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, m.geom_bodyid[g]) for g in (c.geom1, c.geom2))
        if "table" not in f"{b1}{b2}":
            print(f"  contact {b1} | {b2}: distance {c.dist:.4f} m")


def trace_policy(results):
    """Step 6: the MuJoCo-trained seed-0 policy on both simulators: hand minus handle every 100 steps, and returns."""
    from stable_baselines3 import SAC

    model = SAC.load(results / TASK / "sb3-mujoco" / "seed0" / "sb3_model.zip", device="cpu")
    for sim in ("rapier", "mujoco"):
        _, env, reset = make_envs(sim, "mt1", TASK, 0, 3, KINEMATIC if sim == "rapier" else None)
        for k in range(3):
            obs, ret, log = reset(k), 0.0, []
            for t in range(500):
                obs, r, *_ = env.step(model.predict(obs, deterministic=True)[0])
                ret += float(r)
                if t % 100 == 99:
                    log.append(np.round(obs[:3] - obs[4:7], 3).tolist())
            print(f"{sim} task {k}: return {ret:.0f}, hand - handle every 100 steps {log}")


same_actions()
five_step_push()
mujoco_contacts()
results = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "results/fidelity")
if (results / TASK / "sb3-mujoco" / "seed0" / "sb3_model.zip").exists():
    trace_policy(results)
else:
    print(f"step 6 skipped: no {results}/{TASK}/sb3-mujoco/seed0/sb3_model.zip (run make compare-fidelity)")
