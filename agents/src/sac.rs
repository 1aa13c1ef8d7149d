//! Soft Actor-Critic as stable-baselines3 implements it (Haarnoja et al. 2018, the variant without a
//! state-value network), readable top to bottom. One gradient step ([`Learner::gradient_step`]):
//!
//! 1. a_π, log π(a_π|s) ← actor(s), its forward pass kept for step 5 (reparameterised, tanh-squashed).
//! 2. α = exp(log α); if automatic: log α ← Adam(−mean(log π + H̄)) (H̄ = target entropy = −|A|).
//! 3. y = r + γ (1 − d) [ min_i Q'_i(s', a') − α log π(a'|s') ], a' ~ π(·|s') (no gradients).
//! 4. For each critic i (in parallel): minimise ½ mean (Q_i(s, a) − y)².
//! 5. Actor: minimise mean [ α log π(a_π|s) − min_i Q_i(s, a_π) ] with the updated critics.
//! 6. (HASAC) the hyper-actor, when attached, takes the same policy loss against these critics.
//! 7. Every `target_update_interval` steps: Q'_i ← τ Q_i + (1 − τ) Q'_i (computed on each critic's
//!    thread right after its step 4; the critics do not change in steps 5–6, so this is the same).
//!
//! During a critic warm-up ([`Learner::critic_warmup_left`] > 0, HASAC's task stage) a gradient step
//! is steps 3, 4 and 7 only: actor, α and hyper-actor stay frozen.

use rapierworld_env::rng::Rng;
use rapierworld_env::ACT_DIM;

use crate::config::SacConfig;
use crate::mlp::{self, critic_rows, pair, Acts, Adam, CriticWork, Layout, PolicyPass};
use crate::nets::{Actor, Critic, Dev};
use crate::replay::{Batch, Replay, Transition};

/// Adam on one scalar (the log entropy coefficient), as `torch.optim.Adam` computes it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScalarAdam {
    pub lr: f64,
    pub m: f64,
    pub v: f64,
    pub t: u64,
}

impl ScalarAdam {
    pub const BETA1: f64 = 0.9;
    pub const BETA2: f64 = 0.999;
    pub const EPS: f64 = 1e-8;

    pub fn new(lr: f64) -> Self {
        Self { lr, m: 0.0, v: 0.0, t: 0 }
    }

    /// The parameter change for gradient `g` (to be added to the parameter).
    pub fn step(&mut self, g: f64) -> f64 {
        self.t += 1;
        self.m = Self::BETA1 * self.m + (1.0 - Self::BETA1) * g;
        self.v = Self::BETA2 * self.v + (1.0 - Self::BETA2) * g * g;
        let m_hat = self.m / (1.0 - Self::BETA1.powi(self.t as i32));
        let v_hat = self.v / (1.0 - Self::BETA2.powi(self.t as i32));
        -self.lr * m_hat / (v_hat.sqrt() + Self::EPS)
    }
}

/// What one gradient step measured.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct UpdateStats {
    pub critic_loss: f64,
    pub actor_loss: f64,
    pub ent_coef: f64,
    pub hyper_loss: Option<f64>,
}

fn finite(v: f64, what: &str) -> Result<f64, String> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(format!("{what} ({v})"))
    }
}

/// Seeds the action-noise stream of a learner or policy from its seed.
fn noise_rng(seed: u64) -> Rng {
    Rng::seed_from_u64(seed ^ 0x4E01_5E00_4E01_5E00)
}

/// Seeds a hyper-actor's own noise stream (its training samples): distinct from every learner's.
fn hyper_noise_rng(seed: u64) -> Rng {
    Rng::seed_from_u64(seed ^ 0x4859_5045_5241_4354)
}

/// An extra actor trained with the policy loss of another learner's critics (HASAC's Hyper-Actor).
pub struct HyperActor<const H: usize, const R: usize> {
    pub actor: Actor<H, R>,
    pub adam: Adam,
    /// Gradient steps it has taken.
    pub updates: u64,
    /// Its own noise stream.
    rng: Rng,
    layout: Layout,
    pass: PolicyPass,
    acts: Acts,
}

impl<const H: usize, const R: usize> HyperActor<H, R> {
    /// A freshly initialised hyper-actor (weights from `dev`), its noise stream seeded by `seed`
    /// (each run and each hyper-actor of a run passes its own).
    pub fn new(dev: &Dev, lr: f64, seed: u64) -> Self {
        Self::from_actor(Actor::new(dev), lr, seed)
    }

