//! The forward and backward passes of an MLP written out by hand on flat parameter vectors, with
//! every buffer preallocated.
//!
//! Why not an autograd library: dfdx builds a tape and allocates a tensor for every operation, and
//! its elementwise ops are not fused. In a SAC step with batch 256 that overhead took about two
//! thirds of the time (54 gradient steps/s for 3×256 networks, where the same matrix products alone
//! run at ~140 GFLOP/s a core). Here each layer is one GEMM plus one fused pass for bias and ReLU,
//! and gradients are only computed where they are used (the actor loss needs the critics' input
//! gradients only, for the four action columns). dfdx stays as the independent reference the tests
//! check these passes against (`sac::reference_tests`).

use super::bf16::{matmul as product, Bf16Work};
use super::kernels::{add_bias, col_sum, relu_mask, View};
use super::layout::{Dense, Layout, Precision};

/// Activations of one forward pass, kept for the backward pass. Buffers grow, never shrink.
#[derive(Debug, Clone, Default)]
pub struct Acts {
    pub rows: usize,
    /// Post-ReLU output of every trunk layer, `rows × width`.
    pub hidden: Vec<Vec<f32>>,
    /// Output of every head, `rows × out`.
    pub heads: Vec<Vec<f32>>,
    /// The bf16 products' packing buffers (bf16 layouts only).
    bf16: Bf16Work,
    /// A one-row sample's noise and σ (`act`'s scratch, so acting allocates only the action it returns).
    pub(super) draw: Vec<f32>,
}

impl Acts {
    fn ensure(&mut self, l: &Layout, rows: usize) {
        self.rows = rows;
        self.hidden.resize_with(l.trunk.len(), Vec::new);
        self.heads.resize_with(l.heads.len(), Vec::new);
        for (v, d) in self.hidden.iter_mut().zip(&l.trunk) {
            v.resize(rows * d.out, 0.0);
        }
        for (v, d) in self.heads.iter_mut().zip(&l.heads) {
            v.resize(rows * d.out, 0.0);
        }
    }
}

/// y = x Wᵀ + b (and ReLU) for `rows` rows.
#[allow(clippy::too_many_arguments)]
fn dense_forward(prec: Precision, d: &Dense, p: &[f32], x: &[f32], rows: usize, y: &mut [f32], relu: bool, w: &mut Bf16Work) {
    product(prec, rows, d.out, d.inp, y, false, View::rows(x, d.inp), View::t(&p[d.w..d.b], d.inp), w);
    add_bias(&mut y[..rows * d.out], &p[d.b..d.b + d.out], relu);
}

/// The forward pass of `rows` input rows `x` (`rows × l.input`) into `acts`, in the layout's precision.
pub fn forward(l: &Layout, p: &[f32], x: &[f32], rows: usize, acts: &mut Acts) {
    forward_with(l.precision, l, p, x, rows, acts);
}

/// The forward pass in `prec` (acting passes fp32 whatever the layout's training precision).
pub fn forward_with(prec: Precision, l: &Layout, p: &[f32], x: &[f32], rows: usize, acts: &mut Acts) {
    assert_eq!(p.len(), l.len, "parameter vector does not match the layout");
    assert!(x.len() >= rows * l.input, "input too short");
    acts.ensure(l, rows);
    let Acts { hidden, heads, bf16, .. } = acts;
    for (i, d) in l.trunk.iter().enumerate() {
        let (done, rest) = hidden.split_at_mut(i);
        let input = if i == 0 { x } else { &done[i - 1][..] };
        dense_forward(prec, d, p, input, rows, &mut rest[0], true, bf16);
    }
    let last = &hidden[l.trunk.len() - 1];
    for (d, out) in l.heads.iter().zip(heads.iter_mut()) {
        dense_forward(prec, d, p, last, rows, out, false, bf16);
    }
}

/// Scratch space of one backward pass (two `rows × widest layer` buffers).
#[derive(Debug, Clone, Default)]
pub struct Scratch {
    a: Vec<f32>,
    b: Vec<f32>,
    bf16: Bf16Work,
}

