"""The Rust agents from Python: training (GIL released), outputs, policies, errors."""

from __future__ import annotations

import csv
import json
import pathlib
import subprocess

import numpy as np
import pytest
from conftest import GIL_STALL_S, longest_main_thread_stall

import rapierworld
from rapierworld import agents

SMALL = dict(net_arch=[64, 64], batch_size=32, learning_starts=100)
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
    assert p.header["algorithm"] == "sac" and p.header["config"]["net_arch"] == [64, 64]


def test_the_finger_model_of_a_run_is_recorded_and_its_policy_evaluates_on_it(tmp_path):
    agents.train("sac", "drawer-open", 600, 1, tmp_path, sac=SMALL, eval_every=300, eval_episodes=1, progress=False,
                 fingers="contact-driven")
    assert json.loads((tmp_path / "config.json").read_text())["spec"]["fingers"] == "contact-driven"
    p = agents.load_policy(tmp_path / "policy.safetensors")
    assert p.header["fingers"] == "contact-driven"
    # evaluate() replays the policy on the physics it trained on: the same returns as a replay by hand on the
    # contact-driven env (start seeds EVAL_SEED + k, deterministic actions)
    returns = []
    for k in range(2):
        env = rapierworld.RapierWorldEnv("drawer-open", fingers="contact-driven")
        obs, _ = env.reset(seed=rapierworld._native.EVAL_SEED + k)
        total = 0.0
        for _ in range(500):
            obs, reward, _, truncated, _ = env.step(p.act(obs))
            total += reward
        returns.append(total)
    assert p.evaluate(episodes=2)["returns"] == pytest.approx(returns, rel=1e-9)
    with pytest.raises(rapierworld.InvalidArgument, match="unknown finger model 'soft'"):
        agents.train("sac", "drawer-open", 600, 1, tmp_path / "bad", sac=SMALL, progress=False, fingers="soft")


def test_the_gil_measurement_fails_on_a_gil_holding_call():
    # the negative control: a native call that spins 1.5 s without releasing the GIL
    duration, stall = longest_main_thread_stall(lambda: rapierworld._native._hold_gil_for_test(1.5))
    assert duration >= 1.5
    assert stall > 0.9 * duration > GIL_STALL_S, (duration, stall)


@pytest.mark.slow
def test_training_releases_the_gil(tmp_path):
    result = {}

    def work():
        # long enough to tell on an idle machine too: 8 000 steps took 0.82 s on this one (2026-12-15)
        result["s"] = agents.train("sac", "window-close", 30_000, 0, tmp_path, module="reach", sac=SMALL,
                                   eval_every=30_000, eval_episodes=1, progress=False)

    duration, stall = longest_main_thread_stall(work)
    assert result["s"]["env_steps"] == 30_000
    assert duration > 4 * GIL_STALL_S, f"the call ({duration:.2f} s) is too short to tell"
    # with the GIL held for the whole call this thread would have stalled for all of it
    assert stall < GIL_STALL_S, f"the main thread stalled {stall:.3f} s during a {duration:.2f} s training call"


def test_bf16_precision_trains_and_keeps_fp32_checkpoints(tmp_path):
    sac = dict(SMALL, precision="bf16")
    run = lambda out: agents.train("sac", "drawer-close", 600, 0, out, sac=sac, eval_every=300,  # noqa: E731
                                   eval_episodes=1, progress=False)
    if not _bf16_available(tmp_path / "probe"):
        # a machine without AMX: refused before the first step, with the reason
        with pytest.raises(ValueError, match="precision bf16 is not available here.*fp32"):
            run(tmp_path)
        return
    s = run(tmp_path)
    assert s["config"]["precision"] == "bf16" and s["env_steps"] == 600
    p = agents.load_policy(tmp_path / "checkpoint.safetensors")  # fp32 tensors: loads like any checkpoint
    assert p.header["config"]["precision"] == "bf16"
    a = p.act(np.zeros(39, np.float32))
    assert a.dtype == np.float32 and np.all(np.isfinite(a))
    # an fp32 config says nothing about precision in its files (they read as before bf16 existed)
    agents.train("sac", "drawer-close", 300, 0, tmp_path / "fp32", sac=SMALL, eval_every=300, eval_episodes=1,
                 progress=False)
    assert "precision" not in json.loads((tmp_path / "fp32" / "config.json").read_text())["sac"]
    with pytest.raises(ValueError, match="fp16"):
        agents.train("sac", "drawer-close", 300, 0, tmp_path / "x", sac=dict(precision="fp16"), progress=False)


def _bf16_available(out) -> bool:
    try:
        agents.check("sac", "drawer-close", 100, 0, out, sac=dict(SMALL, precision="bf16"))
    except ValueError:
        return False
    return True


