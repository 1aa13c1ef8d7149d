//! The fused training kernels (`mlp`) against dfdx's autograd on the same networks: forward passes,
//! the critic loss gradient and the actor loss gradient (through the squashed Gaussian and both
//! critics) must agree to float rounding.

use dfdx::optim::{Sgd, SgdConfig};
use dfdx::prelude::*;
use rapierworld_agents::mlp::{self, Acts, CriticWork, PolicyPass};
use rapierworld_agents::nets::{flatten, Actor, Critic, Dev, LOG_STD_MAX, LOG_STD_MIN, TANH_EPS};
use rapierworld_env::rng::Rng;
use rapierworld_env::{ACT_DIM, OBS_DIM};

const IN: usize = OBS_DIM + ACT_DIM;
type B<const N: usize, T = NoneTape> = Tensor<(usize, Const<N>), f32, Dev, T>;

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

/// dfdx's parameter change under SGD with lr 1 is the gradient itself, in `flatten` order.
fn sgd_grad<M: TensorCollection<f32, Dev> + Clone>(net: &M, grads: &Gradients<f32, Dev>) -> Vec<f32> {
    let mut m = net.clone();
    let mut opt = Sgd::new(&m, SgdConfig { lr: 1.0, momentum: None, weight_decay: None });
    opt.update(&mut m, grads).unwrap();
    flatten(net).iter().zip(flatten(&m)).map(|(a, b)| a - b).collect()
}

fn check_forward<const H: usize, const R: usize>() {
    let dev = Dev::seed_from_u64(1);
    let mut rng = Rng::seed_from_u64(2);
    let n = 33;
    let actor = Actor::<H, R>::new(&dev);
    let critic = Critic::<H, R>::new(&dev);
    let obs = uniform(&mut rng, n * OBS_DIM, -1.0, 1.0);
    let x = uniform(&mut rng, n * IN, -1.0, 1.0);
    let (mu, ls) = actor.to_dfdx(&dev).forward(dev.tensor_from_vec(obs.clone(), (n, Const::<OBS_DIM>)));
    let q = critic.to_dfdx(&dev).forward(dev.tensor_from_vec(x.clone(), (n, Const::<IN>)));
    let mut acts = Acts::default();
    mlp::forward(&Actor::<H, R>::layout(), &actor.params, &obs, n, &mut acts);
    assert_close("actor mu", &acts.heads[0], &mu.as_vec(), 1e-5);
    assert_close("actor log std", &acts.heads[1], &ls.as_vec(), 1e-5);
    mlp::forward(&Critic::<H, R>::layout(), &critic.params, &x, n, &mut acts);
    assert_close("critic", &acts.heads[0], &q.as_vec(), 1e-5);
}

#[test]
fn forward_passes_match_dfdx() {
    check_forward::<64, 1>();
    check_forward::<256, 2>();
}

#[test]
fn critic_loss_gradient_matches_dfdx() {
    let dev = Dev::seed_from_u64(3);
    let mut rng = Rng::seed_from_u64(4);
    let n = 40;
    let critic = Critic::<64, 1>::new(&dev);
    let x = uniform(&mut rng, n * IN, -1.0, 1.0);
    let y = uniform(&mut rng, n, -2.0, 2.0);
    let net = critic.to_dfdx(&dev);
    let xt: B<IN> = dev.tensor_from_vec(x.clone(), (n, Const::<IN>));
    let q = net.forward(xt.traced(net.alloc_grads())).reshape_like(&(n,));
    let loss = mse_loss(q, dev.tensor_from_vec(y.clone(), (n,))) * 0.5;
    let want_loss = loss.array();
    let want = sgd_grad(&net, &loss.backward());
    let mut w = CriticWork::default();
    let got_loss = w.loss_grad(&Critic::<64, 1>::layout(), &critic.params, &x, &y);
    assert!((got_loss - f64::from(want_loss)).abs() < 1e-5 * (1.0 + got_loss.abs()), "{got_loss} vs {want_loss}");
    assert_close("critic gradient", &w.grad, &want, 1e-4);
}

