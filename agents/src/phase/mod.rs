//! One training phase, generic over [`Env`] and [`Agent`]: env steps, gradient steps as the agent
//! schedules them, evaluation at a fixed interval, checkpoints, metrics.csv rows and progress. A run
//! (`crate::run`) is a list of phases.

mod display;
mod eval;

use std::fmt;
use std::path::PathBuf;
use std::str::FromStr;
use std::time::Instant;

use serde::{Deserialize, Deserializer, Serialize, Serializer};

use rapierworld_env::{Env, Module};

use crate::checkpoint::Header;
use crate::error::AgentError;
use crate::metrics::{MetricsLog, Row};
use crate::policy::Agent;
use crate::replay::Transition;

use display::ProgressDisplay;
pub use eval::{evaluate, EvalPolicy, EvalResult, Evaluations, EVAL_SEED};

/// A stage of a run: a module trained as its own environment, or the full task. Written
/// `module:<name>` and `task` in metrics.csv, summary.json and progress.json.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    Module(Module),
    Task,
}

impl Phase {
    pub fn of(module: Option<Module>) -> Self {
        module.map_or(Phase::Task, Phase::Module)
    }
}

impl fmt::Display for Phase {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Phase::Module(m) => write!(f, "module:{}", m.name()),
            Phase::Task => f.write_str("task"),
        }
    }
}

impl FromStr for Phase {
    type Err = AgentError;
    fn from_str(s: &str) -> Result<Self, AgentError> {
        match s.strip_prefix("module:") {
            Some(m) => Ok(Phase::Module(m.parse()?)),
            None if s == "task" => Ok(Phase::Task),
            None => Err(AgentError::Config(format!("unknown phase '{s}': expected 'task' or 'module:<module>'"))),
        }
    }
}

impl Serialize for Phase {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

impl<'de> Deserialize<'de> for Phase {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        String::deserialize(d)?.parse().map_err(serde::de::Error::custom)
    }
}

/// The schedule and bookkeeping of one training phase.
#[derive(Debug, Clone)]
pub struct PhaseConfig {
    /// Env steps of this phase (what is left of it, when it resumes from a checkpoint).
    pub steps: u64,
    /// Run step at which these steps start (HASAC: steps of the task's earlier phases); metrics.csv's x.
    pub step_offset: u64,
    pub eval_every: u64,
    pub eval_episodes: usize,
    /// Evaluate once before the first step (the jumpstart point).
    pub eval_at_start: bool,
    pub checkpoint_every: u64,
    /// Where the agent is checkpointed every `checkpoint_every` steps and at the end (None: never).
    pub checkpoint: Option<PathBuf>,
    /// The checkpoints' header; each is stamped with its step and episode count.
    pub header: Header,
    /// The agent's name in metrics.csv's `agent` column and the progress lines ("sac", "sac-elite",
    /// "hasac", "curriculum": the comparison's names, so an ablation's rows say what they came from).
    pub label: String,
    /// The task's name: metrics.csv's `task`.
    pub task: String,
    pub phase: Phase,
    /// The seed of the env's first reset.
    pub seed: u64,
    /// Episodes finished before these steps (a resumed phase); metrics.csv's `episodes` counts on.
    pub episodes_before: u64,
    pub progress: bool,
    /// Seconds already spent by the run (resume, later phases).
    pub wall_offset: f64,
}

/// What a phase measured.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct PhaseReport {
    pub phase: Phase,
    pub env_steps: u64,
    pub episodes: u64,
    pub wall_s: f64,
    /// Env steps per second over the phase (training, evaluations excluded).
    pub train_steps_per_s: f64,
    /// The evaluations of the phase's first (primary) policy.
    pub evals: Vec<(u64, EvalResult)>,
    /// Env steps taken with uniform random actions (warm-up).
    #[serde(default)]
    pub random_steps: u64,
    /// Gradient steps of the critics alone (critic warm-up).
    #[serde(default)]
    pub critic_only_updates: u64,
    /// The learner's entropy coefficient α at each evaluation point (step, α): how SAC's exploration
    /// evolved alongside its success (docs/reference/compare.md, "Budget pilot").
    #[serde(default)]
    pub ent_coef: Vec<(u64, f64)>,
}

/// Episodes whose mean return is metrics.csv's `train_return`.
const RECENT_EPISODES: usize = 10;

