//! `exp`, `ln` and `tanh` in f32, written without branches so that a loop over a slice of them
//! vectorizes (inside [`simd_fn!`](super::kernels::simd_fn)).
//!
//! Why not the standard library's: its `f32::tanh`, `exp` and `ln` are calls into the C library,
//! one element at a time, and the squashed Gaussian's three per action component took 8 % of a
//! 2 × 64 SAC step. No maintained crate offers vectorizable ones on stable Rust. These are Cephes'
//! single-precision algorithms (S. L. Moshier, `expf.c`, `logf.c`, `tanhf.c`): range reduction and
//! the same minimax polynomials, with every branch replaced by a select. Their error is within
//! 2 ulp of the exact value on the ranges the policy uses (the tests sweep them), and a NaN
//! argument gives NaN, so a diverged network is still caught by the loss check. Plain `*` and `+`
//! (no `mul_add`, which is fused on FMA targets and a library call elsewhere): every instruction
//! set gives the same bits.

// the constants as Cephes publishes them (rounded to f32 by the compiler), so they can be checked against its source
#![allow(clippy::excessive_precision)]

const LOG2E: f32 = std::f32::consts::LOG2_E;
/// ln 2 split in two: `LN2_HI` has few enough bits that n · `LN2_HI` is exact for |n| < 2⁸.
const LN2_HI: f32 = 0.693_359_375;
const LN2_LO: f32 = -2.121_944_4e-4;
/// Arguments whose exp overflows or underflows f32 to a non-normal result are clamped to these.
const EXP_MAX: f32 = 88.0;
const EXP_MIN: f32 = -87.0;

/// eˣ (Cephes `expf`): x = n ln 2 + r with |r| ≤ ½ ln 2, eʳ by a degree-7 polynomial, 2ⁿ through
/// the exponent bits. Arguments are clamped to [−87, 88], so the result is a normal number.
#[inline(always)]
pub fn exp(x: f32) -> f32 {
    let xc = x.clamp(EXP_MIN, EXP_MAX);
    let n = (xc * LOG2E + 0.5).floor();
    let r = xc - n * LN2_HI - n * LN2_LO;
    let z = r * r;
    let p =
        ((((1.987_569_2e-4 * r + 1.398_2e-3) * r + 8.333_452e-3) * r + 4.166_579_6e-2) * r + 1.666_666_5e-1) * r + 5.000_000_1e-1;
    let er = p * z + r + 1.0;
    let two_n = f32::from_bits(((n as i32 + 127) as u32) << 23);
    let y = er * two_n;
    if x.is_nan() {
        x
    } else {
        y
    }
}

/// ln x for positive normal x (Cephes `logf`): x = 2ᵉ m with m in [√½, √2), ln m by a degree-9
/// polynomial in m − 1. Zero, negative, subnormal and infinite arguments are outside its use (the
/// policy's argument is in [10⁻⁶, 1 + 10⁻⁶]) and give finite garbage; NaN gives NaN.
#[inline(always)]
pub fn ln(x: f32) -> f32 {
    let bits = x.to_bits();
    let mut e = ((bits >> 23) & 0xff) as i32 - 126;
    // the mantissa as a number in [0.5, 1)
    let m0 = f32::from_bits((bits & 0x007f_ffff) | 0x3f00_0000);
    let low = m0 < std::f32::consts::FRAC_1_SQRT_2;
    e -= i32::from(low);
    let m = if low { m0 + m0 - 1.0 } else { m0 - 1.0 };
    let ef = e as f32;
    let z = m * m;
    let p = (((((((7.037_683_6e-2 * m - 1.151_461e-1) * m + 1.167_699_9e-1) * m - 1.242_014_1e-1) * m + 1.424_932_3e-1) * m
        - 1.666_805_8e-1)
        * m
        + 2.000_071_4e-1)
        * m
        - 2.499_999_4e-1)
        * m
        + 3.333_333_1e-1;
    let y = p * m * z + ef * LN2_LO - 0.5 * z;
    let out = m + y + ef * LN2_HI;
    if x.is_nan() {
        x
    } else {
        out
    }
}