    pub fn from_actor(actor: Actor<H, R>, lr: f64, seed: u64) -> Self {
        let layout = Actor::<H, R>::layout();
        Self {
            adam: Adam::new(layout.len, lr),
            actor,
            updates: 0,
            rng: hyper_noise_rng(seed),
            layout,
            pass: PolicyPass::default(),
            acts: Acts::default(),
        }
    }

    /// One step on mean[α log π_h(a|s) − min_i Q_i(s, a)], a ~ π_h(·|s), against `critics`.
    pub fn update(&mut self, critics: [&[f32]; 2], cl: &Layout, obs: &[f32], rows: usize, alpha: f64, parallel: bool) -> Result<f64, String> {
        self.pass.draw(&mut self.rng, rows);
        self.pass.sample(&self.layout, &self.actor.params, obs);
        let (loss, g) = self.pass.loss_grad(&self.layout, &self.actor.params, obs, cl, critics, alpha as f32, parallel);
        let loss = finite(loss, "hyper-actor loss")?;
        self.adam.step_split(&mut self.actor.params, g, parallel);
        self.updates += 1;
        Ok(loss)
    }

    pub fn act(&mut self, obs: &[f32], deterministic: bool) -> [f32; ACT_DIM] {
        mlp::act(&self.layout, &self.actor.params, obs, deterministic, &mut self.rng, &mut self.acts)
    }
}

/// The learner's preallocated per-step buffers.
#[derive(Clone, Default)]
struct Work {
    pi: PolicyPass,
    next: PolicyPass,
    x: Vec<f32>,
    x_next: Vec<f32>,
    y: Vec<f32>,
    critics: [CriticWork; 2],
    acts: Acts,
}

/// SAC's networks, optimisers and entropy coefficient.
#[derive(Clone)]
pub struct Learner<const H: usize, const R: usize> {
    pub cfg: SacConfig,
    pub actor: Actor<H, R>,
    pub actor_adam: Adam,
    pub critics: [Critic<H, R>; 2],
    pub targets: [Critic<H, R>; 2],
    pub critic_adams: [Adam; 2],
    pub log_alpha: f64,
    pub alpha_opt: ScalarAdam,
    /// Gradient steps taken.
    pub updates: u64,
    /// Critic-only gradient steps still to take before actor and α learn (HASAC's critic warm-up).
    pub critic_warmup_left: u64,
    /// Critic-only gradient steps taken.
    pub critic_only_updates: u64,
    /// The action-noise stream (training samples and stochastic actions).
    pub rng: Rng,
    al: Layout,
    cl: Layout,
    work: Work,
    /// Whether every thread of the pool has sized its GEMM buffers (see `ready_threads`).
    threads_ready: bool,
}

impl<const H: usize, const R: usize> Learner<H, R> {
    /// Fresh networks from `seed` (dfdx's initialisation from a device seeded with `seed`).
    pub fn new(cfg: SacConfig, seed: u64) -> Self {
        let dev = Dev::seed_from_u64(seed);
        let actor = Actor::new(&dev);
        let critics = [Critic::new(&dev), Critic::new(&dev)];
        Self::from_parts(seed, cfg, actor, critics)
    }

    /// A learner around given networks (targets start equal to the critics); `seed` seeds the noise.
    pub fn from_parts(seed: u64, cfg: SacConfig, actor: Actor<H, R>, critics: [Critic<H, R>; 2]) -> Self {
        let (al, cl) = (Actor::<H, R>::layout(), Critic::<H, R>::layout());
        let lr = cfg.learning_rate;
        Self {
            log_alpha: cfg.ent_coef_init.ln(),
            alpha_opt: ScalarAdam::new(lr),
            actor_adam: Adam::new(al.len, lr),
            critic_adams: [Adam::new(cl.len, lr), Adam::new(cl.len, lr)],
            targets: critics.clone(),
            critics,
            actor,
            cfg,
            updates: 0,
            critic_warmup_left: 0,
            critic_only_updates: 0,
            rng: noise_rng(seed),
            al,
            cl,
            work: Work::default(),
            threads_ready: false,
        }
    }

