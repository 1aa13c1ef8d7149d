//! The training loop (generic over [`Env`] and [`Agent`]), evaluation, and the SAC run: warm-up with
//! random actions, gradient steps as configured, periodic evaluation, checkpoints, metrics.csv and
//! summary.json.

use std::path::{Path, PathBuf};
use std::time::Instant;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde::{Deserialize, Serialize};

use rapierworld_env::{Env, EnvConfig, Module, Task};

use crate::agent::{Agent, Policy};
use crate::checkpoint::{self, Header, Loaded};
use crate::config::{EliteConfig, SacConfig};
use crate::error::AgentError;
use crate::metrics::{CurveMetrics, MetricsLog, Point, Row};
use crate::replay::{Replay, Transition};
use crate::sac::Sac;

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
    pub agent: String,
    pub task: String,
    pub phase: String,
    pub seed: u64,
    pub progress: bool,
    /// Seconds already spent by the run (resume, later phases).
    pub wall_offset: f64,
}

/// What a phase measured.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct PhaseReport {
    pub phase: String,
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

/// The evaluations taken at one evaluation point: (policy name, result), the primary policy first.
pub type Evaluations = Vec<(String, EvalResult)>;

fn progress_bar(cfg: &PhaseConfig) -> ProgressBar {
    let pb = ProgressBar::with_draw_target(
        Some(cfg.steps),
        if cfg.progress { ProgressDrawTarget::stderr_with_hz(4) } else { ProgressDrawTarget::hidden() },
    );
    pb.set_style(
        ProgressStyle::with_template(
            "{prefix:>22} [{bar:30}] {human_pos}/{human_len} steps {per_sec:>12} ETA {eta:>4} {msg}",
        )
        .expect("static template")
        .progress_chars("=> "),
    );
    pb.set_prefix(format!("{} {} {}", cfg.agent, cfg.task, cfg.phase));
    pb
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
    let mut report = PhaseReport { phase: cfg.phase.clone(), ..Default::default() };
    let mut recent: Vec<f64> = Vec::with_capacity(10);
    let mut episodes = episodes_before;
    let pb = progress_bar(cfg);

    let mut do_eval = |agent: &mut dyn Agent, step: u64, episodes: u64, recent: &[f64], report: &mut PhaseReport, eval_time: &mut f64| {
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
                agent: cfg.agent.clone(),
                task: cfg.task.clone(),
                phase: cfg.phase.clone(),
                policy: policy.clone(),
            })?;
        }
        let primary = results.into_iter().next().ok_or_else(|| AgentError::Config("an evaluation evaluated no policy".into()))?;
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
            .observe(&Transition { obs: &obs, action: &action, reward: s.reward as f32, next_obs: &s.obs, terminated: s.terminated })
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
            pb.set_message(format!(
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
        pb.inc(1);
    }
    pb.finish_and_clear();
    report.random_steps = agent.random_steps();
    report.critic_only_updates = agent.critic_only_updates();
    report.env_steps = cfg.steps;
    report.episodes = episodes - episodes_before;
    report.wall_s = start.elapsed().as_secs_f64();
    let train_s = (report.wall_s - eval_time).max(1e-9);
    report.train_steps_per_s = cfg.steps as f64 / train_s;
    Ok(report)
}

/// What `train` is asked to do.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TrainSpec {
    /// "sac" or "hasac".
    pub agent: String,
    /// A task name, or for HASAC "all" (its task sequence).
    pub task: String,
    pub module: Option<String>,
    /// Env-step budget (HASAC: per task, modules included).
    pub steps: u64,
    pub seed: u64,
    pub out: PathBuf,
    pub preset: Option<String>,
    pub eval_every: u64,
    pub eval_episodes: usize,
    pub checkpoint_every: u64,
    pub resume: bool,
    pub progress: bool,
    /// Overrides of the SAC config (e.g. smaller networks for tests).
    pub sac: Option<SacConfig>,
    /// HASAC's curriculum overrides.
    pub hasac: Option<crate::config::HasacConfig>,
    /// SAC only: replay with HASAC's elite buffer D_e (the "SAC + elite replay" ablation).
    #[serde(default)]
    pub elite: Option<EliteConfig>,
    /// Success rate at which `time_to_threshold` is measured.
    pub success_threshold: f64,
}

