//! Reference tests of SAC's arithmetic: every fused pass against an independent computation.
//!
//! - dfdx's autograd on the same networks (built from the same `Layout`, with runtime shapes):
//!   forward passes, the critic loss, the actor loss through the squash and the min of both
//!   critics (log σ inside and beyond its clamp), and the entropy-coefficient loss, for several
//!   `net_arch`s including three layers and non-square widths;
//! - stable-baselines3's own `SquashedDiagGaussianDistribution` on golden values made once with
//!   torch (`agents/tests/data/sb3_squashed_gaussian.py`, with its output);
//! - f64 re-computations of the soft Bellman target and of the hyper-actor's update;
//! - closed forms: Polyak averaging, Adam's first steps, the change-of-variables log-density.

use dfdx::prelude::*;

use rapierworld_env::Rng;
use rapierworld_env::{ACT_DIM, OBS_DIM};

use crate::nn::Dims;

const D: Dims = Dims::RAPIERWORLD;

use super::loss::{critic_rows, CriticWork, PolicyPass};
use super::{entropy_gradient, hyper_noise_rng, HyperActor, Learner};
use crate::config::SacConfig;
use crate::nn::{fill_normal, forward, squash, Acts, Layout, Precision, ScalarAdam, LOG_STD_MAX, LOG_STD_MIN, TANH_EPS};
use crate::replay::{Batch, Replay, Transition};

type Dev = Cpu;
/// A 2-d tensor of runtime shape, with or without a tape.
type T2<T = NoneTape> = Tensor<(usize, usize), f32, Dev, T>;
type Taped = OwnedTape<f32, Dev>;

/// The shapes every dfdx check runs on: stable-baselines3's default at small width, non-square
/// two layers, three layers, and uneven widths.
const SHAPES: [&[usize]; 4] = [&[64, 64], &[400, 300], &[256, 256, 256], &[48, 96, 24]];

fn uniform(rng: &mut Rng, n: usize, lo: f64, hi: f64) -> Vec<f32> {
    (0..n).map(|_| (lo + (hi - lo) * rng.next_f64()) as f32).collect()
}

fn assert_close(what: &str, a: &[f32], b: &[f32], tol: f32) {
    assert_eq!(a.len(), b.len(), "{what}: lengths");
    let scale = b.iter().fold(0.0f32, |m, v| m.max(v.abs())).max(1e-3);
    let worst = a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0f32, f32::max);
    assert!(worst <= tol * scale, "{what}: max difference {worst} (scale {scale})");
    assert!(b.iter().any(|v| *v != 0.0), "{what}: the reference is all zeros, the test would prove nothing");
}

/// A network of `layout` as dfdx tensors (weights `[out, in]`, biases `[out]`), each traceable.
struct DfdxNet {
    layout: Layout,
    w: Vec<T2>,
    b: Vec<Tensor<(usize,), f32, Dev>>,
}

impl DfdxNet {
    fn new(dev: &Dev, layout: &Layout, p: &[f32]) -> Self {
        let dense = layout.trunk.iter().chain(&layout.heads);
        let w = dense.clone().map(|d| dev.tensor_from_vec(p[d.w..d.b].to_vec(), (d.out, d.inp))).collect();
        let b = dense.map(|d| dev.tensor_from_vec(p[d.b..d.b + d.out].to_vec(), (d.out,))).collect();
        Self { layout: layout.clone(), w, b }
    }

    /// x Wᵀ + b for layer k, every parameter traced (gradients are read per tensor afterwards).
    fn dense(&self, k: usize, x: T2<Taped>) -> T2<Taped> {
        let rows = x.shape().0;
        let out = self.w[k].shape().0;
        let y = x.matmul(self.w[k].leaky_trace().permute::<(usize, usize), Axes2<1, 0>>());
        y + self.b[k].leaky_trace().broadcast_like::<_, Axis<0>>(&(rows, out))
    }

    /// Every head's output for the rows `x`.
    fn forward(&self, x: T2<Taped>) -> Vec<T2<Taped>> {
        let mut h = x;
        for k in 0..self.layout.trunk.len() {
            h = self.dense(k, h).relu();
        }
        let t = self.layout.trunk.len();
        let heads = self.layout.heads.len();
        // the last hidden layer feeds every head: all but the last use take an empty tape
        let mut out: Vec<_> = (0..heads - 1).map(|i| self.dense(t + i, h.with_empty_tape())).collect();
        out.push(self.dense(t + heads - 1, h));
        out
    }

    /// ∂L/∂θ in layout order.
    fn grad(&self, g: &Gradients<f32, Dev>) -> Vec<f32> {
        let mut out = vec![0.0; self.layout.len];
        for (k, d) in self.layout.trunk.iter().chain(&self.layout.heads).enumerate() {
            out[d.w..d.b].copy_from_slice(&g.get(&self.w[k]).as_vec());
            out[d.b..d.b + d.out].copy_from_slice(&g.get(&self.b[k]).as_vec());
        }
        out
    }
}

