//! The fused training kernels: forward and backward passes of the MLPs written out by hand on flat
//! parameter vectors, with every buffer preallocated.
//!
//! Why: dfdx builds a tape and allocates a tensor for every operation, and its elementwise ops are
//! not fused. In a SAC step with batch 256 that overhead took about two thirds of the time (54
//! gradient steps/s for 3×256 networks, where the same matrix products alone run at ~140 GFLOP/s a
//! core). Here each layer is one GEMM (the `gemm` crate, the same kernels dfdx calls, AVX-512 where
//! the CPU has it) plus one fused pass for bias and ReLU; gradients are only computed where they are
//! used (the critics' backward pass in the actor loss computes input gradients only, for the four
//! action columns).
//!
//! The parameter layout is exactly dfdx's visiting order (`nets::flatten`): for every `Linear` the
//! weight `[out, in]` row-major, then the bias; trunk layers first, then the heads. dfdx builds and
//! initialises the networks, and the tests check every pass here against dfdx's autograd.

use gemm::{gemm, Parallelism};

use rapierworld_env::rng::Rng;
use rapierworld_env::{ACT_DIM, OBS_DIM};

use crate::nets::{CRITIC_IN, LOG_STD_MAX, LOG_STD_MIN, TANH_EPS};

/// −½ ln 2π, the log density of N(0, 1) at 0 up to the quadratic term.
const HALF_LN_2PI: f32 = 0.918_938_5;

