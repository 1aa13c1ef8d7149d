//! stable-baselines3's tanh-squashed diagonal Gaussian (`SquashedDiagGaussianDistribution`) and the
//! project's standard normal sampler.

use std::convert::Infallible;

use rand_core::TryRng;
use rand_distr::{Distribution, StandardNormal};
use rapierworld_env::Rng;

use super::kernels::simd_fn;
use super::layout::Layout;
use super::layout::Precision;
use super::mlp::{forward_with, Acts};
use super::vmath;

/// stable-baselines3's clamp of the actor's log σ (`LOG_STD_MIN`, `LOG_STD_MAX` in its sac/policies.py).
pub const LOG_STD_MIN: f32 = -20.0;
pub const LOG_STD_MAX: f32 = 2.0;
/// stable-baselines3's epsilon in log(1 − tanh(u)² + ε).
pub const TANH_EPS: f32 = 1e-6;
/// ½ ln 2π: −log N(0, 1) at 0.
const HALF_LN_2PI: f32 = 0.918_938_5;

/// A standard normal sample: rand_distr's ziggurat (`StandardNormal`, in f64, rounded) on the project's RNG.
pub fn normal(rng: &mut Rng) -> f32 {
    StandardNormal.sample(&mut Bits(rng))
}

/// The project's generator as a rand_core generator, for rand_distr's samplers.
struct Bits<'a>(&'a mut Rng);

impl TryRng for Bits<'_> {
    type Error = Infallible;
    fn try_next_u32(&mut self) -> Result<u32, Infallible> {
        // the high half: xoshiro's low bits are its weakest
        Ok((self.0.next_u64() >> 32) as u32)
    }
    fn try_next_u64(&mut self) -> Result<u64, Infallible> {
        Ok(self.0.next_u64())
    }
    fn try_fill_bytes(&mut self, dst: &mut [u8]) -> Result<(), Infallible> {
        for chunk in dst.chunks_mut(8) {
            chunk.copy_from_slice(&self.0.next_u64().to_le_bytes()[..chunk.len()]);
        }
        Ok(())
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
/// the backward pass). exp, tanh and ln are [`vmath`]'s, the first two in one vectorized pass.
pub fn squash(act: usize, mu: &[f32], log_std: &[f32], eps: &[f32], a: &mut [f32], logp: &mut [f32], std: &mut [f32]) {
    let n = logp.len() * act;
    sigma_and_action(&mu[..n], &log_std[..n], &eps[..n], &mut a[..n], &mut std[..n]);
    // ln(1 − a² + 10⁻⁶) of a block of rows at a time into a stack buffer, so that it vectorizes too
    let mut corr = [0.0f32; SQUASH_BLOCK];
    let rows_per_block = (SQUASH_BLOCK / act.max(1)).max(1);
    for (b, lps) in logp.chunks_mut(rows_per_block).enumerate() {
        let j0 = b * rows_per_block * act;
        let len = lps.len() * act;
        let corr = if len <= SQUASH_BLOCK { &mut corr[..len] } else { &mut vec![0.0; len][..] };
        tanh_correction(&a[j0..j0 + len], corr);
        for (r, lp) in lps.iter_mut().enumerate() {
            let mut gauss = 0.0f32;
            let mut sum = 0.0f32;
            for k in r * act..(r + 1) * act {
                let (ls, e) = (log_std[j0 + k].clamp(LOG_STD_MIN, LOG_STD_MAX), eps[j0 + k]);
                gauss += -ls - 0.5 * e * e - HALF_LN_2PI;
                sum += corr[k];
            }
            *lp = gauss - sum;
        }
    }
}

/// Action components whose tanh correction [`squash`] computes in one pass (a stack buffer's length).
const SQUASH_BLOCK: usize = 256;

simd_fn! {
    /// σ = exp(clamp(log σ)) and a = tanh(μ + σ ε), element by element.
    fn sigma_and_action(mu: &[f32], log_std: &[f32], eps: &[f32], a: &mut [f32], std: &mut [f32]) {
        for ((((m, ls), e), a), s) in mu.iter().zip(log_std).zip(eps).zip(a.iter_mut()).zip(std.iter_mut()) {
            *s = vmath::exp(ls.clamp(LOG_STD_MIN, LOG_STD_MAX));
            *a = vmath::tanh(m + *s * e);
        }
    }
}

simd_fn! {
    /// corr = ln(1 − a² + 10⁻⁶), element by element (log π's change of variables through tanh).
    fn tanh_correction(a: &[f32], corr: &mut [f32]) {
        for (c, a) in corr.iter_mut().zip(a) {
            *c = vmath::ln(1.0 - a * a + TANH_EPS);
        }
    }
}

/// The action of an actor for one observation: tanh(μ) if `deterministic`, else a sample.
pub fn act(l: &Layout, p: &[f32], obs: &[f32], deterministic: bool, rng: &mut Rng, acts: &mut Acts) -> Vec<f32> {
    // one row: fp32 whatever the training precision (a bf16 product of one row buys nothing)
    forward_with(Precision::Fp32, l, p, obs, 1, acts);
    let n = l.head_width();
    let (mu, ls) = (&acts.heads[0][..n], &acts.heads[1][..n]);
    if deterministic {
        mu.iter().map(|m| vmath::tanh(*m)).collect()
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