/// stable-baselines3's squashed Gaussian in dfdx ops: (a, log π) per row.
fn dfdx_squash(mu: T2<Taped>, log_std: T2<Taped>, eps: T2) -> (T2<Taped>, Tensor<(usize,), f32, Dev, Taped>) {
    let log_std = log_std.clamp(LOG_STD_MIN, LOG_STD_MAX);
    let std = log_std.with_empty_tape().exp();
    let gauss = (log_std.negate() - eps.clone().square() * 0.5 - 0.918_938_5).sum::<(usize,), Axis<1>>();
    let a = (mu + std * eps).tanh();
    // (1 − a²) + ε in this order, as stable-baselines3 (and the fused pass) round it: where tanh
    // saturates, (1 + ε) − a² differs by ~5 % inside the log
    let corr = ((a.with_empty_tape().square().negate() + 1.0) + TANH_EPS).ln().sum::<(usize,), Axis<1>>();
    (a, gauss - corr)
}

#[test]
fn forward_passes_match_dfdx_for_every_shape() {
    let dev = Dev::default();
    for arch in SHAPES {
        let mut rng = Rng::seed_from_u64(2);
        let n = 33;
        let (al, cl) = (Layout::actor(D, arch), Layout::critic(D, arch));
        let (actor, critic) = (al.init(&mut rng), cl.init(&mut rng));
        let obs = uniform(&mut rng, n * OBS_DIM, -1.0, 1.0);
        let x = uniform(&mut rng, n * cl.input, -1.0, 1.0);
        let heads = DfdxNet::new(&dev, &al, &actor).forward(dev.tensor_from_vec(obs.clone(), (n, OBS_DIM)).leaky_traced());
        let q = DfdxNet::new(&dev, &cl, &critic).forward(dev.tensor_from_vec(x.clone(), (n, cl.input)).leaky_traced());
        let mut acts = Acts::default();
        forward(&al, &actor, &obs, n, &mut acts);
        assert_close(&format!("{arch:?} actor mu"), &acts.heads[0], &heads[0].as_vec(), 1e-5);
        assert_close(&format!("{arch:?} actor log std"), &acts.heads[1], &heads[1].as_vec(), 1e-5);
        forward(&cl, &critic, &x, n, &mut acts);
        assert_close(&format!("{arch:?} critic"), &acts.heads[0], &q[0].as_vec(), 1e-5);
    }
}

#[test]
fn critic_loss_gradient_matches_dfdx_for_every_shape() {
    for arch in SHAPES {
        critic_loss_check(arch, Precision::Fp32, 1e-5, 1e-4);
    }
}

/// The relative tolerance of a bf16 pass against dfdx's fp32 one, from bf16's 8-bit significand: each product
/// rounds both operands (at most 2u + u² relative, u = 2⁻⁸), and a gradient runs through `layers` dense layers
/// forward and back before its weight product, each adding its rounding: (2·layers + 1)(2u + u²), relative to the
/// largest element (the scale of `assert_close`). Measured errors are below half of it (2 × 64: 1.8 % on the
/// critic gradient against 5.5 %).
fn bf16_tolerance(layers: usize) -> f32 {
    let u = 2f32.powi(-8);
    (2 * layers + 1) as f32 * (2.0 * u + u * u)
}

/// The shapes of the bf16 checks: the studies' two layers, three layers, and uneven widths.
const BF16_SHAPES: [&[usize]; 3] = [&[64, 64], &[256, 256, 256], &[48, 96, 24]];

#[test]
fn critic_and_actor_gradients_in_bf16_match_dfdx_within_bf16s_precision() {
    if crate::nn::bf16::kernel().is_err() {
        return; // no bf16 kernel: SacConfig::validate refuses bf16 here, nothing to check
    }
    for (k, arch) in BF16_SHAPES.iter().enumerate() {
        let tol = bf16_tolerance(arch.len() + 1);
        critic_loss_check(arch, Precision::Bf16, f64::from(tol), tol);
        actor_loss_check(arch, [0.0; ACT_DIM], 2.0, 6 + k as u64, Precision::Bf16, tol);
    }
}