/// Defines `fn $name(args)` that runs the loop `$body` compiled for AVX-512, else AVX2, else
/// baseline x86-64 / other targets, picked at run time. The loops are elementwise (lane-independent
/// IEEE operations, no reassociation), so every path gives bit-identical results.
macro_rules! simd_fn {
    ($(#[$m:meta])* fn $name:ident($($a:ident: $t:ty),* $(,)?) $body:block) => {
        $(#[$m])*
        fn $name($($a: $t),*) {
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

simd_fn! {
    /// y ← max(y + b, 0) (ReLU) or y + b, row by row.
    fn add_bias(y: &mut [f32], bias: &[f32], relu: bool) {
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
    /// g ← g where y > 0, else 0 (the ReLU's backward pass, from its output).
    fn relu_mask(g: &mut [f32], y: &[f32]) {
        for (g, y) in g.iter_mut().zip(y) {
            *g = if *y > 0.0 { *g } else { 0.0 };
        }
    }
}

simd_fn! {
    /// db ← Σ over the rows of `d` (`rows × db.len()`), rows in order.
    fn col_sum(d: &[f32], db: &mut [f32]) {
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
    fn add_assign(a: &mut [f32], b: &[f32]) {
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

simd_fn! {
    /// The Adam update of a slice (coefficients k = [lr, 1/(1−β₁ᵗ), 1/(1−β₂ᵗ)]).
    fn adam_kernel(p: &mut [f32], g: &[f32], m: &mut [f32], v: &mut [f32], k: [f32; 3]) {
        let [lr, c1, c2] = k;
        for (((p, g), m), v) in p.iter_mut().zip(g).zip(m.iter_mut()).zip(v.iter_mut()) {
            let mm = *m * Adam::BETA1 + g * (1.0 - Adam::BETA1);
            let vv = *v * Adam::BETA2 + g * g * (1.0 - Adam::BETA2);
            // Subnormal moments are flushed to zero: arithmetic on them takes a microcode assist
            // (~100 cycles) on x86, and dead ReLU units leave many m decaying through that range.
            // Their share of θ's update is below 10⁻³⁰, far under f32 resolution of θ.
            *m = if mm.abs() < f32::MIN_POSITIVE { 0.0 } else { mm };
            *v = if vv < f32::MIN_POSITIVE { 0.0 } else { vv };
            *p -= lr * (*m * c1) / ((*v * c2).sqrt() + Adam::EPS);
        }
    }
}

/// Where one dense layer lives in a flat parameter vector.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Dense {
    /// Offset of the weight `[out, in]`, row-major.
    pub w: usize,
    /// Offset of the bias `[out]`.
    pub b: usize,
    pub inp: usize,
    pub out: usize,
}

/// An MLP: ReLU trunk layers, then linear heads that all read the last hidden layer.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Layout {
    pub input: usize,
    pub hidden: usize,
    pub trunk: Vec<Dense>,
    pub heads: Vec<Dense>,
    /// Number of parameters.
    pub len: usize,
}

impl Layout {
    pub fn new(input: usize, hidden: usize, layers: usize, heads: &[usize]) -> Self {
        assert!(layers >= 1, "an MLP needs a hidden layer");
        let mut off = 0;
        let mut dense = |inp: usize, out: usize| {
            let d = Dense { w: off, b: off + inp * out, inp, out };
            off += inp * out + out;
            d
        };
        let trunk = (0..layers).map(|l| dense(if l == 0 { input } else { hidden }, hidden)).collect();
        let heads = heads.iter().map(|&o| dense(hidden, o)).collect();
        Self { input, hidden, trunk, heads, len: off }
    }

    /// The actor: observation in, heads μ and log σ (each `ACT_DIM` wide).
    pub fn actor(hidden: usize, layers: usize) -> Self {
        Self::new(OBS_DIM, hidden, layers, &[ACT_DIM, ACT_DIM])
    }

    /// The critic: (a, s) in, one value out.
    pub fn critic(hidden: usize, layers: usize) -> Self {
        Self::new(CRITIC_IN, hidden, layers, &[1])
    }
}

/// A row-major or transposed view of a matrix for [`matmul`]: element (i, j) is `data[i·rs + j·cs]`.
#[derive(Clone, Copy)]
struct View<'a> {
    data: &'a [f32],
    rs: usize,
    cs: usize,
}

impl<'a> View<'a> {
    fn rows(data: &'a [f32], cols: usize) -> Self {
        Self { data, rs: cols, cs: 1 }
    }
    /// The transpose of the row-major matrix `data` with `cols` columns.
    fn t(data: &'a [f32], cols: usize) -> Self {
        Self { data, rs: 1, cs: cols }
    }
    fn check(&self, r: usize, c: usize) {
        assert!(r == 0 || c == 0 || (r - 1) * self.rs + (c - 1) * self.cs < self.data.len(), "matrix view out of bounds");
    }
}

/// dst (`m×n`, row-major) = lhs (`m×k`) · rhs (`k×n`), added to dst if `acc`. One thread.
fn matmul(m: usize, n: usize, k: usize, dst: &mut [f32], acc: bool, lhs: View<'_>, rhs: View<'_>) {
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

/// Activations of one forward pass, kept for the backward pass. Buffers grow, never shrink.
#[derive(Debug, Clone, Default)]
pub struct Acts {
    pub rows: usize,
    /// Post-ReLU output of every trunk layer, `rows × hidden`.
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

/// Scratch space of one backward pass (two `rows × hidden` buffers).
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
    let h = l.hidden;
    s.a.resize(n * h, 0.0);
    s.b.resize(n * h, 0.0);
    let layer_in = |i: usize| -> &[f32] {
        if i == 0 {
            &x[r0 * l.input..r1 * l.input]
        } else {
            &acts.hidden[i - 1][r0 * h..r1 * h]
        }
    };
    let last_i = l.trunk.len() - 1;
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
        // through the ReLU: its output is positive exactly where its input was
        relu_mask(&mut d[..n * h], &acts.hidden[i][r0 * h..r1 * h]);
        let input = layer_in(i);
        if let Some(g) = grad.as_deref_mut() {
            matmul(dl.out, dl.inp, n, &mut g[dl.w..dl.b], false, View::t(d, h), View::rows(input, dl.inp));
            col_sum(&d[..n * h], &mut g[dl.b..dl.b + dl.out]);
        }
        if i > 0 {
            matmul(n, dl.inp, h, prev, false, View::rows(d, h), View::rows(&p[dl.w..dl.b], dl.inp));
            std::mem::swap(&mut d, &mut prev);
        } else if let Some((buf, cols)) = dx.take() {
            assert!(cols <= dl.inp && buf.len() >= n * cols, "input gradient buffer too small");
            // W restricted to its first `cols` columns: element (o, j) at o·inp + j
            matmul(n, cols, h, buf, false, View::rows(d, h), View { data: &p[dl.w..dl.b], rs: dl.inp, cs: 1 });
        }
    }
}

/// Adam as torch and dfdx compute it, over a flat parameter vector.
#[derive(Debug, Clone, PartialEq)]
pub struct Adam {
    pub lr: f32,
    pub m: Vec<f32>,
    pub v: Vec<f32>,
    pub t: u64,
}

impl Adam {
    pub const BETA1: f32 = 0.9;
    pub const BETA2: f32 = 0.999;
    pub const EPS: f32 = 1e-8;

    pub fn new(len: usize, lr: f64) -> Self {
        Self { lr: lr as f32, m: vec![0.0; len], v: vec![0.0; len], t: 0 }
    }

    /// m ← β₁m + (1−β₁)g, v ← β₂v + (1−β₂)g², θ ← θ − lr · m̂ / (√v̂ + ε).
    pub fn step(&mut self, p: &mut [f32], g: &[f32]) {
        self.step_split(p, g, false);
    }

    /// [`Adam::step`] with the vector cut in two halves updated on two threads if `parallel`
    /// (the same arithmetic either way).
    pub fn step_split(&mut self, p: &mut [f32], g: &[f32], parallel: bool) {
        assert!(p.len() == self.m.len() && g.len() == p.len(), "Adam state does not match the parameters");
        self.t += 1;
        let t = self.t.min(i32::MAX as u64) as i32;
        let k = [self.lr, (1.0 - Self::BETA1.powi(t)).recip(), (1.0 - Self::BETA2.powi(t)).recip()];
        let h = p.len() / 2;
        let (p0, p1) = p.split_at_mut(h);
        let (g0, g1) = g.split_at(h);
        let (m0, m1) = self.m.split_at_mut(h);
        let (v0, v1) = self.v.split_at_mut(h);
        pair(parallel, || adam_kernel(p0, g0, m0, v0, k), || adam_kernel(p1, g1, m1, v1, k));
    }
}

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
/// with log σ clamped to [−20, 2] (stable-baselines3). Writes a, log π and σ (kept for the backward pass).
pub fn squash(mu: &[f32], log_std: &[f32], eps: &[f32], a: &mut [f32], logp: &mut [f32], std: &mut [f32]) {
    let rows = logp.len();
    for r in 0..rows {
        let mut gauss = 0.0f32;
        let mut corr = 0.0f32;
        for j in r * ACT_DIM..(r + 1) * ACT_DIM {
            let ls = log_std[j].clamp(LOG_STD_MIN, LOG_STD_MAX);
            let s = ls.exp();
            std[j] = s;
            gauss += -ls - 0.5 * eps[j] * eps[j] - HALF_LN_2PI;
            let t = (mu[j] + s * eps[j]).tanh();
            a[j] = t;
            corr += (1.0 - t * t + TANH_EPS).ln();
        }
        logp[r] = gauss - corr;
    }
}

/// The critic input rows (a, s).
pub fn critic_rows(obs: &[f32], act: &[f32], rows: usize, x: &mut Vec<f32>) {
    x.clear();
    for i in 0..rows {
        x.extend_from_slice(&act[i * ACT_DIM..(i + 1) * ACT_DIM]);
        x.extend_from_slice(&obs[i * OBS_DIM..(i + 1) * OBS_DIM]);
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

/// One critic's part of the actor-loss pass: Q_i(s, a) and ∂(loss)/∂a through it.
#[derive(Debug, Clone, Default)]
pub struct CriticProbe {
    acts: Acts,
    scratch: Scratch,
    /// ∂L/∂Q_i per row.
    dq: Vec<f32>,
    /// ∂L/∂a per row through this critic (`rows × ACT_DIM`).
    pub da: Vec<f32>,
}

impl CriticProbe {
    fn q(&self) -> &[f32] {
        &self.acts.heads[0]
    }
}

/// A policy's loss pass: a ~ π(·|s) by reparameterisation, the loss
/// L = mean_b [ α log π(a_b|s_b) − min_i Q_i(s_b, a_b) ] and ∂L/∂φ, everything preallocated.
#[derive(Debug, Clone, Default)]
pub struct PolicyPass {
    pub rows: usize,
    pub acts: Acts,
    pub eps: Vec<f32>,
    pub a: Vec<f32>,
    pub logp: Vec<f32>,
    std: Vec<f32>,
    x: Vec<f32>,
    probes: [CriticProbe; 2],
    dmu: Vec<f32>,
    dls: Vec<f32>,
    grads: [Vec<f32>; 2],
    scratch: [Scratch; 2],
}

impl PolicyPass {
    /// Draws the noise ε for `rows` rows (done on the calling thread, so the stream is fixed).
    pub fn draw(&mut self, rng: &mut Rng, rows: usize) {
        self.rows = rows;
        self.eps.resize(rows * ACT_DIM, 0.0);
        fill_normal(rng, &mut self.eps);
    }

    /// The actor's forward pass on `obs` and the squashed sample with the drawn ε.
    pub fn sample(&mut self, l: &Layout, p: &[f32], obs: &[f32]) {
        let rows = self.rows;
        forward(l, p, obs, rows, &mut self.acts);
        self.a.resize(rows * ACT_DIM, 0.0);
        self.std.resize(rows * ACT_DIM, 0.0);
        self.logp.resize(rows, 0.0);
        squash(&self.acts.heads[0], &self.acts.heads[1], &self.eps, &mut self.a, &mut self.logp, &mut self.std);
    }

    /// Mean log π of the sample.
    pub fn logp_mean(&self) -> f64 {
        self.logp.iter().map(|v| f64::from(*v)).sum::<f64>() / self.rows.max(1) as f64
    }

    /// The loss of the sample against `critics` and ∂L/∂φ (returned as a slice of the pass's buffer).
    /// `sample` must have run with the same parameters `p`.
    #[allow(clippy::too_many_arguments)]
    pub fn loss_grad(
        &mut self,
        al: &Layout,
        p: &[f32],
        obs: &[f32],
        cl: &Layout,
        critics: [&[f32]; 2],
        alpha: f32,
        parallel: bool,
    ) -> (f64, &[f32]) {
        let n = self.rows;
        critic_rows(obs, &self.a, n, &mut self.x);
        let x = &self.x;
        let [p0, p1] = &mut self.probes;
        for probe in [&mut *p0, &mut *p1] {
            probe.dq.resize(n, 0.0);
            probe.da.resize(n * ACT_DIM, 0.0);
        }
        pair(parallel, || forward(cl, critics[0], x, n, &mut p0.acts), || forward(cl, critics[1], x, n, &mut p1.acts));
        // the gradient of −mean min_i Q_i flows into the smaller critic of each row (torch.min keeps
        // the first on ties)
        let mut min_q_sum = 0.0f64;
        let inv_n = 1.0 / n as f32;
        for r in 0..n {
            let (q0, q1) = (p0.q()[r], p1.q()[r]);
            let first = q0 <= q1;
            min_q_sum += f64::from(if first { q0 } else { q1 });
            p0.dq[r] = if first { -inv_n } else { 0.0 };
            p1.dq[r] = if first { 0.0 } else { -inv_n };
        }
        let probe_back = |probe: &mut CriticProbe, cp: &[f32]| {
            let CriticProbe { acts, scratch, dq, da } = probe;
            backward(cl, cp, x, acts, 0, n, &[&dq[..]], None, Some((&mut da[..], ACT_DIM)), scratch);
        };
        pair(parallel, || probe_back(p0, critics[0]), || probe_back(p1, critics[1]));
        // heads: a = tanh(μ + σε) with log π's own dependence on a and on log σ
        self.dmu.resize(n * ACT_DIM, 0.0);
        self.dls.resize(n * ACT_DIM, 0.0);
        let k = alpha * inv_n;
        for j in 0..n * ACT_DIM {
            let a = self.a[j];
            let da = p0.da[j] + p1.da[j] + k * 2.0 * a / (1.0 - a * a + TANH_EPS);
            let du = da * (1.0 - a * a);
            self.dmu[j] = du;
            let ls = self.acts.heads[1][j];
            self.dls[j] = if (LOG_STD_MIN..=LOG_STD_MAX).contains(&ls) { -k + du * self.eps[j] * self.std[j] } else { 0.0 };
        }
        // backward through the actor, the batch split in two halves (one per thread), then summed
        let half = n / 2;
        let (acts, dmu, dls) = (&self.acts, &self.dmu, &self.dls);
        let [g0, g1] = &mut self.grads;
        g0.resize(al.len, 0.0);
        g1.resize(al.len, 0.0);
        let [s0, s1] = &mut self.scratch;
        let back = |r0: usize, r1: usize, g: &mut Vec<f32>, s: &mut Scratch| {
            let hd = [&dmu[r0 * ACT_DIM..r1 * ACT_DIM], &dls[r0 * ACT_DIM..r1 * ACT_DIM]];
            backward(al, p, obs, acts, r0, r1, &hd, Some(&mut g[..]), None, s);
        };
        pair(parallel, || back(0, half, g0, s0), || back(half, n, g1, s1));
        let h = al.len / 2;
        let (a0, a1) = g0.split_at_mut(h);
        let (b0, b1) = g1.split_at(h);
        pair(parallel, || add_assign(a0, b0), || add_assign(a1, b1));
        let loss = f64::from(alpha) * self.logp_mean() - min_q_sum / n as f64;
        (loss, &self.grads[0])
    }
}

/// One critic's training state: its forward passes and gradient buffer.
#[derive(Debug, Clone, Default)]
pub struct CriticWork {
    target_acts: Acts,
    acts: Acts,
    scratch: Scratch,
    dq: Vec<f32>,
    pub grad: Vec<f32>,
}

impl CriticWork {
    /// Q'(s', a') of the target network for the rows `x` = (a', s').
    pub fn target_q(&mut self, l: &Layout, target: &[f32], x: &[f32], rows: usize) -> &[f32] {
        forward(l, target, x, rows, &mut self.target_acts);
        &self.target_acts.heads[0]
    }

    /// ½ mean (Q(x) − y)² and its gradient in `self.grad`.
    pub fn loss_grad(&mut self, l: &Layout, p: &[f32], x: &[f32], y: &[f32]) -> f64 {
        let n = y.len();
        forward(l, p, x, n, &mut self.acts);
        self.dq.resize(n, 0.0);
        let mut sq = 0.0f64;
        for (r, (q, t)) in self.acts.heads[0].iter().zip(y).enumerate() {
            let e = q - t;
            sq += f64::from(e) * f64::from(e);
            self.dq[r] = e / n as f32;
        }
        self.grad.resize(l.len, 0.0);
        backward(l, p, x, &self.acts, 0, n, &[&self.dq[..]], Some(&mut self.grad[..]), None, &mut self.scratch);
        0.5 * sq / n as f64
    }
}

/// The action of an actor for one observation: tanh(μ) if `deterministic`, else a sample.
pub fn act(l: &Layout, p: &[f32], obs: &[f32], deterministic: bool, rng: &mut Rng, acts: &mut Acts) -> [f32; ACT_DIM] {
    forward(l, p, obs, 1, acts);
    let (mu, ls) = (&acts.heads[0], &acts.heads[1]);
    let mut out = [0.0f32; ACT_DIM];
    if deterministic {
        for j in 0..ACT_DIM {
            out[j] = mu[j].tanh();
        }
    } else {
        let mut eps = [0.0f32; ACT_DIM];
        fill_normal(rng, &mut eps);
        let (mut logp, mut std) = ([0.0f32], [0.0f32; ACT_DIM]);
        squash(mu, ls, &eps, &mut out, &mut logp, &mut std);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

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

    #[test]
    fn layout_offsets_are_contiguous() {
        let l = Layout::actor(256, 3);
        assert_eq!(l.trunk[0], Dense { w: 0, b: 39 * 256, inp: 39, out: 256 });
        assert_eq!(l.len, 39 * 256 + 256 + 2 * (256 * 256 + 256) + 2 * (256 * 4 + 4));
        assert_eq!(l.heads[1].b + 4, l.len);
    }

    #[test]
    fn backward_matches_finite_differences() {
        let l = Layout::new(6, 8, 2, &[3, 2]);
        let mut rng = Rng::seed_from_u64(5);
        let p: Vec<f64> = (0..l.len).map(|_| rng.next_f64() - 0.5).collect();
        let rows = 4;
        let x: Vec<f32> = (0..rows * 6).map(|_| rng.next_f64() as f32 - 0.5).collect();
        let w: Vec<f32> = (0..rows * 5).map(|_| rng.next_f64() as f32 - 0.5).collect();
        // L = Σ w ⊙ [head0 | head1]
        let loss = |p: &[f32]| -> f64 {
            let mut acts = Acts::default();
            forward(&l, p, &x, rows, &mut acts);
            (0..rows)
                .map(|r| {
                    (0..3).map(|j| f64::from(acts.heads[0][r * 3 + j] * w[r * 5 + j])).sum::<f64>()
                        + (0..2).map(|j| f64::from(acts.heads[1][r * 2 + j] * w[r * 5 + 3 + j])).sum::<f64>()
                })
                .sum()
        };
        let pf: Vec<f32> = p.iter().map(|v| *v as f32).collect();
        let mut acts = Acts::default();
        forward(&l, &pf, &x, rows, &mut acts);
        let d0: Vec<f32> = (0..rows).flat_map(|r| w[r * 5..r * 5 + 3].to_vec()).collect();
        let d1: Vec<f32> = (0..rows).flat_map(|r| w[r * 5 + 3..r * 5 + 5].to_vec()).collect();
        let mut g = vec![0.0; l.len];
        let mut dx = vec![0.0; rows * 2];
        backward(&l, &pf, &x, &acts, 0, rows, &[&d0, &d1], Some(&mut g), Some((&mut dx, 2)), &mut Scratch::default());
        let h = 1e-3f32;
        let fd = |k: usize, h: f32| {
            let mut a = pf.clone();
            a[k] += h;
            let mut b = pf.clone();
            b[k] -= h;
            (loss(&a) - loss(&b)) / (2.0 * f64::from(h))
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
        // input gradient, first two columns
        let lx = |x: &[f32]| -> f64 {
            let mut acts = Acts::default();
            forward(&l, &pf, x, rows, &mut acts);
            (0..rows)
                .map(|r| {
                    (0..3).map(|j| f64::from(acts.heads[0][r * 3 + j] * w[r * 5 + j])).sum::<f64>()
                        + (0..2).map(|j| f64::from(acts.heads[1][r * 2 + j] * w[r * 5 + 3 + j])).sum::<f64>()
                })
                .sum()
        };
        for r in 0..rows {
            for c in 0..2 {
                let (mut a, mut b) = (x.clone(), x.clone());
                a[r * 6 + c] += h;
                b[r * 6 + c] -= h;
                let fd = (lx(&a) - lx(&b)) / (2.0 * f64::from(h));
                assert!((fd - f64::from(dx[r * 2 + c])).abs() < 2e-3, "dx[{r},{c}]");
            }
        }
        // a row range gives the rows' share: two halves sum to the whole
        let mut g1 = vec![0.0; l.len];
        let mut g2 = vec![0.0; l.len];
        backward(&l, &pf, &x, &acts, 0, 2, &[&d0[..6], &d1[..4]], Some(&mut g1), None, &mut Scratch::default());
        backward(&l, &pf, &x, &acts, 2, 4, &[&d0[6..], &d1[4..]], Some(&mut g2), None, &mut Scratch::default());
        for k in 0..l.len {
            assert!((g1[k] + g2[k] - g[k]).abs() < 1e-5);
        }
    }

    #[test]
    fn adam_first_step_has_size_lr() {
        let mut a = Adam::new(3, 0.01);
        let mut p = vec![1.0f32, 2.0, 3.0];
        a.step(&mut p, &[0.5, -2.0, 0.0]);
        assert!((p[0] - 0.99).abs() < 1e-6 && (p[1] - 2.01).abs() < 1e-6 && p[2] == 3.0);
    }

    #[test]
    fn adam_flushes_subnormal_moments_without_moving_theta_differently() {
        // m decays by β₁ each step once the gradient is 0; reaching the subnormal range it is set to 0
        let mut a = Adam::new(1, 1e-3);
        let mut p = [0.5f32];
        a.step(&mut p, &[1e-3]);
        let mut reference = p[0];
        let (mut m, mut v) = (f64::from(a.m[0]), f64::from(a.v[0]));
        for t in 2..2000 {
            a.step(&mut p, &[0.0]);
            m *= 0.9;
            v *= 0.999;
            let upd = 1e-3 * (m / (1.0 - 0.9f64.powi(t))) / ((v / (1.0 - 0.999f64.powi(t))).sqrt() + 1e-8);
            reference -= upd as f32;
            assert!(a.m[0] == 0.0 || a.m[0].abs() >= f32::MIN_POSITIVE, "step {t}: subnormal m {}", a.m[0]);
        }
        assert_eq!(a.m[0], 0.0);
        assert!((p[0] - reference).abs() < 1e-7, "{} vs {reference}", p[0]);
    }

    #[test]
    fn adam_split_equals_serial() {
        let mut rng = Rng::seed_from_u64(9);
        let g: Vec<f32> = (0..1001).map(|_| rng.next_f64() as f32 - 0.5).collect();
        let (mut a, mut b) = (Adam::new(1001, 0.01), Adam::new(1001, 0.01));
        let (mut p, mut q) = (vec![0.1f32; 1001], vec![0.1f32; 1001]);
        for _ in 0..3 {
            a.step(&mut p, &g);
            b.step_split(&mut q, &g, true);
        }
        assert_eq!(p, q);
        assert_eq!(a, b);
    }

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
