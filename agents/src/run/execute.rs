//! Executes a [`RunPlan`]: its phases in order, each on the phase loop (`crate::phase`), with resume,
//! the files each phase saves, the outputs it evaluates, progress.json, evaluations.json and
//! summary.json.
//!
//! Resume is generic. A run of several phases records each finished phase in progress.json: on
//! resume, finished phases are skipped (their learners and hyper-actors reloaded from their files
//! where a later phase needs them) and the first unfinished one starts again. A phase with a
//! checkpoint (SAC's one phase) resumes from it, mid-phase.

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

use rapierworld_env::{Env, Module};

use super::envs::Purpose;
use super::files;
use super::plan::{ActorFrom, EvalEnv, FinalEval, HyperId, LearnerFrom, PhasePlan, RunPlan, Save, Subject};
use super::seeds::Seeds;
use crate::checkpoint::{Header, Loaded};
use crate::config::{SacConfig, TransferConfig};
use crate::error::AgentError;
use crate::metrics::{read_rows, CurveMetrics, MetricsLog, Point, Row, SuccessMetrics};
use crate::nn::Adam;
use crate::phase::{evaluate, run_phase, EvalResult, Evaluations, Phase, PhaseConfig, PhaseReport, EVAL_SEED};
use crate::policy::{ActorPolicy, Agent};
use crate::replay::Replay;
use crate::sac::{load_hyper_into, load_sac_into, save_actor, save_hyper, save_sac, HyperActor, Learner, Sac};
use crate::spec::{Summary, TrainSpec};

/// The finished phases of a run (progress.json).
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
struct PhasesDone {
    /// (task, phase) pairs in the order they finished.
    done: Vec<(String, Phase)>,
    /// Seconds the finished phases took.
    wall_s: f64,
    reports: Vec<PhaseReport>,
    /// The outputs evaluated so far (name, result).
    outputs: Vec<(String, EvalResult)>,
}

impl PhasesDone {
    fn has(&self, task: &str, phase: &str) -> bool {
        self.done.iter().any(|(t, p)| t == task && p.to_string() == phase)
    }

    fn is_done(&self, p: &PhasePlan) -> bool {
        self.done.iter().any(|(t, ph)| *t == p.task && *ph == p.phase)
    }
}

/// What the phases of a run hand on: the learner each phase ended with (kept while a later phase
/// transfers from it) and the hyper-actors.
struct Handover {
    learners: Vec<Option<Learner>>,
    hypers: BTreeMap<HyperId, HyperActor>,
    /// The last phase that transfers from each phase's learner.
    last_use: Vec<Option<usize>>,
}

impl Handover {
    fn new(plan: &RunPlan) -> Self {
        let mut last_use = vec![None; plan.phases.len()];
        for (j, p) in plan.phases.iter().enumerate() {
            if let LearnerFrom::Transfer { from, .. } = p.learner {
                last_use[from] = Some(j);
            }
        }
        let (dims, arch, lr, prec) = (plan.dims, &plan.sac.net_arch, plan.sac.learning_rate, plan.sac.precision);
        let hyper = |seed| HyperActor::new(dims, arch, lr, seed).with_precision(prec);
        let hypers = plan.hypers.iter().map(|&(id, seed)| (id, hyper(seed))).collect();
        Self { learners: vec![None; plan.phases.len()], hypers, last_use }
    }

    fn hyper(&self, id: HyperId) -> Result<&HyperActor, AgentError> {
        self.hypers.get(&id).ok_or_else(|| missing_hyper(id))
    }

    /// The learner phase `p` starts with.
    fn learner_for(&self, plan: &RunPlan, p: &PhasePlan) -> Result<Learner, AgentError> {
        let LearnerFrom::Transfer { from, actor, keep_critics } = p.learner else {
            return Ok(Learner::new(plan.sac.clone(), plan.dims, p.seed));
        };
        let src = self.learners[from].as_ref().ok_or_else(|| {
            AgentError::Config(format!("phase {} {} transfers from a phase whose learner is gone", p.task, p.phase))
        })?;
        let (weights, adam) = match actor {
            ActorFrom::Source => (src.actor.clone(), &src.actor_adam),
            ActorFrom::Hyper(id) => {
                let h = self.hyper(id)?;
                (h.actor.clone(), &h.adam)
            }
        };
        Ok(transferred_learner(&plan.sac, &plan.transfer, p.seed, weights, adam, src, keep_critics))
    }