impl TrainSpec {
    pub fn new(agent: &str, task: &str, steps: u64, seed: u64, out: impl Into<PathBuf>) -> Self {
        Self {
            agent: agent.into(),
            task: task.into(),
            module: None,
            steps,
            seed,
            out: out.into(),
            preset: None,
            eval_every: 5000,
            eval_episodes: 10,
            checkpoint_every: 10_000,
            resume: false,
            progress: false,
            sac: None,
            hasac: None,
            elite: None,
            success_threshold: 0.9,
        }
    }

    pub fn sac_config(&self) -> Result<SacConfig, AgentError> {
        let cfg = match (&self.sac, &self.preset) {
            (Some(c), _) => c.clone(),
            (None, Some(p)) => SacConfig::preset(p)?,
            (None, None) => SacConfig::default(),
        };
        cfg.validate()?;
        Ok(cfg)
    }

    pub fn validate(&self) -> Result<(), AgentError> {
        if self.steps == 0 || self.eval_every == 0 || self.eval_episodes == 0 || self.checkpoint_every == 0 {
            return Err(AgentError::Config("steps, eval_every, eval_episodes and checkpoint_every must be positive".into()));
        }
        if !matches!(self.agent.as_str(), "sac" | "hasac") {
            return Err(AgentError::Config(format!("unknown agent '{}': expected 'sac' or 'hasac'", self.agent)));
        }
        Ok(())
    }
}

/// Result of a whole run, written to summary.json.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Summary {
    pub agent: String,
    pub task: String,
    pub module: Option<String>,
    pub seed: u64,
    pub env_steps: u64,
    pub wall_s: f64,
    pub train_steps_per_s: f64,
    pub success: CurveMetrics,
    pub eval_return: CurveMetrics,
    pub final_eval: EvalResult,
    pub phases: Vec<PhaseReport>,
    /// HASAC: evaluations of every output policy (name → result).
    pub outputs: Vec<(String, EvalResult)>,
    pub config: serde_json::Value,
    pub version: String,
}

pub(crate) fn write_json<T: Serialize>(path: &Path, v: &T) -> Result<(), AgentError> {
    let s = serde_json::to_string_pretty(v).map_err(|e| AgentError::Config(e.to_string()))?;
    let tmp = path.with_extension("json.tmp");
    std::fs::write(&tmp, s).and_then(|_| std::fs::rename(&tmp, path)).map_err(|e| AgentError::io(path, e))
}

/// The evaluation recorded in a metrics.csv row (per-episode lists are not in the CSV).
pub(crate) fn row_eval(r: &Row) -> (u64, EvalResult) {
    (r.step, EvalResult {
        episodes: 0,
        mean_return: r.eval_return,
        success_rate: r.eval_success_rate,
        mean_first_success: r.eval_first_success.is_finite().then_some(r.eval_first_success),
        ..Default::default()
    })
}

/// Curves of a run's evaluations: (success points, return points).
pub(crate) fn curves(evals: &[(u64, EvalResult)]) -> (Vec<Point>, Vec<Point>) {
    (
        evals.iter().map(|(s, r)| (*s, r.success_rate)).collect(),
        evals.iter().map(|(s, r)| (*s, r.mean_return)).collect(),
    )
}

pub(crate) fn env_config(task: Task, module: Option<Module>) -> EnvConfig {
    EnvConfig::for_task(task).module(module)
}

