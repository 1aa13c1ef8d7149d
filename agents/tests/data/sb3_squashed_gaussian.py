"""Golden values of stable-baselines3's tanh-squashed Gaussian, for agents' reference tests.

Run once with the project's test environment (stable-baselines3 and torch installed):

    .venv/bin/python agents/tests/data/sb3_squashed_gaussian.py > agents/tests/data/sb3_squashed_gaussian.json

For each row: the actor's mean μ and its raw (unclamped) log σ head, the noise ε, and what
stable-baselines3 computes from them: log σ clamped to [LOG_STD_MIN, LOG_STD_MAX] as its SAC
actor does (stable_baselines3/sac/policies.py, Actor.get_action_dist_params), then
SquashedDiagGaussianDistribution: u = μ + σ ε, a = tanh(u), log π(a) = Σ log N(u; μ, σ) −
Σ log(1 − a² + 1e-6). Rows cover log σ inside the clamp, exactly at both bounds and beyond them.
The computation runs in float64 so the golden values carry no float32 rounding of their own.
"""
import json

import numpy as np
import stable_baselines3
import torch as th
from stable_baselines3.common.distributions import SquashedDiagGaussianDistribution
from stable_baselines3.sac.policies import LOG_STD_MAX, LOG_STD_MIN


def main():
    rng = np.random.default_rng(20261214)
    n = 24
    mu = rng.uniform(-1.5, 1.5, (n, 4))
    log_std = rng.uniform(-3.0, 1.0, (n, 4))
    eps = rng.normal(size=(n, 4))
    # at and beyond the clamp: rows 0-3 at the bounds, rows 4-7 beyond them, mixed within a row
    log_std[0] = LOG_STD_MAX
    log_std[1] = LOG_STD_MIN
    log_std[2] = [LOG_STD_MAX, LOG_STD_MIN, 0.0, -1.0]
    log_std[3] = [LOG_STD_MIN, -5.0, LOG_STD_MAX, 0.5]
    log_std[4] = [3.0, 7.5, 50.0, 2.5]
    log_std[5] = [-25.0, -20.5, -100.0, -21.0]
    log_std[6] = [5.0, -30.0, 0.2, -0.7]
    log_std[7] = [2.0001, -20.0001, 10.0, -40.0]
    mu_t, ls_t, eps_t = (th.tensor(v, dtype=th.float64) for v in (mu, log_std, eps))
    clamped = th.clamp(ls_t, LOG_STD_MIN, LOG_STD_MAX)
    dist = SquashedDiagGaussianDistribution(4).proba_distribution(mu_t, clamped)
    u = mu_t + clamped.exp() * eps_t
    a = th.tanh(u)
    logp = dist.log_prob(a, gaussian_actions=u)
    rows = [
        dict(mu=mu[i].tolist(), log_std=log_std[i].tolist(), eps=eps[i].tolist(), action=a[i].tolist(), log_prob=float(logp[i]))
        for i in range(n)
    ]
    print(json.dumps(dict(
        generator="agents/tests/data/sb3_squashed_gaussian.py",
        stable_baselines3=stable_baselines3.__version__,
        torch=th.__version__,
        log_std_min=LOG_STD_MIN,
        log_std_max=LOG_STD_MAX,
        rows=rows,
    ), indent=1))


if __name__ == "__main__":
    main()