/// tanh x (Cephes `tanhf`): an odd polynomial for |x| < 0.625, else 1 − 2 / (e^{2|x|} + 1) with
/// x's sign. From about 9.01 on the result rounds to ±1 in f32, so larger arguments are clamped to 10.
#[inline(always)]
pub fn tanh(x: f32) -> f32 {
    let a = x.abs().min(10.0);
    let z = x * x;
    let small =
        ((((-5.704_988_7e-3 * z + 2.063_908_9e-2) * z - 5.373_971_6e-2) * z + 1.333_144_2e-1) * z - 3.333_328_2e-1) * z * x + x;
    let large = (1.0 - 2.0 / (exp(a + a) + 1.0)).copysign(x);
    let y = if a < 0.625 { small } else { large };
    // ±0 and NaN are their own tanh (the polynomial would turn −0 into +0)
    if x.is_nan() || x == 0.0 {
        x
    } else {
        y
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The distance in ulp between `got` and the exact value `want` (rounded to f32 first).
    fn ulps(got: f32, want: f64) -> u32 {
        let w = want as f32;
        if got == w {
            return 0;
        }
        let key = |v: f32| {
            let b = v.to_bits() as i64;
            if b < 0x8000_0000 {
                b
            } else {
                0x8000_0000 - b
            }
        };
        (key(got) - key(w)).unsigned_abs() as u32
    }

    /// Every f32 in [lo, hi] at a stride of `step` ulp.
    fn sweep(lo: f32, hi: f32, step: u32) -> impl Iterator<Item = f32> {
        let (a, b) = (lo.to_bits(), hi.to_bits());
        let pos = (a.min(b)..=a.max(b)).step_by(step as usize).map(f32::from_bits);
        pos.filter(move |v| *v >= lo.min(hi) && *v <= lo.max(hi))
    }

    fn worst(f: impl Fn(f32) -> f32, exact: impl Fn(f64) -> f64, xs: impl Iterator<Item = f32>) -> (u32, f32) {
        xs.map(|x| (ulps(f(x), exact(f64::from(x))), x)).max_by_key(|(u, _)| *u).expect("a non-empty sweep")
    }

    #[test]
    fn exp_is_within_two_ulp_over_the_log_std_range_and_beyond() {
        // the policy's log σ is clamped to [−20, 2]; tanh takes exp of up to 20
        for (lo, hi) in [(-20.0f32, -1e-6f32), (1e-6, 20.0), (-87.0, -20.0), (20.0, 88.0)] {
            let (u, x) = worst(exp, f64::exp, sweep(lo, hi, 97));
            assert!(u <= 2, "exp({x}): {u} ulp");
        }
        assert_eq!(exp(0.0), 1.0);
        assert!(exp(f32::NAN).is_nan());
        assert!(exp(1e9).is_finite() && exp(-1e9) > 0.0, "clamped to normal results");
    }

    #[test]
    fn ln_is_within_two_ulp_on_the_squash_correction_range() {
        // ln(1 − tanh² + 10⁻⁶) takes arguments in [10⁻⁶, 1 + 10⁻⁶]
        let (u, x) = worst(ln, f64::ln, sweep(1e-6, 1.000_001, 61));
        assert!(u <= 2, "ln({x}): {u} ulp");
        let (u, x) = worst(ln, f64::ln, sweep(1.0, 1e30, 4099));
        assert!(u <= 2, "ln({x}): {u} ulp");
        assert_eq!(ln(1.0), 0.0);
        assert!(ln(f32::NAN).is_nan());
    }

    #[test]
    fn tanh_is_within_two_ulp_odd_and_saturates() {
        let (u, x) = worst(tanh, f64::tanh, sweep(1e-30, 12.0, 61));
        assert!(u <= 2, "tanh({x}): {u} ulp");
        for x in sweep(1e-6, 12.0, 9973) {
            assert_eq!(tanh(-x).to_bits(), (-tanh(x)).to_bits(), "odd at {x}");
        }
        assert_eq!(tanh(0.0).to_bits(), 0.0f32.to_bits());
        assert_eq!(tanh(-0.0).to_bits(), (-0.0f32).to_bits());
        assert_eq!((tanh(1e6), tanh(-f32::INFINITY)), (1.0, -1.0));
        assert!(tanh(f32::NAN).is_nan());
    }
}