/// The critic loss ½ mean (Q(x) − y)² and its gradient in `precision` against dfdx's (fp32), within `tol_loss`
/// and `tol_grad` (relative).
fn critic_loss_check(arch: &[usize], precision: Precision, tol_loss: f64, tol_grad: f32) {
    let dev = Dev::default();
    let mut rng = Rng::seed_from_u64(4);
    let n = 40;
    let cl = Layout::critic(D, arch).with_precision(precision);
    let critic = cl.init(&mut rng);
    let x = uniform(&mut rng, n * cl.input, -1.0, 1.0);
    let y = uniform(&mut rng, n, -2.0, 2.0);
    let net = DfdxNet::new(&dev, &cl, &critic);
    let q = net.forward(dev.tensor_from_vec(x.clone(), (n, cl.input)).leaky_traced()).remove(0).reshape_like(&(n,));
    let loss = mse_loss(q, dev.tensor_from_vec(y.clone(), (n,))) * 0.5;
    let want_loss = loss.array();
    let want = net.grad(&loss.backward());
    let mut w = CriticWork::default();
    let got_loss = w.loss_grad(&cl, &critic, &x, &y);
    let what = format!("{arch:?} {precision:?}");
    assert!((got_loss - f64::from(want_loss)).abs() < tol_loss * (1.0 + got_loss.abs()), "{what}: {got_loss} vs {want_loss}");
    assert_close(&format!("{what} critic gradient"), &w.grad, &want, tol_grad);
}

/// The actor loss mean_b [α log π(a_b|s_b) − min_i Q_i(s_b, a_b)] and its gradient, by dfdx, with
/// the log σ head's bias shifted by `log_std_shift` per action dimension (to push it past the clamp)
/// and the noise ε uniform in ±`eps_bound`.
fn actor_loss_check(arch: &[usize], log_std_shift: [f32; ACT_DIM], eps_bound: f64, seed: u64, precision: Precision, tol: f32) {
    let dev = Dev::default();
    let mut rng = Rng::seed_from_u64(seed);
    let n = 48;
    let alpha = 0.37f32;
    let (al, cl) = (Layout::actor(D, arch).with_precision(precision), Layout::critic(D, arch).with_precision(precision));
    let mut actor = al.init(&mut rng);
    let ls_bias = al.heads[1].b;
    for (j, s) in log_std_shift.iter().enumerate() {
        actor[ls_bias + j] += s;
    }
    let critics = [cl.init(&mut rng), cl.init(&mut rng)];
    let obs = uniform(&mut rng, n * OBS_DIM, -1.0, 1.0);
    let eps = uniform(&mut rng, n * ACT_DIM, -eps_bound, eps_bound);

    // dfdx: one graph through actor, squash and both critics (inputs (a, s))
    let anet = DfdxNet::new(&dev, &al, &actor);
    let cnets = [DfdxNet::new(&dev, &cl, &critics[0]), DfdxNet::new(&dev, &cl, &critics[1])];
    let o: T2 = dev.tensor_from_vec(obs.clone(), (n, OBS_DIM));
    let mut heads = anet.forward(o.clone().leaky_traced());
    let ls = heads.pop().unwrap();
    let mu = heads.pop().unwrap();
    let (a, logp) = dfdx_squash(mu, ls, dev.tensor_from_vec(eps.clone(), (n, ACT_DIM)));
    let q = |c: &DfdxNet, a: T2<Taped>| {
        let x: T2<Taped> = (a, o.clone()).concat_along(Axis::<1>);
        c.forward(x).remove(0).reshape_like(&(n,))
    };
    let a_vals = a.as_vec();
    let q0 = q(&cnets[0], a.with_empty_tape());
    let q1 = q(&cnets[1], a); // the tape with the actor's ops goes with the last use
    let loss = (logp * alpha - q0.minimum(q1)).mean();
    let want_loss = loss.array();
    let want = anet.grad(&loss.backward());

    let mut pass = PolicyPass::default();
    pass.rows = n;
    pass.eps = eps;
    pass.sample(&al, &actor, &obs);
    let (tol_act, tol_loss, tol_grad) = if precision == Precision::Fp32 { (1e-5, 1e-4, 2e-4) } else { (tol, tol, tol) };
    let what = format!("{arch:?} {precision:?}");
    assert_close(&format!("{what} sampled actions"), &pass.a, &a_vals, tol_act);
    for parallel in [false, true] {
        let (got_loss, g) = pass.loss_grad(&al, &actor, &obs, &cl, [&critics[0], &critics[1]], alpha, parallel);
        let loss_err = (got_loss - f64::from(want_loss)).abs();
        assert!(loss_err < f64::from(tol_loss) * (1.0 + got_loss.abs()), "{what}: {got_loss} vs {want_loss}");
        assert_close(&format!("{what} actor gradient"), g, &want, tol_grad);
        // a clamped log σ passes no gradient: its head bias's gradient is exactly 0 where every
        // row is past the clamp
        for (j, s) in log_std_shift.iter().enumerate() {
            if s.abs() > 100.0 {
                assert_eq!(g[ls_bias + j], 0.0, "{arch:?}: log σ {j} is clamped in every row");
                assert_eq!(want[ls_bias + j], 0.0);
            }
        }
    }
}

