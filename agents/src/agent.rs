//! The `Agent` and `Policy` traits the training loop programs against, and their implementations
//! for SAC's network shapes.

use std::path::Path;

use rapierworld_env::rng::Rng;
use rapierworld_env::ACT_DIM;

use crate::checkpoint::{self, Header};
use crate::config::SacConfig;
use crate::error::AgentError;
use crate::mlp::{self, Acts, Layout};
use crate::nets::Actor;
use crate::replay::{Replay, Transition};
use crate::sac::{HyperActor, Sac, UpdateStats};

/// Anything that maps observations to actions.
pub trait Policy: Send {
    /// An action for `obs`: the mean action if `deterministic`, a sample otherwise.
    fn act(&mut self, obs: &[f32], deterministic: bool) -> [f32; ACT_DIM];
}

/// A learning agent: acts, observes transitions, updates itself, saves and loads checkpoints.
pub trait Agent: Policy {
    /// The action to explore with (random during warm-up, a policy sample afterwards).
    fn explore(&mut self, obs: &[f32]) -> [f32; ACT_DIM];
    /// Stores a transition; runs the gradient steps that are due.
    fn observe(&mut self, t: &Transition<'_>) -> Result<Option<UpdateStats>, String>;
    /// Env steps observed so far.
    fn num_timesteps(&self) -> u64;
    /// Gradient steps taken so far.
    fn updates(&self) -> u64;
    /// Writes a checkpoint (atomically) with `header`'s bookkeeping.
    fn save(&self, path: &Path, header: &Header) -> Result<(), AgentError>;
    /// The agent's current entropy coefficient α.
    fn ent_coef(&self) -> f64;
    /// HASAC: the hyper-actor attached to this agent, as a policy.
    fn hyper_policy(&mut self) -> Option<&mut dyn Policy> {
        None
    }
    /// Env steps taken with uniform random actions so far.
    fn random_steps(&self) -> u64 {
        0
    }
    /// Gradient steps that updated the critics alone so far (critic warm-up).
    fn critic_only_updates(&self) -> u64 {
        0
    }
}

/// A trained actor used for evaluation, with its own noise stream.
pub struct ActorPolicy<const H: usize, const R: usize> {
    pub actor: Actor<H, R>,
    rng: Rng,
    layout: Layout,
    acts: Acts,
}

impl<const H: usize, const R: usize> ActorPolicy<H, R> {
    /// The policy of `actor`; `seed` seeds its action noise.
    pub fn new(actor: Actor<H, R>, seed: u64) -> Self {
        Self { actor, rng: Rng::seed_from_u64(seed), layout: Actor::<H, R>::layout(), acts: Acts::default() }
    }
}

impl<const H: usize, const R: usize> Policy for ActorPolicy<H, R> {
    fn act(&mut self, obs: &[f32], deterministic: bool) -> [f32; ACT_DIM] {
        mlp::act(&self.layout, &self.actor.params, obs, deterministic, &mut self.rng, &mut self.acts)
    }
}

impl<const H: usize, const R: usize> Policy for Sac<H, R> {
    fn act(&mut self, obs: &[f32], deterministic: bool) -> [f32; ACT_DIM] {
        self.learner.act(obs, deterministic)
    }
}

impl<const H: usize, const R: usize> Agent for Sac<H, R> {
    fn explore(&mut self, obs: &[f32]) -> [f32; ACT_DIM] {
        Sac::explore(self, obs)
    }
    fn observe(&mut self, t: &Transition<'_>) -> Result<Option<UpdateStats>, String> {
        Sac::observe(self, t)
    }
    fn num_timesteps(&self) -> u64 {
        self.num_timesteps
    }
    fn updates(&self) -> u64 {
        self.learner.updates
    }
    fn save(&self, path: &Path, header: &Header) -> Result<(), AgentError> {
        checkpoint::save_sac(self, path, header)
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

impl<const H: usize, const R: usize> Policy for HyperActor<H, R> {
    fn act(&mut self, obs: &[f32], deterministic: bool) -> [f32; ACT_DIM] {
        HyperActor::act(self, obs, deterministic)
    }
}

/// Runs `$body` with `H`, `R` bound to the network shape of `$cfg` (2×64, 2×256 or 3×256).
#[macro_export]
macro_rules! with_shape {
    ($cfg:expr, |$h:ident, $r:ident| $body:expr) => {{
        let cfg: &$crate::config::SacConfig = $cfg;
        match (cfg.layers, cfg.hidden) {
            (2, 64) => {
                const $h: usize = 64;
                const $r: usize = 1;
                $body
            }
            (2, 256) => {
                const $h: usize = 256;
                const $r: usize = 1;
                $body
            }
            (3, 256) => {
                const $h: usize = 256;
                const $r: usize = 2;
                $body
            }
            (l, h) => Err($crate::error::AgentError::Config(format!(
                "network shape {l}x{h} is not built in: use 2x64, 2x256 or 3x256"
            ))),
        }
    }};
}

/// A boxed SAC agent of `cfg`'s network shape.
pub fn new_sac(cfg: &SacConfig, replay: Replay, seed: u64) -> Result<Box<dyn Agent>, AgentError> {
    cfg.validate()?;
    with_shape!(cfg, |H, R| Ok(Box::new(Sac::<H, R>::new(cfg.clone(), replay, seed)) as Box<dyn Agent>))
}
