"""The Rust agents from Python: training (GIL released), outputs, policies, errors."""

from __future__ import annotations

import csv
import json
import threading

import numpy as np
import pytest

import rapierworld
from rapierworld import agents

SMALL = dict(hidden=64, layers=2, batch_size=32, learning_starts=100)
CSV_COLUMNS = ["step", "wall_s", "episodes", "train_return", "eval_return", "eval_success_rate", "eval_first_success",
               "agent", "task", "phase", "policy"]


def test_train_sac_writes_outputs_and_the_policy_acts(tmp_path):
    s = agents.train("sac", "drawer-open", 600, 1, tmp_path, module="reach", sac=SMALL, eval_every=300,
                     eval_episodes=1, progress=False)
    assert s["agent"] == "sac" and s["env_steps"] == 600 and s["module"] == "reach"
    for f in ("metrics.csv", "summary.json", "config.json", "checkpoint.safetensors", "policy.safetensors"):
        assert (tmp_path / f).is_file(), f
    with open(tmp_path / "metrics.csv") as f:
        rows = list(csv.DictReader(f))
    assert list(rows[0]) == CSV_COLUMNS
    assert [int(r["step"]) for r in rows] == [0, 300, 600]
    assert json.loads((tmp_path / "summary.json").read_text()) == s
    # summary numbers are the CSV's: recompute the initial and asymptotic success from the rows
    succ = [float(r["eval_success_rate"]) for r in rows]
    assert s["success"]["initial"] == succ[0]
    assert s["success"]["asymptotic"] == pytest.approx(sum(succ) / 3)
    p = agents.load_policy(tmp_path / "policy.safetensors")
    env = rapierworld.RapierWorldEnv("drawer-open", module="reach")
    obs, _ = env.reset(seed=0)
    a = p.act(obs)
    assert a.dtype == np.float32 and a.shape == (4,) and np.all(np.abs(a) < 1)
    assert np.array_equal(a, p.act(obs))  # deterministic
    r = p.evaluate(episodes=2)
    assert set(r) >= {"success_rate", "mean_return", "returns"} and len(r["returns"]) == 2
    assert p.header["algorithm"] == "sac" and p.header["config"]["hidden"] == 64


def test_training_releases_the_gil(tmp_path):
    done = threading.Event()
    result = {}

    def work():
        result["s"] = agents.train("sac", "window-close", 800, 0, tmp_path, module="reach", sac=SMALL,
                                   eval_every=800, eval_episodes=1, progress=False)
        done.set()

    t = threading.Thread(target=work)
    t.start()
    ticks = 0
    while not done.is_set():
        ticks += 1
    t.join()
    assert result["s"]["env_steps"] == 800
    # with the GIL held for the whole call this loop could not have run meanwhile
    assert ticks > 10_000, ticks


def test_presets_and_configs():
    assert agents.sac_config()["hidden"] == 256 and agents.sac_config()["layers"] == 2
    paper = agents.sac_config("paper")
    assert (paper["layers"], paper["learning_rate"], paper["gamma"]) == (3, 1e-3, 0.98)
    assert agents.hasac_config()["tasks"] == ["window-open", "window-close", "drawer-open", "drawer-close"]
    # transfer options: partial overrides merge into the defaults, unknown ones are refused
    h = agents.hasac_config(transfer=dict(critic_warmup_steps=7))
    assert h["transfer"]["critic_warmup_steps"] == 7 and h["transfer"]["skip_random_warmup"] is True
    assert agents.hasac_config(hyper_actors=False)["hyper_actors"] is False
    with pytest.raises(ValueError, match="unknown HASAC transfer option"):
        agents.hasac_config(transfer=dict(warmup=1))


def test_bad_arguments_raise_clear_errors(tmp_path):
    with pytest.raises(ValueError, match="unknown agent"):
        agents.train("ppo", "drawer-open", 10, 0, tmp_path)
    with pytest.raises(ValueError, match="steps"):
        agents.train("sac", "drawer-open", 0, 0, tmp_path)
    with pytest.raises(ValueError, match="unknown SAC option"):
        agents.train("sac", "drawer-open", 10, 0, tmp_path, sac=dict(hiden=64))
    with pytest.raises(ValueError, match="unknown task"):
        agents.train("sac", "door-open", 10, 0, tmp_path, sac=SMALL)
    with pytest.raises(ValueError, match="not built in"):
        agents.train("sac", "drawer-open", 10, 0, tmp_path, sac=dict(hidden=100))
    with pytest.raises(ValueError, match="unknown preset"):
        agents.train("sac", "drawer-open", 10, 0, tmp_path, preset="huge")
    bad = tmp_path / "bad.safetensors"
    bad.write_bytes(b"\x00" * 64)
    with pytest.raises(ValueError, match="corrupt"):
        agents.load_policy(bad)
    with pytest.raises(OSError):
        agents.load_policy(tmp_path / "missing.safetensors")


def test_policy_rejects_bad_observations(tmp_path):
    agents.train("sac", "drawer-open", 150, 0, tmp_path, sac=SMALL, eval_every=150, eval_episodes=1, progress=False)
    p = agents.load_policy(tmp_path / "policy.safetensors")
    with pytest.raises(ValueError, match="shape"):
        p.act(np.zeros(10))
    with pytest.raises(ValueError, match="not finite"):
        p.act(np.full(39, np.nan))
