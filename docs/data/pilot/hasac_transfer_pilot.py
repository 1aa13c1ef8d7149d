"""Pilot 2 (docs/design/hasac.md, "Pilot"): HASAC's transfer options over the four-task sequence, pilot seed 100.

    .venv/bin/python docs/data/pilot/hasac_transfer_pilot.py OUT VARIANT [STEPS]   # STEPS per task, default 50 000
"""
import sys

from rapierworld import agents

out, variant = sys.argv[1], sys.argv[2]
steps = int(sys.argv[3]) if len(sys.argv) > 3 else 50_000
VARIANTS = {
    "all-on": dict(),
    "none": dict(skip_random_warmup=False, carry_entropy=False, carry_optimiser=False, critic_warmup_steps=0),
    "no-critic-warmup": dict(critic_warmup_steps=0),
    "no-carry": dict(carry_entropy=False, carry_optimiser=False),
}
sac = agents.sac_config("sb3", hidden=64, layers=2, learning_starts=1000)
hasac = dict(transfer=VARIANTS[variant], reach_fraction=0.3, pull_fraction=0.3)
s = agents.train("hasac", "all", steps, 100, f"{out}/{variant}", sac=sac, hasac=hasac, eval_every=2500,
                 eval_episodes=10, checkpoint_every=steps, progress=False, fingers="kinematic",
                 module_version="v1")  # the pilot's model and modules (the defaults until 2026-12-24)
print(variant, "done", s["wall_s"])