    /// A finished phase `i` of a resumed run: its learner (where a later phase transfers from it)
    /// and its hyper-actor reloaded from the files it saved.
    fn restore(&mut self, plan: &RunPlan, i: usize) -> Result<(), AgentError> {
        let p = &plan.phases[i];
        if self.last_use[i].is_some() {
            let path = p
                .agent_file()
                .ok_or_else(|| AgentError::Config(format!("phase {} {} saves no agent to transfer from", p.task, p.phase)))?;
            let mut a = Sac::new(plan.sac.clone(), plan.dims, Replay::plain(1, plan.dims), p.seed);
            load_sac_into(&Loaded::read(path)?, &mut a)?;
            self.learners[i] = Some(a.learner);
        }
        if let (Some(id), Some(path)) = (p.hyper, p.hyper_file()) {
            let h = self.hypers.get_mut(&id).ok_or_else(|| missing_hyper(id))?;
            load_hyper_into(path, h)?;
        }
        Ok(())
    }

    /// After phase `i`: its learner is kept while a later phase needs it; learners no later phase
    /// needs are dropped.
    fn keep(&mut self, i: usize, learner: Learner) {
        self.learners[i] = Some(learner);
        for (j, slot) in self.learners.iter_mut().enumerate() {
            if self.last_use[j].is_none_or(|k| k <= i) {
                *slot = None;
            }
        }
    }
}

fn missing_hyper(id: HyperId) -> AgentError {
    AgentError::Config(format!("the run plan uses hyper-actor {id:?}, which the run does not have"))
}

/// The learner of a phase that starts from transferred weights (docs/design/hasac.md, "Transfer at phase
/// boundaries"): `actor` with `actor_adam` (its optimiser state, where it has one), the critics of
/// `source` if `keep_critics` else fresh ones, and what `t` says to carry from `source`.
pub(crate) fn transferred_learner(
    cfg: &SacConfig,
    t: &TransferConfig,
    seed: u64,
    actor: Vec<f32>,
    actor_adam: &Adam,
    source: &Learner,
    keep_critics: bool,
) -> Learner {
    let critics = if keep_critics { source.critics.clone() } else { Learner::fresh_critics(cfg, source.dims, seed) };
    let mut l = Learner::from_parts(seed, cfg.clone(), source.dims, actor, critics);
    if t.carry_entropy {
        l.log_alpha = source.log_alpha;
        l.alpha_opt = source.alpha_opt;
    }
    if t.carry_optimiser {
        l.actor_adam = actor_adam.clone();
        if keep_critics {
            l.critic_adams = source.critic_adams.clone();
        }
    }
    if !keep_critics {
        l.critic_warmup_left = t.critic_warmup_steps;
    }
    l
}

/// A checkpoint the first unfinished phase resumes from.
struct MidPhase {
    index: usize,
    ck: Loaded,
}

