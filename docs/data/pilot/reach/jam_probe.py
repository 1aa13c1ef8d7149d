"""Is the window-close reach jam a trap of the mocap lead? (docs/design/rewards.md, "Why this reach".) The learned
reach policies that fail end with the hand at the floor of the mocap box, 7.45 cm below the reach point r, pressed
toward the window (mean action, pre-tanh, about (0.8, 1.45, -1.5); `diagnosis/peak-window-close-s101-avx2-heads.txt`).
Meta-World's action moves the mocap target, which keeps moving while the hand is held, so a hand pressed into geometry
is pulled into it by a lead the observation does not show. This probe drives the hand into that pose with the jammed
policy's action for JAM steps, then commands straight up (+z) for UP steps, and prints how far the hand rises, on
RapierWorld (kinematic and compliant fingers) and on MuJoCo Meta-World (the same MT1 task vector, the same actions). A
second run first backs off (-y) for BACK steps before going up: the lead unwound, the hand is free again. A second
table follows MuJoCo's fingers on the way in: the lowest points of its two claws against the hand's (TCP) height, which
are fixed in RapierWorld (the hand's rotation is locked: each finger reaches 4.5 cm below the TCP). A last count
widens the one action to BASIN random constant actions toward the window and down (x in [-1, 1], y in [0.3, 1], z in
[-1, -0.3], gripper open; random task vectors 0-9): a run counts as jammed when the UP steps of +z lift the hand by
less than 3 cm.

    python docs/data/pilot/reach/jam_probe.py [TASK_INDEX ...]   # default 0-4; output in jam_probe.out.md
"""

import sys
import warnings

import numpy as np

import rapierworld
from rapierworld.compare.baseline import make_envs

warnings.filterwarnings("ignore")
TASK = "window-close"
JAM, UP, BACK, BASIN = 80, 40, 20, 30
A_JAM = np.tanh([0.82, 1.45, -1.5, -1.96]).astype(np.float32)  # the jammed policy's mean action, squashed


def probe(simulator: str, fingers: str | None, k: int, back: int) -> dict:
    _, env, reset = make_envs(simulator, "mt1", TASK, 0, max(3, k + 1), fingers=fingers)
    reset(k)
    # MuJoCo's window-close reset observation is stale (the pane is placed after it; docs/design/differences.md):
    # the object point is read after one step at rest, on both simulators alike
    obs, *_ = env.step(np.array([0, 0, 0, A_JAM[3]], dtype=np.float32))
    r = np.asarray(rapierworld.reach_point(TASK, obs[4:7].astype(np.float32)))
    low = np.inf
    for _ in range(JAM):
        obs, *_ = env.step(A_JAM)
        low = min(low, float(obs[2]))
    jam = obs[:3] - r
    for _ in range(back):
        obs, *_ = env.step(np.array([0, -1, 0, A_JAM[3]], dtype=np.float32))
    z0 = obs[2]
    best = np.inf
    for _ in range(UP):
        obs, *_ = env.step(np.array([0, 0, 1, A_JAM[3]], dtype=np.float32))
        best = min(best, float(np.linalg.norm(obs[:3] - r)))
    return dict(jam=jam, low=low, rise=obs[2] - z0, closest=best)


def other(m, c, claws: set[int]) -> str:
    """A claw contact of MuJoCo model ``m`` in words: the claw, and what it touches (the table, or a geom id)."""
    claw, geom = (c.geom1, c.geom2) if c.geom1 in claws else (c.geom2, c.geom1)
    body = m.body(m.geom_bodyid[geom]).name
    what = "the table" if body == "tablelink" else f"geom {geom} (body {body or m.geom_bodyid[geom]})"
    return f"{m.geom(claw).name} on {what}"


