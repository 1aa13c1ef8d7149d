//! Evaluation: K deterministic episodes of a policy, the same for every agent and run, and the names
//! of the policies a run evaluates.

use serde::{Deserialize, Serialize};

use rapierworld_env::Env;

use crate::error::AgentError;
use crate::policy::Policy;

/// Evaluation episodes start from seeds `EVAL_SEED + k`, the same for every agent and run.
pub const EVAL_SEED: u64 = 1_000_000;

/// K deterministic episodes.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct EvalResult {
    pub episodes: usize,
    pub mean_return: f64,
    /// Fraction of episodes with a success at any step (Meta-World's count).
    pub success_rate: f64,
    /// Mean 1-based first-success step over the successful episodes.
    pub mean_first_success: Option<f64>,
    pub returns: Vec<f64>,
    pub first_success: Vec<Option<u32>>,
}

/// Runs `episodes` deterministic episodes of `policy` on `env` from seeds `seed + k`.
pub fn evaluate(env: &mut dyn Env, policy: &mut dyn Policy, episodes: usize, seed: u64) -> Result<EvalResult, AgentError> {
    if episodes == 0 {
        // A success rate "over 0 episodes" would read as a measured 0.
        return Err(AgentError::Config("an evaluation needs at least 1 episode (got 0)".into()));
    }
    let mut r = EvalResult { episodes, ..Default::default() };
    for k in 0..episodes {
        let mut obs = env.reset(Some(seed + k as u64))?;
        let (mut ret, mut first) = (0.0, None);
        for t in 1.. {
            let s = env.step(&policy.act(&obs, true))?;
            ret += s.reward;
            if s.info.success > 0.0 && first.is_none() {
                first = Some(t);
            }
            obs = s.obs;
            if s.terminated || s.truncated {
                break;
            }
        }
        r.returns.push(ret);
        r.first_success.push(first);
    }
    let n = episodes.max(1) as f64;
    r.mean_return = r.returns.iter().sum::<f64>() / n;
    let ok: Vec<f64> = r.first_success.iter().flatten().map(|t| f64::from(*t)).collect();
    r.success_rate = ok.len() as f64 / n;
    r.mean_first_success = (!ok.is_empty()).then(|| ok.iter().sum::<f64>() / ok.len() as f64);
    Ok(r)
}

/// A policy evaluated at an evaluation point; its name is metrics.csv's `policy` column.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EvalPolicy {
    /// A SAC run's agent.
    Agent,
    /// HASAC: a module phase's actor on its own module environment.
    ModuleActor,
    /// HASAC: a module phase's actor on the full task.
    ModuleActorOnTask,
    /// HASAC: ρ^{M_i} on the full task.
    HyperActorModule,
    /// HASAC: ρ^T on the full task.
    HyperActorTask,
    /// HASAC: the task stage's actor.
    TaskActor,
}

impl EvalPolicy {
    /// Whether this is the phase's learner evaluated on the phase's own env (not a hyper-actor, not on the task).
    pub fn is_phase_learner(self) -> bool {
        matches!(self, EvalPolicy::Agent | EvalPolicy::ModuleActor | EvalPolicy::TaskActor)
    }

    pub fn name(self) -> &'static str {
        match self {
            EvalPolicy::Agent => "agent",
            EvalPolicy::ModuleActor => "module_actor",
            EvalPolicy::ModuleActorOnTask => "module_actor_on_task",
            EvalPolicy::HyperActorModule => "hyper_actor_module",
            EvalPolicy::HyperActorTask => "hyper_actor_task",
            EvalPolicy::TaskActor => "task_actor",
        }
    }
}

/// The evaluations taken at one evaluation point: (policy, result), the primary policy first.
pub type Evaluations = Vec<(EvalPolicy, EvalResult)>;
