"""python -m rapierworld.compare run|report: the command line."""

from __future__ import annotations

import argparse
import calendar
import json
import pathlib
import sys
import time

from . import report
from .distributed import require_ray
from .presets import PRESETS, cost_lines, preset, validate
from .runner import check_setup, run_all
from .schema import AGENTS, ENTRIES, PROTOCOLS, STUDY_RECORD, study_setup


def stop_by_time(text: str, now: float) -> float:
    """``HH:MM`` (UTC) as a time.time() value: its next occurrence after ``now``, as ``at`` and ``shutdown`` read a
    time, so a sitting that starts in the evening can stop after midnight. The start line prints the date it means."""
    try:
        hours, minutes = (int(x) for x in text.split(":"))
        if not (0 <= hours < 24 and 0 <= minutes < 60):
            raise ValueError
    except ValueError:
        raise ValueError(f"expected HH:MM (UTC), got {text!r}") from None
    day = calendar.timegm(time.gmtime(now)[:3] + (0, 0, 0))
    when = day + 3600 * hours + 60 * minutes
    if when <= now:
        when += 24 * 3600
    return float(when)


def positive_int(text: str) -> int:
    """An argparse type: an integer of at least 1 (argparse names the option in its error)."""
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
    if n < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, got {n}")
    return n


def positive_list(text: str) -> list[int]:
    """An argparse type: comma-separated integers of at least 1."""
    return [positive_int(n) for n in text.split(",")]


def cmd_run(args) -> int:
    if args.backend == "ray":
        try:
            # a local instance (no --address) binds every port to 127.0.0.1 (docs/reference/distributed.md, Security)
            require_ray(local=not args.address)
        except RuntimeError as e:
            print(f"error: {e}", file=sys.stderr)
            return 2
    elif args.address:
        print("error: --address is an option of --backend ray", file=sys.stderr)
        return 2
    if args.threads is not None and args.threads < 1:
        print(f"error: --threads must be at least 1, got {args.threads}", file=sys.stderr)
        return 2
    stop_by = None
    if args.stop_by:
        try:
            stop_by = stop_by_time(args.stop_by, time.time())
        except ValueError as e:
            print(f"error: --stop-by: {e}", file=sys.stderr)
            return 2
    cfg = preset(args.preset)
    for key, value in (("tasks", args.tasks), ("agents", args.agents)):
        if value:
            cfg[key] = value.split(",")
    if args.agents and cfg.get("agent_tasks"):
        # --agents narrows the study: the task lists of the arms it leaves out go with them
        cfg["agent_tasks"] = {a: t for a, t in cfg["agent_tasks"].items() if a in cfg["agents"]}
    for key in ("seeds", "steps", "protocol", "entry", "eval_every"):
        if getattr(args, key):
            cfg[key] = getattr(args, key)
    if args.steps:
        cfg.pop("task_steps", None)  # one budget for every task
    bad = validate(cfg)
    out = pathlib.Path(args.out)
    # every run's setup is checked before the first one starts, and before the study is recorded
    bad = bad or check_setup(cfg, out)
    if bad:
        print("error: " + "; ".join(bad), file=sys.stderr)
        return 2
    out.mkdir(parents=True, exist_ok=True)
    study = out / STUDY_RECORD
    record = dict(cfg, jobs=args.jobs)
    if study.exists():
        old = study_setup(json.loads(study.read_text()))
        differ = sorted(k for k in set(old) | set(record) if k != "jobs" and old.get(k) != record.get(k))
        if differ:
            print(f"error: {out} holds a study with another setup ({study}: {', '.join(differ)} differ); use a new --out",
                  file=sys.stderr)
            return 2
    study.write_text(json.dumps(record, indent=2))
    try:
        failed = run_all(cfg, out, args.jobs, log=lambda s: print(s, flush=True), backend=args.backend,
                         address=args.address, threads=args.threads, stop_by=stop_by)
    except RuntimeError as e:  # the Ray backend could not start or join its cluster
        print(f"error: {e}", file=sys.stderr)
        return 2
    print(f"runs in {out}; report: python -m rapierworld.compare report {out}")
    return 1 if failed else 0


def cmd_report(args) -> int:
    out = pathlib.Path(args.results)
    try:
        path, files = report.write(out)
    except (FileNotFoundError, ValueError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    print(f"wrote {path} and {len(files)} plots in {out / 'plots'}")
    return 0


def main(argv: list[str] | None = None) -> int:
    from . import __doc__ as doc

    p = argparse.ArgumentParser(prog="python -m rapierworld.compare", description=doc,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", help="train every run of a preset; skips complete runs")
    r.add_argument("--preset", choices=sorted(PRESETS), default="smoke", help="the study (default: %(default)s; "
                   "docs/reference/compare.md lists them)")
    r.add_argument("--out", required=True)
    r.add_argument("--protocol", choices=PROTOCOLS, help="single or sequence (default: the preset's)")
    r.add_argument("--entry", choices=ENTRIES, help="how the sb3 arms meet a task: task or mt1 (default: the "
                   "preset's; docs/reference/compare.md)")
    r.add_argument("--tasks", help="comma-separated tasks, in sequence order (default: the preset's)")
    r.add_argument("--agents", help=f"comma-separated agents among {', '.join(AGENTS)} (default: the preset's)")
    r.add_argument("--seeds", type=int, help="number of seeds (default: the preset's)")
    r.add_argument("--steps", type=int, help="env-step budget per run and task, the same for every task (default: the "
                   "preset's)")
    r.add_argument("--eval-every", type=int, help="env steps between evaluations (default: the preset's); HASAC needs "
                   "its module budgets on this grid")
    r.add_argument("--jobs", type=int, default=2, help="local backend: runs in parallel (processes)")
    r.add_argument("--stop-by", metavar="HH:MM", help="start only the runs expected to finish by this time (UTC, "
                   "its next occurrence, so 01:10 in the evening is after midnight; the end of a sitting), at "
                   "this study's measured rates; the others wait for the next invocation")
    r.add_argument("--backend", choices=("local", "ray"), default="local",
                   help="local: a process pool on this machine; ray: one Ray task per run (docs/reference/distributed.md)")
    r.add_argument("--address", help="ray: join this cluster ('auto' or host:port); default: start a local Ray "
                   "instance on 127.0.0.1")
    r.add_argument("--threads", type=int, help="threads per run (ray: and Ray CPUs; default 1); local: default the "
                   "cores over --jobs, which oversubscribes the cores when something else runs beside the study")
    rep = sub.add_parser("report", help="plots, report.md and report.json from a results directory")
    rep.add_argument("results")
    c = sub.add_parser("cost", help="a preset's core-hours per agent at the env steps/s measured on the project's "
                       "2-core machine (presets.RATES), and its wall clock on N nodes of C cores "
                       "(docs/reference/distributed.md)")
    c.add_argument("--preset", choices=sorted(PRESETS), default="paper", help="the study (default: %(default)s)")
    c.add_argument("--nodes", type=positive_list, default="1,2,4,8",
                   help="comma-separated node counts, each at least 1 (default: %(default)s)")
    c.add_argument("--cores", type=positive_int, default=16,
                   help="cores per node, one run per core (default: %(default)s)")
    args = p.parse_args(argv)
    if args.command == "cost":
        print("\n".join(cost_lines(args.preset, args.nodes, args.cores)))
        return 0
    return cmd_run(args) if args.command == "run" else cmd_report(args)
