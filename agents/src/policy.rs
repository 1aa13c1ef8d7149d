//! The `Agent` and `Policy` traits the runner programs against, and a trained actor as a policy.

use std::path::Path;

use rapierworld_env::Rng;

use crate::checkpoint::{Header, Loaded};
use crate::error::AgentError;
use crate::nn::{self, Acts, Dims, Layout};
use crate::replay::Transition;

/// Anything that maps observations to actions.
pub trait Policy: Send {
    /// An action for `obs` (`dims().obs` numbers; `dims().act` come back): the mean action if
    /// `deterministic`, a sample otherwise.
    fn act(&mut self, obs: &[f32], deterministic: bool) -> Vec<f32>;
    /// The observation and action sizes it acts on.
    fn dims(&self) -> Dims;
}

/// The action of `policy` for `obs`, checked first: an observation that is not `dims().obs` finite numbers is
/// refused with an error naming what is wrong. For callers outside training (the bindings, tools); in training the
/// env guarantees its observations.
pub fn act_checked(policy: &mut dyn Policy, obs: &[f32], deterministic: bool) -> Result<Vec<f32>, AgentError> {
    let n = policy.dims().obs;
    if obs.len() != n {
        return Err(AgentError::InvalidInput(format!("obs must hold {n} numbers, got {}", obs.len())));
    }
    if let Some(i) = obs.iter().position(|x| !x.is_finite()) {
        return Err(AgentError::InvalidInput(format!("obs component {i} is not finite ({})", obs[i])));
    }
    Ok(policy.act(obs, deterministic))
}

/// What one gradient step measured.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct UpdateStats {
    pub critic_loss: f64,
    pub actor_loss: f64,
    pub ent_coef: f64,
    pub hyper_loss: Option<f64>,
}

/// A learning agent: acts, observes transitions, updates itself, saves checkpoints.
pub trait Agent: Policy {
    /// The action to explore with (random during warm-up, a policy sample afterwards).
    fn explore(&mut self, obs: &[f32]) -> Vec<f32>;
    /// Stores a transition; runs the gradient steps that are due. `Err` names a non-finite quantity.
    fn observe(&mut self, t: &Transition<'_>) -> Result<Option<UpdateStats>, String>;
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
pub struct ActorPolicy {
    layout: Layout,
    params: Vec<f32>,
    rng: Rng,
    acts: Acts,
}

impl ActorPolicy {
    /// The policy of the actor `params` of `net_arch` for envs of `dims`; `seed` seeds its action noise.
    /// `params` must have the layout's length (checkpoints are checked when read, learners hold their
    /// own layout).
    pub fn new(dims: Dims, net_arch: &[usize], params: Vec<f32>, seed: u64) -> Self {
        let layout = Layout::actor(dims, net_arch);
        assert_eq!(params.len(), layout.len, "actor parameters do not match net_arch {net_arch:?}");
        Self { layout, params, rng: Rng::seed_from_u64(seed), acts: Acts::default() }
    }
}

impl Policy for ActorPolicy {
    fn act(&mut self, obs: &[f32], deterministic: bool) -> Vec<f32> {
        nn::act(&self.layout, &self.params, obs, deterministic, &mut self.rng, &mut self.acts)
    }
    fn dims(&self) -> Dims {
        Dims { obs: self.layout.input, act: self.layout.head_width() }
    }
}

/// The actor of any checkpoint as a policy for evaluation; `seed` seeds its action noise.
pub fn load_policy(path: &Path, seed: u64) -> Result<(Box<dyn Policy>, Header), AgentError> {
    let ck = Loaded::read(path)?;
    let (dims, arch) = (ck.header.dims, &ck.header.config.net_arch);
    let params = ck.f32s_of_len("actor", Layout::actor(dims, arch).len)?;
    let policy = ActorPolicy::new(dims, arch, params, seed);
    Ok((Box::new(policy), ck.header))
}
