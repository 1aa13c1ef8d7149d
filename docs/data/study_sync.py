"""Copies the raw metrics of a study's finished runs into docs/data, for a study that runs over several sittings.

    python docs/data/study_sync.py results/sequence-solved docs/data/sequence-solved

A study trains in an ignored directory (its runs hold checkpoints, which are not committed); this copies study.json
and, of every run whose run.json says complete, its CSV and JSON files (metrics.csv, run.json, summary.json,
config.json, evaluations.json, ...) into the committed directory, so that `python -m rapierworld.compare report DST`
recomputes the report from what is committed. Runs still in flight are left out; running it again adds those that
finished since. It prints what it copied and how many runs are complete.
"""

import json
import pathlib
import shutil
import sys

KEPT = (".csv", ".json", ".jsonl")


def sync(src: pathlib.Path, dst: pathlib.Path) -> tuple[int, int]:
    if not (src / "study.json").exists():
        raise SystemExit(f"{src} holds no study (no study.json)")
    dst.mkdir(parents=True, exist_ok=True)
    shutil.copy2(src / "study.json", dst / "study.json")
    done = total = 0
    for record in sorted(src.glob("**/run.json")):
        total += 1
        run = record.parent
        if not json.loads(record.read_text()).get("complete"):
            continue
        done += 1
        target = dst / run.relative_to(src)
        target.mkdir(parents=True, exist_ok=True)
        for f in run.iterdir():
            if f.is_file() and f.suffix in KEPT:
                shutil.copy2(f, target / f.name)
    return done, total


if __name__ == "__main__":
    if len(sys.argv) != 3:
        raise SystemExit(__doc__)
    done, total = sync(pathlib.Path(sys.argv[1]), pathlib.Path(sys.argv[2]))
    print(f"{done} of {total} started runs complete, their metrics copied to {sys.argv[2]}")