#[test]
fn actor_loss_gradient_matches_dfdx_through_both_critics_for_every_shape() {
    for (k, arch) in SHAPES.iter().enumerate() {
        actor_loss_check(arch, [0.0; ACT_DIM], 2.0, 6 + k as u64, Precision::Fp32, 0.0);
    }
}

#[test]
fn the_clamp_branch_of_the_log_std_gradient_matches_dfdx() {
    // log σ far above LOG_STD_MAX, far below LOG_STD_MIN, and two dimensions inside the clamp. ε
    // within ±0.3, so that σ = e² keeps |u| below about 3: beyond, 1 − tanh(u)² is a few f32 ulp
    // of 1, and log π moves by percent with a one-ulp difference between two tanh implementations
    // (the agents' and dfdx's), which would test rounding, not the clamp
    for arch in [&[64, 64][..], &[48, 96, 24]] {
        actor_loss_check(arch, [500.0, -500.0, 0.0, 1.0], 0.3, 11, Precision::Fp32, 0.0);
    }
}

#[test]
fn entropy_coefficient_gradient_matches_dfdx() {
    // stable-baselines3: loss(log α) = −mean(log α · (log π + H̄).detach()); Learner uses entropy_gradient
    let dev = Dev::default();
    let mut rng = Rng::seed_from_u64(13);
    let logp = uniform(&mut rng, 64, -6.0, 3.0);
    let target = -4.0f32;
    let log_alpha = dev.tensor(-0.7f32);
    let lp = dev.tensor_from_vec(logp.iter().map(|v| v + target).collect::<Vec<_>>(), (64,));
    let loss = (log_alpha.leaky_trace().broadcast_like(&(64,)) * lp).mean().negate();
    let want = loss.backward().get(&log_alpha).array();
    let mean = logp.iter().map(|v| f64::from(*v)).sum::<f64>() / 64.0;
    let got = entropy_gradient(mean, f64::from(target));
    assert!((got - f64::from(want)).abs() < 1e-5, "{got} vs {want}");
}

#[derive(serde::Deserialize)]
struct Golden {
    rows: Vec<GoldenRow>,
}

#[derive(serde::Deserialize)]
struct GoldenRow {
    mu: Vec<f64>,
    log_std: Vec<f64>,
    eps: Vec<f64>,
    action: Vec<f64>,
    log_prob: f64,
}

#[test]
fn squashed_gaussian_matches_stable_baselines3_golden_values() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/sb3_squashed_gaussian.json");
    let golden: Golden = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    assert!(golden.rows.len() >= 8);
    let f32s = |v: &[f64]| v.iter().map(|x| *x as f32).collect::<Vec<_>>();
    let mut beyond = 0;
    for (i, row) in golden.rows.iter().enumerate() {
        let (mut a, mut logp, mut std) = ([0.0f32; ACT_DIM], [0.0f32], [0.0f32; ACT_DIM]);
        squash(ACT_DIM, &f32s(&row.mu), &f32s(&row.log_std), &f32s(&row.eps), &mut a, &mut logp, &mut std);
        beyond += row.log_std.iter().filter(|l| **l > 2.0 || **l < -20.0).count();
        // float32 rounding of a near ±1 moves ln(1 − a² + 1e-6) by about 2·|a|·δa / (1 − a² + 1e-6)
        let mut tol = 1e-4 * (1.0 + row.log_prob.abs());
        for j in 0..ACT_DIM {
            assert!((f64::from(a[j]) - row.action[j]).abs() < 1e-6, "row {i} action {j}: {} vs {}", a[j], row.action[j]);
            tol += 2.0 * 1.2e-7 / (1.0 - row.action[j].powi(2) + 1e-6);
        }
        assert!(
            (f64::from(logp[0]) - row.log_prob).abs() <= tol,
            "row {i}: log π {} vs stable-baselines3 {} (tolerance {tol})",
            logp[0],
            row.log_prob
        );
    }
    assert!(beyond >= 8, "the golden rows must reach beyond the clamp");
}

/// A naive f64 forward pass (independent of the fused kernels): every head's output per row.
fn naive_forward(l: &Layout, p: &[f32], x: &[f32], rows: usize) -> Vec<Vec<f64>> {
    let dense = |d: &crate::nn::Dense, input: &[f64], relu: bool| -> Vec<f64> {
        (0..d.out)
            .map(|o| {
                let v = f64::from(p[d.b + o]) + (0..d.inp).map(|i| f64::from(p[d.w + o * d.inp + i]) * input[i]).sum::<f64>();
                if relu {
                    v.max(0.0)
                } else {
                    v
                }
            })
            .collect()
    };
    (0..rows)
        .map(|r| {
            let mut h: Vec<f64> = x[r * l.input..(r + 1) * l.input].iter().map(|v| f64::from(*v)).collect();
            for d in &l.trunk {
                h = dense(d, &h, true);
            }
            l.heads.iter().flat_map(|d| dense(d, &h, false)).collect()
        })
        .collect()
}

