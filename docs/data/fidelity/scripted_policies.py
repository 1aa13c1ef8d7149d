"""The table of docs/studies/fidelity.md, "Meta-World's scripted policies on RapierWorld": Meta-World's policy classes on
RapierWorld/MT1 and Meta-World/MT1, seed 0, task vectors 0-19 (python_tests/test_metaworld_policies.py asserts on it).

    python docs/data/fidelity/scripted_policies.py [FINGERS]
    # FINGERS: RapierWorld's finger model, one of rapierworld.FINGER_MODELS (default kinematic; docs/design/physics.md)
"""

import pathlib
import sys

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[3] / "python_tests"))
from test_metaworld_policies import EPISODES, POLICIES, first_successes  # noqa: E402

print("| task | successes RapierWorld / MuJoCo | mean first success RapierWorld / MuJoCo | per-episode difference (min, max) |")
print("|---|---|---|---|")
FINGERS = sys.argv[1] if len(sys.argv) > 1 else "kinematic"
print(f"RapierWorld's finger model: {FINGERS}")
for task in POLICIES:
    ours, theirs = first_successes("rapier", task, FINGERS), first_successes("mujoco", task)
    diff = [a - b for a, b in zip(ours, theirs) if a is not None and b is not None]
    print(f"| {task} | {sum(f is not None for f in ours)}/{EPISODES} / {sum(f is not None for f in theirs)}/{EPISODES} | "
          f"{np.mean([f for f in ours if f]):.1f} / {np.mean([f for f in theirs if f]):.1f} | {min(diff)}, {max(diff)} |")