/// Runs `plan` with `spec`'s schedule (evaluation, checkpoints, progress, resume) into `spec.out`.
pub fn execute(plan: &RunPlan, spec: &TrainSpec) -> Result<Summary, AgentError> {
    let out = &spec.out;
    let metrics = out.join(files::METRICS);
    let mut done = match (&plan.progress_file, spec.resume) {
        (Some(path), true) => read_progress(path)?,
        _ => PhasesDone::default(),
    };
    let open = plan.phases.iter().position(|p| !done.is_done(p));
    let mut mid = match open {
        Some(i) if spec.resume => mid_phase(plan, i)?,
        _ => None,
    };
    let (mut log, mut wall) = if spec.resume {
        let rows = read_rows(&metrics)?;
        let kept: Vec<Row> = rows
            .into_iter()
            .filter(|r| {
                done.has(&r.task, &r.phase)
                    || mid.as_ref().is_some_and(|m| {
                        let p = &plan.phases[m.index];
                        r.task == p.task && r.phase == p.phase.to_string() && r.step <= m.ck.header.run_step
                    })
            })
            .collect();
        let mut log = MetricsLog::create(&metrics)?;
        for r in &kept {
            log.write(r)?;
        }
        let wall = match &mid {
            Some(_) => kept.last().map_or(0.0, |r| r.wall_s),
            None => done.wall_s,
        };
        (log, wall)
    } else {
        (MetricsLog::create(&metrics)?, 0.0)
    };
    let mut config = serde_json::Map::new();
    config.insert("spec".into(), serde_json::to_value(spec).map_err(|e| AgentError::Config(e.to_string()))?);
    config.insert(plan.config_key.into(), plan.config.clone());
    write_json(&out.join(files::CONFIG), &serde_json::Value::Object(config))?;

    let mut handover = Handover::new(plan);
    for (i, p) in plan.phases.iter().enumerate() {
        if done.is_done(p) {
            handover.restore(plan, i)?;
            continue;
        }
        let resumed = mid.take_if(|m| m.index == i).map(|m| m.ck);
        let Trained { learner, report, outputs } = train_phase(plan, spec, p, &mut handover, &mut log, wall, resumed)?;
        handover.keep(i, learner);
        wall += report.wall_s;
        done.wall_s = wall;
        done.reports.push(report);
        done.outputs.extend(outputs);
        done.done.push((p.task.clone(), p.phase));
        if let Some(path) = &plan.progress_file {
            write_json(path, &done)?;
        }
    }

    let mut outputs = done.outputs.clone();
    let end = plan.phases.last().map_or(0, PhasePlan::end);
    for f in &plan.finals {
        let h = handover.hyper(f.id)?;
        let header = Header::new(plan.agent, f.role, &plan.sac, plan.dims, &f.task, None, spec.seed)
            .on_fingers(plan.fingers)
            .at(end, 0, h.updates);
        save_actor(&h.actor, &f.path, &header)?;
        let mut policy = ActorPolicy::new(plan.dims, &plan.sac.net_arch, h.actor.clone(), Seeds::of(spec.seed).output_policy());
        for task in &f.on {
            let mut env = plan.envs.build(task, None, Purpose::Evaluate, plan.dims)?;
            let r = evaluate(env.as_mut(), &mut policy, spec.eval_episodes, EVAL_SEED)?;
            outputs.push((format!("{}:{}", f.role.name(), task), r));
        }
    }
    if plan.phases.iter().any(|p| !p.outputs.is_empty()) || !plan.finals.is_empty() {
        write_json(&out.join(files::EVALUATIONS), &outputs)?;
    }
    let summary = summarize(plan, spec, &read_rows(&metrics)?, wall, done.reports, outputs)?;
    write_json(&out.join(files::SUMMARY), &summary)?;
    Ok(summary)
}

/// The checkpoint phase `i` resumes from, if it has one: checked against the plan. A run without a
/// progress file (one phase) must have it.
fn mid_phase(plan: &RunPlan, i: usize) -> Result<Option<MidPhase>, AgentError> {
    let p = &plan.phases[i];
    let Some(path) = &p.checkpoint else { return Ok(None) };
    if plan.progress_file.is_some() && !path.exists() {
        return Ok(None);
    }
    let ck = Loaded::read(path)?;
    let h = &ck.header;
    let module = p.module().map(Module::name);
    if h.algorithm != plan.agent || h.task != p.task || h.module.as_deref() != module {
        return Err(AgentError::checkpoint(
            path,
            format!(
                "was written by a {} run on {}; this run is {} on {} (resume the same task and module, or start \
                 afresh with --overwrite)",
                h.algorithm,
                on_what(&h.task, h.module.as_deref()),
                plan.agent,
                on_what(&p.task, module)
            ),
        ));
    }
    if h.finger_model()? != plan.fingers {
        return Err(AgentError::checkpoint(
            path,
            format!(
                "was trained with {} fingers; this run has {} fingers (resume with the same fingers, or start afresh \
                 with --overwrite)",
                h.finger_model()?.name(),
                plan.fingers.name()
            ),
        ));
    }
    if module.is_some() && h.module_version()? != plan.module_version {
        return Err(AgentError::checkpoint(
            path,
            format!(
                "was trained on module version {}; this run has module version {} (resume on the same \
                 module version, or start afresh with --overwrite)",
                h.module_version()?.name(),
                plan.module_version.name()
            ),
        ));
    }
    if h.dims != plan.dims {
        return Err(AgentError::checkpoint(path, format!("holds networks for {:?}; this run's env has {:?}", h.dims, plan.dims)));
    }
    if h.config != plan.sac {
        return Err(AgentError::checkpoint(
            path,
            format!(
                "was trained with another SAC config: {} (resume with the same preset and options, or start afresh \
                 with --overwrite)",
                config_differences(&h.config, &plan.sac).join("; ")
            ),
        ));
    }
    if h.run_step > p.end() {
        return Err(AgentError::Config(format!("the checkpoint is at step {}, past this run's {} steps", h.run_step, p.end())));
    }
    // at the phase's end: the run was stopped after its last checkpoint, before its final files; it is finished
    // from the checkpoint without training
    Ok(Some(MidPhase { index: i, ck }))
}

