//! Soft Actor-Critic as stable-baselines3 implements it (Haarnoja et al. 2018, the variant without a
//! state-value network), readable top to bottom. One gradient step ([`Learner::gradient_step`]):
//!
//! 1. a_π, log π(a_π|s) ← actor(s) with its graph kept (reparameterised, tanh-squashed).
//! 2. α = exp(log α); if automatic: log α ← Adam(−mean(log π + H̄)) (H̄ = target entropy = −|A|).
//! 3. y = r + γ (1 − d) [ min_i Q'_i(s', a') − α log π(a'|s') ], a' ~ π(·|s') (no gradients).
//! 4. For each critic i (in parallel): minimise ½ mean (Q_i(s, a) − y)².
//! 5. Actor: minimise mean [ α log π(a_π|s) − min_i Q_i(s, a_π) ] with the updated critics.
//! 6. (HASAC) the hyper-actor, when attached, takes the same policy loss against these critics.
//! 7. Every `target_update_interval` steps: Q'_i ← τ Q_i + (1 − τ) Q'_i.

use dfdx::optim::{Adam, AdamConfig};
use dfdx::prelude::*;

use rapierworld_env::rng::Rng;
use rapierworld_env::{ACT_DIM, OBS_DIM};

use crate::config::SacConfig;
use crate::nets::{batch, critic_input, Actor, ActorNet, Batch as NetBatch, Column, Critic, CriticNet, Dev, CRITIC_IN};
use crate::replay::{Batch, Replay, Transition};

/// dfdx's `Adam` carries a `PhantomData<*const M>` marker, which makes it `!Send` although it owns
/// only gradients (plain `Vec<f32>` buffers). This wrapper restores `Send` so optimisers can move
/// into the critic threads and agents can live in Python objects.
pub struct Opt<M>(pub Adam<M, f32, Dev>);
// SAFETY: `Adam<M, f32, Cpu>` holds an `AdamConfig`, a step counter and two `Gradients<f32, Cpu>`
// (maps of `Vec<f32>`); the raw pointer is only inside `PhantomData` and never dereferenced.
unsafe impl<M> Send for Opt<M> {}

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

fn adam_cfg(lr: f64) -> AdamConfig {
    AdamConfig { lr, betas: [ScalarAdam::BETA1, ScalarAdam::BETA2], eps: ScalarAdam::EPS, weight_decay: None }
}

fn finite(v: f32, what: &str) -> Result<f64, String> {
    if v.is_finite() {
        Ok(f64::from(v))
    } else {
        Err(format!("{what} ({v})"))
    }
}

/// An extra actor trained with the policy loss of another learner's critics (HASAC's Hyper-Actor).
pub struct HyperActor<const H: usize, const R: usize> {
    pub actor: Actor<H, R>,
    opt: Opt<ActorNet<H, R>>,
    grads: Option<Gradients<f32, Dev>>,
    /// Gradient steps it has taken.
    pub updates: u64,
    /// Its own device (its own noise stream when it acts stochastically).
    pub dev: Dev,
}

impl<const H: usize, const R: usize> HyperActor<H, R> {
    pub fn new(dev: &Dev, lr: f64) -> Self {
        Self::from_actor(Actor::new(dev), lr)
    }

    pub fn from_actor(actor: Actor<H, R>, lr: f64) -> Self {
        let opt = Opt(Adam::new(&actor.net, adam_cfg(lr)));
        let grads = Some(actor.net.alloc_grads());
        Self { actor, opt, grads, updates: 0, dev: Dev::seed_from_u64(0x4859_5045) }
    }

    /// One step on mean[α log π_h(a|s) − min_i Q_i(s, a)], a ~ π_h(·|s), against `critics`.
    pub fn update(&mut self, critics: &[Critic<H, R>; 2], obs: &NetBatch<OBS_DIM>, alpha: f64, dev: &Dev) -> Result<f64, String> {
        let grads = self.grads.take().unwrap_or_else(|| self.actor.net.alloc_grads());
        let (a, logp) = self.actor.sample_traced(obs.clone().traced(grads), dev);
        let q0 = critics[0].q_traced(obs.clone(), a.with_empty_tape());
        let q1 = critics[1].q_traced(obs.clone(), a);
        let loss = (logp * alpha as f32 - q0.minimum(q1)).mean();
        let value = finite(loss.array(), "hyper-actor loss")?;
        let mut grads = loss.backward();
        self.opt.0.update(&mut self.actor.net, &grads).map_err(|e| format!("hyper-actor update: {e:?}"))?;
        self.actor.net.zero_grads(&mut grads);
        self.grads = Some(grads);
        self.updates += 1;
        Ok(value)
    }
}

