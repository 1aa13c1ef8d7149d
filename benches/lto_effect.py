"""What cross-crate thin LTO buys at run time: the env's single-thread step rate (env/examples/speed.rs) and Rust SAC's
training rate (`rapierworld train`, 2 x 64, 8 000 env steps on drawer-close), each built in the release profile and in
the release profile with thin LTO (through cargo's --config, so no second profile lives in Cargo.toml), run
interleaved, REPS times each. Writes JSON (machine, commit, every measurement, medians) to OUT.

    python benches/lto_effect.py docs/data/benchmarks/lto/lto_effect.json [REPS]
"""

from __future__ import annotations

import json
import pathlib
import platform
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parent.parent
THIN_LTO = ["--config", 'profile.thinlto.inherits="release"', "--config", 'profile.thinlto.lto="thin"']
BUILDS = {"release": ["--release"], "thin-lto": [*THIN_LTO, "--profile", "thinlto"]}


def cpu() -> str:
    text = pathlib.Path("/proc/cpuinfo").read_text() if pathlib.Path("/proc/cpuinfo").exists() else ""
    field = lambda k: (re.search(rf"^{k}\s*:\s*(.*)$", text, re.M) or [None, "?"])[1]
    return f"{field('model name')} (family {field('cpu family')}, model {field('model')})"


def build(name: str, copies: pathlib.Path) -> dict[str, pathlib.Path]:
    target = ROOT / "target" / ("release" if name == "release" else "thinlto")
    subprocess.run(["cargo", "build", *BUILDS[name], "-p", "rapierworld-env", "--example", "speed"], cwd=ROOT, check=True)
    subprocess.run(["cargo", "build", *BUILDS[name], "-p", "rapierworld-agents", "--bin", "rapierworld"], cwd=ROOT,
                   check=True)
    out = {}
    for binary in ("examples/speed", "rapierworld"):
        dst = copies / f"{name}-{pathlib.Path(binary).name}"
        shutil.copy(target / binary, dst)
        out[pathlib.Path(binary).name] = dst
    return out


def env_rates(speed: pathlib.Path) -> dict[str, float]:
    r = subprocess.run([str(speed), "--json", "2000", "5"], capture_output=True, text=True, check=True)
    return {task: v["steps_per_s"] for task, v in json.loads(r.stdout).items()}


def train_rate(cli: pathlib.Path, out: pathlib.Path) -> float:
    shutil.rmtree(out, ignore_errors=True)
    t0 = time.perf_counter()
    subprocess.run([str(cli), "train", "--agent", "sac", "--task", "drawer-close", "--steps", "8000", "--seed", "0",
                    "--out", str(out), "--net-arch", "64,64", "--learning-starts", "1000", "--eval-every", "8000",
                    "--eval-episodes", "1", "--checkpoint-every", "8000"], capture_output=True, check=True,
                   env={"RAYON_NUM_THREADS": "1", "PATH": "/usr/bin:/bin"})
    return 8000 / (time.perf_counter() - t0)


def main() -> None:
    out_path = pathlib.Path(sys.argv[1])
    reps = int(sys.argv[2]) if len(sys.argv) > 2 else 3
    commit = subprocess.run(["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True, text=True).stdout.strip()
    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        binaries = {name: build(name, tmp) for name in BUILDS}
        runs = []
        for rep in range(reps):
            for name, b in binaries.items():
                runs.append(dict(rep=rep, build=name, env_steps_per_s=env_rates(b["speed"]),
                                 train_env_steps_per_s=train_rate(b["rapierworld"], tmp / "run")))
    medians = {}
    for name in BUILDS:
        mine = [r for r in runs if r["build"] == name]
        medians[name] = dict(env_steps_per_s={t: statistics.median(r["env_steps_per_s"][t] for r in mine)
                                              for t in mine[0]["env_steps_per_s"]},
                             train_env_steps_per_s=statistics.median(r["train_env_steps_per_s"] for r in mine))
    ratio = dict(env={t: medians["thin-lto"]["env_steps_per_s"][t] / medians["release"]["env_steps_per_s"][t]
                      for t in medians["release"]["env_steps_per_s"]},
                 train=medians["thin-lto"]["train_env_steps_per_s"] / medians["release"]["train_env_steps_per_s"])
    record = dict(machine=dict(cpu=cpu(), cores=len(__import__("os").sched_getaffinity(0)), python=platform.python_version()),
                  commit=commit, reps=reps, runs=runs, medians=medians, thin_lto_over_release=ratio)
    out_path.write_text(json.dumps(record, indent=1) + "\n")
    print(json.dumps(ratio, indent=1))


if __name__ == "__main__":
    main()
