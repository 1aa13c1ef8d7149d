"""The comparison: the single and sequence protocols end to end on tiny budgets (runs, CSV schema, every policy,
plots, report numbers), the report's per-task split and both x-axes on fabricated CSVs, grid checks, statistics."""

from __future__ import annotations

import csv
import itertools
import json
import math
import os
import pathlib
import socket
import subprocess
import sys
from fractions import Fraction

import numpy as np
import pytest
from conftest import smoke_runs
from scipy import stats as sstats

import rapierworld
from rapierworld import compare
from rapierworld.compare import continual, curves, metrics, report, stats
from rapierworld.compare.presets import PRESETS
from rapierworld.compare.schema import CSV_COLUMNS, TASKS

PNG = b"\x89PNG\r\n\x1a\n"
MODULE_POLICIES = {"hyper_actor_module", "module_actor_on_task", "module_actor", "hyper_actor_task"}
TASK_POLICIES = {"task_actor", "hyper_actor_task", "hyper_actor_module"}


def run_cli(*args, timeout=900):
    return subprocess.run([sys.executable, "-m", "rapierworld.compare", *args], capture_output=True, text=True,
                          timeout=timeout)


@pytest.fixture(scope="module")
def results(smoke_results):
    rep = run_cli("report", str(smoke_results), timeout=300)
    assert rep.returncode == 0, rep.stdout + rep.stderr
    return smoke_results


@pytest.fixture(scope="module")
def sequence(tmp_path_factory):
    out = tmp_path_factory.mktemp("sequence")
    r = run_cli("run", "--preset", "sequence-smoke", "--out", str(out), "--jobs", "2")
    assert r.returncode == 0, r.stdout + r.stderr
    rep = run_cli("report", str(out), timeout=300)
    assert rep.returncode == 0, rep.stdout + rep.stderr
    return out


def rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def test_every_run_logs_the_common_schema_and_records_its_setup(results):
    # every RapierWorld agent on its default physics
    assert PRESETS["smoke"]["agents"] == [a for a in compare.AGENTS if not a.endswith("-mujoco") and a not in
                                          ("sac-contact", "sac-compliant", "sac-claws", "sac-compliant-claws")]
    for agent in PRESETS["smoke"]["agents"]:
        for seed in (0, 1):
            d = results / "drawer-open" / agent / f"seed{seed}"
            with open(d / "metrics.csv", newline="") as f:
                assert next(csv.reader(f)) == compare.CSV_COLUMNS
            rs = rows(d / "metrics.csv")
            assert rs[0]["step"] == "0" and rs[-1]["step"] == "2000"
            assert all(0 <= float(r["eval_success_rate"]) <= 1 for r in rs)
            run = json.loads((d / "run.json").read_text())
            assert run["complete"] and run["seed"] == seed and run["steps"] == 2000
            assert run["sac"]["net_arch"] == [64, 64] and "rapierworld" in run["machine"]
            # the CPU's family and SIMD sets, which decide gemm's kernels (and so the run's exact numbers)
            cpu = run["machine"]["cpu"]
            assert cpu == {} or (cpu["family"] and set(cpu["simd"]) <= set(compare.jobs.SIMD_FLAGS)), cpu
            # the run's own CPU time (every thread of its worker), beside the wall clock that the load shares
            assert 0 < run["cpu_s"] < 2 * 2 * run["wall_s"] + 1, (run["cpu_s"], run["wall_s"])
            # every run, stable-baselines3's too, has the Rust runs' summary.json and a config.json
            summary = json.loads((d / "summary.json").read_text())
            assert summary["env_steps"] == 2000 and summary["success"]["threshold"] == 0.9
            assert summary["final_eval"]["success_rate"] == float(rs[-1]["eval_success_rate"])
            assert summary["eval_return"]["initial"] == float(rs[0]["eval_return"])
            config = json.loads((d / "config.json").read_text())
            assert (config.get("sac") or config["hasac"]["sac"])["net_arch"] == [64, 64]
            # the record is what ran: HASAC's SAC config as the agents crate wrote it (config.json, which leaves out
            # the options at their defaults)
            if "hasac" in run:
                ran = config["hasac"]["sac"]
                assert {k: run["hasac"]["sac"][k] for k in ran} == ran, (run["hasac"]["sac"], ran)
            # the code that ran: a commit and whether the code had uncommitted changes
            assert run["machine"]["code"] == rapierworld.BUILD
            # metrics.csv names the agent, ablations included
            assert {r["agent"] for r in rs} == {agent}
    # the same evaluation schedule for SAC and stable-baselines3
    assert [r["step"] for r in rows(results / "drawer-open/sb3/seed0/metrics.csv")] == \
        [r["step"] for r in rows(results / "drawer-open/sac/seed0/metrics.csv")] == ["0", "500", "1000", "1500", "2000"]
    # the ablations are what they say: SAC with an elite buffer, HASAC without hyper-actors
    assert json.loads((results / "drawer-open/sac-elite/seed0/run.json").read_text())["elite"]["fraction"] > 0
    cur = json.loads((results / "drawer-open/curriculum/seed0/run.json").read_text())["hasac"]
    assert cur["hyper_actors"] is False
    assert not any(r["policy"].startswith("hyper") for r in rows(results / "drawer-open/curriculum/seed0/metrics.csv"))


def test_plots_are_non_empty_pngs(results):
    pngs = sorted((results / "plots").glob("*.png"))
    assert {p.name for p in pngs} == {"drawer-open_success.png", "drawer-open_return.png", "success_bars.png"}
    for p in pngs:
        data = p.read_bytes()
        assert data[:8] == PNG and len(data) > 5000


def test_report_tables_hold_numbers_computed_from_the_csvs(results):
    report_md = (results / "report.md").read_text()
    # recompute the Table 2 row of Rust SAC: per run the mean evaluation return, then mean/std/max/min over seeds
    per_run = [np.mean([float(r["eval_return"]) for r in rows(results / f"drawer-open/sac/seed{s}/metrics.csv")])
               for s in (0, 1)]
    expected = f"| sac | 2 | {np.mean(per_run):.2f} | {np.std(per_run):.2f} | {max(per_run):.2f} | {min(per_run):.2f} |"
    assert expected in report_md, expected
    # final success of stable-baselines3 with its interval, as the report prints it
    final = [float(rows(results / f"drawer-open/sb3/seed{s}/metrics.csv")[-1]["eval_success_rate"]) for s in (0, 1)]
    assert f"| sb3 | {stats.estimate(final).fmt()} |" in report_md
    for section in ("Transfer against Rust SAC", "HASAC's output policies", "hyper_actor_task:drawer-open", "IQM",
                    "n = 2 seeds", "module env at the end of its phase"):
        assert section in report_md, section


