//! The roofline of training: the core's measured fp32 peak, and the floating-point work of one
//! SAC gradient step, so that a benchmark states a step's speed as a fraction of what the core
//! can do (`make bench-train`).

use std::time::Instant;

use crate::nn::Dims;

/// A measured fp32 peak of one core.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Peak {
    /// Floating-point operations per second, in units of 10⁹ (a fused multiply-add counts two).
    pub gflops: f64,
    /// The instructions it was measured with: "avx512" (16-lane FMA), "avx2-fma" (8-lane FMA) or
    /// "sse2" (4-lane multiply and add, where the CPU has no FMA).
    pub isa: &'static str,
}

/// Independent accumulators of the peak loop: more than FMA latency × FMA ports (4 × 2 on the
/// cores this project has run on), so that the loop is bound by throughput, not latency.
const CHAINS: usize = 12;
/// Multiply-adds per accumulator per timed call.
const ROUNDS: usize = 4096;

/// The fp32 peak of the calling thread's core: the widest multiply-add the CPU has, on 12 (`CHAINS`)
/// independent registers, timed for about `seconds` and the best of five slices kept (a slice a
/// scheduler interrupted is slower, never faster).
pub fn fp32_peak(seconds: f64) -> Peak {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx512f") {
            // SAFETY: the CPU has the instructions the loop is compiled with.
            return measure("avx512", 16, seconds, |x| unsafe { x86::fma512(x) });
        }
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma") {
            // SAFETY: as above.
            return measure("avx2-fma", 8, seconds, |x| unsafe { x86::fma256(x) });
        }
    }
    measure("sse2", 4, seconds, portable::mul_add)
}

/// Runs `round` (CHAINS × ROUNDS multiply-adds of `lanes` lanes from a start value the optimizer
/// cannot see, returning a value it must keep, so no call can be hoisted or skipped) in five slices
/// of `seconds` / 5 and converts the fastest slice to GFLOP/s.
fn measure(isa: &'static str, lanes: usize, seconds: f64, round: impl Fn(f32) -> f32) -> Peak {
    let flops_per_round = (2 * lanes * CHAINS * ROUNDS) as f64;
    let slice = (seconds / 5.0).max(1e-3);
    let mut sink = 0.0f32;
    let mut best = 0.0f64;
    for _ in 0..5 {
        let (t, mut rounds) = (Instant::now(), 0u64);
        while t.elapsed().as_secs_f64() < slice {
            sink += round(std::hint::black_box(1.0));
            rounds += 1;
        }
        best = best.max(rounds as f64 * flops_per_round / t.elapsed().as_secs_f64());
    }
    std::hint::black_box(sink);
    Peak { gflops: best / 1e9, isa }
}

#[cfg(target_arch = "x86_64")]
mod x86 {
    use std::arch::x86_64::*;

    use super::{CHAINS, ROUNDS};

    #[target_feature(enable = "avx512f")]
    pub unsafe fn fma512(start: f32) -> f32 {
        let (a, b) = (_mm512_set1_ps(0.999_999), _mm512_set1_ps(1e-7));
        let mut acc = [_mm512_set1_ps(start); CHAINS];
        for _ in 0..ROUNDS {
            for v in &mut acc {
                *v = _mm512_fmadd_ps(*v, a, b);
            }
        }
        acc.iter().map(|v| _mm512_reduce_add_ps(*v)).sum()
    }

    #[target_feature(enable = "avx2,fma")]
    pub unsafe fn fma256(start: f32) -> f32 {
        let (a, b) = (_mm256_set1_ps(0.999_999), _mm256_set1_ps(1e-7));
        let mut acc = [_mm256_set1_ps(start); CHAINS];
        for _ in 0..ROUNDS {
            for v in &mut acc {
                *v = _mm256_fmadd_ps(*v, a, b);
            }
        }
        let mut out = [0.0f32; 8];
        let sum = acc.iter().fold(_mm256_setzero_ps(), |s, v| _mm256_add_ps(s, *v));
        _mm256_storeu_ps(out.as_mut_ptr(), sum);
        out.iter().sum()
    }
}

mod portable {
    use super::{CHAINS, ROUNDS};

