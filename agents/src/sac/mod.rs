//! Soft Actor-Critic as stable-baselines3 implements it (Haarnoja et al. 2018, the variant without a
//! state-value network), readable top to bottom. One gradient step ([`Learner::gradient_step`]):
//!
//! 1. a_π, log π(a_π|s) ← actor(s), its forward pass kept for step 5 (reparameterised, tanh-squashed).
//! 2. α = exp(log α); if automatic: log α ← Adam(−mean(log π + H̄)) (H̄ = target entropy = −|A|), then
//!    log α ← max(log α, log α_min) where a floor is configured (not stable-baselines3's; off by default).
//! 3. y = r + γ (1 − d) [ min_i Q'_i(s', a') − α log π(a'|s') ], a' ~ π(·|s') (no gradients).
//! 4. For each critic i (in parallel): minimise ½ mean (Q_i(s, a) − y)².
//! 5. Actor: minimise mean [ α log π(a_π|s) − min_i Q_i(s, a_π) ] with the updated critics.
//! 6. (HASAC) the hyper-actor, when attached, takes the same policy loss against these critics.
//! 7. Every `target_update_interval` steps: Q'_i ← τ Q_i + (1 − τ) Q'_i (computed on each critic's
//!    thread right after its step 4; the critics do not change in steps 5–6, so this is the same).
//!
//! During a critic warm-up ([`Learner::critic_warmup_left`] > 0, HASAC's task stage) a gradient step
//! is steps 3, 4 and 7 only: actor, α and hyper-actor stay frozen.

use std::path::Path;

mod loss;
#[cfg(test)]
mod reference_tests;
mod state;

use rapierworld_env::Rng;

use crate::checkpoint::Header;
use crate::config::SacConfig;
use crate::error::AgentError;
use crate::nn::{self, pair, Acts, Adam, Dims, Layout, Precision, ScalarAdam};
use crate::policy::{Agent, Policy, UpdateStats};
use crate::replay::{Batch, Replay, Transition};

use loss::{critic_rows, CriticWork, PolicyPass};
pub use state::{load_hyper_into, load_sac_into, save_actor, save_hyper, save_sac};

