//! SAC's loss passes on the fused MLP kernels: the critics' soft Bellman regression and the policy
//! loss through the squashed Gaussian and the smaller of the two critics, each with its gradient.
//! Everything is preallocated and reused from step to step.

use rapierworld_env::Rng;

use crate::nn::{
    add_assign, backward, fill_normal, forward, pair, squash, Acts, Dims, Layout, Scratch, LOG_STD_MAX, LOG_STD_MIN, TANH_EPS,
};

/// The critic input rows (a, s).
pub fn critic_rows(dims: Dims, obs: &[f32], act: &[f32], rows: usize, x: &mut Vec<f32>) {
    let Dims { obs: o, act: a } = dims;
    x.clear();
    for i in 0..rows {
        x.extend_from_slice(&act[i * a..(i + 1) * a]);
        x.extend_from_slice(&obs[i * o..(i + 1) * o]);
    }
}

/// One critic's part of the actor-loss pass: Q_i(s, a) and ∂(loss)/∂a through it.
#[derive(Debug, Clone, Default)]
pub struct CriticProbe {
    acts: Acts,
    scratch: Scratch,
    /// ∂L/∂Q_i per row.
    dq: Vec<f32>,
    /// ∂L/∂a per row through this critic (`rows × act`).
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
    /// Draws the noise ε for `rows` rows of `act` components (done on the calling thread, so the stream is fixed).
    pub fn draw(&mut self, rng: &mut Rng, rows: usize, act: usize) {
        self.rows = rows;
        self.eps.resize(rows * act, 0.0);
        fill_normal(rng, &mut self.eps);
    }

    /// The actor's forward pass on `obs` and the squashed sample with the drawn ε.
    pub fn sample(&mut self, l: &Layout, p: &[f32], obs: &[f32]) {
        let (rows, act) = (self.rows, l.head_width());
        forward(l, p, obs, rows, &mut self.acts);
        self.a.resize(rows * act, 0.0);
        self.std.resize(rows * act, 0.0);
        self.logp.resize(rows, 0.0);
        let heads = &self.acts.heads;
        squash(act, &heads[0], &heads[1], &self.eps, &mut self.a, &mut self.logp, &mut self.std);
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
        let dims = Dims { obs: al.input, act: al.head_width() };
        let act = dims.act;
        critic_rows(dims, obs, &self.a, n, &mut self.x);
        let x = &self.x;
        let [p0, p1] = &mut self.probes;
        for probe in [&mut *p0, &mut *p1] {
            probe.dq.resize(n, 0.0);
            probe.da.resize(n * act, 0.0);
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
            backward(cl, cp, x, acts, 0, n, &[&dq[..]], None, Some((&mut da[..], act)), scratch);
        };
        pair(parallel, || probe_back(p0, critics[0]), || probe_back(p1, critics[1]));
        // heads: a = tanh(μ + σε) with log π's own dependence on a and on log σ
        self.dmu.resize(n * act, 0.0);
        self.dls.resize(n * act, 0.0);
        let k = alpha * inv_n;
        for j in 0..n * act {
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
            let hd = [&dmu[r0 * act..r1 * act], &dls[r0 * act..r1 * act]];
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
