//! Elementwise kernels and the one-thread matrix product under the MLP passes.
//!
//! The elementwise loops are compiled three times (AVX-512, AVX2, baseline) and picked at run time;
//! they are lane-independent IEEE operations without reassociation, so every path gives
//! bit-identical results. The matrix product is the `gemm` crate's (AVX-512 kernels through its
//! `x86-v4` feature, chosen at run time too).

use gemm::{gemm, Parallelism};

/// Defines `fn $name(args)` that runs the loop `$body` compiled for AVX-512, else AVX2, else
/// baseline x86-64 / other targets, picked at run time.
macro_rules! simd_fn {
    ($(#[$m:meta])* $vis:vis fn $name:ident($($a:ident: $t:ty),* $(,)?) $body:block) => {
        $(#[$m])*
        $vis fn $name($($a: $t),*) {
            #[inline(always)]
            fn generic($($a: $t),*) $body
            #[cfg(target_arch = "x86_64")]
            {
                #[target_feature(enable = "avx512f")]
                unsafe fn avx512($($a: $t),*) {
                    generic($($a),*)
                }
                #[target_feature(enable = "avx2")]
                unsafe fn avx2($($a: $t),*) {
                    generic($($a),*)
                }
                if std::arch::is_x86_feature_detected!("avx512f") {
                    // SAFETY: the CPU supports the instructions the function was compiled with.
                    return unsafe { avx512($($a),*) };
                }
                if std::arch::is_x86_feature_detected!("avx2") {
                    // SAFETY: as above.
                    return unsafe { avx2($($a),*) };
                }
            }
            generic($($a),*)
        }
    };
}
pub(crate) use simd_fn;

simd_fn! {
    /// y ← max(y + b, 0) (ReLU) or y + b, row by row.
    pub fn add_bias(y: &mut [f32], bias: &[f32], relu: bool) {
        let n = bias.len();
        for row in y.chunks_exact_mut(n) {
            if relu {
                for (v, b) in row.iter_mut().zip(bias) {
                    *v = (*v + b).max(0.0);
                }
            } else {
                for (v, b) in row.iter_mut().zip(bias) {
                    *v += b;
                }
            }
        }
    }
}

simd_fn! {
    /// out ← g where y > 0, else 0 (the ReLU's backward pass, from its output).
    ///
    /// Out of place on purpose: in place, the compiler turns the loop into masked stores of the
    /// zeros (`vmaskmovps`), which AMD's cores microcode; that took 8 % of a 2 × 64 SAC step.
    pub fn relu_mask(g: &[f32], y: &[f32], out: &mut [f32]) {
        for ((o, g), y) in out.iter_mut().zip(g).zip(y) {
            *o = if *y > 0.0 { *g } else { 0.0 };
        }
    }
}

simd_fn! {
    /// db ← Σ over the rows of `d` (`rows × db.len()`), rows in order.
    pub fn col_sum(d: &[f32], db: &mut [f32]) {
        db.fill(0.0);
        for row in d.chunks_exact(db.len()) {
            for (s, v) in db.iter_mut().zip(row) {
                *s += v;
            }
        }
    }
}

simd_fn! {
    /// a ← a + b.
    pub fn add_assign(a: &mut [f32], b: &[f32]) {
        for (a, b) in a.iter_mut().zip(b) {
            *a += b;
        }
    }
}

simd_fn! {
    /// Polyak averaging: t ← (1 − τ) t + τ c.
    fn polyak_kernel(t: &mut [f32], c: &[f32], tau: f32) {
        for (t, c) in t.iter_mut().zip(c) {
            *t = *t * (1.0 - tau) + *c * tau;
        }
    }
}

/// Polyak averaging of a target network's parameters toward `c`: t ← (1 − τ) t + τ c.
pub fn polyak(t: &mut [f32], c: &[f32], tau: f32) {
    assert_eq!(t.len(), c.len(), "target and network differ in size");
    polyak_kernel(t, c, tau);
}

/// A row-major or transposed view of a matrix for [`matmul`]: element (i, j) is `data[i·rs + j·cs]`.
#[derive(Clone, Copy)]
pub struct View<'a> {
    pub data: &'a [f32],
    pub rs: usize,
    pub cs: usize,
}

impl<'a> View<'a> {
    pub fn rows(data: &'a [f32], cols: usize) -> Self {
        Self { data, rs: cols, cs: 1 }
    }
    /// The transpose of the row-major matrix `data` with `cols` columns.
    pub fn t(data: &'a [f32], cols: usize) -> Self {
        Self { data, rs: 1, cs: cols }
    }
    fn check(&self, r: usize, c: usize) {
        assert!(r == 0 || c == 0 || (r - 1) * self.rs + (c - 1) * self.cs < self.data.len(), "matrix view out of bounds");
    }
}

/// dst (`m×n`, row-major) = lhs (`m×k`) · rhs (`k×n`), added to dst if `acc`. One thread.
pub fn matmul(m: usize, n: usize, k: usize, dst: &mut [f32], acc: bool, lhs: View<'_>, rhs: View<'_>) {
    if m == 0 || n == 0 {
        return;
    }
    assert!(dst.len() >= m * n, "matmul destination too small");
    lhs.check(m, k);
    rhs.check(k, n);
    if k == 0 {
        if !acc {
            dst[..m * n].fill(0.0);
        }
        return;
    }
    // SAFETY: the bounds of all three views were checked above; dst does not alias lhs or rhs (it is
    // a distinct &mut borrow).
    unsafe {
        gemm(
            m,
            n,
            k,
            dst.as_mut_ptr(),
            1,
            n as isize,
            acc,
            lhs.data.as_ptr(),
            lhs.cs as isize,
            lhs.rs as isize,
            rhs.data.as_ptr(),
            rhs.cs as isize,
            rhs.rs as isize,
            1.0,
            1.0,
            false,
            false,
            false,
            Parallelism::None,
        );
    }
}

/// Runs two closures, on two threads if `parallel`.
pub fn pair<A: Send, B: Send>(parallel: bool, a: impl FnOnce() -> A + Send, b: impl FnOnce() -> B + Send) -> (A, B) {
    if parallel {
        rayon::join(a, b)
    } else {
        (a(), b())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rapierworld_env::Rng;

    fn naive(m: usize, n: usize, k: usize, a: &[f32], b: &[f32]) -> Vec<f32> {
        let mut c = vec![0.0; m * n];
        for i in 0..m {
            for j in 0..n {
                c[i * n + j] = (0..k).map(|t| a[i * k + t] * b[t * n + j]).sum();
            }
        }
        c
    }

    #[test]
    fn matmul_views_match_a_naive_product() {
        let mut rng = Rng::seed_from_u64(1);
        let (m, n, k) = (7, 5, 9);
        let a: Vec<f32> = (0..m * k).map(|_| rng.next_f64() as f32 - 0.5).collect();
        let b: Vec<f32> = (0..k * n).map(|_| rng.next_f64() as f32 - 0.5).collect();
        let want = naive(m, n, k, &a, &b);
        let mut c = vec![0.0; m * n];
        matmul(m, n, k, &mut c, false, View::rows(&a, k), View::rows(&b, n));
        // transposed storage of both operands
        let at: Vec<f32> = (0..k * m).map(|i| a[(i % m) * k + i / m]).collect();
        let bt: Vec<f32> = (0..n * k).map(|i| b[(i % k) * n + i / k]).collect();
        let mut c2 = vec![1.0; m * n];
        matmul(m, n, k, &mut c2, false, View::t(&at, m), View::t(&bt, k));
        let mut c3 = want.clone();
        matmul(m, n, k, &mut c3, true, View::rows(&a, k), View::rows(&b, n));
        for i in 0..m * n {
            assert!((c[i] - want[i]).abs() < 1e-5 && (c2[i] - want[i]).abs() < 1e-5);
            assert!((c3[i] - 2.0 * want[i]).abs() < 1e-5, "accumulate");
        }
    }
}
