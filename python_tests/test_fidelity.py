"""The fidelity arm (docs/studies/fidelity.md): stable-baselines3 SAC on MuJoCo Meta-World through Meta-World/MT1 beside the
same agent on RapierWorld/MT1: end to end on a tiny budget in the common schema, the same evaluation task vectors on
both simulators, the setup checks, and the report's fidelity section on fabricated CSVs."""

from __future__ import annotations

import csv
import json
import math
import subprocess
import sys

import numpy as np
import pytest
from conftest import requirement

from rapierworld.compare import baseline, report
from rapierworld.compare.schema import CSV_COLUMNS

requirement("metaworld")
# Meta-World's observations leave its declared bounds
pytestmark = [pytest.mark.mujoco, pytest.mark.filterwarnings("ignore:.*WARN:")]


def run_cli(*args, timeout=600):
    return subprocess.run([sys.executable, "-m", "rapierworld.compare", *args], capture_output=True, text=True,
                          timeout=timeout)


def read(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def test_the_mujoco_arms_run_end_to_end_and_write_the_common_schema(tmp_path):
    out = tmp_path / "fidelity"
    r = run_cli("run", "--preset", "fidelity-smoke", "--out", str(out), "--jobs", "2")
    assert r.returncode == 0, r.stdout + r.stderr
    grids = {}
    for agent, simulator in (("sb3", "rapier"), ("sb3-mujoco", "mujoco"), ("sac", "rapier"), ("sac-mujoco", "mujoco"),
                             ("sac-contact", "rapier"), ("sac-compliant", "rapier"), ("sac-claws", "rapier"),
                             ("sac-compliant-claws", "rapier")):
        d = out / "drawer-close" / agent / "seed0"
        with open(d / "metrics.csv", newline="") as f:
            assert next(csv.reader(f)) == CSV_COLUMNS
        rows = read(d / "metrics.csv")
        assert {x["agent"] for x in rows} == {agent} and {x["policy"] for x in rows} == {"agent"}
        grids[agent] = [int(x["step"]) for x in rows]
        assert all(0.0 <= float(x["eval_success_rate"]) <= 1.0 for x in rows)
        rec = json.loads((d / "run.json").read_text())
        assert rec["complete"] and rec["simulator"] == simulator and rec["entry"] == "mt1"
        assert rec["sac"]["net_arch"] == [64, 64] and rec["sac"]["learning_starts"] == 100  # the same hyperparameters
        assert {x["task"] for x in rows} == {"drawer-close"}
        fingers = {"sac-contact": "contact-driven", "sac-compliant": "compliant", "sac-claws": "kinematic-claws",
                   "sac-compliant-claws": "compliant-claws"}.get(agent, None if simulator == "mujoco" else "kinematic")
        assert rec.get("fingers") == fingers
    assert grids["sb3"] == grids["sb3-mujoco"] == grids["sac"] == grids["sac-mujoco"] == [0, 300, 600]
    assert grids["sac-contact"] == grids["sac-compliant"] == grids["sac-claws"] == grids["sac-compliant-claws"] == grids["sac"]
    # the finger model changes the dynamics: the three Rust arms on RapierWorld part
    curves = [read(out / f"drawer-close/{a}/seed0/metrics.csv") for a in ("sac", "sac-contact", "sac-compliant")]
    assert curves[0] != curves[1] != curves[2] != curves[0]
    rep = run_cli("report", str(out), timeout=300)
    assert rep.returncode == 0, rep.stdout + rep.stderr
    text = (out / "report.md").read_text()
    assert "## Fidelity" in text and "entry point mt1" in text
    assert "RapierWorld (`sac`) vs MuJoCo Meta-World (`sac-mujoco`)" in text
    assert "RapierWorld (`sac-contact`) vs MuJoCo Meta-World (`sac-mujoco`)" in text
    assert "RapierWorld's arm: Rust SAC on RapierWorld with contact-driven fingers" in text
    assert "RapierWorld (`sac-compliant`) vs MuJoCo Meta-World (`sac-mujoco`)" in text
    assert "RapierWorld's arm: Rust SAC on RapierWorld with contact-driven fingers on a compliant gripper base" in text
    assert "RapierWorld (`sac-claws`) vs MuJoCo Meta-World (`sac-mujoco`)" in text
    assert "RapierWorld (`sac-compliant-claws`) vs MuJoCo Meta-World (`sac-mujoco`)" in text
    for name in ("drawer-close_fidelity.png", "drawer-close_fidelity_sac.png", "drawer-close_fidelity_sac-contact.png",
                 "drawer-close_fidelity_sac-compliant.png"):
        assert (out / "plots" / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_the_rust_arm_evaluates_on_the_sb3_arms_mt1_episodes():
    # evaluation episode k of a Rust run resets with seed EVAL_SEED + k: on the mt1 entry that is task vector k
    for simulator in ("rapier", "mujoco"):
        _, env, reset = baseline.make_envs(simulator, "mt1", "drawer-close", 4, 3)
        wrapped = baseline.eval_by_index(env, reset)
        for k in range(3):
            a, _ = wrapped.reset(seed=baseline.EVAL_SEED + k)
            np.testing.assert_array_equal(a, reset(k))
        with pytest.raises(ValueError, match="EVAL_SEED"):
            wrapped.reset(seed=7)


def test_both_simulators_evaluate_on_the_same_mt1_task_vectors():
    _, ours, reset_ours = baseline.make_envs("rapier", "mt1", "window-open", 3, 5)
    _, theirs, reset_theirs = baseline.make_envs("mujoco", "mt1", "window-open", 3, 5)
    for k in range(5):
        a, b = reset_ours(k), reset_theirs(k)
        assert np.array_equal(np.array(ours.unwrapped.task_vector), theirs.unwrapped._last_rand_vec)
        # the same starting state in Meta-World's observation layout: hand, object and goal
        np.testing.assert_allclose(a[36:39], b[36:39], atol=1e-5)
        np.testing.assert_allclose(a[4:7], b[4:7], atol=2e-3)
    with pytest.raises(ValueError, match="50 task vectors"):
        baseline.make_envs("rapier", "mt1", "window-open", 3, 51)


def test_setups_the_arms_cannot_run_are_refused(tmp_path):
    r = run_cli("run", "--preset", "fidelity-smoke", "--entry", "task", "--out", str(tmp_path / "a"), timeout=60)
    assert r.returncode == 2 and "sb3-mujoco runs on Meta-World's MT1 only" in r.stderr
    r = run_cli("run", "--preset", "fidelity-smoke", "--agents", "hasac", "--out", str(tmp_path / "b"), timeout=60)
    assert r.returncode == 2 and "trains on RapierWorld's task entry only" in r.stderr
    # fidelity-full restricts some arms to drawer-close: --agents leaves the others out with their task lists, and
    # the narrowed study is judged on its own
    r = run_cli("run", "--preset", "fidelity-full", "--agents", "sac-contact,hasac", "--out", str(tmp_path / "c"),
                timeout=60)
    assert r.returncode == 2 and "agent_tasks" not in r.stderr, r.stderr
    assert "agent hasac (HASAC's curriculum) trains on RapierWorld's task entry only, not mt1" in r.stderr, r.stderr
    assert not (tmp_path / "c").exists()


def test_missing_metaworld_is_a_clear_error(monkeypatch):
    monkeypatch.setitem(sys.modules, "metaworld", None)  # import metaworld now raises ImportError
    with pytest.raises(RuntimeError, match=r"pip install .*\[fidelity\]"):
        baseline.make_envs("mujoco", "mt1", "drawer-close", 0, 2)


def write_run(d, agent, task, successes, returns):
    d.mkdir(parents=True)
    with open(d / "metrics.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(CSV_COLUMNS)
        for step, s, ret in zip((0, 50, 100), successes, returns):
            w.writerow([step, 1.0, 0, "", ret, s, "", agent, task, "task", "agent"])
    (d / "run.json").write_text(json.dumps(dict(agent=agent, tasks=[task], steps=100, complete=True, wall_s=10.0)))


def test_held_is_the_fraction_of_later_evaluations_still_at_the_threshold():
    from rapierworld.compare import metrics
    from rapierworld.compare.curves import Curve

    x = np.array([0, 10, 20, 30, 40, 50], dtype=float)
    s = np.array([0.0, 0.9, 0.5, 0.95, 0.9, 0.2])
    c = Curve(x, s, np.zeros(6), np.zeros(6))
    summary = metrics.summary(c)
    assert summary.time_to_90 == 10  # Rust's first crossing
    assert summary.held_90 == pytest.approx(2 / 4)  # 0.5, 0.95, 0.9, 0.2 follow it
    assert metrics.held(c, 40, 0.9) == 0.0 and math.isnan(metrics.held(c, 50, 0.9))  # nothing follows the last
    assert math.isnan(metrics.summary(Curve(x, s / 2, np.zeros(6), np.zeros(6))).held_90)  # never reached


RAPIER = [(0.0, 0.5, 1.0), (0.0, 0.6, 1.0), (0.0, 0.4, 0.9)]
MUJOCO = [(0.0, 0.2, 0.8), (0.0, 0.3, 1.0), (0.0, 0.1, 0.6)]


def test_fidelity_section_matches_hand_computed_values(tmp_path):
    out = tmp_path / "fab"
    for agent, curves in (("sb3", RAPIER), ("sb3-mujoco", MUJOCO)):
        for seed, succ in enumerate(curves):
            write_run(out / "drawer-close" / agent / f"seed{seed}", agent, "drawer-close", succ,
                      [1000 * s for s in succ])
    (out / "study.json").write_text(json.dumps(dict(preset="fab", protocol="single", entry="mt1",
                                                    tasks=["drawer-close"], seeds=3, steps=100, eval_every=50,
                                                    eval_episodes=10, sac={}, hasac={})))
    path, files = report.write(out)
    f = json.loads((out / "report.json").read_text())["fidelity"]["drawer-close"]["sb3"]
    arms, gaps = f["arms"], f["gaps"]
    assert arms["sb3"]["final_success"] == [1.0, 1.0, 0.9] and arms["sb3-mujoco"]["final_success"] == [0.8, 1.0, 0.6]
    assert gaps["final_success"]["value"] == pytest.approx(np.mean([1.0, 1.0, 0.9]) - np.mean([0.8, 1.0, 0.6]))
    assert gaps["final_return"]["value"] == pytest.approx(1000 * (2.9 - 2.4) / 3)
    # the first evaluation at >= 50 %: RapierWorld 50, 50, 100; MuJoCo 100, 100, 100
    assert arms["sb3"]["time_to_50"] == [50, 50, 100] and arms["sb3-mujoco"]["time_to_50"] == [100, 100, 100]
    assert gaps["time_to_50"]["value"] == pytest.approx(200 / 3 - 100)
    # 90 %: two MuJoCo runs never reach it, so the gap in steps is undefined rather than biased
    assert arms["sb3-mujoco"]["time_to_90"][1] == 100 and gaps["time_to_90"] is None
    # mean success over the curve (trapezoids / span), per run
    auc = [((a + b) / 2 * 50 + (b + c) / 2 * 50) / 100 for a, b, c in RAPIER]
    assert arms["sb3"]["auc_success"] == pytest.approx(auc)
    text = path.read_text()
    assert "### Fidelity on drawer-close" in text and "- (not every run reached it)" in text
    assert "| env steps to 90 % success | 100 [100, 100] (3/3) | 100 [100, 100] (1/3) |" in text
    # a run that reaches 90 % at its last evaluation has nothing after it to hold
    assert all(math.isnan(v) for v in arms["sb3"]["held_90"]) and gaps["held_90"] is None
    assert any(p.name == "drawer-close_fidelity.png" for p in files)