def test_run_skips_complete_runs_and_rejects_unknown_agents_and_changed_setups(results):
    r = run_cli("run", "--preset", "smoke", "--out", str(results), timeout=120)
    assert r.returncode == 0 and f"{smoke_runs()} already complete" in r.stdout
    bad = run_cli("run", "--agents", "ppo", "--out", str(results), timeout=60)
    assert bad.returncode == 2 and "unknown agent" in bad.stderr
    changed = run_cli("run", "--preset", "smoke", "--steps", "4000", "--out", str(results), timeout=60)
    assert changed.returncode == 2 and "another setup" in changed.stderr


def test_a_study_recorded_before_the_finger_model_was_a_choice_resumes_on_the_kinematic_model(tmp_path):
    from rapierworld.compare.presets import preset
    from rapierworld.compare.schema import study_setup

    # a study.json from before 2026-12-24 has no "fingers": it ran on the kinematic model, which the presets of those
    # studies name, so that they resume; a study of a preset on the default model is refused, naming the difference
    for name in ("fidelity-full", "sequence-solved"):
        cfg = preset(name)
        old = {k: v for k, v in cfg.items() if k != "fingers"}
        assert cfg["fingers"] == "kinematic" and study_setup(old) == cfg
    old = {k: v for k, v in dict(preset("smoke"), jobs=1).items() if k != "fingers"}
    (tmp_path / "study.json").write_text(json.dumps(old))
    r = run_cli("run", "--preset", "smoke", "--out", str(tmp_path), timeout=60)
    assert r.returncode == 2 and "fingers differ" in r.stderr, r.stderr


def test_report_of_a_missing_directory_is_a_clear_error(tmp_path):
    r = run_cli("report", str(tmp_path / "nothing"), timeout=60)
    assert r.returncode == 2 and "is not a results directory" in r.stderr and "Traceback" not in r.stderr


def test_sequence_protocol_trains_hasac_once_over_all_tasks_with_every_policy(sequence):
    for agent in ("hasac", "curriculum"):
        for seed in (0, 1):
            d = sequence / "sequence" / agent / f"seed{seed}"
            rs = rows(d / "metrics.csv")
            assert list(dict.fromkeys(r["task"] for r in rs)) == list(TASKS)
            for task in TASKS:
                t_rows = [r for r in rs if r["task"] == task]
                mod = {r["policy"] for r in t_rows if r["phase"].startswith("module:")}
                tsk = {r["policy"] for r in t_rows if r["phase"] == "task"}
                if agent == "hasac":
                    assert mod == MODULE_POLICIES and tsk == TASK_POLICIES, task
                else:
                    assert mod == {"module_actor_on_task", "module_actor"} and tsk == {"task_actor"}, task
            if agent == "hasac":
                ev = dict(json.loads((d / "evaluations.json").read_text()))
                assert {f"hyper_actor_task:{t}" for t in TASKS} <= set(ev)
    # the from-scratch agents run each task on its own, with the same per-task budget
    for agent in ("sb3", "sac", "sac-elite"):
        for task in TASKS:
            rs = rows(sequence / task / agent / "seed0" / "metrics.csv")
            assert [int(r["step"]) for r in rs] == [0, 100, 200, 300, 400]
    # HASAC's parts without transfer: its modules and task stage on each task alone, hyper-actors included, with the
    # same per-task budget as the sequence's
    for task in TASKS:
        rs = rows(sequence / task / "hasac-single" / "seed0" / "metrics.csv")
        assert {r["task"] for r in rs} == {task} and int(rs[-1]["step"]) == 400
        assert {r["policy"] for r in rs if r["phase"].startswith("module:")} == MODULE_POLICIES
        assert {r["policy"] for r in rs if r["phase"] == "task"} == TASK_POLICIES
        run = json.loads((sequence / task / "hasac-single" / "seed0" / "run.json").read_text())
        assert run["hasac"]["hyper_actors"] is True and run["hasac"]["tasks"] == [task]
    rep = (sequence / "report.md").read_text()
    assert "## Primary endpoint: drawer-close" in rep and "ρ^T on every task" in rep
    # the preset's pre-registered comparisons, the secondary families (speed, average reward on both axes) included
    assert "## Pre-registered comparisons" in rep and "| hasac − hasac-single | 2 v 2 |" in rep
    for row in ("| hasac − sac | env steps to 90 % (cumulative) |", "| hasac − hasac-single | env steps to 90 % (cumulative) |",
                "| hasac − sac | average reward (task-local) |", "| hasac − sac | final success |"):
        assert row in rep, row
    assert rep.index("Primary endpoint") < rep.index("## window-open")
    for task in TASKS:
        png = sequence / "plots" / f"{task}_success.png"
        assert png.read_bytes()[:8] == PNG


# ------------------------------------------------------------------------ fabricated studies: hand-computed values

