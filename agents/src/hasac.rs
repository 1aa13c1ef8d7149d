//! HASAC (Hyper-Actor Soft Actor-Critic) as docs/hasac.md reads the paper (Algorithm 1), top to bottom:
//!
//! ```text
//! ρ^T ← new actor                                   Hyper-Actor-Task, kept across the task sequence
//! for task i in tasks:                              default: window-open, window-close, drawer-open, drawer-close
//!     ρ^{M_i} ← new actor                           Hyper-Actor-Module of task i, kept across its modules
//!     for module m in (reach, pull-lever):          the module environments (own start, reward, success)
//!         (φ, θ₁, θ₂) ← most related earlier module  same module of the previous task, else previous module of task i
//!         SAC on module m with elite replay; after every gradient step:
//!             ρ^{M_i} ← ρ^{M_i} − λ ∇ E_{s∈D∪D_e}[ α log ρ^{M_i}(a|s) − min_j Q_{θ_j}(s, a) ]
//!     save ρ^{M_i}                                  "the final action design for task i"
//!     φ ← ρ^{M_i}; fresh critics; SAC on the full task with elite replay; after every gradient step:
//!         ρ^T ← ρ^T − λ ∇ E[ α log ρ^T(a|s) − min_j Q^{task i}_{θ_j}(s, a) ]
//! save ρ^T                                          the multi-task policy ("Meta-Action")
//! ```
//!
//! Budget: each task gets `steps` env steps; `reach_fraction` and `pull_fraction` of them go to the
//! modules, the rest to the full task. In metrics.csv `step` counts env steps within the task (modules
//! included), so HASAC's curve for a task shares the x axis of a SAC run with the same budget.
//! Resume works at phase granularity: completed phases are reloaded, the interrupted one restarts.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use rapierworld_env::{Env, Module, Task};

use crate::agent::{ActorPolicy, Agent, Policy};
use crate::checkpoint::{self, Header, Loaded};
use crate::config::HasacConfig;
use crate::error::AgentError;
use crate::metrics::{read_rows, CurveMetrics, MetricsLog};
use crate::nets::{Actor, Critic, Dev};
use crate::replay::Replay;
use crate::sac::{HyperActor, Learner, Sac};
use crate::train::{curves, env_config, evaluate, row_eval, run_phase, write_json, EvalResult, PhaseConfig, PhaseReport, Summary, TrainSpec, EVAL_SEED};

const MODULES: [Module; 2] = [Module::Reach, Module::PullLever];

/// The phases finished so far (progress.json), for resuming.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
struct Progress {
    /// (task, phase) pairs in the order they finished; phase = "module:reach", "module:pull-lever", "task".
    done: Vec<(String, String)>,
    wall_s: f64,
    reports: Vec<PhaseReport>,
    outputs: Vec<(String, EvalResult)>,
}

impl Progress {
    fn is_done(&self, task: Task, phase: &str) -> bool {
        self.done.iter().any(|(t, p)| t == task.name() && p == phase)
    }
}

struct Ctx<'a> {
    spec: &'a TrainSpec,
    hc: &'a HasacConfig,
    dir: PathBuf,
    log: MetricsLog,
    progress: Progress,
}

impl Ctx<'_> {
    fn task_dir(&self, task: Task) -> PathBuf {
        self.dir.join(task.name())
    }

    fn replay(&self) -> Replay {
        let e = &self.hc.elite;
        Replay::with_elite(self.hc.sac.buffer_size, e.capacity, e.threshold, e.fraction)
    }

    fn header(&self, role: &str, task: Task, module: Option<Module>) -> Header {
        Header::new("hasac", role, &self.hc.sac, task.name(), module.map(Module::name), self.spec.seed)
    }

    fn phase_config(&self, task: Task, phase: &str, policy: &str, steps: u64, offset: u64, seed: u64) -> PhaseConfig {
        PhaseConfig {
            steps,
            step_offset: offset,
            eval_every: self.spec.eval_every,
            eval_episodes: self.spec.eval_episodes,
            eval_at_start: offset == 0,
            checkpoint_every: self.spec.checkpoint_every,
            checkpoint: None,
            agent: "hasac".into(),
            task: task.name().into(),
            phase: phase.into(),
            policy: policy.into(),
            seed,
            progress: self.spec.progress,
            wall_offset: self.progress.wall_s,
        }
    }

    fn finish_phase(&mut self, task: Task, phase: &str, report: PhaseReport) -> Result<(), AgentError> {
        self.progress.wall_s += report.wall_s;
        self.progress.reports.push(report);
        self.progress.done.push((task.name().into(), phase.into()));
        write_json(&self.dir.join("progress.json"), &self.progress)
    }
}