/// Trains an agent as `spec` says and writes `metrics.csv`, `summary.json`, `config.json` and the
/// checkpoints into `spec.out`. Returns the summary.
pub fn train(spec: &TrainSpec) -> Result<Summary, AgentError> {
    spec.validate()?;
    std::fs::create_dir_all(&spec.out).map_err(|e| AgentError::io(&spec.out, e))?;
    // The run executes on a thread of rayon's pool, so the learner's two-thread splits are local
    // joins: called from outside the pool, every join would go through rayon's global injector
    // queue, which allocates a block every 63 jobs and wakes a sleeping worker each time.
    on_pool(|| match spec.agent.as_str() {
        "sac" => train_sac(spec),
        _ => crate::hasac::train_hasac(spec),
    })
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

fn train_sac(spec: &TrainSpec) -> Result<Summary, AgentError> {
    let cfg = spec.sac_config()?;
    if spec.task == "all" {
        return Err(AgentError::Config("SAC trains one task: pass a task name, not 'all'".into()));
    }
    let task: Task = spec.task.parse()?;
    let module = spec.module.as_deref().map(str::parse::<Module>).transpose()?;
    crate::with_shape!(&cfg, |H, R| train_sac_shaped::<H, R>(spec, cfg.clone(), task, module))
}

fn train_sac_shaped<const H: usize, const R: usize>(
    spec: &TrainSpec,
    cfg: SacConfig,
    task: Task,
    module: Option<Module>,
) -> Result<Summary, AgentError> {
    let out = &spec.out;
    let ck_path = out.join("checkpoint.safetensors");
    let env_cfg = env_config(task, module);
    let mut env = env_cfg.clone().build()?;
    let mut eval_env = env_cfg.build()?;
    let replay = match &spec.elite {
        Some(e) => Replay::with_elite(cfg.buffer_size, e.capacity, e.threshold, e.fraction),
        None => Replay::plain(cfg.buffer_size),
    };
    let mut agent = Sac::<H, R>::new(cfg.clone(), replay, spec.seed);
    let header = Header::new("sac", "agent", &cfg, task.name(), module.map(Module::name), spec.seed);

    let (mut log, start_step, episodes, wall_offset, mut evals) = if spec.resume {
        let ck = Loaded::read(&ck_path)?;
        if ck.header.algorithm != "sac" || ck.header.task != task.name() || ck.header.module.as_deref() != module.map(Module::name) {
            return Err(AgentError::checkpoint(&ck_path, format!(
                "was written by a {} run on {} {:?}; this run is sac on {} {:?}",
                ck.header.algorithm, ck.header.task, ck.header.module, task.name(), module.map(Module::name)
            )));
        }
        if ck.header.config != cfg {
            return Err(AgentError::checkpoint(&ck_path, "its config differs from this run's (same preset and options needed to resume)"));
        }
        checkpoint::load_sac_into(&ck, &mut agent)?;
        let (log, rows) = MetricsLog::resume(&out.join("metrics.csv"), ck.header.run_step)?;
        let wall = rows.last().map_or(0.0, |r| r.wall_s);
        let evals: Vec<(u64, EvalResult)> = rows.iter().map(row_eval).collect();
        (log, ck.header.run_step, ck.header.episodes, wall, evals)
    } else {
        (MetricsLog::create(&out.join("metrics.csv"))?, 0, 0, 0.0, vec![])
    };
    if start_step >= spec.steps {
        return Err(AgentError::Config(format!("the checkpoint is at step {start_step}, nothing left of {} steps", spec.steps)));
    }
    write_json(&out.join("config.json"), &serde_json::json!({ "spec": spec, "sac": cfg }))?;

    let phase = PhaseConfig {
        steps: spec.steps - start_step,
        step_offset: start_step,
        eval_every: spec.eval_every,
        eval_episodes: spec.eval_episodes,
        eval_at_start: start_step == 0,
        checkpoint_every: spec.checkpoint_every,
        checkpoint: Some(ck_path),
        agent: "sac".into(),
        task: task.name().into(),
        phase: module.map_or("task".into(), |m| format!("module:{}", m.name())),
        seed: spec.seed.wrapping_add(start_step),
        progress: spec.progress,
        wall_offset,
    };
    let n_eval = spec.eval_episodes;
    let mut eval = |a: &mut dyn Agent| Ok(vec![("agent".to_string(), evaluate(&mut eval_env, a, n_eval, EVAL_SEED)?)]);
    let report = run_phase(&mut env, &mut agent, &phase, &mut log, &header, episodes, &mut eval)?;
    checkpoint::save_actor(&agent.learner.actor, &out.join("policy.safetensors"), &{
        let mut h = header.clone();
        h.run_step = spec.steps;
        h.num_timesteps = agent.num_timesteps;
        h.updates = agent.learner.updates;
        h
    })?;
    evals.extend(report.evals.iter().cloned());
    let (succ, ret) = curves(&evals);
    let summary = Summary {
        agent: "sac".into(),
        task: task.name().into(),
        module: module.map(|m| m.name().into()),
        seed: spec.seed,
        env_steps: spec.steps,
        wall_s: wall_offset + report.wall_s,
        train_steps_per_s: report.train_steps_per_s,
        success: CurveMetrics::of(&succ, spec.success_threshold, None),
        eval_return: CurveMetrics::of(&ret, f64::INFINITY, None),
        final_eval: report.evals.last().map(|e| e.1.clone()).unwrap_or_default(),
        phases: vec![report],
        outputs: vec![],
        config: serde_json::to_value(&cfg).map_err(|e| AgentError::Config(e.to_string()))?,
        version: env!("CARGO_PKG_VERSION").into(),
    };
    write_json(&out.join("summary.json"), &summary)?;
    Ok(summary)
}