#[test]
fn the_td_target_and_critic_loss_match_an_f64_recomputation() {
    // y = r + γ (1 − d) [min_i Q'_i(s', a') − α log π(a'|s')], a' = tanh(μ(s') + σ(s') ε'),
    // critic loss Σ_i ½ mean (Q_i(s, a) − y)², all with the networks before the step
    let cfg = SacConfig { net_arch: vec![48, 32], batch_size: 32, gamma: 0.97, ..SacConfig::default() };
    let mut l = Learner::new(cfg, D, 21);
    // targets distinct from the critics, α ≠ 1
    l.targets[0].iter_mut().for_each(|v| *v *= 0.9);
    l.targets[1].iter_mut().for_each(|v| *v += 0.01);
    l.log_alpha = -1.3;
    let replay = filled_replay(300);
    let mut b = Batch::with_capacity(32, D);
    replay.sample(&mut Rng::seed_from_u64(5), 32, &mut b);
    assert!(b.done.contains(&1.0) && b.done.contains(&0.0), "the batch needs terminal and non-terminal rows");
    let n = b.rows;
    // the noise gradient_step will draw: ε for a_π ~ π(·|s), then ε' for a' ~ π(·|s')
    let mut rng = l.rng.clone();
    let (mut eps_pi, mut eps_next) = (vec![0.0f32; n * ACT_DIM], vec![0.0f32; n * ACT_DIM]);
    fill_normal(&mut rng, &mut eps_pi);
    fill_normal(&mut rng, &mut eps_next);
    let (al, cl) = (Layout::actor(D, &l.cfg.net_arch), Layout::critic(D, &l.cfg.net_arch));
    let alpha = l.alpha();
    let heads = naive_forward(&al, &l.actor, &b.next_obs, n);
    let mut y = vec![0.0f64; n];
    let mut x_next = vec![];
    let mut a_next = vec![0.0f32; n * ACT_DIM];
    let mut logp_next = vec![0.0f64; n];
    for r in 0..n {
        for j in 0..ACT_DIM {
            let (mu, ls) = (heads[r][j], heads[r][ACT_DIM + j].clamp(-20.0, 2.0));
            let e = f64::from(eps_next[r * ACT_DIM + j]);
            let a = (mu + ls.exp() * e).tanh();
            a_next[r * ACT_DIM + j] = a as f32;
            logp_next[r] += -0.5 * e * e - ls - 0.5 * (2.0 * std::f64::consts::PI).ln() - (1.0 - a * a + 1e-6).ln();
        }
    }
    critic_rows(D, &b.next_obs, &a_next, n, &mut x_next);
    let (t0, t1) = (naive_forward(&cl, &l.targets[0], &x_next, n), naive_forward(&cl, &l.targets[1], &x_next, n));
    for r in 0..n {
        let v = t0[r][0].min(t1[r][0]) - alpha * logp_next[r];
        y[r] = f64::from(b.reward[r]) + (1.0 - f64::from(b.done[r])) * l.cfg.gamma * v;
    }
    let mut x = vec![];
    critic_rows(D, &b.obs, &b.action, n, &mut x);
    let want: f64 = l
        .critics
        .iter()
        .map(|c| naive_forward(&cl, c, &x, n).iter().zip(&y).map(|(q, y)| 0.5 * (q[0] - y).powi(2)).sum::<f64>() / n as f64)
        .sum();
    let stats = l.gradient_step(&b, None).unwrap();
    assert!(
        (stats.critic_loss - want).abs() < 1e-4 * (1.0 + want.abs()),
        "critic loss {} vs recomputed {want}",
        stats.critic_loss
    );
    assert!((stats.ent_coef - alpha).abs() < 1e-12, "the target uses α before its update");
}

