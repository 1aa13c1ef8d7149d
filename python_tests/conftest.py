"""Shared helpers for the Python tests of the `rapierworld` package."""

from __future__ import annotations

import importlib
import os
import pathlib
import threading
import time

import gymnasium as gym
import numpy as np
import pytest

import rapierworld

DATA = pathlib.Path(__file__).parent / "data"
GOLDEN = pathlib.Path(__file__).parent.parent / "env" / "tests" / "data" / "golden_trajectories.txt"
TASKS = rapierworld.TASKS
MODULES = (None, "reach", "pull-lever")
#: Set by `make test-python` (so under CI): every test requirement must be installed, and a test module whose package
#: is missing fails instead of being skipped.
REQUIRE_ALL = os.environ.get("RAPIERWORLD_TEST_REQUIRE_ALL") == "1"


def smoke_runs() -> int:
    """The smoke preset's runs: every RapierWorld agent x its seeds on drawer-open."""
    from rapierworld.compare.presets import PRESETS

    return len(PRESETS["smoke"]["agents"]) * PRESETS["smoke"]["seeds"]


#: The test lanes (README.md, "For contributors"): `make check` runs the tests with none of these markers, `make test`
#: runs them all.
MARKERS = {
    "slow": "trains, runs a study or a subprocess for more than a few seconds (make test runs it, make check does not)",
    "ray": "starts a real Ray cluster on 127.0.0.1 (make test runs it, make check does not)",
    "mujoco": "runs MuJoCo Meta-World beside RapierWorld (make test runs it, make check does not)",
}
#: A test that uses one of these fixtures pays for what the fixture runs, so it gets the fixture's marker.
FIXTURE_MARKERS = {"smoke_results": "slow", "results": "slow", "sequence": "slow", "cluster": "ray"}


def pytest_configure(config):
    for name, doc in MARKERS.items():
        config.addinivalue_line("markers", f"{name}: {doc}")


def pytest_collection_modifyitems(config, items):
    for item in items:
        for fixture, marker in FIXTURE_MARKERS.items():
            if fixture in getattr(item, "fixturenames", ()):
                item.add_marker(marker)


def requirement(name: str):
    """The package ``name``, one of the test requirements (bindings/pyproject.toml, ``test``): a test module that
    needs it is skipped where it is missing, except under REQUIRE_ALL, where the ImportError fails it."""
    if REQUIRE_ALL:
        return importlib.import_module(name)
    return pytest.importorskip(name, reason=f"{name} is part of the test requirements")


def golden_action(t: int) -> np.ndarray:
    """Action t of the golden sequence (env/tests/golden.rs), computed in float32."""
    k = np.array([(t * 7 + j * 13) % 21 for j in range(4)], dtype=np.float32)
    return k / np.float32(10.0) - np.float32(1.0)


class Fnv:
    """FNV-1a 64, as env/tests/golden.rs computes it."""

    def __init__(self) -> None:
        self.h = 0xCBF29CE484222325

    def eat(self, data: bytes) -> None:
        h = self.h
        for b in data:
            h = ((h ^ b) * 0x100000001B3) & 0xFFFFFFFFFFFFFFFF
        self.h = h


def random_actions(n: int, seed: int, scale: float = 1.0) -> np.ndarray:
    return (np.random.default_rng(seed).uniform(-scale, scale, size=(n, 4))).astype(np.float32)


@pytest.fixture(params=TASKS)
def task(request) -> str:
    return request.param


def make(task: str, **kwargs) -> gym.Env:
    return gym.make(rapierworld.env_id(task), **kwargs)


@pytest.fixture(scope="session")
def smoke_results(tmp_path_factory):
    """The comparison's smoke preset run once with the local backend (test_compare.py, and test_ray.py's reference)."""
    import subprocess
    import sys

    out = tmp_path_factory.mktemp("smoke")
    r = subprocess.run([sys.executable, "-m", "rapierworld.compare", "run", "--preset", "smoke", "--out", str(out),
                        "--jobs", "2"], capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, r.stdout + r.stderr
    assert f"{smoke_runs()} runs (0 already complete)" in r.stdout and "estimated" in r.stdout and "ETA" in r.stdout
    return out


def longest_main_thread_stall(call) -> tuple[float, float]:
    """Runs ``call`` on a worker thread while this thread spins; returns (the call's duration, the longest
    stretch in which this thread did not run). A call that holds the GIL stalls this thread for its whole
    duration; one that releases it leaves only scheduling hiccups."""
    done = threading.Event()
    span = {}

    def work():
        span["t0"] = time.perf_counter()
        call()
        span["t1"] = time.perf_counter()
        done.set()

    last = time.perf_counter()
    stall = 0.0
    t = threading.Thread(target=work)
    t.start()
    while True:
        now = time.perf_counter()
        stall, last = max(stall, now - last), now
        if done.is_set():
            break
    t.join()
    return span["t1"] - span["t0"], stall


# A stall longer than this while a call runs means the call held the GIL (scheduling noise on the 2-core
# CI machine, with training on both cores, stays below ~50 ms).
GIL_STALL_S = 0.25