/// Trains HASAC as `spec` says (one task, or `task = "all"` for the configured sequence).
pub fn train_hasac(spec: &TrainSpec) -> Result<Summary, AgentError> {
    let mut hc = spec.hasac.clone().unwrap_or_default();
    hc.sac = spec.sac_config()?;
    if spec.task != "all" {
        hc.tasks = vec![spec.task.clone()];
    }
    if spec.module.is_some() {
        return Err(AgentError::Config("HASAC trains whole tasks through their modules: --module is for SAC".into()));
    }
    hc.validate()?;
    let tasks: Vec<Task> = hc.tasks.iter().map(|t| t.parse()).collect::<Result<_, _>>()?;
    crate::with_shape!(&hc.sac.clone(), |H, R| train_shaped::<H, R>(spec, &hc, &tasks))
}

/// Module and task step budgets of one task: (reach, pull-lever, task).
pub fn split_budget(steps: u64, hc: &HasacConfig) -> (u64, u64, u64) {
    let reach = ((steps as f64 * hc.reach_fraction).round() as u64).max(1);
    let pull = ((steps as f64 * hc.pull_fraction).round() as u64).max(1);
    (reach, pull, steps.saturating_sub(reach + pull).max(1))
}

fn train_shaped<const H: usize, const R: usize>(spec: &TrainSpec, hc: &HasacConfig, tasks: &[Task]) -> Result<Summary, AgentError> {
    let out = &spec.out;
    let dir = out.join("hasac");
    std::fs::create_dir_all(&dir).map_err(|e| AgentError::io(&dir, e))?;
    let metrics = out.join("metrics.csv");
    let (log, progress) = if spec.resume {
        let p: Progress = serde_json::from_str(
            &std::fs::read_to_string(dir.join("progress.json")).map_err(|e| AgentError::io(dir.join("progress.json"), e))?,
        )
        .map_err(|e| AgentError::checkpoint(dir.join("progress.json"), e.to_string()))?;
        let rows = read_rows(&metrics)?;
        let mut log = MetricsLog::create(&metrics)?;
        for r in rows.iter().filter(|r| p.done.iter().any(|(t, ph)| *t == r.task && *ph == r.phase)) {
            log.write(r)?;
        }
        (log, p)
    } else {
        (MetricsLog::create(&metrics)?, Progress::default())
    };
    write_json(&out.join("config.json"), &serde_json::json!({ "spec": spec, "hasac": hc }))?;
    let mut cx = Ctx { spec, hc, dir, log, progress };
    let lr = hc.sac.learning_rate;
    let seed = spec.seed;
    let dev = Dev::seed_from_u64(seed ^ 0x4A5A_C000);
    let mut hyper_task = HyperActor::<H, R>::new(&dev, lr);
    // the last trained (actor, critics) of each module kind, from earlier tasks
    let mut last_of_module: [Option<(Actor<H, R>, [Critic<H, R>; 2])>; 2] = [None, None];
    let (reach_steps, pull_steps, task_steps) = split_budget(spec.steps, hc);

    for (ti, &task) in tasks.iter().enumerate() {
        let tdir = cx.task_dir(task);
        std::fs::create_dir_all(&tdir).map_err(|e| AgentError::io(&tdir, e))?;
        let mut eval_env = env_config(task, None).build()?;
        let mut hyper_module = HyperActor::<H, R>::new(&dev, lr);
        let mut prev_in_task: Option<(Actor<H, R>, [Critic<H, R>; 2])> = None;
        let mut offset = 0u64;

        // ---- modules ----
        for (mi, (module, steps)) in MODULES.into_iter().zip([reach_steps, pull_steps]).enumerate() {
            let phase = format!("module:{}", module.name());
            let agent_path = tdir.join(format!("{}.safetensors", module.name()));
            let hyper_path = tdir.join(format!("hyper_actor_module.after-{}.safetensors", module.name()));
            let phase_seed = seed.wrapping_add(1000 * ti as u64 + 10 * mi as u64);
            let mut agent = if cx.progress.is_done(task, &phase) {
                // resume: reload what this phase produced
                let mut a = Sac::<H, R>::new(hc.sac.clone(), Replay::plain(1), phase_seed);
                checkpoint::load_sac_into(&Loaded::read(&agent_path)?, &mut a)?;
                let mut h = Actor::<H, R>::new(&dev);
                checkpoint::load_actor_into(&hyper_path, &mut h)?;
                hyper_module = HyperActor::from_actor(h, lr);
                a
            } else {
                let init = last_of_module[mi].clone().or_else(|| prev_in_task.clone());
                let learner = match init {
                    Some((actor, critics)) => Learner::from_parts(phase_seed, hc.sac.clone(), actor, critics),
                    None => Learner::new(hc.sac.clone(), phase_seed),
                };
                let mut a = Sac::with_learner(learner, cx.replay(), phase_seed);
                a.hyper = Some(hyper_module);
                let mut env = env_config(task, Some(module)).build()?;
                let pc = cx.phase_config(task, &phase, "hyper_actor_module", steps, offset, phase_seed);
                let n = spec.eval_episodes;
                let mut eval = |a: &mut dyn Agent, e: &mut dyn Env| match a.hyper_policy() {
                    Some(h) => evaluate(e, h, n, EVAL_SEED),
                    None => Err(AgentError::Config("the module agent lost its hyper-actor".into())),
                };
                let header = cx.header("module_agent", task, Some(module));
                let report = run_phase(&mut env, &mut eval_env, &mut a, &pc, &mut cx.log, &header, 0, &mut eval)?;
                hyper_module = a.hyper.take().expect("hyper-actor attached");
                let mut h = header.clone();
                h.run_step = offset + steps;
                checkpoint::save_sac(&a, &agent_path, &h)?;
                checkpoint::save_actor(&hyper_module.actor, &hyper_path, &cx.header("hyper_actor_module", task, None))?;
                cx.finish_phase(task, &phase, report)?;
                a
            };
            let params = (agent.learner.actor.clone(), agent.learner.critics.clone());
            last_of_module[mi] = Some(params.clone());
            prev_in_task = Some(params);
            agent.replay = Replay::plain(1); // free the module's buffers now
            offset += steps;
        }
        let hm_path = tdir.join("hyper_actor_module.safetensors");
        checkpoint::save_actor(&hyper_module.actor, &hm_path, &cx.header("hyper_actor_module", task, None))?;

        // ---- the full task, actor initialised from ρ^{M_i} ----
        let phase = "task".to_string();
        let task_path = tdir.join("task_agent.safetensors");
        let hyper_task_path = cx.dir.join("hyper_actor_task.safetensors");
        if cx.progress.is_done(task, &phase) {
            let mut h = Actor::<H, R>::new(&dev);
            checkpoint::load_actor_into(&hyper_task_path.with_extension(format!("after-{}.safetensors", task.name())), &mut h)?;
            hyper_task = HyperActor::from_actor(h, lr);
        } else {
            let phase_seed = seed.wrapping_add(1000 * ti as u64 + 500);
            let learner = Learner::from_parts(
                phase_seed,
                hc.sac.clone(),
                hyper_module.actor.clone(),
                [Critic::new(&Dev::seed_from_u64(phase_seed ^ 1)), Critic::new(&Dev::seed_from_u64(phase_seed ^ 2))],
            );
            let mut a = Sac::with_learner(learner, cx.replay(), phase_seed);
            a.hyper = Some(hyper_task);
            let mut env = env_config(task, None).build()?;
            let pc = cx.phase_config(task, &phase, "task_actor", task_steps, offset, phase_seed);
            let n = spec.eval_episodes;
            let mut eval = |a: &mut dyn Agent, e: &mut dyn Env| evaluate(e, a, n, EVAL_SEED);
            let header = cx.header("task_agent", task, None);
            let report = run_phase(&mut env, &mut eval_env, &mut a, &pc, &mut cx.log, &header, 0, &mut eval)?;
            hyper_task = a.hyper.take().expect("hyper-actor attached");
            let mut h = header.clone();
            h.run_step = offset + task_steps;
            checkpoint::save_sac(&a, &task_path, &h)?;
            checkpoint::save_actor(&a.learner.actor, &tdir.join("task_actor.safetensors"), &cx.header("task_actor", task, None))?;
            checkpoint::save_actor(
                &hyper_task.actor,
                &hyper_task_path.with_extension(format!("after-{}.safetensors", task.name())),
                &cx.header("hyper_actor_task", task, None),
            )?;
            // evaluations of this task's outputs
            let mut pm = ActorPolicy::new(hyper_module.actor.clone(), seed);
            let rm = evaluate(&mut eval_env, &mut pm, n, EVAL_SEED)?;
            cx.progress.outputs.push((format!("hyper_actor_module:{}", task.name()), rm));
            let mut pt = ActorPolicy::new(a.learner.actor.clone(), seed);
            let rt = evaluate(&mut eval_env, &mut pt, n, EVAL_SEED)?;
            cx.progress.outputs.push((format!("task_actor:{}", task.name()), rt));
            cx.finish_phase(task, &phase, report)?;
        }
    }

    // ---- the multi-task policy ρ^T ----
    let hyper_task_path = cx.dir.join("hyper_actor_task.safetensors");
    checkpoint::save_actor(&hyper_task.actor, &hyper_task_path, &cx.header("hyper_actor_task", *tasks.last().expect("tasks"), None))?;
    let mut outputs = cx.progress.outputs.clone();
    let mut pt = ActorPolicy::new(hyper_task.actor.clone(), seed);
    for &task in tasks {
        let mut env = env_config(task, None).build()?;
        outputs.push((format!("hyper_actor_task:{}", task.name()), evaluate(&mut env, &mut pt, spec.eval_episodes, EVAL_SEED)?));
    }
    write_json(&out.join("evaluations.json"), &outputs)?;

    // ---- summary: curves of the last task of the sequence (the one HASAC is judged on) ----
    let rows = read_rows(&metrics)?;
    let last = tasks.last().expect("tasks").name();
    let evals: Vec<(u64, EvalResult)> = rows.iter().filter(|r| r.task == last).map(row_eval).collect();
    let (succ, ret) = curves(&evals);
    let reports = cx.progress.reports.clone();
    let env_steps = spec.steps * tasks.len() as u64;
    let train_s: f64 = reports.iter().map(|r| r.env_steps as f64 / r.train_steps_per_s.max(1e-9)).sum();
    let summary = Summary {
        agent: "hasac".into(),
        task: if tasks.len() == 1 { last.into() } else { "all".into() },
        module: None,
        seed,
        env_steps,
        wall_s: cx.progress.wall_s,
        train_steps_per_s: env_steps as f64 / train_s.max(1e-9),
        success: CurveMetrics::of(&succ, spec.success_threshold, None),
        eval_return: CurveMetrics::of(&ret, f64::INFINITY, None),
        final_eval: outputs
            .iter()
            .find(|(k, _)| *k == format!("task_actor:{last}"))
            .map(|o| o.1.clone())
            .unwrap_or_default(),
        phases: reports,
        outputs,
        config: serde_json::to_value(hc).map_err(|e| AgentError::Config(e.to_string()))?,
        version: env!("CARGO_PKG_VERSION").into(),
    };
    write_json(&out.join("summary.json"), &summary)?;
    Ok(summary)
}

/// Whether `path` holds a finished HASAC run (summary.json present).
pub fn is_complete(path: &Path) -> bool {
    path.join("summary.json").exists()
}

/// Evaluates a saved policy checkpoint (any role) on a task.
pub fn evaluate_checkpoint(path: &Path, task: Task, module: Option<Module>, episodes: usize, seed: u64) -> Result<EvalResult, AgentError> {
    let (mut p, _) = checkpoint::load_policy(path, seed)?;
    let mut env = env_config(task, module).build()?;
    evaluate(&mut env, p.as_mut() as &mut dyn Policy, episodes, EVAL_SEED)
}
