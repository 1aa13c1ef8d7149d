//! SAC's arithmetic: squashed-Gaussian log-probability, Polyak averaging, entropy-coefficient updates.

use rapierworld_agents::config::SacConfig;
use rapierworld_agents::mlp::squash;
use rapierworld_agents::replay::{Batch, Replay, Transition};
use rapierworld_agents::sac::{Learner, ScalarAdam};
use rapierworld_env::rng::Rng;

/// `mlp::squash` for `rows` rows: (a, log π).
fn squashed(mu: &[f32], ls: &[f32], eps: &[f32]) -> (Vec<f32>, Vec<f32>) {
    let rows = mu.len() / 4;
    let (mut a, mut logp, mut std) = (vec![0.0; rows * 4], vec![0.0; rows], vec![0.0; rows * 4]);
    squash(mu, ls, eps, &mut a, &mut logp, &mut std);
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
    let mut replay = Replay::plain(n);
    let mut rng = Rng::seed_from_u64(3);
    for _ in 0..n {
        let o: Vec<f32> = (0..39).map(|_| rng.next_f64() as f32).collect();
        let a: Vec<f32> = (0..4).map(|_| rng.next_f64() as f32 * 2.0 - 1.0).collect();
        replay.push(&Transition { obs: &o, action: &a, reward: rng.next_f64() as f32, next_obs: &o, terminated: rng.next_f64() < 0.1 });
    }
    replay
}

fn small(cfg: SacConfig) -> SacConfig {
    SacConfig { hidden: 64, layers: 2, batch_size: 32, ..cfg }
}

#[test]
fn polyak_update_of_the_targets_is_exact() {
    let cfg = small(SacConfig { tau: 0.1, ..SacConfig::default() });
    let mut l = Learner::<64, 1>::new(cfg, 1);
    // make targets differ from the critics first
    let t0: Vec<f32> = l.targets[0].params.iter().map(|x| x + 0.5).collect();
    l.targets[0].params.copy_from_slice(&t0);
    let replay = filled_replay(200);
    let mut b = Batch::with_capacity(32);
    replay.sample(&mut Rng::seed_from_u64(0), 32, &mut b);
    l.gradient_step(&b, None).unwrap();
    let critic = l.critics[0].params.clone();
    let target = l.targets[0].params.clone();
    for k in 0..critic.len() {
        let expected = 0.9 * t0[k] + 0.1 * critic[k];
        assert!((target[k] - expected).abs() < 1e-6, "param {k}: {} vs {expected}", target[k]);
    }
}

#[test]
fn target_update_interval_skips_steps() {
    let cfg = small(SacConfig { target_update_interval: 2, ..SacConfig::default() });
    let mut l = Learner::<64, 1>::new(cfg, 1);
    let before = l.targets[1].params.clone();
    let replay = filled_replay(100);
    let mut b = Batch::with_capacity(32);
    replay.sample(&mut Rng::seed_from_u64(0), 32, &mut b);
    l.gradient_step(&b, None).unwrap();
    assert_eq!(l.targets[1].params.clone(), before, "step 1 of interval 2 must not move the targets");
    l.gradient_step(&b, None).unwrap();
    assert_ne!(l.targets[1].params.clone(), before);
}

#[test]
fn entropy_coefficient_moves_toward_the_target_entropy() {
    let replay = filled_replay(100);
    let mut b = Batch::with_capacity(32);
    replay.sample(&mut Rng::seed_from_u64(0), 32, &mut b);
    // policy entropy far below the target (target_entropy huge): α must grow, and vice versa
    for (target, grows) in [(100.0, true), (-100.0, false)] {
        let cfg = small(SacConfig { target_entropy: Some(target), ..SacConfig::default() });
        let mut l = Learner::<64, 1>::new(cfg, 2);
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
    let mut l = Learner::<64, 1>::new(cfg, 2);
    l.gradient_step(&b, None).unwrap();
    assert!((l.alpha() - 0.2).abs() < 1e-12, "a fixed α must not move");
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
        let mut l = Learner::<64, 1>::new(cfg, 9);
        let mut rng = Rng::seed_from_u64(4);
        let mut b = Batch::with_capacity(32);
        for _ in 0..5 {
            replay.sample(&mut rng, 32, &mut b);
            l.gradient_step(&b, None).unwrap();
        }
        out.push((l.actor.params.clone(), l.critics[0].params.clone(), l.critics[1].params.clone(), l.log_alpha));
    }
    assert!(out[0] == out[1], "parallel critics changed the arithmetic");
}

#[test]
fn critic_warmup_steps_update_the_critics_alone() {
    let mut l = Learner::<64, 1>::new(small(SacConfig::default()), 1);
    let mut hyper = rapierworld_agents::sac::HyperActor::<64, 1>::from_actor(l.actor.clone(), 3e-4, 9);
    l.critic_warmup_left = 2;
    let replay = filled_replay(200);
    let mut b = Batch::with_capacity(32);
    replay.sample(&mut Rng::seed_from_u64(0), 32, &mut b);
    let (actor0, critic0, alpha0, hyper0) = (l.actor.params.clone(), l.critics[0].params.clone(), l.log_alpha, hyper.actor.params.clone());
    for k in 1..=2 {
        let s = l.gradient_step(&b, Some(&mut hyper)).unwrap();
        assert!(s.actor_loss.is_nan() && s.hyper_loss.is_none(), "step {k}: {s:?}");
        assert_eq!(l.actor.params, actor0, "step {k}: the actor moved during the critic warm-up");
        assert_eq!(hyper.actor.params, hyper0, "step {k}: the hyper-actor moved");
        assert_eq!(l.log_alpha, alpha0, "step {k}: alpha moved");
        assert_eq!(l.actor_adam.t, 0);
        assert_eq!(l.critic_only_updates, k);
    }
    assert_ne!(l.critics[0].params, critic0, "the critics did not learn");
    assert_eq!((l.critic_warmup_left, l.updates), (0, 2));
    // the warm-up is over: the next step is a full one
    let s = l.gradient_step(&b, Some(&mut hyper)).unwrap();
    assert!(s.actor_loss.is_finite() && s.hyper_loss.is_some());
    assert_ne!(l.actor.params, actor0);
    assert_ne!(l.log_alpha, alpha0);
    assert_eq!(l.critic_only_updates, 2);
}
