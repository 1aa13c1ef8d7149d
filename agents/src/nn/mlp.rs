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

use super::kernels::{add_bias, col_sum, matmul, relu_mask, View};
use super::layout::{Dense, Layout};

/// Activations of one forward pass, kept for the backward pass. Buffers grow, never shrink.
#[derive(Debug, Clone, Default)]
pub struct Acts {
    pub rows: usize,
    /// Post-ReLU output of every trunk layer, `rows × width`.
    pub hidden: Vec<Vec<f32>>,
    /// Output of every head, `rows × out`.
    pub heads: Vec<Vec<f32>>,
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
fn dense_forward(d: &Dense, p: &[f32], x: &[f32], rows: usize, y: &mut [f32], relu: bool) {
    matmul(rows, d.out, d.inp, y, false, View::rows(x, d.inp), View::t(&p[d.w..d.b], d.inp));
    add_bias(&mut y[..rows * d.out], &p[d.b..d.b + d.out], relu);
}

/// The forward pass of `rows` input rows `x` (`rows × l.input`) into `acts`.
pub fn forward(l: &Layout, p: &[f32], x: &[f32], rows: usize, acts: &mut Acts) {
    assert_eq!(p.len(), l.len, "parameter vector does not match the layout");
    assert!(x.len() >= rows * l.input, "input too short");
    acts.ensure(l, rows);
    for (i, d) in l.trunk.iter().enumerate() {
        let (done, rest) = acts.hidden.split_at_mut(i);
        let input = if i == 0 { x } else { &done[i - 1][..] };
        dense_forward(d, p, input, rows, &mut rest[0], true);
    }
    let last = &acts.hidden[l.trunk.len() - 1];
    for (d, out) in l.heads.iter().zip(acts.heads.iter_mut()) {
        dense_forward(d, p, last, rows, out, false);
    }
}

/// Scratch space of one backward pass (two `rows × widest layer` buffers).
#[derive(Debug, Clone, Default)]
pub struct Scratch {
    a: Vec<f32>,
    b: Vec<f32>,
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
    let n = r1 - r0;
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
    let (mut d, mut prev) = (&mut s.a, &mut s.b);
    for (k, (hd, dy)) in l.heads.iter().zip(dheads).enumerate() {
        assert!(dy.len() >= n * hd.out, "head gradient too short");
        matmul(n, h, hd.out, d, k > 0, View::rows(dy, hd.out), View::rows(&p[hd.w..hd.b], h));
        if let Some(g) = grad.as_deref_mut() {
            matmul(hd.out, h, n, &mut g[hd.w..hd.b], false, View::t(dy, hd.out), View::rows(last, h));
            col_sum(&dy[..n * hd.out], &mut g[hd.b..hd.b + hd.out]);
        }
    }
    let mut dx = dx;
    for i in (0..=last_i).rev() {
        let dl = &l.trunk[i];
        let w = dl.out;
        // through the ReLU: its output is positive exactly where its input was
        relu_mask(&mut d[..n * w], &acts.hidden[i][r0 * w..r1 * w]);
        let input = layer_in(i);
        if let Some(g) = grad.as_deref_mut() {
            matmul(dl.out, dl.inp, n, &mut g[dl.w..dl.b], false, View::t(d, w), View::rows(input, dl.inp));
            col_sum(&d[..n * w], &mut g[dl.b..dl.b + dl.out]);
        }
        if i > 0 {
            matmul(n, dl.inp, w, prev, false, View::rows(d, w), View::rows(&p[dl.w..dl.b], dl.inp));
            std::mem::swap(&mut d, &mut prev);
        } else if let Some((buf, cols)) = dx.take() {
            assert!(cols <= dl.inp && buf.len() >= n * cols, "input gradient buffer too small");
            // W restricted to its first `cols` columns: element (o, j) at o·inp + j
            matmul(n, cols, w, buf, false, View::rows(d, w), View { data: &p[dl.w..dl.b], rs: dl.inp, cs: 1 });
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
}