    /// Before the first parallel step: every thread of rayon's pool runs one serial gradient step
    /// on a throw-away copy of the learner, so that each thread's GEMM packing buffers (kept per
    /// thread, vendor/README.md) reach the size of every pass. Which thread runs which half of a
    /// `join` varies from step to step (an idle thread may steal nothing for many steps), so without
    /// this a thread could meet its first large GEMM, and allocate, at any later step. The serial
    /// passes are at least as large as the split ones. The copies' results are dropped.
    fn ready_threads(&mut self, b: &Batch) {
        self.threads_ready = true;
        let mut copy = self.clone();
        copy.cfg.parallel_critics = false;
        copy.threads_ready = true;
        copy.critic_warmup_left = 0; // the full step sizes every buffer
        let copy = &copy;
        rayon::broadcast(|_| {
            let mut c = copy.clone();
            // only the buffers matter: a non-finite loss on the copy is the real step's to report
            let _ = c.gradient_step(b, None);
        });
    }

    pub fn alpha(&self) -> f64 {
        self.log_alpha.exp()
    }

    /// One SAC gradient step on `b` (steps 1–7 of the module docs; steps 3, 4, 7 alone during a
    /// critic warm-up). `Err` names the first non-finite quantity; the networks may then hold a
    /// partial update and should be discarded.
    pub fn gradient_step(&mut self, b: &Batch, hyper: Option<&mut HyperActor<H, R>>) -> Result<UpdateStats, String> {
        let n = b.rows;
        let par = self.cfg.parallel_critics;
        if par && !self.threads_ready {
            self.ready_threads(b);
        }
        let critics_only = self.critic_warmup_left > 0;
        let (al, cl) = (&self.al, &self.cl);
        let w = &mut self.work;

        // 1 and 3 (sampling part): a_π ~ π(·|s) and a' ~ π(·|s'), noise drawn in this order
        let actor = &self.actor.params;
        if critics_only {
            w.next.draw(&mut self.rng, n);
            w.next.sample(al, actor, &b.next_obs);
        } else {
            w.pi.draw(&mut self.rng, n);
            w.next.draw(&mut self.rng, n);
            let (pi, next) = (&mut w.pi, &mut w.next);
            pair(par, || pi.sample(al, actor, &b.obs), || next.sample(al, actor, &b.next_obs));
        }

        // 2. entropy coefficient (the value before its update is used below, as stable-baselines3)
        let alpha = self.log_alpha.exp();
        if self.cfg.auto_entropy && !critics_only {
            // d/d log α of −log α · mean(log π + H̄)
            let g = -(w.pi.logp_mean() + self.cfg.target_entropy());
            if !g.is_finite() {
                return Err(format!("entropy-coefficient gradient ({g})"));
            }
            self.log_alpha += self.alpha_opt.step(g);
        }

        // 3. soft Bellman target y = r + γ (1 − d) [min_i Q'_i(s', a') − α log π(a'|s')]
        critic_rows(&b.next_obs, &w.next.a, n, &mut w.x_next);
        let [cw0, cw1] = &mut w.critics;
        let [t0, t1] = &self.targets;
        let xn = &w.x_next;
        let (q0, q1) = pair(par, || cw0.target_q(cl, &t0.params, xn, n), || cw1.target_q(cl, &t1.params, xn, n));
        w.y.resize(n, 0.0);
        let gamma = self.cfg.gamma as f32;
        for r in 0..n {
            let v = q0[r].min(q1[r]) - alpha as f32 * w.next.logp[r];
            w.y[r] = b.reward[r] + (1.0 - b.done[r]) * gamma * v;
        }

        // 4. the two critics, independent: one thread each
        critic_rows(&b.obs, &b.action, n, &mut w.x);
        let (x, y) = (&w.x, &w.y);
        let [c0, c1] = &mut self.critics;
        let [o0, o1] = &mut self.critic_adams;
        let [t0, t1] = &mut self.targets;
        // 7 (done here, on the critic's thread: the critics do not change after their step). Polyak
        // averaging of the targets every `target_update_interval` gradient steps.
        let polyak = (self.updates + 1).is_multiple_of(self.cfg.target_update_interval as u64);
        let tau = self.cfg.tau as f32;
        let step = |c: &mut Critic<H, R>, t: &mut Critic<H, R>, o: &mut Adam, cw: &mut CriticWork| {
            let loss = cw.loss_grad(cl, &c.params, x, y);
            if loss.is_finite() {
                o.step(&mut c.params, &cw.grad);
                if polyak {
                    mlp::polyak(&mut t.params, &c.params, tau);
                }
            }
            loss
        };
        let (l0, l1) = pair(par, || step(c0, t0, o0, cw0), || step(c1, t1, o1, cw1));
        let critic_loss = finite(l0 + l1, "critic loss")?;
        if critics_only {
            self.critic_warmup_left -= 1;
            self.critic_only_updates += 1;
            self.updates += 1;
            return Ok(UpdateStats { critic_loss, actor_loss: f64::NAN, ent_coef: alpha, hyper_loss: None });
        }

        // 5. actor against the updated critics, with the sample of step 1
        let critics = [&self.critics[0].params[..], &self.critics[1].params[..]];
        let (actor_loss, g) = w.pi.loss_grad(al, &self.actor.params, &b.obs, cl, critics, alpha as f32, par);
        let actor_loss = finite(actor_loss, "actor loss")?;
        self.actor_adam.step_split(&mut self.actor.params, g, par);

        // 6. HASAC's hyper-actor, same loss against the same critics
        let hyper_loss = match hyper {
            Some(h) => Some(h.update(critics, cl, &b.obs, n, alpha, par)?),
            None => None,
        };

        self.updates += 1;
        Ok(UpdateStats { critic_loss, actor_loss, ent_coef: alpha, hyper_loss })
    }

