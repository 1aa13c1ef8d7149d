"""Side-by-side comparison on identical dynamics: stable-baselines3 SAC, Rust SAC, HASAC and its ablations.

    python -m rapierworld.compare run --preset sequence-quick --out results/sequence-quick   # train (resumable)
    python -m rapierworld.compare report results/sequence-quick                            # report.md + plots

Protocols: "single" trains every agent on each task alone; "sequence" (the HASAC paper's) trains HASAC and the
curriculum ablation once over window-open, window-close, drawer-open, drawer-close with transfer, and the other
agents on each task from scratch with the same per-task budget and seeds. Every run is evaluated on the same grid
(every ``eval_every`` env steps and at step 0, K deterministic episodes from start seeds 1 000 000 + k) and logs the
same metrics.csv schema. Each run's directory records versions, seeds, hyperparameters and the machine (run.json);
finished runs are skipped, so an interrupted ``run`` resumes where it stopped. docs/reference/compare.md has the protocol.

Modules: schema (agents, tasks, CSV schema, curve policies), presets (studies and their cost), jobs (one run and its
resume), runner (planning, the one job loop, the local backend), distributed (the Ray backend), baseline (the
stable-baselines3 arm), curves (runs on disk, the two x-axes), metrics (on the Rust curve metrics), stats (scipy
estimators), results (a report's numbers, typed), report (renders them through report.md.j2), plots, cli.
"""

from .cli import main
from .metrics import area
from .schema import AGENTS, CSV_COLUMNS, EVAL_SEED, TASKS
from .stats import estimate, iqm

__all__ = ["AGENTS", "CSV_COLUMNS", "EVAL_SEED", "TASKS", "area", "estimate", "iqm", "main"]