/// SAC's networks, optimisers and entropy coefficient.
pub struct Learner<const H: usize, const R: usize> {
    pub dev: Dev,
    pub cfg: SacConfig,
    pub actor: Actor<H, R>,
    actor_opt: Opt<ActorNet<H, R>>,
    actor_grads: Option<Gradients<f32, Dev>>,
    pub critics: [Critic<H, R>; 2],
    pub targets: [Critic<H, R>; 2],
    critic_opts: [Opt<CriticNet<H, R>>; 2],
    critic_grads: [Option<Gradients<f32, Dev>>; 2],
    pub log_alpha: f64,
    pub alpha_opt: ScalarAdam,
    /// Gradient steps taken.
    pub updates: u64,
}

impl<const H: usize, const R: usize> Learner<H, R> {
    /// Fresh networks from `seed` (dfdx's device RNG drives initialisation and action noise).
    pub fn new(cfg: SacConfig, seed: u64) -> Self {
        let dev = Dev::seed_from_u64(seed);
        let actor = Actor::new(&dev);
        let critics = [Critic::new(&dev), Critic::new(&dev)];
        Self::from_parts(dev, cfg, actor, critics)
    }

    /// A learner around given networks (targets start equal to the critics).
    pub fn from_parts(dev: Dev, cfg: SacConfig, actor: Actor<H, R>, critics: [Critic<H, R>; 2]) -> Self {
        let lr = cfg.learning_rate;
        let actor_opt = Opt(Adam::new(&actor.net, adam_cfg(lr)));
        let critic_opts = [Opt(Adam::new(&critics[0].net, adam_cfg(lr))), Opt(Adam::new(&critics[1].net, adam_cfg(lr)))];
        let actor_grads = Some(actor.net.alloc_grads());
        let critic_grads = [Some(critics[0].net.alloc_grads()), Some(critics[1].net.alloc_grads())];
        let targets = critics.clone();
        Self {
            log_alpha: cfg.ent_coef_init.ln(),
            alpha_opt: ScalarAdam::new(lr),
            dev,
            cfg,
            actor,
            actor_opt,
            actor_grads,
            critics,
            targets,
            critic_opts,
            critic_grads,
            updates: 0,
        }
    }

    pub fn alpha(&self) -> f64 {
        self.log_alpha.exp()
    }

    fn tensor<const N: usize>(&self, rows: usize, data: &[f32]) -> NetBatch<N> {
        let mut t: NetBatch<N> = self.dev.zeros_like(&(rows, Const::<N>));
        t.copy_from(data);
        t
    }

    fn column(&self, data: &[f32]) -> Column {
        let mut t: Column = self.dev.zeros_like(&(data.len(),));
        t.copy_from(data);
        t
    }

