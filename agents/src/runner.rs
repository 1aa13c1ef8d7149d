//! The bottom of the training stack: one training phase generic over [`Env`] and [`Agent`] (env
//! steps, gradient steps as the agent schedules them, periodic evaluation, checkpoints, metrics.csv
//! rows, progress), evaluation, and the small helpers every run shares. SAC's run (`sac::run`) and
//! HASAC's curriculum (`hasac`) are built on it.

use std::fmt;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::str::FromStr;
use std::time::Instant;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use rapierworld_env::{Env, EnvConfig, Module, Task};

use crate::checkpoint::Header;
use crate::config::Algorithm;
use crate::error::AgentError;
use crate::metrics::{MetricsLog, Point, Row};
use crate::policy::{Agent, Policy};
use crate::replay::Transition;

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

/// The schedule and bookkeeping of one training phase.
#[derive(Debug, Clone)]
pub struct PhaseConfig {
    /// Env steps of this phase.
    pub steps: u64,
    /// Run step at which this phase starts (HASAC: steps of earlier phases); `metrics.csv`'s x.
    pub step_offset: u64,
    pub eval_every: u64,
    pub eval_episodes: usize,
    /// Evaluate once before the first step (the jumpstart point).
    pub eval_at_start: bool,
    pub checkpoint_every: u64,
    pub checkpoint: Option<PathBuf>,
    pub agent: Algorithm,
    pub task: Task,
    pub phase: Phase,
    pub seed: u64,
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

/// Seconds between progress lines when stderr is not a terminal (a log file, a pipe, CI).
const PROGRESS_LINE_S: f64 = 10.0;

/// A phase's progress on stderr: a bar on a terminal, else a line every [`PROGRESS_LINE_S`] seconds
/// (and one at the end), with rate and ETA either way. Silent unless `cfg.progress`.
enum Progress {
    Bar(ProgressBar),
    Lines { prefix: String, steps: u64, start: Instant, last: Instant, message: String },
    Off,
}

impl Progress {
    fn new(cfg: &PhaseConfig) -> Self {
        let prefix = format!("{} {} {}", cfg.agent, cfg.task.name(), cfg.phase);
        if !cfg.progress {
            return Progress::Off;
        }
        if !std::io::stderr().is_terminal() {
            let now = Instant::now();
            return Progress::Lines { prefix, steps: cfg.steps, start: now, last: now, message: String::new() };
        }
        let pb = ProgressBar::with_draw_target(Some(cfg.steps), ProgressDrawTarget::stderr_with_hz(4));
        pb.set_style(
            ProgressStyle::with_template(
                "{prefix:>22} [{bar:30}] {human_pos}/{human_len} steps {per_sec:>12} ETA {eta:>4} {msg}",
            )
            .expect("static template")
            .progress_chars("=> "),
        );
        pb.set_prefix(prefix);
        Progress::Bar(pb)
    }

    fn message(&mut self, m: String) {
        match self {
            Progress::Bar(pb) => pb.set_message(m),
            Progress::Lines { message, .. } => *message = m,
            Progress::Off => {}
        }
    }

    /// `done` of the phase's steps are done.
    fn update(&mut self, done: u64) {
        match self {
            Progress::Bar(pb) => pb.set_position(done),
            Progress::Lines { prefix, steps, start, last, message } => {
                if last.elapsed().as_secs_f64() >= PROGRESS_LINE_S || done == *steps {
                    *last = Instant::now();
                    let t = start.elapsed().as_secs_f64().max(1e-9);
                    let rate = done as f64 / t;
                    let eta = (*steps - done) as f64 / rate.max(1e-9);
                    eprintln!("{prefix}: {done}/{steps} steps, {rate:.0} steps/s, ETA {eta:.0} s {message}");
                }
            }
            Progress::Off => {}
        }
    }

