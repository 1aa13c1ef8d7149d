"""The paired ratios (thin LTO over release, per rep) of lto_effect.json: median and range per measure.

    python docs/data/benchmarks/lto/paired.py
"""

import json
import pathlib
import statistics

record = json.loads((pathlib.Path(__file__).parent / "lto_effect.json").read_text())
reps = [{r["build"]: r for r in record["runs"] if r["rep"] == rep} for rep in range(record["reps"])]
measures = {"Rust SAC training, env steps/s": lambda r: r["train_env_steps_per_s"]}
measures.update({f"env step, {t}": (lambda r, t=t: r["env_steps_per_s"][t]) for t in record["runs"][0]["env_steps_per_s"]})
print("| measure | median of the paired ratios | range |\n|---|---|---|")
for name, value in measures.items():
    ratios = [value(p["thin-lto"]) / value(p["release"]) for p in reps]
    print(f"| {name} | {statistics.median(ratios):.2f} | {min(ratios):.2f}–{max(ratios):.2f} |")