/// The backward pass over rows `r0..r1` of a forward pass.
///
/// `dheads[h]` is ∂L/∂(head h's output) for those rows (`(r1 − r0) × out_h`). If `grad` is given it
/// receives ∂L/∂θ (overwritten, the layout's length). If `dx` is given as `(buffer, cols)`, it
/// receives ∂L/∂x for the first `cols` input columns (`(r1 − r0) × cols`, overwritten).
#[allow(clippy::too_many_arguments)]
pub fn backward(
    l: &Layout,
    p: &[f32],
    x: &[f32],
    acts: &Acts,
    r0: usize,
    r1: usize,
    dheads: &[&[f32]],
    mut grad: Option<&mut [f32]>,
    dx: Option<(&mut [f32], usize)>,
    s: &mut Scratch,
) {
    assert!(r0 <= r1 && r1 <= acts.rows, "row range outside the forward pass");
    assert_eq!(dheads.len(), l.heads.len());
    if let Some(g) = &grad {
        assert_eq!(g.len(), l.len, "gradient buffer does not match the layout");
    }
    let (n, prec) = (r1 - r0, l.precision);
    let widest = l.max_width();
    s.a.resize(n * widest, 0.0);
    s.b.resize(n * widest, 0.0);
    // the rows r0..r1 of layer i's input (the observation rows, or layer i − 1's output)
    let layer_in = |i: usize| -> &[f32] {
        let w = l.trunk[i].inp;
        if i == 0 {
            &x[r0 * w..r1 * w]
        } else {
            &acts.hidden[i - 1][r0 * w..r1 * w]
        }
    };
    let last_i = l.trunk.len() - 1;
    let h = l.last_width();
    let last = &acts.hidden[last_i][r0 * h..r1 * h];
    // heads: ∂L/∂(last hidden) = Σ_h dhead_h W_h; their weight gradients dhead_hᵀ · last
    let Scratch { a: d, b: dz, bf16: w } = s;
    for (k, (hd, dy)) in l.heads.iter().zip(dheads).enumerate() {
        assert!(dy.len() >= n * hd.out, "head gradient too short");
        product(prec, n, h, hd.out, d, k > 0, View::rows(dy, hd.out), View::rows(&p[hd.w..hd.b], h), w);
        if let Some(g) = grad.as_deref_mut() {
            product(prec, hd.out, h, n, &mut g[hd.w..hd.b], false, View::t(dy, hd.out), View::rows(last, h), w);
            col_sum(&dy[..n * hd.out], &mut g[hd.b..hd.b + hd.out]);
        }
    }
    let mut dx = dx;
    for i in (0..=last_i).rev() {
        let dl = &l.trunk[i];
        let width = dl.out;
        // through the ReLU (its output is positive exactly where its input was): `d` holds ∂L/∂(layer i's
        // output), `dz` receives ∂L/∂(its pre-activation), and `d` then ∂L/∂(layer i's input)
        relu_mask(&d[..n * width], &acts.hidden[i][r0 * width..r1 * width], &mut dz[..n * width]);
        let input = layer_in(i);
        if let Some(g) = grad.as_deref_mut() {
            product(prec, dl.out, dl.inp, n, &mut g[dl.w..dl.b], false, View::t(dz, width), View::rows(input, dl.inp), w);
            col_sum(&dz[..n * width], &mut g[dl.b..dl.b + dl.out]);
        }
        if i > 0 {
            product(prec, n, dl.inp, width, d, false, View::rows(dz, width), View::rows(&p[dl.w..dl.b], dl.inp), w);
        } else if let Some((buf, cols)) = dx.take() {
            assert!(cols <= dl.inp && buf.len() >= n * cols, "input gradient buffer too small");
            // W restricted to its first `cols` columns: element (o, j) at o·inp + j
            let rhs = View { data: &p[dl.w..dl.b], rs: dl.inp, cs: 1 };
            product(prec, n, cols, width, buf, false, View::rows(dz, width), rhs, w);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rapierworld_env::Rng;

    /// L = Σ w ⊙ [head0 | head1] of the forward pass of `x`.
    fn weighted_heads(l: &Layout, p: &[f32], x: &[f32], rows: usize, w: &[f32]) -> f64 {
        let mut acts = Acts::default();
        forward(l, p, x, rows, &mut acts);
        let (h0, h1) = (l.heads[0].out, l.heads[1].out);
        (0..rows)
            .map(|r| {
                (0..h0).map(|j| f64::from(acts.heads[0][r * h0 + j] * w[r * (h0 + h1) + j])).sum::<f64>()
                    + (0..h1).map(|j| f64::from(acts.heads[1][r * h1 + j] * w[r * (h0 + h1) + h0 + j])).sum::<f64>()
            })
            .sum()
    }

    #[test]
    fn backward_matches_finite_differences_with_uneven_widths() {
        // three trunk layers of different widths, two heads
        let l = Layout::new(6, &[8, 5, 7], &[3, 2]);
        let mut rng = Rng::seed_from_u64(5);
        let p: Vec<f32> = (0..l.len).map(|_| rng.next_f64() as f32 - 0.5).collect();
        let rows = 4;
        let x: Vec<f32> = (0..rows * 6).map(|_| rng.next_f64() as f32 - 0.5).collect();
        let w: Vec<f32> = (0..rows * 5).map(|_| rng.next_f64() as f32 - 0.5).collect();
        let mut acts = Acts::default();
        forward(&l, &p, &x, rows, &mut acts);
        let d0: Vec<f32> = (0..rows).flat_map(|r| w[r * 5..r * 5 + 3].to_vec()).collect();
        let d1: Vec<f32> = (0..rows).flat_map(|r| w[r * 5 + 3..r * 5 + 5].to_vec()).collect();
        let mut g = vec![0.0; l.len];
        let mut dx = vec![0.0; rows * 2];
        backward(&l, &p, &x, &acts, 0, rows, &[&d0, &d1], Some(&mut g), Some((&mut dx, 2)), &mut Scratch::default());
        let h = 1e-3f32;
        let fd = |k: usize, h: f32| {
            let (mut a, mut b) = (p.clone(), p.clone());
            a[k] += h;
            b[k] -= h;
            (weighted_heads(&l, &a, &x, rows, &w) - weighted_heads(&l, &b, &x, rows, &w)) / (2.0 * f64::from(h))
        };
        // a central difference that straddles a ReLU kink is not a derivative: such parameters show
        // up as two step sizes disagreeing, and are skipped (a few at most)
        let mut kinks = 0;
        for k in 0..l.len {
            let (f1, f2) = (fd(k, h), fd(k, h / 4.0));
            if (f1 - f2).abs() > 1e-3 {
                kinks += 1;
                continue;
            }
            assert!((f2 - f64::from(g[k])).abs() < 2e-3, "param {k}: {f2} vs {}", g[k]);
        }
        assert!(kinks * 20 <= l.len, "{kinks} of {} parameters near a kink", l.len);
        assert!(g.iter().any(|v| v.abs() > 1e-3), "a zero gradient would pass the check trivially");
        // input gradient, first two columns
        for r in 0..rows {
            for c in 0..2 {
                let (mut a, mut b) = (x.clone(), x.clone());
                a[r * 6 + c] += h;
                b[r * 6 + c] -= h;
                let fd = (weighted_heads(&l, &p, &a, rows, &w) - weighted_heads(&l, &p, &b, rows, &w)) / (2.0 * f64::from(h));
                assert!((fd - f64::from(dx[r * 2 + c])).abs() < 2e-3, "dx[{r},{c}]");
            }
        }
        // a row range gives the rows' share: two halves sum to the whole
        let mut g1 = vec![0.0; l.len];
        let mut g2 = vec![0.0; l.len];
        backward(&l, &p, &x, &acts, 0, 2, &[&d0[..6], &d1[..4]], Some(&mut g1), None, &mut Scratch::default());
        backward(&l, &p, &x, &acts, 2, 4, &[&d0[6..], &d1[4..]], Some(&mut g2), None, &mut Scratch::default());
        for k in 0..l.len {
            assert!((g1[k] + g2[k] - g[k]).abs() < 1e-5);
        }
    }

    #[test]
    fn bf16_passes_track_the_fp32_ones_within_bf16s_precision() {
        if crate::nn::bf16::kernel().is_err() {
            return; // no AMX here: SacConfig::validate refuses bf16, nothing to compare
        }
        let mut rng = Rng::seed_from_u64(8);
        let l32 = Layout::new(39, &[64, 48], &[4, 4]);
        let l16 = l32.clone().with_precision(Precision::Bf16);
        let mut p: Vec<f32> = (0..l32.len).map(|_| rng.next_f64() as f32 - 0.5).collect();
        // trunk biases of 3: every ReLU stays active, so no unit's mask flips between the two precisions
        // (a pre-activation within bf16's rounding of 0 would flip, a whole term, not a rounding error)
        for d in &l32.trunk {
            p[d.b..d.b + d.out].fill(3.0);
        }
        let rows = 37;
        let x: Vec<f32> = (0..rows * 39).map(|_| rng.next_f64() as f32 * 2.0 - 1.0).collect();
        let dy: Vec<f32> = (0..rows * 4).map(|_| rng.next_f64() as f32 - 0.5).collect();
        let run = |l: &Layout| {
            let mut acts = Acts::default();
            forward(l, &p, &x, rows, &mut acts);
            let (mut g, mut dx) = (vec![0.0; l.len], vec![0.0; rows * 4]);
            backward(l, &p, &x, &acts, 0, rows, &[&dy, &dy], Some(&mut g), Some((&mut dx, 4)), &mut Scratch::default());
            (acts.heads[0].clone(), g, dx)
        };
        let (a, b) = (run(&l32), run(&l16));
        // relative to each quantity's scale: bf16 rounds every operand to 8 significant bits (2^-8 = 0.4 %),
        // through two layers of products
        for (name, x32, x16) in [("head", &a.0, &b.0), ("gradient", &a.1, &b.1), ("input gradient", &a.2, &b.2)] {
            let scale = x32.iter().map(|v| v.abs()).fold(0.0f32, f32::max);
            let err = x32.iter().zip(x16).map(|(u, v)| (u - v).abs()).fold(0.0f32, f32::max);
            assert!(err <= 0.02 * scale && err > 0.0, "{name}: max error {err} against scale {scale}");
        }
    }
}