def write_run(d, agent, tasks, steps, rows_, extra=None):
    d.mkdir(parents=True)
    with open(d / "metrics.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(CSV_COLUMNS)
        for r in rows_:
            w.writerow([r["step"], r.get("wall_s", 1.0), 0, "", r["ret"], r["succ"], "", agent, r["task"], r["phase"],
                        r["policy"]])
    rec = dict(agent=agent, tasks=tasks, steps=steps, complete=True, wall_s=100.0, **(extra or {}))
    (d / "run.json").write_text(json.dumps(rec))


def fabricated(tmp_path, sac_grid=(0, 50, 100)):
    """Two tasks, B = 100 per task; HASAC modules 25 + 25, task stage 50; eval every 25."""
    out = tmp_path / "fab"
    tasks = ["drawer-open", "drawer-close"]
    hrows = []
    for i, task in enumerate(tasks):
        for phase, steps in (("module:reach", (0, 25)), ("module:pull-lever", (25, 50))):
            for s in steps:
                for pol in MODULE_POLICIES:
                    succ = 0.1 * i if pol == "hyper_actor_module" else 0.0
                    hrows.append(dict(step=s, task=task, phase=phase, policy=pol, ret=10 * i + s, succ=succ))
        for s, succ in ((50, 0.2), (75, 0.6), (100, 1.0)):
            for pol in TASK_POLICIES:
                hrows.append(dict(step=s, task=task, phase="task", policy=pol, ret=100 + s + i,
                                  succ=succ if pol == "task_actor" else 0.3))
    write_run(out / "sequence" / "hasac" / "seed0", "hasac", tasks, 100, hrows)
    for seed, base in ((0, 0.0), (1, 0.5)):
        for task in tasks:
            srows = [dict(step=s, task=task, phase="task", policy="agent", ret=s + 10 * base, succ=base * (s / 100))
                     for s in sac_grid]
            write_run(out / task / "sac" / f"seed{seed}", "sac", [task], 100, srows)
    (out / "study.json").write_text(json.dumps(dict(preset="fab", protocol="sequence", tasks=tasks, seeds=2,
                                                    steps=100, eval_every=25, eval_episodes=1, sac={}, hasac={})))
    return out


def test_continual_world_metrics_match_hand_computed_values(tmp_path):
    # the fabricated sequence: HASAC's drawer-close curve (cumulative, every sample) is 0.1 over its module stages, then
    # 0.2, 0.6, 1.0 in its task stage: area 2.5 + 2.5 + 10 + 20 = 35 over a span of 100; SAC's seeds 0 and 0.25 (areas 0
    # and 25 over 100)
    out = fabricated(tmp_path)
    # rho^T after the sequence (evaluations.json): 0.1 on drawer-open, whose task stage it ended at 0.3; 1.0 on the last
    evaluations = [[f"hyper_actor_task:{t}", dict(episodes=1, success_rate=v, mean_return=0.0, mean_first_success=None)]
                   for t, v in (("drawer-open", 0.1), ("drawer-close", 1.0))]
    (out / "sequence" / "hasac" / "seed0" / "evaluations.json").write_text(json.dumps(evaluations))
    r = report.study_result(out)
    (close,) = r.continual["drawer-close"]
    reference = np.mean([0.0, 0.25])
    assert close.agent == "hasac" and close.forward_transfer.value == pytest.approx((0.35 - reference) / (1 - reference))
    assert close.forgetting is None  # the last task: nothing after it to forget in
    (open_,) = r.continual["drawer-open"]
    assert open_.forgetting.value == pytest.approx(0.3 - 0.1) and open_.forgetting.n == 1
    # drawer-open's curve: 0 over the modules, then 0.2, 0.6, 1.0: area 10 + 20 = 30
    assert open_.forward_transfer.value == pytest.approx((0.30 - reference) / (1 - reference))
    # a reference solved from its first evaluation leaves nothing to transfer: undefined, not a division by zero
    assert math.isnan(continual.forward_transfer(1.0, 1.0)) and continual.forward_transfer(0.5, 0.0) == 0.5
    text = report.render(r, [])
    assert "## Continual World's metrics" in text and "| drawer-open | hasac |" in text


def test_per_task_split_and_both_axes_match_hand_computed_values(tmp_path):
    out = fabricated(tmp_path)
    runs = curves.load(out)
    h = next(r for r in runs if r.agent == "hasac")
    assert h.tasks == ["drawer-open", "drawer-close"] and h.steps == 100
    # task-local: only the task stage, x = 0 at its start
    c = curves.curve(h, "drawer-close", "task-local")
    assert c.x.tolist() == [0, 25, 50] and c.success.tolist() == [0.2, 0.6, 1.0] and c.ret.tolist() == [151, 176, 201]
    # cumulative: i * B + step within the task, rho^{M_i} in the module stages, then the task actor
    c = curves.curve(h, "drawer-close", "cumulative")
    assert c.x.tolist() == [100, 125, 125, 150, 150, 175, 200]
    assert c.success.tolist() == [0.1, 0.1, 0.1, 0.1, 0.2, 0.6, 1.0]
    c0 = curves.curve(h, "drawer-open", "cumulative")
    assert c0.x.tolist() == [0, 25, 25, 50, 50, 75, 100]
    # a from-scratch run: both axes are its own steps
    s = next(r for r in runs if r.agent == "sac" and r.seed == 1 and r.tasks == ["drawer-close"])
    assert curves.curve(s, "drawer-close", "cumulative").x.tolist() == [0, 50, 100]
    assert curves.curve(s, "drawer-close", "task-local").x.tolist() == [0, 50, 100]
    # thresholds on both axes: 50 % is first reached at task-local 25 = cumulative 175
    assert metrics.time_to(curves.curve(h, "drawer-close", "task-local"), 0.5) == 25
    assert metrics.time_to(curves.curve(h, "drawer-close", "cumulative"), 0.5) == 175
    # each env step once, at a boundary the next phase's evaluation: a module phase's last evaluation at 0.6 and the
    # task stage's first at 0.1 on the same step do not count as reaching 50 % there
    edge = curves.Curve(np.array([0, 25, 50, 50, 75]), np.array([0.0, 0.2, 0.6, 0.1, 0.7]), np.arange(5.0), np.zeros(5))
    assert metrics.time_to(edge, 0.5) == 75 and metrics.summary(edge).time_to_50 == 75
    assert metrics.summary(edge).average_reward == pytest.approx(np.mean([0, 1, 3, 4]))
    # module ends and jumpstarts, from the report's numbers
    tm = report.task_metrics(curves.by_task_agent(runs)["drawer-close"], "drawer-close")
    m = tm["hasac"][0]
    sac_start_succ, sac_start_ret = 0.0, np.mean([0 + 0, 0 + 5])  # SAC's step-0 success and return, over seeds
    assert m.jumpstart_actor.success == pytest.approx(0.2 - sac_start_succ)
    assert m.jumpstart_actor.ret == pytest.approx(151 - sac_start_ret)
    assert m.jumpstart_rho_T.ret == pytest.approx(10 - sac_start_ret)  # rho^T at task 2's step 0: ret 10 * 1 + 0
    first = report.task_metrics(curves.by_task_agent(runs)["drawer-open"], "drawer-open")["hasac"][0]
    assert first.jumpstart_rho_T is None  # the first task: rho^T untrained
    assert m.modules["reach"]["step"] == 25 and m.modules["pull-lever"]["step"] == 50
    # transfer ratio on the task-local axis: HASAC's area over [0, 50] / SAC's mean area over [0, 50]
    hasac_area = (151 + 176) / 2 * 25 + (176 + 201) / 2 * 25
    sac_area = np.mean([(0 + 50) / 2 * 50, (5 + 55) / 2 * 50])
    assert m.transfer_ratio == pytest.approx(hasac_area / sac_area)
    # the paper's Table 2 average reward counts each evaluation step once: the curve holds two evaluations at the
    # phase boundaries 25 and 50 (a phase's end, the next one's start); the later one is kept
    assert m["cumulative"].average_reward == pytest.approx((10 + 35 + 151 + 176 + 201) / 5)
    assert m["task-local"].average_reward == pytest.approx((151 + 176 + 201) / 3)  # the task stage alone
    assert m["task-local"].final_success == 1.0 and m["cumulative"].time_to_90 == 200
    # the paper's multi-task bar: per seed, the mean final success over both tasks (SAC seed 1: 0.5 on each; HASAC's
    # task actor ends at 1.0 on each)
    assert report.study_result(out).multi_task == {"hasac": [1.0], "sac": [0.0, 0.5]}
    # the whole report builds, with the primary endpoint first
    path, _ = report.write(out)
    text = path.read_text()
    assert text.index("## Primary endpoint: drawer-close") < text.index("## drawer-open")
    assert "| mean over the 2 tasks |" in text and "- hasac: +0.75 (n = 1: no interval, no p)" in text
    # against SAC from scratch: HASAC's Table 2 average (114.6, above) minus SAC's mean over its seeds (50 and 55);
    # steps to 50 % undefined, as SAC's seed 0 never reaches it
    v = next(x for x in report.study_result(out).by_task["drawer-close"].vs_sac if x.agent == "hasac")
    assert v.cells["average reward"].value == pytest.approx(114.6 - 52.5) and v.cells["to 50 % (task-local)"] is None
    assert "| hasac | +62 (n = 1: no interval, no p) | +0.75 (n = 1: no interval, no p) | - (not every run" in text
    # the spread table, against SAC's two seeds (final success 0 and 0.5 on drawer-close: sd 0.25; HASAC has one seed)
    assert "| drawer-close | hasac | 0.00 against 0.25 (n = 1: no test) |" in text


def test_unequal_evaluation_grids_fail_loudly(tmp_path):
    out = fabricated(tmp_path)
    # seed 1 of SAC on drawer-close evaluated on another grid
    d = out / "drawer-close" / "sac" / "seed1"
    srows = [dict(step=s, task="drawer-close", phase="task", policy="agent", ret=s, succ=0.0) for s in (0, 40, 100)]
    import shutil

    shutil.rmtree(d)
    write_run(d, "sac", ["drawer-close"], 100, srows)
    with pytest.raises(ValueError, match="evaluation grids differ"):
        report.write(out)
    r = run_cli("report", str(out), timeout=60)
    assert r.returncode == 2 and "evaluation grids differ" in r.stderr


def test_statistics_come_from_scipy():
    v = [0, 1, 2, 3, 4, 5, 6, 100]
    assert compare.iqm(v) == pytest.approx(np.mean([2, 3, 4, 5])) == pytest.approx(sstats.trim_mean(v, 0.25))
    e = stats.estimate([1.0, 2.0, 3.0, 4.0])
    assert e.n == 4 and e.value == 2.5 and 1.0 <= e.lo < 2.5 < e.hi <= 4.0
    assert stats.estimate([0.7, 0.7, 0.7]).fmt() == "0.70 [0.70, 0.70]"
    d = stats.difference([1.0, 1.0, 0.9], [0.0, 0.1, 0.0])
    assert d.value == pytest.approx(0.9333, abs=1e-3) and d.lo > 0
    # exact permutation test: the most extreme of C(6, 3) = 20 splits, two-sided
    assert d.p == pytest.approx(0.1) == pytest.approx(stats.smallest_p(3, 3))
    # ties (success rates take few values): the exact p, every split of the ten values enumerated in exact arithmetic
    for a, b in [([1.0, 1.0, 1.0, 0.9, 1.0], [1.0, 0.9, 1.0, 1.0, 1.0]),      # the same values: p = 1 exactly
                 ([1.0, 0.95, 1.0, 0.9, 1.0], [1.0, 1.0, 0.95, 0.9, 0.85]),
                 ([0.7, 0.8, 0.9, 0.6, 0.6], [0.1, 0.9, 0.8, 0.3, 0.7])]:
        values = [Fraction(str(x)) for x in a + b]
        observed = abs(sum(values[:5]) - sum(values[5:]))
        splits = list(itertools.combinations(range(10), 5))
        extreme = sum(abs(2 * sum(values[i] for i in s) - sum(values)) >= observed for s in splits)
        assert stats.difference(a, b).p == pytest.approx(extreme / len(splits), abs=1e-12), (a, b, extreme)
    # one seed in an arm: the difference is printed without an interval or a p (never "p = nan")
    one = stats.difference([0.9], [0.0, 0.1, 0.0])
    assert math.isnan(one.p) and one.fmt() == "+0.87 (n = 1: no interval, no p)"
    assert compare.area(np.array([0, 10]), np.array([0.0, 1.0])) == 5.0
    # spread over seeds: standard deviations (ddof 0) and the Brown–Forsythe test, scipy's levene on the median
    a, b = [0.9, 0.8, 1.0, 0.7, 0.95], [0.0, 1.0, 0.5, 0.2, 1.0]
    sp = stats.spread(a, b)
    assert sp.sd_a == pytest.approx(np.std(a)) and sp.sd_b == pytest.approx(np.std(b)) and sp.sd_a < sp.sd_b
    assert sp.p == pytest.approx(sstats.levene(a, b, center="median").pvalue) and sp.p < 0.05
    assert stats.spread([1.0] * 5, [1.0] * 5).p == 1.0  # neither varies: nothing to tell apart (levene would be nan)
    # deviations constant within each sample, different between (levene: F infinite, p 0): the exact permutation floor
    assert stats.spread([1.0] * 4, [0.0, 0.0, 1.0, 1.0]).p == pytest.approx(2 / 70)
    assert stats.spread([0.1, 0.2], [0.6]).fmt() == "0.05 against 0.00 (n = 1: no test)"


def test_cost_of_a_preset_matches_its_measured_wall_clock():
    # sequence-quick ran in 60.1 min on this project's 2 cores (docs/studies/results.md); the rates predict it
    r = run_cli("cost", "--preset", "sequence-quick", "--nodes", "1", "--cores", "2", timeout=60)
    assert r.returncode == 0, r.stderr
    line = next(x for x in r.stdout.splitlines() if x.startswith("| 1 x 2 |"))
    assert abs(float(line.split("|")[2]) - 60.1 / 60) < 0.1, line
    # the paper preset: 70 runs, the HASAC sequence run is the floor of its wall clock on many cores
    p = run_cli("cost", "--preset", "paper", "--nodes", "1,8", "--cores", "16", timeout=60).stdout
    assert "| all | 70 |" in p
    hasac_run_h = 4 * 500_000 / 70.0 / 3600
    assert f"| 8 x 16 | {hasac_run_h:.2f} |" in p


@pytest.mark.parametrize("args", [("--nodes", "0"), ("--nodes", "1,-2"), ("--cores", "0"), ("--nodes", "two")])
def test_cost_refuses_a_machine_count_below_one(args):
    from rapierworld.compare.cli import main

    with pytest.raises(SystemExit) as e:
        main(["cost", *args])
    assert e.value.code == 2  # argparse's usage error, naming the option


def test_run_and_cost_state_their_default_preset(capsys):
    from rapierworld.compare.cli import main

    for command, default in (("run", "smoke"), ("cost", "paper")):
        with pytest.raises(SystemExit):
            main([command, "--help"])
        assert f"(default: {default}" in " ".join(capsys.readouterr().out.split()), command


@pytest.mark.slow
def test_the_local_backend_prints_progress_while_runs_are_in_flight(tmp_path, monkeypatch):
    # a line per finished run, and between them a line at a steady interval (30 s; 0.2 s here)
    from rapierworld.compare import presets, runner

    cfg = presets.preset("smoke")
    cfg.update(agents=["sac"], seeds=2)
    monkeypatch.setattr(runner, "PROGRESS_EVERY_S", 0.2)
    lines = []
    # one job for two runs: the second waits for the first
    assert runner.run_all(cfg, tmp_path, 1, log=lines.append) == 0
    finished = [line for line in lines if line.startswith(("[1/", "[2/")) and "done (" in line]
    between = [line for line in lines if "waiting]" in line]
    assert len(finished) == 2, lines
    assert between and all("env steps/s" in line and "ETA" in line for line in between), lines
    # a run waiting for the free job is not counted as running (the pool's futures say running when only queued)
    assert any(line.startswith("[0/2 done, 1 running, 1 waiting]") for line in between), lines
    assert not any(" 2 running" in line for line in between), lines


def stopped_smoke_run(tmp_path, steps_done: int):
    """The smoke preset with one Rust SAC run, and that run's directory as a stopped study leaves it: the first
    ``steps_done`` of its 2 000 steps trained (checkpoints every 500, metrics.csv), no run.json."""
    from rapierworld import agents
    from rapierworld.compare import presets, runner

    cfg = presets.preset("smoke")
    cfg.update(agents=["sac"], seeds=1)
    d = runner.run_dir(tmp_path, "sac", 0, "drawer-open")
    sac = agents.sac_config("sb3", **cfg["sac"])
    agents.train("sac", "drawer-open", steps_done, 0, d, sac=sac, eval_every=500, eval_episodes=2,
                 checkpoint_every=500, progress=False)
    return cfg, d


@pytest.mark.slow
def test_a_stopped_local_run_resumes_from_its_checkpoint(tmp_path):
    # stopped half-way through the run
    from rapierworld.compare import runner

    cfg, d = stopped_smoke_run(tmp_path, 1000)
    first = (d / "metrics.csv").read_text().splitlines()
    lines = []
    assert runner.run_all(cfg, tmp_path, 1, log=lines.append) == 0
    assert "drawer-open/sac/seed0: resuming from its checkpoint at 1000 env steps" in lines, lines
    rows = (d / "metrics.csv").read_text().splitlines()
    assert rows[:len(first)] == first  # the first part's rows kept as they were
    assert [r.split(",")[0] for r in rows[1:]] == ["0", "500", "1000", "1500", "2000"]  # each evaluation once
    record = json.loads((d / "run.json").read_text())
    assert record["complete"] and record["resumed_from"] == 1000


@pytest.mark.slow
def test_with_one_checkpoint_per_run_a_stopped_run_starts_again_and_matches_one_trained_in_one_go(tmp_path):
    # checkpoints=1 (sequence-solved's setting): a run's only checkpoint is its last step, so a run stopped part-way
    # has none and trains again from step 0, with the rows of a run that was never stopped
    from rapierworld.compare import jobs, runner

    cfg, d = stopped_smoke_run(tmp_path / "stopped", 1000)
    for ck in d.glob("*.safetensors"):
        ck.unlink()  # stopped before its first checkpoint
    cfg["checkpoints"] = 1
    assert jobs.checkpoint_every(dict(steps=2000, checkpoints=1)) == 2000
    lines = []
    assert runner.run_all(cfg, tmp_path / "stopped", 1, log=lines.append) == 0
    assert "drawer-open/sac/seed0: stopped before its first checkpoint, starts again from step 0" in lines, lines
    assert runner.run_all(cfg, tmp_path / "one-go", 1, log=lambda s: None) == 0
    one_go = runner.run_dir(tmp_path / "one-go", "sac", 0, "drawer-open")

    def evaluations(run):
        with open(run / "metrics.csv", newline="") as f:
            return [(r["step"], r["eval_return"], r["eval_success_rate"]) for r in csv.DictReader(f)]

    assert [s for s, _, _ in evaluations(d)] == ["0", "500", "1000", "1500", "2000"]  # each evaluation once
    assert evaluations(d) == evaluations(one_go)
    assert (d / "policy.safetensors").read_bytes() == (one_go / "policy.safetensors").read_bytes()
    assert json.loads((d / "run.json").read_text())["resumed_from"] is None


def test_agent_tasks_restricts_an_arm_to_some_tasks_and_bad_ones_are_refused(tmp_path):
    # fidelity-full runs the stable-baselines3 pair and the contact-driven arm on drawer-close only, the compliant arm on
    # every task but drawer-open, its claw-and-pad variant on window-close, the Rust pair on all four tasks
    from rapierworld.compare import presets, runner

    cfg = presets.preset("fidelity-full")
    jobs = runner.plan(cfg, tmp_path)
    by_agent = {a: sorted({j["task"] for j in jobs if j["agent"] == a}) for a in cfg["agents"]}
    assert by_agent["sb3"] == by_agent["sb3-mujoco"] == by_agent["sac-contact"] == ["drawer-close"]
    assert by_agent["sac-compliant"] == ["drawer-close", "window-close", "window-open"]
    assert by_agent["sac-compliant-claws"] == ["window-close"]
    assert by_agent["sac"] == by_agent["sac-mujoco"] == sorted(cfg["tasks"])
    assert len(jobs) == 5 * (4 + 4 + 1 + 1 + 1 + 3 + 1) and presets.validate(cfg) == []
    assert len([a for a, _ in presets.run_hours(cfg) if a == "sb3"]) == 5  # the cost counts only the runs planned
    bad = dict(cfg, agent_tasks={"hasac": ["drawer-close"], "sb3": ["door-open"]})
    problems = " ".join(presets.validate(bad))
    assert "agent_tasks names 'hasac'" in problems and "leaves sb3 no task" in problems, problems
    seq = presets.preset("sequence-solved")
    assert "cannot restrict" in " ".join(presets.validate(dict(seq, agent_tasks={"hasac": ["drawer-close"]})))


def test_the_cost_estimate_knows_bf16s_speed():
    from rapierworld.compare import presets

    fp32 = dict(net_arch=[256, 256, 256])
    bf16 = dict(fp32, precision="bf16")
    speedup = presets.BF16_SPEEDUP[(256, 256, 256)]  # measured by make bench-train (docs/studies/benchmarks.md)
    assert speedup > 1.0
    assert presets.rate("sac", bf16) == pytest.approx(presets.rate("sac", fp32) * speedup)
    assert presets.rate("hasac", bf16) > presets.rate("hasac", fp32)
    assert presets.rate("sb3", bf16) == presets.rate("sb3", fp32)  # stable-baselines3 trains in fp32 whatever is asked


def test_the_ray_store_refuses_files_from_a_superseded_attempt(tmp_path):
    # a worker cut off from Ray but alive goes on shipping after its retry started: its writes are refused
    from rapierworld.compare.distributed import RunStore

    store = RunStore(str(tmp_path))
    first = store.attempt("t/sac/seed0", dict(pid=1))
    assert store.put("t/sac/seed0", first, {"metrics.csv": b"first"}, 0.5)
    second = store.attempt("t/sac/seed0", dict(pid=2))
    assert second == first + 1
    assert store.put("t/sac/seed0", second, {"metrics.csv": b"retry"}, 0.1)
    assert not store.put("t/sac/seed0", first, {"metrics.csv": b"stale", "x.bin": b"stale"}, 0.9)
    assert (tmp_path / "t/sac/seed0/metrics.csv").read_bytes() == b"retry"
    assert not (tmp_path / "t/sac/seed0/x.bin").exists()
    assert store.status()[0]["t/sac/seed0"] == 0.1  # the stale attempt's progress is not taken either
    store.finished("t/sac/seed0")
    assert not store.put("t/sac/seed0", second, {"metrics.csv": b"late"})  # nor anything after the run ended


def test_compare_modules_have_no_import_cycle():
    # every `from .x import` / `from . import x` of the package's modules, function-level imports included
    import ast
    import pathlib

    pkg = pathlib.Path(compare.__file__).parent
    graph = {}
    for path in pkg.glob("*.py"):
        deps = set()
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.level == 1:
                deps |= {node.module} if node.module else {a.name for a in node.names}
        graph[path.stem] = deps & {p.stem for p in pkg.glob("*.py")}
    assert {"runner", "distributed", "jobs", "results", "report"} <= set(graph)

    def cycle_from(start, node, seen):
        for d in graph[node]:
            if d == start:
                return [*seen, d]
            if d not in seen:
                found = cycle_from(start, d, [*seen, d])
                if found:
                    return found
        return None

    for m in graph:
        assert cycle_from(m, m, [m]) is None, f"import cycle: {' -> '.join(cycle_from(m, m, [m]))}"
    assert "runner" not in graph["distributed"] and "runner" not in graph["jobs"]


@pytest.mark.slow
def test_an_off_grid_budget_is_refused_before_any_run_starts(tmp_path):
    # sequence-smoke's HASAC splits 150 steps into modules of 38: off its 100-step evaluation grid
    out = tmp_path / "bad"
    r = run_cli("run", "--preset", "sequence-smoke", "--steps", "150", "--out", str(out), timeout=120)
    assert r.returncode == 2, r.stdout + r.stderr
    assert "Nearest valid --steps with --eval-every 100: none below, 400 above" in r.stderr, r.stderr
    assert "--eval-every 2" in r.stderr and "sequence/hasac/seed0" in r.stderr
    assert not (out / "study.json").exists() and not any(out.glob("*/*/seed*"))  # nothing ran, nothing recorded
    # --eval-every overrides the preset's grid
    ok = run_cli("run", "--preset", "smoke", "--agents", "sac", "--seeds", "1", "--steps", "600", "--eval-every", "300",
                 "--out", str(tmp_path / "ok"), timeout=300)
    assert ok.returncode == 0, ok.stdout + ok.stderr
    rows = (tmp_path / "ok" / "drawer-open" / "sac" / "seed0" / "metrics.csv").read_text().splitlines()
    assert [r.split(",")[0] for r in rows[1:]] == ["0", "300", "600"]
    assert json.loads((tmp_path / "ok" / "study.json").read_text())["eval_every"] == 300


@pytest.mark.slow
def test_a_run_stopped_after_its_last_checkpoint_is_finished_from_it(tmp_path):
    # the run trained to its end (checkpoint at 2 000 of 2 000) and was stopped before its final files
    from rapierworld.compare import runner

    cfg, d = stopped_smoke_run(tmp_path, 2000)
    policy, metrics_csv = (d / "policy.safetensors").read_bytes(), (d / "metrics.csv").read_text()
    for f in ("policy.safetensors", "summary.json"):
        (d / f).unlink()
    lines = []
    assert runner.run_all(cfg, tmp_path, 1, log=lines.append) == 0
    assert "drawer-open/sac/seed0: resuming from its checkpoint at 2000 env steps" in lines, lines
    assert (d / "policy.safetensors").read_bytes() == policy  # finished from the checkpoint, bit for bit
    assert (d / "metrics.csv").read_text() == metrics_csv  # nothing retrained, nothing evaluated twice
    assert json.loads((d / "run.json").read_text())["resumed_from"] == 2000


def test_a_run_finished_since_the_study_was_planned_is_not_trained_again(tmp_path):
    # a study over several sittings: a narrowed runner (or a copy) finished a run the main runner planned as to do
    from rapierworld.compare import jobs, presets, runner

    job = runner.plan(presets.preset("smoke"), tmp_path)[0]
    d = pathlib.Path(job["dir"])
    d.mkdir(parents=True)
    (d / "metrics.csv").write_text("finished elsewhere\n")
    (d / "run.json").write_text(json.dumps(dict(agent=job["agent"], complete=True, wall_s=1.0)))
    before = {p.name: p.read_bytes() for p in d.iterdir()}
    record = jobs.one_run(dict(job, threads=1))
    assert record == dict(agent=job["agent"], complete=True, wall_s=1.0)
    assert {p.name: p.read_bytes() for p in d.iterdir()} == before


@pytest.mark.slow
def test_stop_by_starts_only_the_runs_expected_to_finish_and_leaves_the_rest(tmp_path):
    import calendar
    import time

    from rapierworld.compare import cli, runner

    now = calendar.timegm((2026, 12, 21, 17, 0, 30, 0, 0, 0))
    assert cli.stop_by_time("18:40", now) == now - 30 + 100 * 60
    # a time already past today is tomorrow's: an evening sitting can stop after midnight
    assert cli.stop_by_time("01:13", now) == now - 30 + (8 * 60 + 13) * 60
    assert cli.stop_by_time("17:00", now) == now - 30 + 24 * 3600
    for bad in ("24:00", "12:60", "soon"):
        with pytest.raises(ValueError):
            cli.stop_by_time(bad, now)
    # a study's measured rate per agent comes from its complete runs' wall clocks
    jobs = [dict(agent=agent, engine="sac", steps=1000, tasks=["drawer-open"], dir=str(tmp_path / f"r{k}"), done=done)
            for k, (agent, done) in enumerate((("sac", True), ("sac", True), ("sac", False), ("sac-elite", False)))]
    for j, wall in zip(jobs[:2], (2.0, 3.0)):
        pathlib.Path(j["dir"]).mkdir()
        (pathlib.Path(j["dir"]) / "run.json").write_text(json.dumps(dict(wall_s=wall)))
    rates = runner.measured_rates(jobs)
    assert rates == {"sac": 2000 / 5.0, "engine:sac": 2000 / 5.0}
    assert runner.expected_seconds(jobs[2], PRESETS["smoke"], rates) == 2.5
    assert runner.expected_seconds(jobs[3], PRESETS["smoke"], rates) == 2.5  # no sac-elite run yet: its engine's
    # with a deadline the longest run that fits starts first (the first in plan order among equals); without one, plan order
    queue = [dict(jobs[2], steps=s, dir=str(tmp_path / f"q{s}")) for s in (1000, 4000, 2000, 4000)]
    assert runner.next_run(queue, PRESETS["smoke"], rates, stop_by=100.0, now=0.0) is queue[1]  # every run fits
    assert runner.next_run(queue, PRESETS["smoke"], rates, stop_by=7.0, now=0.0) is queue[2]  # 4 000 steps: 12 s > 7
    assert runner.next_run(queue, PRESETS["smoke"], rates, stop_by=2.0, now=0.0) is None
    assert runner.next_run(queue, PRESETS["smoke"], rates, stop_by=None) is queue[0]
    soon = time.strftime("%H:%M", time.gmtime(time.time() + 120))  # 1-2 minutes ahead
    # 200 000-step runs take minutes at any rate this machine has: none starts, and none is cut off part-way
    long = tmp_path / "long"
    r = run_cli("run", "--preset", "smoke", "--agents", "sac", "--steps", "200000", "--out", str(long), "--jobs", "1",
                "--stop-by", soon, timeout=120)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "2 runs left for a later sitting: none of them is expected to finish by" in r.stdout, r.stdout
    assert not (long / "drawer-open").exists()
    # tiny runs fit: they run to the end
    short = tmp_path / "short"
    r = run_cli("run", "--preset", "smoke", "--agents", "sac", "--steps", "500", "--out", str(short), "--jobs", "1",
                "--stop-by", soon, "--threads", "1", timeout=120)
    assert r.returncode == 0 and "later sitting" not in r.stdout, r.stdout + r.stderr
    # --threads sets the threads of a local run (beside another study: the cores it leaves)
    assert "1 parallel jobs of 1 thread(s)" in r.stdout, r.stdout
    assert f"starting only runs expected to finish by {time.strftime('%Y-%m-%d', time.gmtime(time.time() + 120))}" \
        in r.stdout, r.stdout
    for k in (0, 1):
        run = json.loads((short / "drawer-open" / "sac" / f"seed{k}" / "run.json").read_text())
        assert run["complete"] and run["threads"] == 1
    r = run_cli("run", "--preset", "smoke", "--out", str(tmp_path / "t"), "--threads", "0", timeout=60)
    assert r.returncode == 2 and "--threads must be at least 1, got 0" in r.stderr
    r = run_cli("run", "--preset", "smoke", "--out", str(tmp_path / "x"), "--stop-by", "7pm", timeout=60)
    assert r.returncode == 2 and "--stop-by: expected HH:MM (UTC), got '7pm'" in r.stderr


def test_a_run_lock_keeps_two_runners_off_one_run_and_a_dead_runners_lock_is_taken_over(tmp_path):
    from rapierworld.compare import jobs

    d = tmp_path / "run"
    with jobs.run_lock(d):
        assert jobs.holder(d).startswith(f"pid {os.getpid()} on ")
        with pytest.raises(jobs.RunHeld, match=r"in flight in another runner \(pid \d+ on "):
            with jobs.run_lock(d):
                pass
    assert not (d / jobs.LOCK).exists() and jobs.holder(d) is None
    # a runner that ended without releasing (killed with its worker, a session that ended): its lock is stale
    gone = subprocess.Popen([sys.executable, "-c", "pass"])
    gone.wait()
    (d / jobs.LOCK).write_text(json.dumps(dict(pid=gone.pid, host=socket.gethostname(), since="then")))
    assert jobs.holder(d) is None
    # a live pid that is not the process that took the lock (the pid was reused since): stale too
    (d / jobs.LOCK).write_text(json.dumps(dict(pid=os.getpid(), started="1", host=socket.gethostname(), since="then")))
    assert jobs.holder(d) is None
    (d / jobs.LOCK).write_text("not json")  # unreadable: no one can be shown to hold it
    with jobs.run_lock(d):
        assert json.loads((d / jobs.LOCK).read_text())["pid"] == os.getpid()
    # a holder on another host cannot be checked from here: it holds
    (d / jobs.LOCK).write_text(json.dumps(dict(pid=1, host="elsewhere", since="now")))
    assert jobs.holder(d) == "pid 1 on elsewhere since now"


@pytest.mark.slow
def test_a_second_runner_of_a_study_skips_the_run_the_first_is_training(tmp_path):
    from rapierworld.compare import jobs

    out = tmp_path / "study"
    held = out / "drawer-open" / "sac" / "seed1"
    held.mkdir(parents=True)
    other = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(600)"])  # the other runner's worker
    try:
        (held / jobs.LOCK).write_text(json.dumps(dict(pid=other.pid, host=socket.gethostname(), since="now")))
        args = ("run", "--preset", "smoke", "--agents", "sac", "--steps", "500", "--out", str(out), "--jobs", "1",
                "--threads", "1")
        r = run_cli(*args, timeout=300)
        assert r.returncode == 0, r.stdout + r.stderr
        assert f"drawer-open/sac/seed1: in flight in another runner (pid {other.pid} on" in r.stdout, r.stdout
        assert "drawer-open/sac/seed1: skipped: in flight in another runner" in r.stdout, r.stdout
        assert "runs 1/2 done, 0 running, 0 failed, 1 left to another runner" in r.stdout, r.stdout
        assert json.loads((out / "drawer-open" / "sac" / "seed0" / "run.json").read_text())["complete"]
        assert not (held / "run.json").exists() and (held / jobs.LOCK).exists()  # untouched
        assert not (out / "drawer-open" / "sac" / "seed0" / jobs.LOCK).exists()  # released when done
    finally:
        other.kill()
        other.wait()
    # that runner gone (its lock left behind), the next invocation trains the run
    r = run_cli(*args, timeout=300)
    assert r.returncode == 0 and "runs 1/1 done, 0 running, 0 failed" in r.stdout, r.stdout + r.stderr
    assert json.loads((held / "run.json").read_text())["complete"] and not (held / jobs.LOCK).exists()


def test_pre_registered_comparisons_match_hand_computed_values(tmp_path):
    from rapierworld.compare import protocol

    # two from-scratch arms on two tasks, 3 seeds, evaluations at 0, 25, ..., 100; final window 2 (steps 75 and 100):
    # sac's seed k ends at 0.1 k on both tasks, sac-elite's at 0.5 + 0.1 k
    out = tmp_path / "pre"
    tasks = ["drawer-open", "drawer-close"]
    for agent, base in (("sac", 0.0), ("sac-elite", 0.5)):
        for seed in range(3):
            for task in tasks:
                end = base + 0.1 * seed
                rows_ = [dict(step=s, task=task, phase="task", policy="agent", ret=s, succ=end if s >= 75 else 0.0)
                         for s in (0, 25, 50, 75, 100)]
                cpu = dict(family="AMD", simd=["avx2", "fma"] if seed < 2 else ["avx2", "fma", "avx512f"])
                write_run(out / task / agent / f"seed{seed}", agent, [task], 100, rows_, dict(seed=seed, machine=dict(cpu=cpu)))
    (out / "study.json").write_text(json.dumps(dict(
        preset="pre", protocol="sequence", tasks=tasks, seeds=3, steps=100, eval_every=25, eval_episodes=1, sac={},
        hasac={}, final_window=2, comparisons=[["sac-elite", "sac"]])))
    r = report.study_result(out)
    p = protocol.protocol_result(r, curves.by_task_agent(r.runs))
    (t,) = p.primary
    # the mean final success per seed: [0.5, 0.6, 0.7] against [0, 0.1, 0.2]; the exact permutation p of a complete
    # separation at 3 against 3 is 2 / C(6, 3) = 0.1, and Holm over a family of one changes nothing
    assert (t.a, t.b, t.scope) == ("sac-elite", "sac", protocol.PRIMARY_SCOPE)
    assert t.diff.value == pytest.approx(0.5) and t.diff.p == pytest.approx(0.1) and t.p_holm == pytest.approx(0.1)
    assert not t.claimed
    assert [x.scope for x in p.per_task] == tasks and all(x.diff.value == pytest.approx(0.5) for x in p.per_task)
    # Holm's corrected p over the two tasks: both p = 0.1, so min(1, 2 x 0.1) for the first, the same for the second
    assert [x.p_holm for x in p.per_task] == pytest.approx([0.2, 0.2])
    assert p.speed == [] and p.reward == [] and p.most_on_drawer_close is None  # no hasac arm
    assert p.isa == {"sac": {"avx2": 4, "avx512": 2}, "sac-elite": {"avx2": 4, "avx512": 2}}
    # Holm against hand-computed values: p (0.01, 0.04, 0.03) -> (0.03, 0.06, 0.06)
    tests = [protocol.Test("a", "b", "e", "s", stats.Difference(0.1, 0.0, 0.2, q, 5, 5), math.nan)
             for q in (0.01, 0.04, 0.03)]
    assert [x.p_holm for x in protocol.holm(tests)] == pytest.approx([0.03, 0.06, 0.06])
    assert tests[0].claimed and not tests[1].claimed
    # a run that never reaches 90 % counts at its end plus one evaluation interval; one that does, at its first step
    never = curves.Curve(np.array([0, 25, 50]), np.array([0.0, 0.5, 0.8]), np.zeros(3), np.zeros(3))
    assert protocol.censored_time_to_90(never, 25) == 75
    assert protocol.censored_time_to_90(curves.Curve(np.array([0, 25]), np.array([0.0, 0.95]), np.zeros(2), np.zeros(2)),
                                        25) == 25
    text = report.render(r, [])
    assert "## Pre-registered comparisons" in text and "| sac-elite − sac | 3 v 3 | +0.50 [" in text
    assert "`sac` avx2 4, avx512 2" in text
    # a study without the keys has no such section
    study = json.loads((out / "study.json").read_text())
    del study["comparisons"]
    (out / "study.json").write_text(json.dumps(study))
    assert "## Pre-registered comparisons" not in report.render(report.study_result(out), [])


COMMITTED_STUDIES = sorted(p.parent.name for p in (pathlib.Path(__file__).parent.parent / "docs" / "data").glob("*/report.md"))


@pytest.mark.slow
@pytest.mark.parametrize("study", COMMITTED_STUDIES)
def test_every_committed_report_regenerates_identically(study, tmp_path):
    # the reports docs/ quotes are what today's code computes from the committed raw metrics, byte for byte
    import shutil

    src = pathlib.Path(__file__).parent.parent / "docs" / "data" / study
    shutil.copytree(src, tmp_path / study)
    r = run_cli("report", str(tmp_path / study), timeout=600)
    assert r.returncode == 0, r.stderr
    for name in ("report.md", "report.json"):
        assert (tmp_path / study / name).read_bytes() == (src / name).read_bytes(), f"{study}/{name} differs"


def test_the_committed_studies_are_found():
    assert {"sequence-quick", "sequence-solved", "fidelity", "fidelity-full"} <= set(COMMITTED_STUDIES)