    /// 4-lane multiply and add (SSE2 on baseline x86-64; whatever the target vectorizes to elsewhere).
    pub fn mul_add(start: f32) -> f32 {
        let mut acc = [[start; 4]; CHAINS];
        for _ in 0..ROUNDS {
            for v in &mut acc {
                for x in v.iter_mut() {
                    *x = *x * 0.999_999 + 1e-7;
                }
            }
        }
        acc.iter().flatten().sum()
    }
}

/// Floating-point operations of one SAC gradient step on a batch of `batch` rows (2 per
/// multiply-add of the matrix products; the elementwise passes, Adam and the sampling are a few
/// percent of it and are not counted), for actor and twin critics with hidden widths `net_arch`:
///
/// - the actor's forward pass on s and on s′, and the target critics' on (s′, a′);
/// - each critic's forward and backward pass on (s, a), with its weight gradients;
/// - each critic's forward pass on (s, a_π) and its backward pass to the action columns only;
/// - the actor's backward pass with its weight gradients.
///
/// A backward pass multiplies by every weight matrix twice (the weights' gradient and the
/// gradient of the layer's input), except the first layer's, whose input gradient is not needed.
pub fn sac_step_flops(dims: Dims, net_arch: &[usize], batch: usize) -> f64 {
    // (inputs, outputs) of each product: the trunk, then the heads on the last hidden layer
    let layers = |input: usize, heads: &[usize]| {
        let mut out = Vec::new();
        let mut inp = input;
        for &w in net_arch {
            out.push((inp, w));
            inp = w;
        }
        out.extend(heads.iter().map(|&h| (inp, h)));
        out
    };
    let actor = layers(dims.obs, &[dims.act, dims.act]);
    let critic = layers(dims.obs + dims.act, &[1]);
    let macs = |l: &[(usize, usize)]| l.iter().map(|(i, o)| i * o).sum::<usize>();
    let first_trunk = |l: &[(usize, usize)]| l[0].0 * l[0].1;
    let forward = |l: &[(usize, usize)]| macs(l);
    let backward_with_weights = |l: &[(usize, usize)]| 2 * macs(l) - first_trunk(l);
    let backward_to_actions = |l: &[(usize, usize)]| macs(l) - first_trunk(l) + dims.act * l[0].1;
    let per_row = 2 * forward(&actor)
        + 2 * forward(&critic)
        + 2 * (forward(&critic) + backward_with_weights(&critic))
        + 2 * (forward(&critic) + backward_to_actions(&critic))
        + backward_with_weights(&actor);
    2.0 * (per_row * batch) as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_step_count_is_the_sum_of_its_products() {
        // obs 3, act 2, one hidden layer of 5, batch 1: actor 3→5→(2, 2), critic 5→5→1
        let d = Dims { obs: 3, act: 2 };
        let (actor_fwd, critic_fwd) = (3 * 5 + 5 * 2 + 5 * 2, 5 * 5 + 5);
        let actor_back = 2 * actor_fwd - 3 * 5;
        let (critic_back, critic_to_actions) = (2 * critic_fwd - 5 * 5, critic_fwd - 5 * 5 + 2 * 5);
        let macs =
            2 * actor_fwd + 2 * critic_fwd + 2 * (critic_fwd + critic_back) + 2 * (critic_fwd + critic_to_actions) + actor_back;
        assert_eq!(sac_step_flops(d, &[5], 1), 2.0 * macs as f64);
        assert_eq!(sac_step_flops(d, &[5], 256), 256.0 * 2.0 * macs as f64);
        // the studies' networks on RapierWorld: 2 × 64, batch 256
        let small = sac_step_flops(Dims::RAPIERWORLD, &[64, 64], 256);
        assert!((5.0e7..6.5e7).contains(&small), "{small}");
    }

    #[test]
    fn the_peak_is_positive_and_names_its_instructions() {
        let p = fp32_peak(0.02);
        // a core does at most a few hundred (two 16-lane FMA ports at 5 GHz: 320): more means the loop was optimized away
        assert!(p.gflops > 0.1 && p.gflops < 1000.0, "{p:?}");
        assert!(portable::mul_add(1.0).is_finite());
        assert!(["avx512", "avx2-fma", "sse2"].contains(&p.isa));
    }
}
