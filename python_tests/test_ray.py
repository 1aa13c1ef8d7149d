"""The Ray backend (docs/reference/distributed.md) on a real local Ray cluster bound to 127.0.0.1 (``ray start --head``, 2 CPUs,
no dashboard): the smoke preset through ``--address`` gives the local backend's metrics.csv numbers for the same seeds;
a run whose worker is killed while it trains is retried, resumes from its checkpoint (attempts.jsonl and the driver's
log say so) and ends with every evaluation exactly once. The cluster is stopped at the end, also when a test fails, and
only it: another Ray cluster on the machine keeps running."""

from __future__ import annotations

import csv
import json
import os
import pathlib
import secrets
import shutil
import signal
import socket
import subprocess
import sys
import time

import pytest
from conftest import requirement, smoke_runs

pytestmark = [pytest.mark.ray]

requirement("ray")

RAY = pathlib.Path(sys.executable).with_name("ray")


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


ENV: dict[str, str] = {}  # the cluster's environment, for the drivers too (set by the cluster fixture)


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    """A head node with 2 CPUs and no dashboard, every port on 127.0.0.1, token authentication on (docs/reference/distributed.md,
    Security); its address."""
    port = free_port()
    temp = tmp_path_factory.mktemp("ray")
    token = temp / "auth_token"
    token.write_text(secrets.token_hex(32))
    token.chmod(0o600)
    ENV.update(os.environ, RAY_USAGE_STATS_ENABLED="0", RAY_AUTH_MODE="token", RAY_AUTH_TOKEN_PATH=str(token),
               # without it Ray replaces 127.0.0.1 by the machine's outward address and listens on every interface
               RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER="0")
    # --block keeps `ray start` in the foreground as the owner of this cluster's processes: SIGTERM to it stops this
    # cluster alone (`ray stop` would stop every Ray cluster of the user on the machine: a study's, another test run's)
    head = subprocess.Popen([str(RAY), "start", "--head", "--block", "--num-cpus", "2", "--include-dashboard=false",
                             "--node-ip-address", "127.0.0.1", "--port", str(port), "--disable-usage-stats",
                             f"--temp-dir={temp}"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=ENV)
    try:
        started, out = wait_for_line(head, "Ray runtime started", timeout=180)
        assert started, out
        yield f"127.0.0.1:{port}"
    finally:
        head.terminate()
        try:
            head.wait(timeout=120)
        except subprocess.TimeoutExpired:
            head.kill()
            head.wait()


def wait_for_line(proc: subprocess.Popen, marker: str, timeout: float) -> tuple[bool, str]:
    """Reads ``proc``'s output until a line holds ``marker`` (True), or the process ends or ``timeout`` s pass
    (False); returns that and what was read. Later output is drained on a thread so that the process never blocks on
    a full pipe."""
    import threading

    lines: list[str] = []
    found = threading.Event()

    def read():
        for line in proc.stdout:
            lines.append(line)
            if marker in line:
                found.set()
        found.set()  # end of output: the process ended

    threading.Thread(target=read, daemon=True).start()
    found.wait(timeout)
    text = "".join(lines)
    return marker in text, text


def run_cli(*args, timeout=900):
    return subprocess.run([sys.executable, "-m", "rapierworld.compare", *args], capture_output=True, text=True,
                          timeout=timeout, env=ENV or None)


def rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def without_wall(rs):
    return [{k: v for k, v in r.items() if k != "wall_s"} for r in rs]


def kill_worker_once(agent: str, steps: int, out: pathlib.Path, cluster: str, marker: str):
    """Runs one smoke-preset run of ``agent`` on the cluster, SIGKILLs its worker as soon as ``marker`` (a resume
    file) has reached the driver's copy, and waits for the study to end; returns (run dir, driver log, killed pid)."""
    cmd = [sys.executable, "-m", "rapierworld.compare", "run", "--preset", "smoke", "--agents", agent, "--seeds", "1",
           "--steps", str(steps), "--out", str(out), "--backend", "ray", "--address", cluster]
    driver = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=ENV)
    run = out / "drawer-open" / agent / "seed0"
    try:
        deadline = time.time() + 300
        while not (run / marker).exists():
            assert driver.poll() is None and time.time() < deadline, f"the run ended before {marker} reached the driver"
            time.sleep(0.1)
        pid = json.loads((run / "attempts.jsonl").read_text().splitlines()[0])["pid"]
        os.kill(pid, signal.SIGKILL)
        log, _ = driver.communicate(timeout=600)
    finally:
        if driver.poll() is None:
            driver.kill()
    assert driver.returncode == 0, log
    return run, log, pid