#[test]
fn the_hyper_actor_takes_one_adam_step_on_the_policy_loss_against_the_given_critics() {
    // its gradient is the same policy-loss gradient (checked against dfdx above) with its own
    // noise stream; Adam's first step moves each parameter by lr · g / (|g| + ε)
    let arch = [32usize, 24];
    let (al, cl) = (Layout::actor(D, &arch), Layout::critic(D, &arch));
    let mut rng = Rng::seed_from_u64(17);
    let critics = [cl.init(&mut rng), cl.init(&mut rng)];
    let actor = al.init(&mut rng);
    let n = 20;
    let obs = uniform(&mut rng, n * OBS_DIM, -1.0, 1.0);
    let (lr, alpha, seed) = (1e-3, 0.25, 99);
    let mut h = HyperActor::from_actor(D, &arch, actor.clone(), lr, seed);
    // the reference: the policy pass with the noise the hyper-actor's own stream draws first
    let mut pass = PolicyPass::default();
    pass.draw(&mut hyper_noise_rng(seed), n, ACT_DIM);
    pass.sample(&al, &actor, &obs);
    let (want_loss, g) = pass.loss_grad(&al, &actor, &obs, &cl, [&critics[0], &critics[1]], alpha as f32, false);
    let g = g.to_vec();
    let got_loss = h.update([&critics[0], &critics[1]], &cl, &obs, n, alpha, true).unwrap();
    assert_eq!(got_loss, want_loss);
    assert_eq!((h.updates, h.adam.t), (1, 1));
    let mut moved = 0;
    for k in 0..actor.len() {
        let want = f64::from(actor[k]) - lr * f64::from(g[k]) / (f64::from(g[k].abs()) + 1e-8);
        assert!((f64::from(h.actor[k]) - want).abs() < 1e-6, "param {k}: {} vs {want}", h.actor[k]);
        moved += usize::from(h.actor[k] != actor[k]);
    }
    assert!(moved * 2 > actor.len(), "most parameters move on the first step ({moved} of {})", actor.len());
    // and with other critics the step differs: the hyper-actor follows the critics it is given
    let other = [cl.init(&mut rng), cl.init(&mut rng)];
    let mut h2 = HyperActor::from_actor(D, &arch, actor.clone(), lr, seed);
    h2.update([&other[0], &other[1]], &cl, &obs, n, alpha, true).unwrap();
    assert_ne!(h2.actor, h.actor);
}

#[test]
fn every_network_draws_its_weights_from_its_own_stream() {
    let cfg = SacConfig { net_arch: vec![400, 300], ..SacConfig::default() };
    let a = Learner::new(cfg.clone(), D, 3);
    let b = Learner::new(cfg.clone(), D, 3);
    assert_eq!((&a.actor, &a.critics), (&b.actor, &b.critics), "same seed, same weights");
    assert_ne!(a.critics[0], a.critics[1], "the two critics differ");
    // a hyper-actor built before a learner changes nothing about the learner's weights
    let _h = HyperActor::new(D, &cfg.net_arch, 3e-4, 3);
    assert_eq!(Learner::new(cfg.clone(), D, 3).actor, a.actor);
    assert_ne!(Learner::new(cfg, D, 4).actor, a.actor);
}

/// `nn::squash` for `rows` rows: (a, log π).
fn squashed(mu: &[f32], ls: &[f32], eps: &[f32]) -> (Vec<f32>, Vec<f32>) {
    let rows = mu.len() / 4;
    let (mut a, mut logp, mut std) = (vec![0.0; rows * 4], vec![0.0; rows], vec![0.0; rows * 4]);
    squash(ACT_DIM, mu, ls, eps, &mut a, &mut logp, &mut std);
    (a, logp)
}

/// log of the density of a = tanh(u), u ~ N(μ, σ²), computed independently in f64 with a
/// finite-difference Jacobian of tanh: log N(u; μ, σ) − Σ log |d tanh(u)/du|.
fn numeric_logp(mu: &[f64], log_std: &[f64], eps: &[f64]) -> f64 {
    let mut lp = 0.0;
    for j in 0..mu.len() {
        let s = log_std[j].clamp(-20.0, 2.0).exp();
        let u = mu[j] + s * eps[j];
        let gauss = -0.5 * ((u - mu[j]) / s).powi(2) - s.ln() - 0.5 * (2.0 * std::f64::consts::PI).ln();
        let h = 1e-5;
        let jac = ((u + h).tanh() - (u - h).tanh()) / (2.0 * h);
        lp += gauss - jac.ln();
    }
    lp
}

#[test]
fn tanh_gaussian_log_prob_matches_a_numerical_change_of_variables() {
    let mut rng = Rng::seed_from_u64(7);
    let rows = 64;
    let mut r = |a: f64, b: f64| (a + (b - a) * rng.next_f64()) as f32;
    let mu: Vec<f32> = (0..rows * 4).map(|_| r(-1.5, 1.5)).collect();
    let ls: Vec<f32> = (0..rows * 4).map(|_| r(-2.0, 0.5)).collect();
    let eps: Vec<f32> = (0..rows * 4).map(|_| r(-2.0, 2.0)).collect();
    let (a, logp) = squashed(&mu, &ls, &eps);
    for i in 0..rows {
        let f = |v: &[f32]| v[i * 4..(i + 1) * 4].iter().map(|x| f64::from(*x)).collect::<Vec<_>>();
        let expected = numeric_logp(&f(&mu), &f(&ls), &f(&eps));
        // the +1e-6 inside the log (stable-baselines3) only matters where tanh saturates
        assert!((f64::from(logp[i]) - expected).abs() < 2e-3 * (1.0 + expected.abs()), "row {i}: {} vs {expected}", logp[i]);
        for j in 0..4 {
            let u = f64::from(mu[i * 4 + j]) + f64::from(ls[i * 4 + j]).exp() * f64::from(eps[i * 4 + j]);
            assert!((f64::from(a[i * 4 + j]) - u.tanh()).abs() < 1e-5);
        }
    }
}