/// The fields in which two SAC configs differ, each as "field: checkpoint's value, this run's value".
fn config_differences(checkpoint: &SacConfig, run: &SacConfig) -> Vec<String> {
    let (a, b) = (serde_json::to_value(checkpoint), serde_json::to_value(run));
    let (Ok(serde_json::Value::Object(a)), Ok(serde_json::Value::Object(b))) = (a, b) else {
        return vec!["(the configs could not be compared field by field)".into()];
    };
    let mut keys: Vec<&String> = a.keys().chain(b.keys()).collect();
    keys.sort();
    keys.dedup();
    let show = |v: Option<&serde_json::Value>| v.map_or("none".to_string(), |v| v.to_string());
    keys.into_iter()
        .filter(|k| a.get(*k) != b.get(*k))
        .map(|k| format!("{k} {} in the checkpoint, {} in this run", show(a.get(k)), show(b.get(k))))
        .collect()
}

/// "drawer-open" or "drawer-open, module reach": what a run trains, in an error message.
fn on_what(task: &str, module: Option<&str>) -> String {
    match module {
        Some(m) => format!("{task}, module {m}"),
        None => task.to_string(),
    }
}

/// What a trained phase hands back.
struct Trained {
    /// The learner it ended with.
    learner: Learner,
    report: PhaseReport,
    /// Its outputs' evaluations (name, result).
    outputs: Vec<(String, EvalResult)>,
}