    /// One SAC gradient step on `b` (steps 1–7 of the module docs). `Err` names the first non-finite
    /// quantity; the networks may then hold a partial update and should be discarded.
    pub fn gradient_step(&mut self, b: &Batch, hyper: Option<&mut HyperActor<H, R>>) -> Result<UpdateStats, String> {
        let n = b.rows;
        let dev = self.dev.clone();
        let obs = self.tensor::<OBS_DIM>(n, &b.obs);
        let next_obs = self.tensor::<OBS_DIM>(n, &b.next_obs);

        // 1. actions of the current policy, graph kept for step 5
        let grads = self.actor_grads.take().unwrap_or_else(|| self.actor.net.alloc_grads());
        let (a_pi, logp) = self.actor.sample_traced(obs.clone().traced(grads), &dev);

        // 2. entropy coefficient (the value before its update is used below, as stable-baselines3)
        let alpha = self.alpha();
        if self.cfg.auto_entropy {
            let logp_v = logp.as_vec();
            let mean = logp_v.iter().map(|x| f64::from(*x)).sum::<f64>() / n as f64;
            // d/d log α of −log α · mean(log π + H̄)
            let g = -(mean + self.cfg.target_entropy());
            if !g.is_finite() {
                return Err(format!("entropy-coefficient gradient ({g})"));
            }
            self.log_alpha += self.alpha_opt.step(g);
        }

        // 3. soft Bellman target
        let (a_next, logp_next) = self.actor.sample(next_obs.clone(), &dev);
        let [t0, t1] = &self.targets;
        let (qt0, qt1) = self.pair(|| t0.q(next_obs.clone(), a_next.clone()), || t1.q(next_obs.clone(), a_next.clone()));
        let q_next = qt0.minimum(qt1);
        let v_next = q_next - logp_next * alpha as f32;
        let not_done: Vec<f32> = b.done.iter().map(|d| (1.0 - d) * self.cfg.gamma as f32).collect();
        let target = self.column(&b.reward) + self.column(&not_done) * v_next;

        // 4. the two critics, independent: one thread each
        let x = self.tensor::<CRITIC_IN>(n, &critic_input(&b.obs, &b.action, n));
        let [c0, c1] = &mut self.critics;
        let [o0, o1] = &mut self.critic_opts;
        let [g0, g1] = &mut self.critic_grads;
        let (r0, r1) = if self.cfg.parallel_critics {
            rayon::join(
                || critic_step(c0, o0, g0, x.clone(), target.clone()),
                || critic_step(c1, o1, g1, x.clone(), target.clone()),
            )
        } else {
            (critic_step(c0, o0, g0, x.clone(), target.clone()), critic_step(c1, o1, g1, x.clone(), target.clone()))
        };
        let critic_loss = r0? + r1?;

        // 5. actor against the updated critics. The two critics' passes are independent, so each runs
        //    on its own thread and returns Q_i(s, a_π) and ∂Q_i/∂a at a_π; the actor is then
        //    backpropagated through the surrogate mean(α log π) + Σ a_π ⊙ G with G = −∂ min_i Q_i/∂a / n,
        //    whose gradient in φ is exactly that of mean[α log π − min_i Q_i(s, a_π)].
        let a_vals = a_pi.as_vec();
        let [c0, c1] = &self.critics;
        let ((q0, g0), (q1, g1)) = self.pair(
            || q_and_action_grad(c0, &obs, &a_vals, &dev),
            || q_and_action_grad(c1, &obs, &a_vals, &dev),
        );
        let mut g = vec![0.0f32; n * ACT_DIM];
        let mut min_q_sum = 0.0f64;
        for r in 0..n {
            // torch.min keeps the first on ties
            let (q, src) = if q0[r] <= q1[r] { (q0[r], &g0) } else { (q1[r], &g1) };
            min_q_sum += f64::from(q);
            for j in 0..ACT_DIM {
                g[r * ACT_DIM + j] = -src[r * ACT_DIM + j] / n as f32;
            }
        }
        let g_t: NetBatch<ACT_DIM> = self.tensor(n, &g);
        let logp_mean = logp.with_empty_tape().mean().array();
        let surrogate = (logp * alpha as f32).mean() + (a_pi * g_t).sum();
        let actor_loss = finite((alpha * f64::from(logp_mean) - min_q_sum / n as f64) as f32, "actor loss")?;
        let mut grads = surrogate.backward();
        self.actor_opt.0.update(&mut self.actor.net, &grads).map_err(|e| format!("actor update: {e:?}"))?;
        self.actor.net.zero_grads(&mut grads);
        self.actor_grads = Some(grads);

        // 6. HASAC's hyper-actor, same loss against the same critics
        let hyper_loss = match hyper {
            Some(h) => Some(h.update(&self.critics, &obs, alpha, &dev)?),
            None => None,
        };

        // 7. Polyak averaging of the targets
        self.updates += 1;
        if self.updates % self.cfg.target_update_interval as u64 == 0 {
            let decay = 1.0 - self.cfg.tau;
            for (t, c) in self.targets.iter_mut().zip(&self.critics) {
                t.net.ema(&c.net, decay);
            }
        }
        Ok(UpdateStats { critic_loss, actor_loss, ent_coef: alpha, hyper_loss })
    }

    /// Runs two independent computations, on two threads if `parallel_critics`.
    fn pair<A: Send, B: Send>(&self, a: impl FnOnce() -> A + Send, b: impl FnOnce() -> B + Send) -> (A, B) {
        if self.cfg.parallel_critics {
            rayon::join(a, b)
        } else {
            (a(), b())
        }
    }

    /// The action for one observation: tanh(μ) if `deterministic`, a sample otherwise.
    pub fn act(&self, obs: &[f32], deterministic: bool) -> [f32; ACT_DIM] {
        act_with(&self.actor, &self.dev, obs, deterministic)
    }
}

/// ½ mean (Q(s, a) − y)² for one critic, and its Adam step.
fn critic_step<const H: usize, const R: usize>(
    critic: &mut Critic<H, R>,
    opt: &mut Opt<CriticNet<H, R>>,
    grads: &mut Option<Gradients<f32, Dev>>,
    x: NetBatch<CRITIC_IN>,
    target: Column,
) -> Result<f64, String> {
    let g = grads.take().unwrap_or_else(|| critic.net.alloc_grads());
    let q = critic.q_train(x.traced(g));
    let loss = mse_loss(q, target) * 0.5;
    let value = finite(loss.array(), "critic loss")?;
    let mut g = loss.backward();
    opt.0.update(&mut critic.net, &g).map_err(|e| format!("critic update: {e:?}"))?;
    critic.net.zero_grads(&mut g);
    *grads = Some(g);
    Ok(value)
}