#[test]
fn log_std_is_clamped_like_stable_baselines3() {
    let z = [0.0f32; 4];
    let (_, lp_hi) = squashed(&z, &[50.0; 4], &z);
    let (_, lp_2) = squashed(&z, &[2.0; 4], &z);
    let (_, lp_lo) = squashed(&z, &[-50.0; 4], &z);
    let (_, lp_20) = squashed(&z, &[-20.0; 4], &z);
    assert_eq!(lp_hi, lp_2);
    assert_eq!(lp_lo, lp_20);
    assert_ne!(lp_2, lp_20);
}

fn filled_replay(n: usize) -> Replay {
    let mut replay = Replay::plain(n, D);
    let mut rng = Rng::seed_from_u64(3);
    for _ in 0..n {
        let o: Vec<f32> = (0..39).map(|_| rng.next_f64() as f32).collect();
        let a: Vec<f32> = (0..4).map(|_| rng.next_f64() as f32 * 2.0 - 1.0).collect();
        replay.push(&Transition {
            obs: &o,
            action: &a,
            reward: rng.next_f64() as f32,
            next_obs: &o,
            terminated: rng.next_f64() < 0.1,
        });
    }
    replay
}

fn small(cfg: SacConfig) -> SacConfig {
    SacConfig { net_arch: vec![64, 64], batch_size: 32, ..cfg }
}

#[test]
fn polyak_update_of_the_targets_is_exact() {
    let cfg = small(SacConfig { tau: 0.1, ..SacConfig::default() });
    let mut l = Learner::new(cfg, D, 1);
    // make targets differ from the critics first
    let t0: Vec<f32> = l.targets[0].iter().map(|x| x + 0.5).collect();
    l.targets[0].copy_from_slice(&t0);
    let replay = filled_replay(200);
    let mut b = Batch::with_capacity(32, D);
    replay.sample(&mut Rng::seed_from_u64(0), 32, &mut b);
    l.gradient_step(&b, None).unwrap();
    let critic = l.critics[0].clone();
    let target = l.targets[0].clone();
    for k in 0..critic.len() {
        let expected = 0.9 * t0[k] + 0.1 * critic[k];
        assert!((target[k] - expected).abs() < 1e-6, "param {k}: {} vs {expected}", target[k]);
    }
}

#[test]
fn target_update_interval_skips_steps() {
    let cfg = small(SacConfig { target_update_interval: 2, ..SacConfig::default() });
    let mut l = Learner::new(cfg, D, 1);
    let before = l.targets[1].clone();
    let replay = filled_replay(100);
    let mut b = Batch::with_capacity(32, D);
    replay.sample(&mut Rng::seed_from_u64(0), 32, &mut b);
    l.gradient_step(&b, None).unwrap();
    assert_eq!(l.targets[1].clone(), before, "step 1 of interval 2 must not move the targets");
    l.gradient_step(&b, None).unwrap();
    assert_ne!(l.targets[1].clone(), before);
}

#[test]
fn entropy_coefficient_moves_toward_the_target_entropy() {
    let replay = filled_replay(100);
    let mut b = Batch::with_capacity(32, D);
    replay.sample(&mut Rng::seed_from_u64(0), 32, &mut b);
    // policy entropy far below the target (target_entropy huge): α must grow, and vice versa
    for (target, grows) in [(100.0, true), (-100.0, false)] {
        let cfg = small(SacConfig { target_entropy: Some(target), ..SacConfig::default() });
        let mut l = Learner::new(cfg, D, 2);
        let a0 = l.alpha();
        l.gradient_step(&b, None).unwrap();
        // Adam's first step has size lr exactly (bias-corrected m/√v = ±1), in log α
        assert!(((l.alpha().ln() - a0.ln()).abs() - 3e-4).abs() < 1e-9);
        for _ in 0..3 {
            l.gradient_step(&b, None).unwrap();
        }
        assert_eq!(l.alpha() > a0, grows, "target {target}: α {a0} -> {}", l.alpha());
    }
    let cfg = small(SacConfig { auto_entropy: false, ent_coef_init: 0.2, ..SacConfig::default() });
    let mut l = Learner::new(cfg, D, 2);
    l.gradient_step(&b, None).unwrap();
    assert!((l.alpha() - 0.2).abs() < 1e-12, "a fixed α must not move");
    // a floor under the learned α: pushed down (target far below the entropy) it stops at the floor, exactly
    let floor = 0.9995;
    let cfg = small(SacConfig { target_entropy: Some(-100.0), ent_coef_min: Some(floor), ..SacConfig::default() });
    let mut l = Learner::new(cfg, D, 2);
    for _ in 0..5 {
        l.gradient_step(&b, None).unwrap();
    }
    assert!((l.alpha() - floor).abs() < 1e-12, "α {} must rest on the floor {floor}", l.alpha());
    assert!(small(SacConfig { auto_entropy: false, ent_coef_min: Some(0.1), ..SacConfig::default() }).validate().is_err());
    // a hold: α stays at its initial value for exactly `hold` gradient steps, then is tuned from there
    let cfg = small(SacConfig { ent_coef_init: 0.05, ent_coef_hold: Some(3), ..SacConfig::default() });
    let mut l = Learner::new(cfg, D, 2);
    for step in 0..3 {
        l.gradient_step(&b, None).unwrap();
        assert_eq!(l.alpha().to_bits(), 0.05f64.ln().exp().to_bits(), "α moved during the hold (step {step})");
    }
    l.gradient_step(&b, None).unwrap();
    assert_ne!(l.alpha().to_bits(), 0.05f64.ln().exp().to_bits(), "α must be tuned after the hold");
    let fixed_and_held = SacConfig { auto_entropy: false, ent_coef_hold: Some(3), ..SacConfig::default() };
    assert!(small(fixed_and_held).validate().is_err());
}