    /// The action for one observation: tanh(μ) if `deterministic`, a sample otherwise.
    pub fn act(&mut self, obs: &[f32], deterministic: bool) -> [f32; ACT_DIM] {
        mlp::act(&self.al, &self.actor.params, obs, deterministic, &mut self.rng, &mut self.work.acts)
    }
}

/// A SAC agent: learner, replay, exploration schedule.
pub struct Sac<const H: usize, const R: usize> {
    pub learner: Learner<H, R>,
    pub replay: Replay,
    rng: Rng,
    batch: Batch,
    /// Env steps observed (stable-baselines3's `num_timesteps`).
    pub num_timesteps: u64,
    /// HASAC: a hyper-actor updated at every gradient step against this agent's critics.
    pub hyper: Option<HyperActor<H, R>>,
    pub last_stats: Option<UpdateStats>,
    /// Whether the first `learning_starts` env steps take uniform random actions (stable-baselines3);
    /// off for a learner that starts from transferred weights (HASAC's `skip_random_warmup`).
    pub random_warmup: bool,
    /// Env steps taken with uniform random actions.
    pub random_steps: u64,
}

impl<const H: usize, const R: usize> Sac<H, R> {
    pub fn new(cfg: SacConfig, replay: Replay, seed: u64) -> Self {
        Self::with_learner(Learner::new(cfg, seed), replay, seed)
    }

    pub fn with_learner(learner: Learner<H, R>, replay: Replay, seed: u64) -> Self {
        let batch = Batch::with_capacity(learner.cfg.batch_size);
        Self {
            learner,
            replay,
            rng: Rng::seed_from_u64(seed ^ 0x5AC0_5AC0_5AC0_5AC0),
            batch,
            num_timesteps: 0,
            hyper: None,
            last_stats: None,
            random_warmup: true,
            random_steps: 0,
        }
    }

    /// The exploration action: uniform random during warm-up (`num_timesteps < learning_starts`, when
    /// `random_warmup`), a policy sample otherwise.
    pub fn explore(&mut self, obs: &[f32]) -> [f32; ACT_DIM] {
        if self.random_warmup && self.num_timesteps < self.learner.cfg.learning_starts {
            self.random_steps += 1;
            [0; ACT_DIM].map(|_| (self.rng.next_f64() * 2.0 - 1.0) as f32)
        } else {
            self.learner.act(obs, false)
        }
    }

    /// Stores a transition and, when due, runs the configured gradient steps. Updates start once the
    /// replay holds more than `learning_starts` transitions (after a resume too).
    pub fn observe(&mut self, t: &Transition<'_>) -> Result<Option<UpdateStats>, String> {
        self.replay.push(t);
        self.num_timesteps += 1;
        let cfg = &self.learner.cfg;
        if (self.replay.len() as u64) <= cfg.learning_starts || self.num_timesteps % cfg.train_freq != 0 {
            return Ok(None);
        }
        let (steps, bs) = (cfg.gradient_steps, cfg.batch_size);
        for _ in 0..steps {
            self.replay.sample(&mut self.rng, bs, &mut self.batch);
            self.last_stats = Some(self.learner.gradient_step(&self.batch, self.hyper.as_mut())?);
        }
        Ok(self.last_stats)
    }
}