/// Trains one phase (from its start, or from `resumed`), saves its files and evaluates its outputs.
fn train_phase(
    plan: &RunPlan,
    spec: &TrainSpec,
    p: &PhasePlan,
    handover: &mut Handover,
    log: &mut MetricsLog,
    wall_offset: f64,
    resumed: Option<Loaded>,
) -> Result<Trained, AgentError> {
    let dims = plan.dims;
    let replay = match &plan.elite {
        Some(e) => Replay::with_elite(dims, plan.sac.buffer_size, e.capacity, e.threshold, e.fraction),
        None => Replay::plain(plan.sac.buffer_size, dims),
    };
    let mut agent = Sac::with_learner(handover.learner_for(plan, p)?, replay, p.seed);
    agent.random_warmup = p.learner == LearnerFrom::Fresh || !plan.transfer.skip_random_warmup;
    let header = Header {
        action_bounds: plan.envs.action_bounds(),
        ..Header::new(plan.agent, p.role, &plan.sac, dims, &p.task, p.module().map(Module::name), spec.seed)
            .on_fingers(plan.fingers)
            .on_module_version(plan.module_version)
    };
    let (start, episodes_before) = match &resumed {
        Some(ck) => {
            load_sac_into(ck, &mut agent)?;
            (ck.header.run_step, ck.header.episodes)
        }
        None => (p.step_offset, 0),
    };
    if let Some(id) = p.hyper {
        agent.hyper = Some(handover.hypers.remove(&id).ok_or_else(|| missing_hyper(id))?);
    }
    let cfg = PhaseConfig {
        steps: p.end() - start,
        step_offset: start,
        eval_every: spec.eval_every,
        eval_episodes: spec.eval_episodes,
        eval_at_start: start == p.step_offset,
        checkpoint_every: spec.checkpoint_every,
        checkpoint: p.checkpoint.clone(),
        header: header.clone(),
        label: plan.label.clone(),
        task: p.task.clone(),
        phase: p.phase,
        seed: Seeds::resumed_reset(p.seed, start - p.step_offset),
        episodes_before,
        progress: spec.progress,
        wall_offset,
    };
    let (envs, module) = (&plan.envs, p.module());
    let mut env = envs.build(&p.task, module, Purpose::Train, dims)?;
    // the envs the evaluations run on: the phase's own, and the full task's where an evaluation or output needs it
    let mut phase_env = envs.build(&p.task, module, Purpose::Evaluate, dims)?;
    let needs_task = !p.outputs.is_empty() || p.evals.iter().any(|e| e.on == EvalEnv::Task);
    let mut task_env = if needs_task { Some(envs.build(&p.task, None, Purpose::Evaluate, dims)?) } else { None };
    let n = spec.eval_episodes;
    let report = {
        let hypers = &mut handover.hypers;
        let (phase_env, task_env) = (phase_env.as_mut(), &mut task_env);
        let mut eval = |a: &mut dyn Agent| -> Result<Evaluations, AgentError> {
            let mut results = Vec::with_capacity(p.evals.len());
            for e in &p.evals {
                let env: &mut dyn Env = match e.on {
                    EvalEnv::Phase => &mut *phase_env,
                    EvalEnv::Task => task_env.as_deref_mut().expect("built where an evaluation needs it"),
                };
                let r = match e.of {
                    Subject::Learner => evaluate(env, a, n, EVAL_SEED)?,
                    Subject::Hyper(id) if Some(id) == p.hyper => {
                        evaluate(env, a.hyper_policy().ok_or_else(|| missing_hyper(id))?, n, EVAL_SEED)?
                    }
                    Subject::Hyper(id) => evaluate(env, hypers.get_mut(&id).ok_or_else(|| missing_hyper(id))?, n, EVAL_SEED)?,
                };
                results.push((e.policy, r));
            }
            Ok(results)
        };
        if cfg.steps == 0 {
            finished_report(p, &read_rows(&spec.out.join(files::METRICS))?)
        } else {
            run_phase(env.as_mut(), &mut agent, &cfg, log, &mut eval)?
        }
    };
    if let Some(id) = p.hyper {
        handover.hypers.insert(id, agent.hyper.take().ok_or_else(|| missing_hyper(id))?);
    }

    let end = p.end();
    for s in &p.saves {
        let (path, role) = match s {
            Save::Agent(path) => (path, p.role),
            Save::Actor { role, path } | Save::Hyper { role, path, .. } => (path, *role),
        };
        if let Some(dir) = path.parent() {
            std::fs::create_dir_all(dir).map_err(|e| AgentError::io(dir, e))?;
        }
        match s {
            Save::Agent(_) => save_sac(&agent, path, &header.clone().at(end, 0, 0))?,
            Save::Actor { .. } => {
                let h = Header { role, ..header.clone() }.at(end, agent.num_timesteps, agent.learner.updates);
                save_actor(&agent.learner.actor, path, &h)?;
            }
            Save::Hyper { id, actor_only, .. } => {
                let hyper = handover.hyper(*id)?;
                let h = Header::new(plan.agent, role, &plan.sac, dims, &p.task, None, spec.seed).on_fingers(plan.fingers);
                if *actor_only {
                    save_actor(&hyper.actor, path, &h.at(end, 0, hyper.updates))?;
                } else {
                    save_hyper(hyper, path, &h.at(end, 0, 0))?;
                }
            }
        }
    }
    let mut outputs = vec![];
    for o in &p.outputs {
        let actor = match o.of {
            Subject::Learner => agent.learner.actor.clone(),
            Subject::Hyper(id) => handover.hyper(id)?.actor.clone(),
        };
        let mut policy = ActorPolicy::new(dims, &plan.sac.net_arch, actor, Seeds::of(spec.seed).output_policy());
        let env = task_env.as_deref_mut().expect("built where the phase has outputs");
        outputs.push((o.name.clone(), evaluate(env, &mut policy, n, EVAL_SEED)?));
    }
    Ok(Trained { learner: agent.learner, report, outputs })
}