def test_cluster_listens_on_loopback_only(cluster):
    ss = subprocess.run(["ss", "-ltnp"], capture_output=True, text=True)
    if ss.returncode != 0:
        pytest.skip("ss is not available")
    ours = [line for line in ss.stdout.splitlines() if "ray" in line or "gcs_server" in line]
    assert any("gcs_server" in line for line in ours) and any("raylet" in line for line in ours), ss.stdout
    for line in ours:
        local = line.split()[3]
        assert local.startswith(("127.0.0.1:", "[::ffff:127.0.0.1]:", "[::1]:")), line


def test_smoke_preset_on_ray_gives_the_local_backends_numbers(cluster, smoke_results, tmp_path):
    out = tmp_path / "ray"
    r = run_cli("run", "--preset", "smoke", "--out", str(out), "--backend", "ray", "--address", cluster)
    assert r.returncode == 0, r.stdout + r.stderr
    n = smoke_runs()
    assert f"{n} runs (0 already complete)" in r.stdout
    assert f"runs {n}/{n} done, 0 running, 0 failed" in r.stdout + r.stderr
    runs = sorted(p.parent for p in out.glob("*/*/seed*/run.json"))
    assert len(runs) == n
    for d in runs:
        rel = d.relative_to(out)
        rec = json.loads((d / "run.json").read_text())
        assert rec["complete"] and rec["backend"] == "ray" and rec["attempts"] == 1
        ours, local = rows(d / "metrics.csv"), rows(smoke_results / rel / "metrics.csv")
        assert list(ours[0]) == list(local[0])
        assert without_wall(ours) == without_wall(local), rel  # same seeds, same numbers
        # the outputs came back to the driver: the final checkpoint or model of every engine
        assert any((d / f).exists() for f in ("policy.safetensors", "sb3_model.zip", "hasac/progress.json")), rel
    # a second start skips every complete run
    again = run_cli("run", "--preset", "smoke", "--out", str(out), "--backend", "ray", "--address", cluster)
    assert again.returncode == 0 and f"{smoke_runs()} already complete" in again.stdout


def test_a_killed_worker_is_retried_and_resumes_from_its_checkpoint(cluster, tmp_path):
    # one Rust SAC run long enough to be killed between its first checkpoint (step 5 000) and its end
    run, log, pid = kill_worker_once("sac", 20000, tmp_path / "fault", cluster, "checkpoint.safetensors")
    attempts = [json.loads(line) for line in (run / "attempts.jsonl").read_text().splitlines()]
    assert len(attempts) == 2 and attempts[0]["resumed_from"] is None and attempts[1]["pid"] != pid
    resumed = attempts[1]["resumed_from"]
    assert resumed in (5000, 10000, 15000), attempts  # a checkpoint step: at most checkpoint_every steps redone
    assert f"resuming from its checkpoint at {resumed} env steps" in log
    assert "(attempt 2, resumed from" in log
    steps = [int(r["step"]) for r in rows(run / "metrics.csv")]
    assert steps == list(range(0, 20001, 500))  # every evaluation exactly once, in order
    rec = json.loads((run / "run.json").read_text())
    assert rec["complete"] and rec["attempts"] == 2 and rec["resumed_from"] == resumed
    assert (run / "policy.safetensors").exists() and (run / "summary.json").exists()


def test_missing_ray_is_a_clear_error(tmp_path):
    # a Python without ray on its path: the package's directory only
    site = pathlib.Path(__import__("rapierworld").__file__).parent.parent
    shadow = tmp_path / "site"
    shadow.mkdir()
    (shadow / "ray.py").write_text("raise ImportError('ray hidden by the test')\n")
    env = dict(os.environ, PYTHONPATH=f"{shadow}{os.pathsep}{site}")
    r = subprocess.run([sys.executable, "-m", "rapierworld.compare", "run", "--preset", "smoke", "--out",
                        str(tmp_path / "x"), "--backend", "ray"], capture_output=True, text=True, env=env, timeout=120)
    assert r.returncode == 2 and 'pip install "./bindings[ray]"' in r.stderr and "Traceback" not in r.stderr
    shutil.rmtree(tmp_path / "x", ignore_errors=True)