/// stable-baselines3's squashed Gaussian in dfdx ops (the reference for `mlp::squash`).
fn dfdx_squash<T: Tape<f32, Dev> + Merge<NoneTape> + Merge<T>>(mu: B<ACT_DIM, T>, log_std: B<ACT_DIM, T>, eps: B<ACT_DIM>) -> (B<ACT_DIM, T>, Tensor<(usize,), f32, Dev, T>) {
    let log_std = log_std.clamp(LOG_STD_MIN, LOG_STD_MAX);
    let std = log_std.with_empty_tape().exp();
    let gauss = (log_std.negate() - eps.clone().square() * 0.5 - 0.918_938_5).sum::<(usize,), Axis<1>>();
    let a = (mu + std * eps).tanh();
    let corr = (a.with_empty_tape().square().negate() + (1.0 + TANH_EPS)).ln().sum::<(usize,), Axis<1>>();
    (a, gauss - corr)
}

#[test]
fn actor_loss_gradient_matches_dfdx_through_both_critics() {
    let dev = Dev::seed_from_u64(5);
    let mut rng = Rng::seed_from_u64(6);
    let n = 48;
    let alpha = 0.37f32;
    let actor = Actor::<64, 1>::new(&dev);
    let critics = [Critic::<64, 1>::new(&dev), Critic::<64, 1>::new(&dev)];
    let obs = uniform(&mut rng, n * OBS_DIM, -1.0, 1.0);
    let eps = uniform(&mut rng, n * ACT_DIM, -2.0, 2.0);

    // dfdx: one graph through actor, squash and both critics (inputs (a, s))
    let anet = actor.to_dfdx(&dev);
    let cnets = [critics[0].to_dfdx(&dev), critics[1].to_dfdx(&dev)];
    let o: B<OBS_DIM> = dev.tensor_from_vec(obs.clone(), (n, Const::<OBS_DIM>));
    let (mu, ls) = anet.forward(o.clone().traced(anet.alloc_grads()));
    let (a, logp) = dfdx_squash(mu, ls, dev.tensor_from_vec(eps.clone(), (n, Const::<ACT_DIM>)));
    let q = |c: &<rapierworld_agents::nets::CriticArch<64, 1> as BuildOnDevice<Dev, f32>>::Built, a: B<ACT_DIM, OwnedTape<f32, Dev>>| {
        let oo: Tensor<(usize, usize), f32, Dev> = o.clone().realize();
        let aa: Tensor<(usize, usize), f32, Dev, _> = a.realize();
        let x: B<IN, _> = (aa, oo).concat_along(Axis::<1>).realize();
        c.forward(x).reshape_like(&(n,))
    };
    let a_vals = a.as_vec();
    let q0 = q(&cnets[0], a.with_empty_tape());
    let q1 = q(&cnets[1], a); // the tape with the actor's ops goes with the last use
    let loss = (logp * alpha - q0.minimum(q1)).mean();
    let want_loss = loss.array();
    let want = sgd_grad(&anet, &loss.backward());

    let mut pass = PolicyPass::default();
    pass.rows = n;
    pass.eps = eps;
    let (al, cl) = (Actor::<64, 1>::layout(), Critic::<64, 1>::layout());
    pass.sample(&al, &actor.params, &obs);
    assert_close("sampled actions", &pass.a, &a_vals, 1e-5);
    for parallel in [false, true] {
        let (got_loss, g) = pass.loss_grad(&al, &actor.params, &obs, &cl, [&critics[0].params, &critics[1].params], alpha, parallel);
        assert!((got_loss - f64::from(want_loss)).abs() < 1e-4 * (1.0 + got_loss.abs()), "{got_loss} vs {want_loss}");
        assert_close("actor gradient", g, &want, 2e-4);
    }
}