def claws_on_the_way(k: int = 0, steps: int = 46) -> None:
    """MuJoCo: per step, the TCP's height and each claw's lowest point, while the jammed action drives the hand in."""
    _, env, reset = make_envs("mujoco", "mt1", TASK, 0, max(3, k + 1))
    reset(k)
    m, d = env.unwrapped.model, env.unwrapped.data
    corners = np.array([[i, j, kk] for i in (-1, 1) for j in (-1, 1) for kk in (-1, 1)], dtype=float)

    def lowest(name: str) -> tuple[float, float]:
        g = m.geom(name).id
        v = (corners * m.geom_size[g]) @ d.geom_xmat[g].reshape(3, 3).T + d.geom_xpos[g]
        return float(v[:, 2].min()), float(v[:, 1].max())

    obs, *_ = env.step(np.array([0, 0, 0, A_JAM[3]], dtype=np.float32))
    print(f"\nMuJoCo, task vector {k}, on the way in: the claws' lowest points against the TCP (RapierWorld: both "
          "fingers 4.5 cm below it at every step)\n")
    print("| step | TCP (x, y, z) | left claw: lowest z, below the TCP (cm), front y | right claw: lowest z, below the "
          "TCP (cm) | the claws' contacts |")
    print("|---|---|---|---|---|")
    claws = {m.geom(n).id for n in ("leftclaw_it", "leftpad_geom", "rightclaw_it", "rightpad_geom")}
    for t in range(steps):
        obs, *_ = env.step(A_JAM)
        if t + 1 >= 31 and (t + 1) % 3 == 1:
            (lz, ly), (rz, _) = lowest("leftclaw_it"), lowest("rightclaw_it")
            touch = sorted({f"{other(m, c, claws)} at z {c.pos[2]:.3f}, normal z {c.frame[2]:+.2f}"
                            for c in (d.contact[i] for i in range(d.ncon)) if c.geom1 in claws or c.geom2 in claws})
            print(f"| {t + 1} | ({obs[0]:.3f}, {obs[1]:.3f}, {obs[2]:.3f}) | {lz:.3f}, {100 * (obs[2] - lz):.1f}, "
                  f"{ly:.3f} | {rz:.3f}, {100 * (obs[2] - rz):.1f} | {'; '.join(touch) or '-'} |")


def basin_actions() -> tuple[np.ndarray, np.ndarray]:
    """BASIN random constant actions toward the window and down, gripper open, and a random task vector (0-9) each."""
    rng = np.random.default_rng(7)
    acts = np.stack([rng.uniform(-1, 1, BASIN), rng.uniform(0.3, 1, BASIN), rng.uniform(-1, -0.3, BASIN),
                     -np.ones(BASIN)], 1).astype(np.float32)
    return acts, rng.integers(0, 10, BASIN)


def jammed(env, reset) -> int:
    """How many of the basin's actions jam the hand of ``env`` (``reset(k)`` resets it to task vector k): JAM steps of
    the action, then UP steps of +z lift it by less than 3 cm."""
    count = 0
    for a, k in zip(*basin_actions()):
        reset(int(k))
        obs, *_ = env.step(np.array([0, 0, 0, -1], dtype=np.float32))
        for _ in range(JAM):
            obs, *_ = env.step(a)
        z0 = obs[2]
        for _ in range(UP):
            obs, *_ = env.step(np.array([0, 0, 1, -1], dtype=np.float32))
        count += obs[2] - z0 < 0.03
    return count


BASIN_TITLE = (f"{BASIN} random constant actions toward the window and down, {JAM} steps, then {UP} of +z: jammed "
               "(lifted < 3 cm)")


def basin() -> None:
    """How many of BASIN random constant toward-and-down actions jam the hand, per simulator."""
    print(f"\n{BASIN_TITLE}\n")
    print("| simulator (fingers) | jammed |")
    print("|---|---|")
    for simulator, fingers in ARMS:
        _, env, reset = make_envs(simulator, "mt1", TASK, 0, 10, fingers=fingers)
        name = "MuJoCo" if simulator == "mujoco" else f"RapierWorld ({fingers})"
        print(f"| {name} | {jammed(env, reset)} of {BASIN} |", flush=True)


ARMS = (("rapier", "kinematic"), ("rapier", "compliant"), ("mujoco", None))


def main() -> None:
    print(f"{TASK}: the hand driven by the jammed reach policy's action for {JAM} steps, then +z for {UP} steps "
          f"(after 0 or {BACK} steps of -y)\n")
    print("| task vector | simulator (fingers) | hand − r after the jam (cm) | lowest hand z (m) | rise at once (cm) | "
          f"closest to r after (cm) | rise after backing off {BACK} steps (cm) | closest to r after (cm) |")
    print("|---|---|---|---|---|---|---|---|")
    for k in [int(a) for a in sys.argv[1:]] or range(5):
        for simulator, fingers in ARMS:
            now, later = probe(simulator, fingers, k, 0), probe(simulator, fingers, k, BACK)
            j = ", ".join(f"{100 * v:+.1f}" for v in now["jam"])
            name = "MuJoCo" if simulator == "mujoco" else f"RapierWorld ({fingers})"
            print(f"| {k} | {name} | ({j}) | {now['low']:.3f} | {100 * now['rise']:.1f} | {100 * now['closest']:.1f} | "
                  f"{100 * later['rise']:.1f} | {100 * later['closest']:.1f} |", flush=True)
    claws_on_the_way()
    basin()


if __name__ == "__main__":
    main()