/// Trains `agent` on `env` for `cfg.steps` env steps. At every evaluation point `eval` evaluates
/// every policy of interest (the agent itself; for HASAC also its hyper-actors) on the envs it holds,
/// and each result becomes one metrics.csv row with its policy name.
pub fn run_phase(
    env: &mut dyn Env,
    agent: &mut dyn Agent,
    cfg: &PhaseConfig,
    log: &mut MetricsLog,
    eval: &mut dyn FnMut(&mut dyn Agent) -> Result<Evaluations, AgentError>,
) -> Result<PhaseReport, AgentError> {
    let mut book = Bookkeeping {
        cfg,
        log,
        eval,
        start: Instant::now(),
        eval_time: 0.0,
        recent: Vec::with_capacity(RECENT_EPISODES),
        episodes: cfg.episodes_before,
        evals: vec![],
        ent_coef: vec![],
    };
    let mut display = ProgressDisplay::new(cfg);
    if cfg.eval_at_start {
        book.evaluate(agent, cfg.step_offset)?;
    }
    let mut obs = env.reset(Some(cfg.seed))?;
    let mut ep_return = 0.0;
    for i in 1..=cfg.steps {
        let step = cfg.step_offset + i;
        let action = agent.explore(&obs);
        let s = env.step(&action)?;
        agent
            .observe(&Transition {
                obs: &obs,
                action: &action,
                reward: s.reward as f32,
                next_obs: &s.obs,
                terminated: s.terminated,
            })
            .map_err(|what| AgentError::NonFinite { step, what })?;
        ep_return += s.reward;
        obs = s.obs;
        if s.terminated || s.truncated {
            book.episode_ended(ep_return);
            ep_return = 0.0;
            obs = env.reset(None)?;
        }
        if i % cfg.eval_every == 0 || i == cfg.steps {
            let results = book.evaluate(agent, step)?;
            display.message(progress_message(&results, agent.ent_coef()));
        }
        if let Some(path) = &cfg.checkpoint {
            if i % cfg.checkpoint_every == 0 || i == cfg.steps {
                let mut h = cfg.header.clone();
                h.run_step = step;
                h.episodes = book.episodes;
                agent.save(path, &h)?;
            }
        }
        display.update(i);
    }
    display.finish();
    let wall_s = book.start.elapsed().as_secs_f64();
    Ok(PhaseReport {
        phase: cfg.phase,
        env_steps: cfg.steps,
        episodes: book.episodes - cfg.episodes_before,
        wall_s,
        train_steps_per_s: cfg.steps as f64 / (wall_s - book.eval_time).max(1e-9),
        evals: book.evals,
        ent_coef: book.ent_coef,
        random_steps: agent.random_steps(),
        critic_only_updates: agent.critic_only_updates(),
    })
}

/// What a phase keeps track of between its steps: the episodes, the recent returns, the evaluations
/// and the time they took.
struct Bookkeeping<'a> {
    cfg: &'a PhaseConfig,
    log: &'a mut MetricsLog,
    eval: &'a mut dyn FnMut(&mut dyn Agent) -> Result<Evaluations, AgentError>,
    start: Instant,
    /// Seconds spent evaluating (not training).
    eval_time: f64,
    /// Returns of the last [`RECENT_EPISODES`] training episodes.
    recent: Vec<f64>,
    episodes: u64,
    /// The primary policy's evaluations.
    evals: Vec<(u64, EvalResult)>,
    /// α at each evaluation point.
    ent_coef: Vec<(u64, f64)>,
}

impl Bookkeeping<'_> {
    fn episode_ended(&mut self, ep_return: f64) {
        self.episodes += 1;
        if self.recent.len() == RECENT_EPISODES {
            self.recent.remove(0);
        }
        self.recent.push(ep_return);
    }

    /// Evaluates every policy of interest at run step `step`: one metrics.csv row each; returns the results.
    fn evaluate(&mut self, agent: &mut dyn Agent, step: u64) -> Result<Evaluations, AgentError> {
        let t = Instant::now();
        let results = (self.eval)(agent)?;
        self.eval_time += t.elapsed().as_secs_f64();
        let recent = &self.recent;
        let train_return = if recent.is_empty() { f64::NAN } else { recent.iter().sum::<f64>() / recent.len() as f64 };
        let cfg = self.cfg;
        let wall_s = cfg.wall_offset + self.start.elapsed().as_secs_f64();
        for (policy, r) in &results {
            self.log.write(&Row {
                step,
                wall_s,
                episodes: self.episodes,
                train_return,
                eval_return: r.mean_return,
                eval_success_rate: r.success_rate,
                eval_first_success: r.mean_first_success.unwrap_or(f64::NAN),
                agent: cfg.label.clone(),
                task: cfg.task.clone(),
                phase: cfg.phase.to_string(),
                policy: policy.name().into(),
            })?;
        }
        let primary = results.first().ok_or_else(|| AgentError::Config("an evaluation evaluated no policy".into()))?;
        self.evals.push((step, primary.1.clone()));
        self.ent_coef.push((step, agent.ent_coef()));
        Ok(results)
    }
}

/// The progress line's message after an evaluation: the phase's own policy (the learner on the phase's env: a
/// module's actor on its module, the task stage's actor, SAC's agent) named as metrics.csv's `policy` column names
/// it, with α. The primary policy, which the curves follow, can be another (a HASAC module phase's is the
/// hyper-actor on the whole task), and a return on the task read as the module's would mislead.
fn progress_message(results: &Evaluations, ent_coef: f64) -> String {
    let own = results.iter().find(|(p, _)| p.is_phase_learner()).or(results.first());
    own.map_or_else(String::new, |(p, r)| {
        format!("{}: return {:.0} success {:.2} α {:.3}", p.name(), r.mean_return, r.success_rate, ent_coef)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn result(mean_return: f64, success_rate: f64) -> EvalResult {
        EvalResult { mean_return, success_rate, ..EvalResult::default() }
    }

    #[test]
    fn the_progress_line_shows_the_phases_own_policy_by_name() {
        // a HASAC module phase: the hyper-actor on the whole task first (the curve's policy), the module's actor after
        let module_phase =
            vec![(EvalPolicy::HyperActorModule, result(1004.0, 0.0)), (EvalPolicy::ModuleActor, result(-444.0, 0.2))];
        assert_eq!(progress_message(&module_phase, 0.1), "module_actor: return -444 success 0.20 α 0.100");
        let sac = vec![(EvalPolicy::Agent, result(12.0, 1.0))];
        assert_eq!(progress_message(&sac, 0.05), "agent: return 12 success 1.00 α 0.050");
        let task_stage = vec![(EvalPolicy::HyperActorTask, result(900.0, 0.5)), (EvalPolicy::TaskActor, result(800.0, 0.4))];
        assert!(progress_message(&task_stage, 0.1).starts_with("task_actor: return 800"));
    }
}