/// d/d log α of stable-baselines3's entropy-coefficient loss −log α · mean(log π + H̄), with
/// mean(log π) of the batch's fresh policy samples and the target entropy H̄.
fn entropy_gradient(logp_mean: f64, target_entropy: f64) -> f64 {
    -(logp_mean + target_entropy)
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

/// The stream one network's initial weights are drawn from: its own, from a seed and the network's
/// name (FNV-1a of the name mixed into the seed). No network's weights depend on how many others
/// were built before it, or on whether they were built at all.
pub fn init_rng(seed: u64, network: &str) -> Rng {
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    for b in network.bytes() {
        h = (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3);
    }
    Rng::seed_from_u64(seed ^ h)
}

/// An extra actor trained with the policy loss of another learner's critics (HASAC's Hyper-Actor).
pub struct HyperActor {
    /// The actor's parameters (layout `Layout::actor(dims, net_arch)`).
    pub actor: Vec<f32>,
    pub adam: Adam,
    /// Gradient steps it has taken.
    pub updates: u64,
    /// Its own noise stream.
    rng: Rng,
    layout: Layout,
    pass: PolicyPass,
    acts: Acts,
}

impl HyperActor {
    /// A freshly initialised hyper-actor of `net_arch` for envs of `dims`: weights and noise stream from
    /// `seed` (each run and each hyper-actor of a run passes its own).
    pub fn new(dims: Dims, net_arch: &[usize], lr: f64, seed: u64) -> Self {
        let actor = Layout::actor(dims, net_arch).init(&mut init_rng(seed, "hyper_actor"));
        Self::from_actor(dims, net_arch, actor, lr, seed)
    }

    /// A hyper-actor starting from the actor `actor` of `net_arch`; `seed` seeds its noise.
    pub fn from_actor(dims: Dims, net_arch: &[usize], actor: Vec<f32>, lr: f64, seed: u64) -> Self {
        let layout = Layout::actor(dims, net_arch);
        assert_eq!(actor.len(), layout.len, "actor does not match net_arch");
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

    /// This hyper-actor with its training passes in `precision` (its learner's).
    pub fn with_precision(mut self, precision: Precision) -> Self {
        self.layout.precision = precision;
        self
    }

    /// One step on mean[α log π_h(a|s) − min_i Q_i(s, a)], a ~ π_h(·|s), against `critics`.
    pub fn update(
        &mut self,
        critics: [&[f32]; 2],
        cl: &Layout,
        obs: &[f32],
        rows: usize,
        alpha: f64,
        parallel: bool,
    ) -> Result<f64, String> {
        self.pass.draw(&mut self.rng, rows, self.layout.head_width());
        self.pass.sample(&self.layout, &self.actor, obs);
        let (loss, g) = self.pass.loss_grad(&self.layout, &self.actor, obs, cl, critics, alpha as f32, parallel);
        let loss = finite(loss, "hyper-actor loss")?;
        self.adam.step_split(&mut self.actor, g, parallel);
        self.updates += 1;
        Ok(loss)
    }

    pub fn act(&mut self, obs: &[f32], deterministic: bool) -> Vec<f32> {
        nn::act(&self.layout, &self.actor, obs, deterministic, &mut self.rng, &mut self.acts)
    }

    /// The observation and action sizes it acts on.
    pub fn dims(&self) -> Dims {
        Dims { obs: self.layout.input, act: self.layout.head_width() }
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
pub struct Learner {
    pub cfg: SacConfig,
    /// Parameters of the actor (layout `Layout::actor(dims, cfg.net_arch)`), the critics and their targets
    /// (`Layout::critic(dims, cfg.net_arch)`).
    pub actor: Vec<f32>,
    pub actor_adam: Adam,
    pub critics: [Vec<f32>; 2],
    pub targets: [Vec<f32>; 2],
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
    /// The observation and action sizes of the env it learns on.
    pub dims: Dims,
    al: Layout,
    cl: Layout,
    work: Work,
}

impl Learner {
    /// Fresh networks for envs of `dims` from `seed`: PyTorch's default initialisation, each network
    /// from its own stream ([`init_rng`]).
    pub fn new(cfg: SacConfig, dims: Dims, seed: u64) -> Self {
        let actor = Layout::actor(dims, &cfg.net_arch).init(&mut init_rng(seed, "actor"));
        let critics = Self::fresh_critics(&cfg, dims, seed);
        Self::from_parts(seed, cfg, dims, actor, critics)
    }

    /// Two freshly initialised critics for a learner seeded `seed`.
    pub fn fresh_critics(cfg: &SacConfig, dims: Dims, seed: u64) -> [Vec<f32>; 2] {
        let l = Layout::critic(dims, &cfg.net_arch);
        [l.init(&mut init_rng(seed, "critic0")), l.init(&mut init_rng(seed, "critic1"))]
    }

    /// A learner around given networks (targets start equal to the critics); `seed` seeds the noise.
    pub fn from_parts(seed: u64, cfg: SacConfig, dims: Dims, actor: Vec<f32>, critics: [Vec<f32>; 2]) -> Self {
        let prec = cfg.precision;
        let (al, cl) =
            (Layout::actor(dims, &cfg.net_arch).with_precision(prec), Layout::critic(dims, &cfg.net_arch).with_precision(prec));
        assert!(actor.len() == al.len && critics.iter().all(|c| c.len() == cl.len), "networks do not match net_arch");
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
            dims,
            al,
            cl,
            work: Work::default(),
        }
    }

    pub fn alpha(&self) -> f64 {
        self.log_alpha.exp()
    }

    /// One SAC gradient step on `b` (steps 1–7 of the module docs; steps 3, 4, 7 alone during a
    /// critic warm-up). `Err` names the first non-finite quantity; the networks may then hold a
    /// partial update and should be discarded.
    pub fn gradient_step(&mut self, b: &Batch, hyper: Option<&mut HyperActor>) -> Result<UpdateStats, String> {
        let n = b.rows;
        let par = self.cfg.parallel_critics;
        let critics_only = self.critic_warmup_left > 0;
        let (actor_layout, critic_layout, dims) = (&self.al, &self.cl, self.dims);
        let work = &mut self.work;

        // 1 and 3 (sampling part): a_π ~ π(·|s) and a' ~ π(·|s'), noise drawn in this order
        let actor = &self.actor;
        if critics_only {
            work.next.draw(&mut self.rng, n, dims.act);
            work.next.sample(actor_layout, actor, &b.next_obs);
        } else {
            work.pi.draw(&mut self.rng, n, dims.act);
            work.next.draw(&mut self.rng, n, dims.act);
            let (pi, next) = (&mut work.pi, &mut work.next);
            pair(par, || pi.sample(actor_layout, actor, &b.obs), || next.sample(actor_layout, actor, &b.next_obs));
        }

        // 2. entropy coefficient (the value before its update is used below, as stable-baselines3)
        let alpha = self.log_alpha.exp();
        let held = self.cfg.ent_coef_hold.is_some_and(|hold| self.updates < hold);
        if self.cfg.auto_entropy && !critics_only && !held {
            // d/d log α of −log α · mean(log π + H̄)
            let gradient = entropy_gradient(work.pi.logp_mean(), self.cfg.target_entropy(dims.act));
            if !gradient.is_finite() {
                return Err(format!("entropy-coefficient gradient ({gradient})"));
            }
            self.log_alpha += self.alpha_opt.step(gradient);
            if let Some(floor) = self.cfg.ent_coef_min {
                self.log_alpha = self.log_alpha.max(floor.ln());
            }
        }

        // 3. the soft Bellman target y = r + γ (1 − d) [min_i Q'_i(s', a') − α log π(a'|s')]
        critic_rows(dims, &b.next_obs, &work.next.a, n, &mut work.x_next);
        let [qf1_work, qf2_work] = &mut work.critics;
        let [qf1_target, qf2_target] = &self.targets;
        let next_rows = &work.x_next;
        let (qf1_next_target, qf2_next_target) = pair(
            par,
            || qf1_work.target_q(critic_layout, qf1_target, next_rows, n),
            || qf2_work.target_q(critic_layout, qf2_target, next_rows, n),
        );
        work.y.resize(n, 0.0);
        let gamma = self.cfg.gamma as f32;
        for r in 0..n {
            let soft_value = qf1_next_target[r].min(qf2_next_target[r]) - alpha as f32 * work.next.logp[r];
            work.y[r] = b.reward[r] + (1.0 - b.done[r]) * gamma * soft_value;
        }

        // 4. the two critics, independent: one thread each
        critic_rows(dims, &b.obs, &b.action, n, &mut work.x);
        let (rows, target) = (&work.x, &work.y);
        let [qf1, qf2] = &mut self.critics;
        let [qf1_adam, qf2_adam] = &mut self.critic_adams;
        let [qf1_target, qf2_target] = &mut self.targets;
        // 7 (done here, on the critic's thread: the critics do not change after their step). Polyak
        // averaging of the targets every `target_update_interval` gradient steps.
        let polyak = (self.updates + 1).is_multiple_of(self.cfg.target_update_interval as u64);
        let tau = self.cfg.tau as f32;
        let step = |critic: &mut Vec<f32>, target_net: &mut Vec<f32>, adam: &mut Adam, critic_work: &mut CriticWork| {
            let loss = critic_work.loss_grad(critic_layout, critic, rows, target);
            if loss.is_finite() {
                adam.step(critic, &critic_work.grad);
                if polyak {
                    nn::polyak(target_net, critic, tau);
                }
            }
            loss
        };
        let (qf1_loss, qf2_loss) =
            pair(par, || step(qf1, qf1_target, qf1_adam, qf1_work), || step(qf2, qf2_target, qf2_adam, qf2_work));
        let critic_loss = finite(qf1_loss + qf2_loss, "critic loss")?;
        if critics_only {
            self.critic_warmup_left -= 1;
            self.critic_only_updates += 1;
            self.updates += 1;
            return Ok(UpdateStats { critic_loss, actor_loss: f64::NAN, ent_coef: alpha, hyper_loss: None });
        }

        // 5. actor against the updated critics, with the sample of step 1
        let critics = [&self.critics[0][..], &self.critics[1][..]];
        let (actor_loss, gradient) =
            work.pi.loss_grad(actor_layout, &self.actor, &b.obs, critic_layout, critics, alpha as f32, par);
        let actor_loss = finite(actor_loss, "actor loss")?;
        self.actor_adam.step_split(&mut self.actor, gradient, par);

        // 6. HASAC's hyper-actor, same loss against the same critics
        let hyper_loss = match hyper {
            Some(h) => Some(h.update(critics, critic_layout, &b.obs, n, alpha, par)?),
            None => None,
        };

        self.updates += 1;
        Ok(UpdateStats { critic_loss, actor_loss, ent_coef: alpha, hyper_loss })
    }

    /// The action for one observation: tanh(μ) if `deterministic`, a sample otherwise.
    pub fn act(&mut self, obs: &[f32], deterministic: bool) -> Vec<f32> {
        nn::act(&self.al, &self.actor, obs, deterministic, &mut self.rng, &mut self.work.acts)
    }
}

/// A SAC agent: learner, replay, exploration schedule.
pub struct Sac {
    pub learner: Learner,
    pub replay: Replay,
    rng: Rng,
    batch: Batch,
    /// Env steps observed (stable-baselines3's `num_timesteps`).
    pub num_timesteps: u64,
    /// HASAC: a hyper-actor updated at every gradient step against this agent's critics.
    pub hyper: Option<HyperActor>,
    pub last_stats: Option<UpdateStats>,
    /// Whether the first `learning_starts` env steps take uniform random actions (stable-baselines3);
    /// off for a learner that starts from transferred weights (HASAC's `skip_random_warmup`).
    pub random_warmup: bool,
    /// Env steps taken with uniform random actions.
    pub random_steps: u64,
}

impl Sac {
    /// A fresh agent for envs of `dims`; `replay` must be built for the same `dims`.
    pub fn new(cfg: SacConfig, dims: Dims, replay: Replay, seed: u64) -> Self {
        Self::with_learner(Learner::new(cfg, dims, seed), replay, seed)
    }

    pub fn with_learner(learner: Learner, replay: Replay, seed: u64) -> Self {
        assert_eq!(replay.dims(), learner.dims, "the replay's sizes differ from the learner's");
        let batch = Batch::with_capacity(learner.cfg.batch_size, learner.dims);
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
    pub fn explore(&mut self, obs: &[f32]) -> Vec<f32> {
        if self.random_warmup && self.num_timesteps < self.learner.cfg.learning_starts {
            self.random_steps += 1;
            (0..self.learner.dims.act).map(|_| (self.rng.next_f64() * 2.0 - 1.0) as f32).collect()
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
        if (self.replay.len() as u64) <= cfg.learning_starts || !self.num_timesteps.is_multiple_of(cfg.train_freq) {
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

impl Policy for Sac {
    fn act(&mut self, obs: &[f32], deterministic: bool) -> Vec<f32> {
        self.learner.act(obs, deterministic)
    }
    fn dims(&self) -> Dims {
        self.learner.dims
    }
}

impl Agent for Sac {
    fn explore(&mut self, obs: &[f32]) -> Vec<f32> {
        Sac::explore(self, obs)
    }
    fn observe(&mut self, t: &Transition<'_>) -> Result<Option<UpdateStats>, String> {
        Sac::observe(self, t)
    }
    fn save(&self, path: &Path, header: &Header) -> Result<(), AgentError> {
        save_sac(self, path, header)
    }
    fn ent_coef(&self) -> f64 {
        self.learner.alpha()
    }
    fn hyper_policy(&mut self) -> Option<&mut dyn Policy> {
        self.hyper.as_mut().map(|h| h as &mut dyn Policy)
    }
    fn random_steps(&self) -> u64 {
        self.random_steps
    }
    fn critic_only_updates(&self) -> u64 {
        self.learner.critic_only_updates
    }
}

impl Policy for HyperActor {
    fn act(&mut self, obs: &[f32], deterministic: bool) -> Vec<f32> {
        HyperActor::act(self, obs, deterministic)
    }
    fn dims(&self) -> Dims {
        HyperActor::dims(self)
    }
}
