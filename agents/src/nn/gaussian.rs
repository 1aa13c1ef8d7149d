//! stable-baselines3's tanh-squashed diagonal Gaussian (`SquashedDiagGaussianDistribution`) and the
//! project's standard normal sampler.

use rapierworld_env::Rng;

use super::layout::Layout;
use super::layout::Precision;
use super::mlp::{forward_with, Acts};

/// stable-baselines3's clamp of the actor's log σ (`LOG_STD_MIN`, `LOG_STD_MAX` in its sac/policies.py).
pub const LOG_STD_MIN: f32 = -20.0;
pub const LOG_STD_MAX: f32 = 2.0;
/// stable-baselines3's epsilon in log(1 − tanh(u)² + ε).
pub const TANH_EPS: f32 = 1e-6;
/// ½ ln 2π: −log N(0, 1) at 0.
const HALF_LN_2PI: f32 = 0.918_938_5;

/// A standard normal sample (Box–Muller on the project's RNG).
pub fn normal(rng: &mut Rng) -> f32 {
    loop {
        let u = rng.next_f64();
        if u > 0.0 {
            let v = rng.next_f64();
            return ((-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()) as f32;
        }
    }
}

/// Fills `out` with standard normal samples.
pub fn fill_normal(rng: &mut Rng, out: &mut [f32]) {
    for v in out {
        *v = normal(rng);
    }
}

/// The tanh-squashed Gaussian, row by row, from the actor heads μ and (unclamped) log σ:
///
/// u = μ + σ ε, a = tanh(u),
/// log π(a|s) = Σ_j [ −½ ε_j² − log σ_j − ½ ln 2π ] − Σ_j ln(1 − a_j² + 10⁻⁶),
///
/// with log σ clamped to [−20, 2] (stable-baselines3). Rows of `act` components; writes a, log π and σ (kept for
/// the backward pass).
pub fn squash(act: usize, mu: &[f32], log_std: &[f32], eps: &[f32], a: &mut [f32], logp: &mut [f32], std: &mut [f32]) {
    for (r, lp) in logp.iter_mut().enumerate() {
        let mut gauss = 0.0f32;
        let mut corr = 0.0f32;
        for j in r * act..(r + 1) * act {
            let ls = log_std[j].clamp(LOG_STD_MIN, LOG_STD_MAX);
            let s = ls.exp();
            std[j] = s;
            gauss += -ls - 0.5 * eps[j] * eps[j] - HALF_LN_2PI;
            let t = (mu[j] + s * eps[j]).tanh();
            a[j] = t;
            corr += (1.0 - t * t + TANH_EPS).ln();
        }
        *lp = gauss - corr;
    }
}

/// The action of an actor for one observation: tanh(μ) if `deterministic`, else a sample.
pub fn act(l: &Layout, p: &[f32], obs: &[f32], deterministic: bool, rng: &mut Rng, acts: &mut Acts) -> Vec<f32> {
    // one row: fp32 whatever the training precision (a bf16 product of one row buys nothing)
    forward_with(Precision::Fp32, l, p, obs, 1, acts);
    let n = l.head_width();
    let (mu, ls) = (&acts.heads[0][..n], &acts.heads[1][..n]);
    if deterministic {
        mu.iter().map(|m| m.tanh()).collect()
    } else {
        acts.draw.resize(2 * n, 0.0);
        let (eps, std) = acts.draw.split_at_mut(n);
        fill_normal(rng, eps);
        let mut out = vec![0.0f32; n];
        squash(n, mu, ls, eps, &mut out, &mut [0.0f32], std);
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normal_samples_have_unit_moments() {
        let mut rng = Rng::seed_from_u64(3);
        let n = 200_000;
        let v: Vec<f64> = (0..n).map(|_| f64::from(normal(&mut rng))).collect();
        let mean = v.iter().sum::<f64>() / n as f64;
        let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        assert!(mean.abs() < 0.01 && (var - 1.0).abs() < 0.01, "mean {mean} var {var}");
    }
}