def test_presets_and_configs():
    assert agents.sac_config()["net_arch"] == [256, 256]
    paper = agents.sac_config("paper")
    assert (paper["net_arch"], paper["learning_rate"], paper["gamma"]) == ([256, 256, 256], 1e-3, 0.98)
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
    with pytest.raises(ValueError, match="net_arch must list"):
        agents.train("sac", "drawer-open", 10, 0, tmp_path, sac=dict(net_arch=[]))
    with pytest.raises(ValueError, match="net_arch must be a list"):
        agents.train("sac", "drawer-open", 10, 0, tmp_path, net_arch="400,300")
    with pytest.raises(ValueError, match="unknown SAC option"):
        agents.train("sac", "drawer-open", 10, 0, tmp_path, sac=dict(hidden=100))
    with pytest.raises(ValueError, match="unknown preset"):
        agents.train("sac", "drawer-open", 10, 0, tmp_path, preset="huge")
    bad = tmp_path / "bad.safetensors"
    bad.write_bytes(b"\x00" * 64)
    with pytest.raises(ValueError, match="corrupt"):
        agents.load_policy(bad)
    with pytest.raises(OSError):
        agents.load_policy(tmp_path / "missing.safetensors")


def test_a_repeated_train_is_refused_unless_overwrite(tmp_path):
    args = ("sac", "drawer-open", 300, 0, tmp_path)
    kw = dict(sac=SMALL, eval_every=150, eval_episodes=1, progress=False)
    agents.train(*args, **kw)
    before = {p.name: p.read_bytes() for p in tmp_path.iterdir() if p.is_file()}
    with pytest.raises(ValueError, match="already holds a run.*resume=True.*overwrite=True.*nothing was changed"):
        agents.train("sac", "drawer-open", 150, 0, tmp_path, **kw)
    assert {p.name: p.read_bytes() for p in tmp_path.iterdir() if p.is_file()} == before
    s = agents.train("sac", "drawer-open", 150, 0, tmp_path, overwrite=True, **kw)
    assert s["env_steps"] == 150
    assert (tmp_path / "metrics.csv").read_text().count("\n") == 3  # header, step 0, step 150


def test_policy_rejects_bad_observations(tmp_path):
    agents.train("sac", "drawer-open", 150, 0, tmp_path, sac=SMALL, eval_every=150, eval_episodes=1, progress=False)
    p = agents.load_policy(tmp_path / "policy.safetensors")
    with pytest.raises(ValueError, match="shape"):
        p.act(np.zeros(10))
    with pytest.raises(ValueError, match="not finite"):
        p.act(np.full(39, np.nan))


def test_any_net_arch_trains_and_round_trips(tmp_path):
    # stable-baselines3's net_arch through Python: a non-square and a three-layer shape
    for arch in ([400, 300], [256, 256, 256]):
        out = tmp_path / "-".join(map(str, arch))
        s = agents.train("sac", "drawer-close", 300, 0, out, net_arch=arch, eval_every=300, eval_episodes=1,
                         progress=False, sac=dict(batch_size=32, learning_starts=100))
        assert s["config"]["net_arch"] == arch and s["env_steps"] == 300
        p = agents.load_policy(out / "policy.safetensors")
        assert p.header["config"]["net_arch"] == arch
        obs = np.linspace(-1, 1, 39, dtype=np.float32)
        assert np.array_equal(p.act(obs), agents.load_policy(out / "checkpoint.safetensors").act(obs))


def test_the_build_records_the_commit_it_was_made_from():
    # run.json's machine.code: the commit of the code that ran and whether it had uncommitted changes (bindings/build.rs)
    root = pathlib.Path(__file__).resolve().parent.parent
    git = lambda *args: subprocess.run(["git", *args], cwd=root, capture_output=True, text=True)
    commit, dirty = rapierworld.BUILD["commit"], rapierworld.BUILD["dirty"]
    if git("rev-parse", "HEAD").returncode != 0:  # not a git checkout: built without git
        assert (commit, dirty) == ("unknown", None)
        return
    assert git("cat-file", "-e", f"{commit}^{{commit}}").returncode == 0, f"{commit} is no commit of this repository"
    if dirty is False:
        # the installed build is that commit's code, and the tree's code is still that (the wheel is rebuilt on change)
        code = ["env/src", "agents/src", "bindings/src", "bindings/python", "bindings/build.rs", "Cargo.toml", "Cargo.lock",
                "env/Cargo.toml", "agents/Cargo.toml", "bindings/Cargo.toml", "bindings/pyproject.toml"]
        assert git("diff", "--quiet", commit, "--", *code).returncode == 0, f"the code differs from {commit}'s"
    else:
        assert dirty is True