def test_sb3_runs_resume_from_their_checkpoint(tmp_path):
    """What a retried stable-baselines3 run does: back to the checkpoint's step, every evaluation once."""
    from rapierworld import agents
    from rapierworld.compare import baseline

    sac = agents.sac_config("sb3", net_arch=[64, 64], learning_starts=100, batch_size=32)
    baseline.sb3_train("drawer-close", 0, 900, sac, 300, 1, tmp_path, checkpoint_every=300)
    full = rows(tmp_path / "metrics.csv")
    assert [r["step"] for r in full] == ["0", "300", "600", "900"]
    assert sorted(p.name for p in tmp_path.glob("sb3_checkpoint-*.zip")) == [
        "sb3_checkpoint-300.zip", "sb3_checkpoint-600.zip", "sb3_checkpoint-900.zip"]
    # as if the worker had died after the checkpoint at 300: the state names it, metrics.csv is ahead of it
    state = json.loads((tmp_path / "sb3_state.json").read_text())
    assert state["checkpoint"] == "sb3_checkpoint-900.zip" and state["step"] == 900
    (tmp_path / "sb3_state.json").write_text(json.dumps(dict(state, step=300, checkpoint="sb3_checkpoint-300.zip")))
    baseline.sb3_train("drawer-close", 0, 900, sac, 300, 1, tmp_path, checkpoint_every=300, resume=True)
    resumed = rows(tmp_path / "metrics.csv")
    assert [r["step"] for r in resumed] == ["0", "300", "600", "900"]  # rows after 300 redone once, none doubled
    assert resumed[:2] == full[:2]  # up to the checkpoint: the first attempt's rows, untouched
    walls = [float(r["wall_s"]) for r in resumed]
    assert walls == sorted(walls)  # the wall clock goes on from the first attempt's
    from stable_baselines3 import SAC

    assert SAC.load(tmp_path / "sb3_model.zip", device="cpu").num_timesteps == 900
    # stopped after its last checkpoint (900 of 900), before its final files: finished from it, nothing retrained
    before = rows(tmp_path / "metrics.csv")
    (tmp_path / "summary.json").unlink()
    summary = baseline.sb3_train("drawer-close", 0, 900, sac, 300, 1, tmp_path, checkpoint_every=300, resume=True)
    assert rows(tmp_path / "metrics.csv") == before
    assert summary["final_eval"]["success_rate"] == float(before[-1]["eval_success_rate"])
    assert json.loads((tmp_path / "summary.json").read_text())["env_steps"] == 900


def test_a_killed_hasac_worker_resumes_at_phase_granularity(cluster, tmp_path):
    # killed once its first phase (reach) is done and on the driver
    run, log, _ = kill_worker_once("hasac", 8000, tmp_path / "hasac-fault", cluster, "hasac/progress.json")
    attempts = [json.loads(line) for line in (run / "attempts.jsonl").read_text().splitlines()]
    assert len(attempts) == 2 and attempts[1]["resumed_from"] >= 1 and attempts[1]["unit"] == "phases done", attempts
    rs = rows(run / "metrics.csv")
    keys = [(r["phase"], r["step"], r["policy"]) for r in rs]
    assert len(keys) == len(set(keys))  # every evaluation once
    grid = {ph: sorted({int(r["step"]) for r in rs if r["phase"] == ph}) for ph in dict.fromkeys(r["phase"] for r in rs)}
    # smoke: 8 000 env steps, eval every 500; modules 2 000 each (a quarter), then the task stage
    assert grid == {"module:reach": list(range(0, 2001, 500)), "module:pull-lever": list(range(2000, 4001, 500)),
                    "task": list(range(4000, 8001, 500))}, grid
    assert json.loads((run / "run.json").read_text())["attempts"] == 2
