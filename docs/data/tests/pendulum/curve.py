"""The learning curve behind python_tests/test_any_env.py's Pendulum budget: Rust SAC through rapierworld.agents.SAC on
Gymnasium's Pendulum-v1 with rl-baselines3-zoo's settings (learning rate 1e-3, the rest stable-baselines3's defaults),
20 000 env steps, evaluated every 1 000 over 10 deterministic episodes. Appends seed,step,eval_return,wall_s rows.

    python docs/data/tests/pendulum/curve.py SEED [SEED ...] >> docs/data/tests/pendulum/curves.csv
"""

import csv
import sys
import tempfile

from rapierworld.agents import SAC

for seed in map(int, sys.argv[1:]):
    with tempfile.TemporaryDirectory() as out:
        SAC("MlpPolicy", "Pendulum-v1", learning_rate=1e-3, seed=seed, eval_freq=1000, n_eval_episodes=10,
            out=f"{out}/run").learn(20_000)
        with open(f"{out}/run/metrics.csv") as f:
            for r in csv.DictReader(f):
                print(f"{seed},{r['step']},{r['eval_return']},{r['wall_s']}")
