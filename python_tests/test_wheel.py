"""The wheel installs and works without Rust: `make wheel`'s wheel (abi3, manylinux) goes into a new virtual environment
whose PATH has no cargo, which then runs a Gymnasium episode, the vector env and a short Rust SAC ``learn``."""

from __future__ import annotations

import os
import pathlib
import shutil
import subprocess
import sys

import pytest
from conftest import REQUIRE_ALL

WHEELS = pathlib.Path(__file__).parent.parent / "target" / "wheels"

# What a user who has only Python does first, run by the new environment's interpreter.
USER_SCRIPT = """
import pathlib, shutil, sys
import gymnasium as gym
import numpy as np
import rapierworld
from rapierworld.agents import SAC

assert shutil.which("cargo") is None, shutil.which("cargo")
native = pathlib.Path(rapierworld._native.__file__)
assert pathlib.Path(sys.prefix) in native.parents and ".abi3." in native.name, native

env = gym.make("RapierWorld/drawer-open-v3")
obs, info = env.reset(seed=0)
for _ in range(500):
    obs, reward, terminated, truncated, info = env.step(rapierworld.scripted_action("drawer-open", obs))
    if terminated or truncated:
        break
assert info["success"] == 1.0, info

venv = gym.make_vec("RapierWorld/window-open-v3", num_envs=4, vectorization_mode="vector_entry_point")
obs, _ = venv.reset(seed=0)
for _ in range(20):
    obs, reward, terminated, truncated, _ = venv.step(venv.action_space.sample())
assert obs.shape == (4, 39) and np.isfinite(obs).all() and reward.shape == (4,)

model = SAC("MlpPolicy", gym.make("RapierWorld/drawer-close-v3"), net_arch=[16, 16], batch_size=16, learning_starts=50,
            eval_freq=200, n_eval_episodes=1, seed=0, out="sac-run")
model.learn(400)
action, _ = model.predict(obs[0], deterministic=True)
assert action.shape == (4,) and model.summary["env_steps"] == 400
print("the wheel works without Rust")
"""


def wheel() -> pathlib.Path | None:
    found = sorted(WHEELS.glob("rapierworld-*.whl"))
    return found[-1] if found else None


def path_without_rust(venv_bin: pathlib.Path) -> str:
    """The new environment's bin, then every directory of PATH that holds neither cargo nor rustc."""
    dirs = [d for d in os.environ.get("PATH", "").split(os.pathsep)
            if d and not any(os.path.exists(os.path.join(d, tool)) for tool in ("cargo", "rustc"))]
    return os.pathsep.join([str(venv_bin), *dirs])


@pytest.mark.slow
def test_the_wheel_installs_and_runs_without_rust(tmp_path):
    whl = wheel()
    if whl is None:
        message = f"no wheel in {WHEELS}: `make wheel` builds it"
        if REQUIRE_ALL:
            pytest.fail(message)
        pytest.skip(message)
    assert "-abi3-" in whl.name, whl.name  # one wheel for every CPython >= 3.10
    if sys.platform == "linux":
        assert "manylinux" in whl.name, whl.name
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True, timeout=120)
    env = {k: v for k, v in os.environ.items() if not k.startswith(("CARGO", "RUSTUP", "VIRTUAL_ENV", "PYTHON"))}
    env["PATH"] = path_without_rust(venv / "bin")
    assert shutil.which("cargo", path=env["PATH"]) is None
    python = str(venv / "bin" / "python")
    pip = subprocess.run([python, "-m", "pip", "install", "-q", str(whl)], capture_output=True, text=True, env=env,
                         timeout=600)
    assert pip.returncode == 0, pip.stdout + pip.stderr
    run = subprocess.run([python, "-c", USER_SCRIPT], capture_output=True, text=True, env=env, cwd=tmp_path,
                         timeout=600)
    assert run.returncode == 0, run.stdout + run.stderr
    assert "the wheel works without Rust" in run.stdout