/// Q(s, a) of one critic for a batch, and ∂Q/∂a (rows of 4), at the given action values.
fn q_and_action_grad<const H: usize, const R: usize>(
    critic: &Critic<H, R>,
    obs: &NetBatch<OBS_DIM>,
    a: &[f32],
    dev: &Dev,
) -> (Vec<f32>, Vec<f32>) {
    let n = obs.shape().0;
    let leaf: NetBatch<ACT_DIM> = dev.tensor_from_vec(a.to_vec(), (n, Const::<ACT_DIM>));
    let q = critic.q_traced(obs.clone(), leaf.clone().traced(Gradients::leaky()));
    let q_vals = q.with_empty_tape().as_vec();
    let grads = q.sum().backward();
    (q_vals, grads.get(&leaf).as_vec())
}

/// One action of `actor` for one observation.
pub fn act_with<const H: usize, const R: usize>(actor: &Actor<H, R>, dev: &Dev, obs: &[f32], deterministic: bool) -> [f32; ACT_DIM] {
    let x: NetBatch<OBS_DIM> = batch(dev, 1, obs.to_vec());
    let a = if deterministic { actor.mean_action(x) } else { actor.sample(x, dev).0 };
    let v = a.as_vec();
    [v[0], v[1], v[2], v[3]]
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
        }
    }

    /// The exploration action: uniform random during warm-up (`num_timesteps < learning_starts`),
    /// a policy sample afterwards.
    pub fn explore(&mut self, obs: &[f32]) -> [f32; ACT_DIM] {
        if self.num_timesteps < self.learner.cfg.learning_starts {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nets::flatten;

    /// The surrogate actor loss of step 5 gives the same actor update as backpropagating
    /// mean[α log π − min_i Q_i(s, a_π)] through the critics in one graph.
    #[test]
    fn surrogate_actor_gradient_equals_the_direct_one() {
        let cfg = SacConfig { hidden: 64, layers: 2, ..SacConfig::default() };
        let n = 48;
        let mut rng = Rng::seed_from_u64(11);
        let obs_v: Vec<f32> = (0..n * OBS_DIM).map(|_| rng.next_f64() as f32).collect();
        let learner = Learner::<64, 1>::new(cfg.clone(), 3);
        let alpha = 0.37f32;
        let run = |direct: bool| -> Vec<f32> {
            let dev = Dev::seed_from_u64(5); // same noise ε in both variants
            let mut actor = learner.actor.clone();
            let mut opt = dfdx::optim::Sgd::new(&actor.net, dfdx::optim::SgdConfig { lr: 1.0, momentum: None, weight_decay: None });
            let obs: NetBatch<OBS_DIM> = dev.tensor_from_vec(obs_v.clone(), (n, Const::<OBS_DIM>));
            let (a_pi, logp) = actor.sample_traced(obs.clone().traced(actor.net.alloc_grads()), &dev);
            let grads = if direct {
                let q0 = learner.critics[0].q_traced(obs.clone(), a_pi.with_empty_tape());
                let q1 = learner.critics[1].q_traced(obs.clone(), a_pi);
                (logp * alpha - q0.minimum(q1)).mean().backward()
            } else {
                let a_vals = a_pi.as_vec();
                let (q0, g0) = q_and_action_grad(&learner.critics[0], &obs, &a_vals, &dev);
                let (q1, g1) = q_and_action_grad(&learner.critics[1], &obs, &a_vals, &dev);
                let g: Vec<f32> = (0..n * ACT_DIM)
                    .map(|k| -(if q0[k / ACT_DIM] <= q1[k / ACT_DIM] { g0[k] } else { g1[k] }) / n as f32)
                    .collect();
                let g_t: NetBatch<ACT_DIM> = dev.tensor_from_vec(g, (n, Const::<ACT_DIM>));
                ((logp * alpha).mean() + (a_pi * g_t).sum()).backward()
            };
            // SGD with lr 1: the parameter change is the gradient itself
            opt.update(&mut actor.net, &grads).unwrap();
            flatten(&actor.net)
        };
        let (a, b) = (run(true), run(false));
        let max = a.iter().zip(&b).map(|(x, y)| (x - y).abs()).fold(0.0f32, f32::max);
        assert!(max < 1e-5, "max gradient difference {max}");
        assert_ne!(a, flatten(&learner.actor.net), "the update moved nothing");
    }
}