    fn finish(self) {
        if let Progress::Bar(pb) = self {
            pb.finish_and_clear();
        }
    }
}

/// Trains `agent` on `env` for `cfg.steps` env steps. At every evaluation point `eval` evaluates
/// every policy of interest (the agent itself; for HASAC also its hyper-actors) on the envs it holds,
/// and each result becomes one metrics.csv row with its policy name.
pub fn run_phase(
    env: &mut dyn Env,
    agent: &mut dyn Agent,
    cfg: &PhaseConfig,
    log: &mut MetricsLog,
    header: &Header,
    episodes_before: u64,
    eval: &mut dyn FnMut(&mut dyn Agent) -> Result<Evaluations, AgentError>,
) -> Result<PhaseReport, AgentError> {
    let start = Instant::now();
    let mut eval_time = 0.0;
    let mut report = PhaseReport {
        phase: cfg.phase,
        env_steps: 0,
        episodes: 0,
        wall_s: 0.0,
        train_steps_per_s: 0.0,
        evals: vec![],
        random_steps: 0,
        critic_only_updates: 0,
    };
    let mut recent: Vec<f64> = Vec::with_capacity(10);
    let mut episodes = episodes_before;
    let mut progress = Progress::new(cfg);

    let mut do_eval =
        |agent: &mut dyn Agent, step: u64, episodes: u64, recent: &[f64], report: &mut PhaseReport, eval_time: &mut f64| {
            let t = Instant::now();
            let results = eval(agent)?;
            *eval_time += t.elapsed().as_secs_f64();
            let train_return = if recent.is_empty() { f64::NAN } else { recent.iter().sum::<f64>() / recent.len() as f64 };
            let wall_s = cfg.wall_offset + start.elapsed().as_secs_f64();
            for (policy, r) in &results {
                log.write(&Row {
                    step,
                    wall_s,
                    episodes,
                    train_return,
                    eval_return: r.mean_return,
                    eval_success_rate: r.success_rate,
                    eval_first_success: r.mean_first_success.unwrap_or(f64::NAN),
                    agent: cfg.agent.name().into(),
                    task: cfg.task.name().into(),
                    phase: cfg.phase.to_string(),
                    policy: policy.name().into(),
                })?;
            }
            let primary =
                results.into_iter().next().ok_or_else(|| AgentError::Config("an evaluation evaluated no policy".into()))?;
            report.evals.push((step, primary.1));
            Ok::<(), AgentError>(())
        };

    if cfg.eval_at_start {
        do_eval(agent, cfg.step_offset, episodes, &recent, &mut report, &mut eval_time)?;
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
            episodes += 1;
            if recent.len() == 10 {
                recent.remove(0);
            }
            recent.push(ep_return);
            ep_return = 0.0;
            obs = env.reset(None)?;
        }
        if i % cfg.eval_every == 0 || i == cfg.steps {
            do_eval(agent, step, episodes, &recent, &mut report, &mut eval_time)?;
            let last = &report.evals.last().expect("just pushed").1;
            progress.message(format!(
                "return {:.0} success {:.2} α {:.3}",
                last.mean_return,
                last.success_rate,
                agent.ent_coef()
            ));
        }
        if let Some(path) = &cfg.checkpoint {
            if i % cfg.checkpoint_every == 0 || i == cfg.steps {
                let mut h = header.clone();
                h.run_step = step;
                h.episodes = episodes;
                agent.save(path, &h)?;
            }
        }
        progress.update(i);
    }
    progress.finish();
    report.random_steps = agent.random_steps();
    report.critic_only_updates = agent.critic_only_updates();
    report.env_steps = cfg.steps;
    report.episodes = episodes - episodes_before;
    report.wall_s = start.elapsed().as_secs_f64();
    let train_s = (report.wall_s - eval_time).max(1e-9);
    report.train_steps_per_s = cfg.steps as f64 / train_s;
    Ok(report)
}

pub fn write_json<T: Serialize>(path: &Path, v: &T) -> Result<(), AgentError> {
    let s = serde_json::to_string_pretty(v).map_err(|e| AgentError::Config(e.to_string()))?;
    let tmp = path.with_extension("json.tmp");
    std::fs::write(&tmp, s).and_then(|_| std::fs::rename(&tmp, path)).map_err(|e| AgentError::io(path, e))
}

/// The evaluation recorded in a metrics.csv row (per-episode lists are not in the CSV).
pub fn row_eval(r: &Row) -> (u64, EvalResult) {
    (
        r.step,
        EvalResult {
            episodes: 0,
            mean_return: r.eval_return,
            success_rate: r.eval_success_rate,
            mean_first_success: r.eval_first_success.is_finite().then_some(r.eval_first_success),
            ..Default::default()
        },
    )
}

/// Curves of a run's evaluations: (success points, return points).
pub fn curves(evals: &[(u64, EvalResult)]) -> (Vec<Point>, Vec<Point>) {
    (evals.iter().map(|(s, r)| (*s, r.success_rate)).collect(), evals.iter().map(|(s, r)| (*s, r.mean_return)).collect())
}

pub fn env_config(task: Task, module: Option<Module>) -> EnvConfig {
    EnvConfig::for_task(task).module(module)
}

/// Runs `f` on a thread of rayon's global pool (the caller waits), or in place if already on one.
pub fn on_pool<T: Send>(f: impl FnOnce() -> T + Send) -> T {
    if rayon::current_thread_index().is_some() {
        f()
    } else {
        let mut out = None;
        rayon::scope(|_| out = Some(f()));
        out.expect("the scope ran its closure")
    }
}