/// The report of a phase whose training was already done (resumed from its final checkpoint): its
/// primary policy's evaluations as metrics.csv holds them (without per-episode lists), no steps
/// trained now, no training rate to give (NaN, null in summary.json).
fn finished_report(p: &PhasePlan, rows: &[Row]) -> PhaseReport {
    let primary = p.evals.first().map(|e| e.policy.name());
    let evals = rows
        .iter()
        .filter(|r| r.task == p.task && r.phase == p.phase.to_string() && Some(r.policy.as_str()) == primary)
        .map(|r| {
            let first = r.eval_first_success.is_finite().then_some(r.eval_first_success);
            let e = EvalResult {
                mean_return: r.eval_return,
                success_rate: r.eval_success_rate,
                mean_first_success: first,
                ..EvalResult::default()
            };
            (r.step, e)
        })
        .collect();
    PhaseReport {
        phase: p.phase,
        env_steps: 0,
        episodes: 0,
        wall_s: 0.0,
        train_steps_per_s: f64::NAN,
        evals,
        random_steps: 0,
        critic_only_updates: 0,
        ent_coef: vec![],
    }
}

/// summary.json: the run's curve (the curve policy's evaluations on the last phase's task), the
/// final evaluation, every phase's report and every output.
fn summarize(
    plan: &RunPlan,
    spec: &TrainSpec,
    rows: &[Row],
    wall_s: f64,
    reports: Vec<PhaseReport>,
    outputs: Vec<(String, EvalResult)>,
) -> Result<Summary, AgentError> {
    let last = plan.phases.last().ok_or_else(|| AgentError::Config("a run needs at least one phase".into()))?;
    let on_curve =
        |r: &Row| plan.phases.iter().any(|p| p.task == r.task && p.phase.to_string() == r.phase && p.curve.name() == r.policy);
    let curve: Vec<&Row> = rows.iter().filter(|r| r.task == last.task && on_curve(r)).collect();
    let success: Vec<Point> = curve.iter().map(|r| (r.step, r.eval_success_rate)).collect();
    let returns: Vec<Point> = curve.iter().map(|r| (r.step, r.eval_return)).collect();
    let final_eval = match &plan.final_eval {
        FinalEval::LastEvaluation => reports.last().and_then(|r| r.evals.last()).map(|e| e.1.clone()),
        FinalEval::Output(name) => outputs.iter().find(|(k, _)| k == name).map(|o| o.1.clone()),
    };
    let steps: u64 = reports.iter().map(|r| r.env_steps).sum();
    let train_s: f64 = reports.iter().map(|r| r.env_steps as f64 / r.train_steps_per_s.max(1e-9)).sum();
    Ok(Summary {
        agent: plan.agent,
        task: plan.task.clone(),
        module: plan.module.clone(),
        seed: spec.seed,
        env_steps: plan.env_steps(),
        wall_s,
        // NaN (null) when this invocation trained nothing: a run finished from its final checkpoint
        train_steps_per_s: if steps > 0 { steps as f64 / train_s.max(1e-9) } else { f64::NAN },
        success: SuccessMetrics::of(&success, spec.success_threshold),
        eval_return: CurveMetrics::of(&returns),
        final_eval: final_eval.unwrap_or_default(),
        phases: reports,
        outputs,
        config: plan.config.clone(),
        version: env!("CARGO_PKG_VERSION").into(),
    })
}

fn read_progress(path: &Path) -> Result<PhasesDone, AgentError> {
    let text = std::fs::read_to_string(path).map_err(|e| AgentError::io(path, e))?;
    serde_json::from_str(&text).map_err(|e| AgentError::checkpoint(path, e.to_string()))
}

/// Writes `v` as pretty JSON, atomically (a temporary file renamed into place).
fn write_json<T: Serialize>(path: &Path, v: &T) -> Result<(), AgentError> {
    let s = serde_json::to_string_pretty(v).map_err(|e| AgentError::Config(e.to_string()))?;
    let tmp = path.with_extension("json.tmp");
    std::fs::write(&tmp, s).and_then(|_| std::fs::rename(&tmp, path)).map_err(|e| AgentError::io(path, e))
}