#[test]
fn scalar_adam_matches_torch_first_steps() {
    // torch.optim.Adam(lr=0.1) on a parameter with gradients 1.0, then -0.5: steps -0.1 and
    // -0.1 * m̂/(√v̂ + ε) with m = 0.9·0.1 − 0.05, v = 0.999·0.001 + 0.00025
    let mut a = ScalarAdam::new(0.1);
    assert!((a.step(1.0) + 0.1).abs() < 1e-9);
    let m: f64 = 0.9 * 0.1 + 0.1 * -0.5;
    let v: f64 = 0.999 * 0.001 + 0.001 * 0.25;
    let expected = -0.1 * (m / (1.0 - 0.81)) / ((v / (1.0 - 0.999f64.powi(2))).sqrt() + 1e-8);
    assert!((a.step(-0.5) - expected).abs() < 1e-12);
}

#[test]
fn parallel_and_serial_critics_give_identical_updates() {
    let replay = filled_replay(300);
    let mut out = vec![];
    for parallel in [true, false] {
        let cfg = small(SacConfig { parallel_critics: parallel, ..SacConfig::default() });
        let mut l = Learner::new(cfg, D, 9);
        let mut rng = Rng::seed_from_u64(4);
        let mut b = Batch::with_capacity(32, D);
        for _ in 0..5 {
            replay.sample(&mut rng, 32, &mut b);
            l.gradient_step(&b, None).unwrap();
        }
        out.push((l.actor.clone(), l.critics[0].clone(), l.critics[1].clone(), l.log_alpha));
    }
    assert!(out[0] == out[1], "parallel critics changed the arithmetic");
}

#[test]
fn critic_warmup_steps_update_the_critics_alone() {
    let mut l = Learner::new(small(SacConfig::default()), D, 1);
    let mut hyper = HyperActor::from_actor(D, &[64, 64], l.actor.clone(), 3e-4, 9);
    l.critic_warmup_left = 2;
    let replay = filled_replay(200);
    let mut b = Batch::with_capacity(32, D);
    replay.sample(&mut Rng::seed_from_u64(0), 32, &mut b);
    let (actor0, critic0, alpha0, hyper0) = (l.actor.clone(), l.critics[0].clone(), l.log_alpha, hyper.actor.clone());
    for k in 1..=2 {
        let s = l.gradient_step(&b, Some(&mut hyper)).unwrap();
        assert!(s.actor_loss.is_nan() && s.hyper_loss.is_none(), "step {k}: {s:?}");
        assert_eq!(l.actor, actor0, "step {k}: the actor moved during the critic warm-up");
        assert_eq!(hyper.actor, hyper0, "step {k}: the hyper-actor moved");
        assert_eq!(l.log_alpha, alpha0, "step {k}: alpha moved");
        assert_eq!(l.actor_adam.t, 0);
        assert_eq!(l.critic_only_updates, k);
    }
    assert_ne!(l.critics[0], critic0, "the critics did not learn");
    assert_eq!((l.critic_warmup_left, l.updates), (0, 2));
    // the warm-up is over: the next step is a full one
    let s = l.gradient_step(&b, Some(&mut hyper)).unwrap();
    assert!(s.actor_loss.is_finite() && s.hyper_loss.is_some());
    assert_ne!(l.actor, actor0);
    assert_ne!(l.log_alpha, alpha0);
    assert_eq!(l.critic_only_updates, 2);
}
