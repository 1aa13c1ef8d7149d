"""The comparison pipeline end to end on the smoke preset: runs, CSV schema, plots, report numbers."""

from __future__ import annotations

import csv
import json
import subprocess
import sys

import numpy as np
import pytest

from rapierworld import compare

PNG = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    out = tmp_path_factory.mktemp("smoke")
    r = subprocess.run([sys.executable, "-m", "rapierworld.compare", "run", "--preset", "smoke", "--out", str(out),
                        "--jobs", "2"], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "6 runs (0 already complete)" in r.stdout and "estimated" in r.stdout
    rep = subprocess.run([sys.executable, "-m", "rapierworld.compare", "report", str(out)],
                         capture_output=True, text=True, timeout=300)
    assert rep.returncode == 0, rep.stdout + rep.stderr
    return out


def rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def test_every_run_logs_the_common_schema_and_records_its_setup(results):
    for agent in ("sb3", "sac", "hasac"):
        for seed in (0, 1):
            d = results / "drawer-open" / agent / f"seed{seed}"
            with open(d / "metrics.csv", newline="") as f:
                assert next(csv.reader(f)) == compare.CSV_COLUMNS
            rs = rows(d / "metrics.csv")
            assert rs[0]["step"] == "0" and rs[-1]["step"] == "1500"
            assert all(0 <= float(r["eval_success_rate"]) <= 1 for r in rs)
            run = json.loads((d / "run.json").read_text())
            assert run["complete"] and run["seed"] == seed and run["steps"] == 1500
            assert run["sac"]["hidden"] == 64 and "rapierworld" in run["machine"]
    # the same evaluation schedule for SAC and stable-baselines3
    assert [r["step"] for r in rows(results / "drawer-open/sb3/seed0/metrics.csv")] == \
        [r["step"] for r in rows(results / "drawer-open/sac/seed0/metrics.csv")] == ["0", "500", "1000", "1500"]


def test_plots_are_non_empty_pngs(results):
    pngs = sorted((results / "plots").glob("*.png"))
    assert {p.name for p in pngs} == {"drawer-open_success.png", "drawer-open_return.png", "success_bars.png"}
    for p in pngs:
        data = p.read_bytes()
        assert data[:8] == PNG and len(data) > 5000


def test_report_tables_hold_numbers_computed_from_the_csvs(results):
    report = (results / "report.md").read_text()
    # recompute the Table 2 row of Rust SAC: per run the mean evaluation return, then mean/std/max/min over seeds
    per_run = [np.mean([float(r["eval_return"]) for r in rows(results / f"drawer-open/sac/seed{s}/metrics.csv")])
               for s in (0, 1)]
    expected = f"| sac | 2 | {np.mean(per_run):.2f} | {np.std(per_run):.2f} | {max(per_run):.2f} | {min(per_run):.2f} |"
    assert expected in report, expected
    # final success of stable-baselines3 (mean over seeds) as the report prints it
    final = [float(rows(results / f"drawer-open/sb3/seed{s}/metrics.csv")[-1]["eval_success_rate"]) for s in (0, 1)]
    assert f"| sb3 | {np.mean(final):.2f} |" in report
    for section in ("Transfer metrics", "HASAC's output policies", "hyper_actor_task:drawer-open", "IQM"):
        assert section in report


def test_run_skips_complete_runs_and_rejects_unknown_agents(results):
    r = subprocess.run([sys.executable, "-m", "rapierworld.compare", "run", "--preset", "smoke", "--out", str(results)],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0 and "6 already complete" in r.stdout
    bad = subprocess.run([sys.executable, "-m", "rapierworld.compare", "run", "--agents", "ppo", "--out",
                          str(results)], capture_output=True, text=True, timeout=60)
    assert bad.returncode == 2 and "unknown agent" in bad.stderr


def test_statistics_helpers():
    assert compare.iqm([0, 1, 2, 3, 4, 5, 6, 100]) == pytest.approx(np.mean([2, 3, 4, 5]))
    lo, hi = compare.bootstrap_ci([1.0, 2.0, 3.0, 4.0])
    assert 1.0 <= lo < 2.5 < hi <= 4.0
    assert compare.area(np.array([0, 10]), np.array([0.0, 1.0])) == 5.0
