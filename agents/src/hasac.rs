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
//! modules, the rest to the full task (each a multiple of `eval_every`). In metrics.csv `step` counts
//! env steps within the task (modules included), so HASAC's curve for a task shares the x axis of a
//! SAC run with the same budget.
//!
//! At a phase boundary the new learner keeps what `HasacConfig::transfer` says (no random warm-up,
//! α and Adam state carried, an optional critic warm-up: `transferred_learner`). Every phase is
//! evaluated at its start and every `eval_every` steps, every policy that exists at that point
//! (module actor on its module env and on the task, ρ^{M_i}, ρ^T, task actor; [`curve_policy`] says
//! which one is the curve). `hyper_actors = false` is the curriculum ablation (no ρ^{M_i}, ρ^T).
//! Resume works at phase granularity: completed phases are reloaded, the interrupted one restarts.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use rapierworld_env::{Module, Task};

use crate::checkpoint::{Header, Loaded, Role};
use crate::config::{Algorithm, HasacConfig};
use crate::error::AgentError;
use crate::metrics::{read_rows, CurveMetrics, MetricsLog};
use crate::nn::Adam;
use crate::policy::{load_policy, ActorPolicy, Agent, Policy};
use crate::replay::Replay;
use crate::runner::{
    curves, env_config, evaluate, row_eval, run_phase, write_json, EvalPolicy, EvalResult, Phase, PhaseConfig, PhaseReport,
    EVAL_SEED,
};
use crate::sac::{load_hyper_into, load_sac_into, save_actor, save_hyper, save_sac, HyperActor, Learner, Sac};
use crate::spec::{Summary, TrainSpec};

const MODULES: [Module; 2] = [Module::Reach, Module::PullLever];

/// The phases finished so far (progress.json), for resuming.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
struct Progress {
    /// (task, phase) pairs in the order they finished.
    done: Vec<(String, Phase)>,
    wall_s: f64,
    reports: Vec<PhaseReport>,
    outputs: Vec<(String, EvalResult)>,
}

impl Progress {
    fn is_done(&self, task: Task, phase: Phase) -> bool {
        self.done.iter().any(|(t, p)| t == task.name() && *p == phase)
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

    fn header(&self, role: Role, task: Task, module: Option<Module>) -> Header {
        Header::new(Algorithm::Hasac, role, &self.hc.sac, task.name(), module.map(Module::name), self.spec.seed)
    }

    /// Every phase evaluates at its start too: the jumpstart of what it was handed.
    fn phase_config(&self, task: Task, phase: Phase, steps: u64, offset: u64, seed: u64) -> PhaseConfig {
        PhaseConfig {
            steps,
            step_offset: offset,
            eval_every: self.spec.eval_every,
            eval_episodes: self.spec.eval_episodes,
            eval_at_start: true,
            checkpoint_every: self.spec.checkpoint_every,
            checkpoint: None,
            agent: Algorithm::Hasac,
            task,
            phase,
            seed,
            progress: self.spec.progress,
            wall_offset: self.progress.wall_s,
        }
    }

    fn finish_phase(&mut self, task: Task, phase: Phase, report: PhaseReport) -> Result<(), AgentError> {
        self.progress.wall_s += report.wall_s;
        self.progress.reports.push(report);
        self.progress.done.push((task.name().into(), phase));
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
    if spec.elite.is_some() {
        return Err(AgentError::Config("HASAC's elite buffer is set in its HASAC config (elite), not in the spec".into()));
    }
    hc.validate()?;
    let (reach, pull, _) = split_budget(spec.steps, &hc);
    let e = spec.eval_every;
    if !on_eval_grid(spec.steps, e, &hc) {
        let show = |b: Option<u64>| b.map_or("none".to_string(), |b| b.to_string());
        let g = gcd(gcd(spec.steps, reach), pull);
        return Err(AgentError::Config(format!(
            "HASAC's budgets must be multiples of eval_every = {e} so that every run evaluates on one grid: \
             {} steps per task split into reach {reach} and pull-lever {pull} (fractions {} and {}). Nearest valid \
             --steps with --eval-every {e}: {} below, {} above; or keep --steps {} with --eval-every {g} \
             (Python: eval_every={g}), the largest that divides {}, {reach} and {pull}",
            spec.steps,
            hc.reach_fraction,
            hc.pull_fraction,
            show(nearest_valid_budget(spec.steps, e, &hc, false)),
            show(nearest_valid_budget(spec.steps, e, &hc, true)),
            spec.steps,
            spec.steps,
        )));
    }
    let tasks: Vec<Task> = hc.tasks.iter().map(|t| t.parse()).collect::<Result<_, _>>()?;
    train_sequence(spec, &hc, &tasks)
}

/// Whether a per-task budget of `steps` puts the task and both module stages on the evaluation grid.
fn on_eval_grid(steps: u64, eval_every: u64, hc: &HasacConfig) -> bool {
    let (reach, pull, _) = split_budget(steps, hc);
    steps.is_multiple_of(eval_every) && reach.is_multiple_of(eval_every) && pull.is_multiple_of(eval_every)
}

/// The nearest per-task budget on the evaluation grid below (or above) `steps`, searched over the
/// multiples of `eval_every` within a factor of 100 of it.
fn nearest_valid_budget(steps: u64, eval_every: u64, hc: &HasacConfig, above: bool) -> Option<u64> {
    let k = steps / eval_every;
    let valid = |m: u64| Some(m * eval_every).filter(|&b| b != steps && on_eval_grid(b, eval_every, hc));
    if above {
        (k + 1..=(k + 1) * 100).find_map(valid)
    } else {
        (1..=k).rev().find_map(valid)
    }
}

fn gcd(a: u64, b: u64) -> u64 {
    if b == 0 {
        a
    } else {
        gcd(b, a % b)
    }
}

/// Module and task step budgets of one task: (reach, pull-lever, task).
pub fn split_budget(steps: u64, hc: &HasacConfig) -> (u64, u64, u64) {
    let reach = ((steps as f64 * hc.reach_fraction).round() as u64).max(1);
    let pull = ((steps as f64 * hc.pull_fraction).round() as u64).max(1);
    (reach, pull, steps.saturating_sub(reach + pull).max(1))
}

/// The policy whose evaluations are "HASAC's curve" in a phase (docs/compare.md): ρ^{M_i} on the
/// full task in the module stages (without hyper-actors: the module's actor on the full task), the
/// task actor in the task stage.
pub fn curve_policy(phase: Phase, hyper_actors: bool) -> EvalPolicy {
    match (phase, hyper_actors) {
        (Phase::Task, _) => EvalPolicy::TaskActor,
        (_, true) => EvalPolicy::HyperActorModule,
        (_, false) => EvalPolicy::ModuleActorOnTask,
    }
}

/// The learner of a phase that starts from transferred weights (docs/hasac.md, "Transfer at phase
/// boundaries"): `actor` with `actor_adam` (its optimiser state, where it has one), the critics of
/// `source` if `keep_critics` else fresh ones, and what `hc.transfer` says to carry from `source`.
fn transferred_learner(
    hc: &HasacConfig,
    seed: u64,
    actor: Vec<f32>,
    actor_adam: &Adam,
    source: &Learner,
    keep_critics: bool,
) -> Learner {
    let t = &hc.transfer;
    let critics = if keep_critics { source.critics.clone() } else { Learner::fresh_critics(&hc.sac, seed) };
    let mut l = Learner::from_parts(seed, hc.sac.clone(), actor, critics);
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

/// The name of one of HASAC's output policies on a task in evaluations.json (e.g. `task_actor:drawer-open`).
fn output_key(role: Role, task: Task) -> String {
    format!("{}:{}", role.name(), task.name())
}

fn train_sequence(spec: &TrainSpec, hc: &HasacConfig, tasks: &[Task]) -> Result<Summary, AgentError> {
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
        for r in rows.iter().filter(|r| p.done.iter().any(|(t, ph)| *t == r.task && ph.to_string() == r.phase)) {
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
    let n = spec.eval_episodes;
    let arch = &hc.sac.net_arch;
    // ρ^T; every hyper-actor has its own weights and noise stream, seeded from the run's seed
    let mut hyper_task = hc.hyper_actors.then(|| HyperActor::new(arch, lr, seed ^ 0x5EED_7A5C));
    // the last trained learner of each module kind, from earlier tasks
    let mut last_of_module: [Option<Learner>; 2] = [None, None];
    let (reach_steps, pull_steps, task_steps) = split_budget(spec.steps, hc);

    for (ti, &task) in tasks.iter().enumerate() {
        let tdir = cx.task_dir(task);
        std::fs::create_dir_all(&tdir).map_err(|e| AgentError::io(&tdir, e))?;
        let mut eval_env = env_config(task, None).build()?;
        let mut hyper_module = hc.hyper_actors.then(|| HyperActor::new(arch, lr, seed.wrapping_add(ti as u64) ^ 0x5EED_3000));
        let mut prev_in_task: Option<Learner> = None;
        let mut offset = 0u64;

        // ---- modules ----
        for (mi, (module, steps)) in MODULES.into_iter().zip([reach_steps, pull_steps]).enumerate() {
            let phase = Phase::Module(module);
            let agent_path = tdir.join(format!("{}.safetensors", module.name()));
            let hyper_path = tdir.join(format!("hyper_actor_module.after-{}.safetensors", module.name()));
            let phase_seed = seed.wrapping_add(1000 * ti as u64 + 10 * mi as u64);
            let learner = if cx.progress.is_done(task, phase) {
                // resume: reload what this phase produced
                let mut a = Sac::new(hc.sac.clone(), Replay::plain(1), phase_seed);
                load_sac_into(&Loaded::read(&agent_path)?, &mut a)?;
                if let Some(hm) = hyper_module.as_mut() {
                    load_hyper_into(&hyper_path, hm)?;
                }
                a.learner
            } else {
                let source = last_of_module[mi].as_ref().or(prev_in_task.as_ref());
                let learner = match source {
                    Some(src) => transferred_learner(hc, phase_seed, src.actor.clone(), &src.actor_adam, src, true),
                    None => Learner::new(hc.sac.clone(), phase_seed),
                };
                let mut a = Sac::with_learner(learner, cx.replay(), phase_seed);
                a.random_warmup = !(source.is_some() && hc.transfer.skip_random_warmup);
                a.hyper = hyper_module.take();
                let mut env = env_config(task, Some(module)).build()?;
                let mut module_eval_env = env_config(task, Some(module)).build()?;
                let pc = cx.phase_config(task, phase, steps, offset, phase_seed);
                let ht = &mut hyper_task;
                let mut eval = |a: &mut dyn Agent| {
                    let mut out = vec![];
                    if let Some(h) = a.hyper_policy() {
                        out.push((EvalPolicy::HyperActorModule, evaluate(&mut eval_env, h, n, EVAL_SEED)?));
                    }
                    out.push((EvalPolicy::ModuleActorOnTask, evaluate(&mut eval_env, a, n, EVAL_SEED)?));
                    out.push((EvalPolicy::ModuleActor, evaluate(&mut module_eval_env, a, n, EVAL_SEED)?));
                    if let Some(h) = ht.as_mut() {
                        out.push((EvalPolicy::HyperActorTask, evaluate(&mut eval_env, h, n, EVAL_SEED)?));
                    }
                    Ok(out)
                };
                let header = cx.header(Role::ModuleAgent, task, Some(module));
                let report = run_phase(&mut env, &mut a, &pc, &mut cx.log, &header, 0, &mut eval)?;
                hyper_module = a.hyper.take();
                let mut h = header.clone();
                h.run_step = offset + steps;
                save_sac(&a, &agent_path, &h)?;
                if let Some(hm) = &hyper_module {
                    save_hyper(hm, &hyper_path, &cx.header(Role::HyperActorModule, task, None).at(offset + steps, 0, 0))?;
                }
                cx.finish_phase(task, phase, report)?;
                a.learner
            };
            last_of_module[mi] = Some(learner.clone());
            prev_in_task = Some(learner);
            offset += steps;
        }
        if let Some(hm) = &hyper_module {
            let hm_path = tdir.join("hyper_actor_module.safetensors");
            save_actor(&hm.actor, &hm_path, &cx.header(Role::HyperActorModule, task, None).at(offset, 0, hm.updates))?;
        }

        // ---- the full task: actor from ρ^{M_i} (without hyper-actors: the last module's actor), fresh critics ----
        let phase = Phase::Task;
        let task_path = tdir.join("task_agent.safetensors");
        let hyper_task_path = cx.dir.join("hyper_actor_task.safetensors");
        let after_path = hyper_task_path.with_extension(format!("after-{}.safetensors", task.name()));
        if cx.progress.is_done(task, phase) {
            if let Some(ht) = hyper_task.as_mut() {
                load_hyper_into(&after_path, ht)?;
            }
        } else {
            let phase_seed = seed.wrapping_add(1000 * ti as u64 + 500);
            let last_module = prev_in_task.as_ref().expect("the module phases ran");
            let (actor, adam) = match &hyper_module {
                Some(hm) => (hm.actor.clone(), &hm.adam),
                None => (last_module.actor.clone(), &last_module.actor_adam),
            };
            let learner = transferred_learner(hc, phase_seed, actor, adam, last_module, false);
            let mut a = Sac::with_learner(learner, cx.replay(), phase_seed);
            a.random_warmup = !hc.transfer.skip_random_warmup;
            a.hyper = hyper_task.take();
            let mut env = env_config(task, None).build()?;
            let pc = cx.phase_config(task, phase, task_steps, offset, phase_seed);
            let hm = &mut hyper_module;
            let mut eval = |a: &mut dyn Agent| {
                let mut out = vec![(EvalPolicy::TaskActor, evaluate(&mut eval_env, a, n, EVAL_SEED)?)];
                if let Some(h) = a.hyper_policy() {
                    out.push((EvalPolicy::HyperActorTask, evaluate(&mut eval_env, h, n, EVAL_SEED)?));
                }
                if let Some(h) = hm.as_mut() {
                    out.push((EvalPolicy::HyperActorModule, evaluate(&mut eval_env, h, n, EVAL_SEED)?));
                }
                Ok(out)
            };
            let header = cx.header(Role::TaskAgent, task, None);
            let report = run_phase(&mut env, &mut a, &pc, &mut cx.log, &header, 0, &mut eval)?;
            hyper_task = a.hyper.take();
            let mut h = header.clone();
            h.run_step = offset + task_steps;
            save_sac(&a, &task_path, &h)?;
            let stamp = (offset + task_steps, a.num_timesteps, a.learner.updates);
            let actor_header = cx.header(Role::TaskActor, task, None).at(stamp.0, stamp.1, stamp.2);
            save_actor(&a.learner.actor, &tdir.join("task_actor.safetensors"), &actor_header)?;
            if let Some(ht) = &hyper_task {
                save_hyper(ht, &after_path, &cx.header(Role::HyperActorTask, task, None).at(offset + task_steps, 0, 0))?;
            }
            // evaluations of this task's outputs
            if let Some(hm) = &hyper_module {
                let mut pm = ActorPolicy::new(arch, hm.actor.clone(), seed);
                let rm = evaluate(&mut eval_env, &mut pm, n, EVAL_SEED)?;
                cx.progress.outputs.push((output_key(Role::HyperActorModule, task), rm));
            }
            let mut pt = ActorPolicy::new(arch, a.learner.actor.clone(), seed);
            let rt = evaluate(&mut eval_env, &mut pt, n, EVAL_SEED)?;
            cx.progress.outputs.push((output_key(Role::TaskActor, task), rt));
            cx.finish_phase(task, phase, report)?;
        }
    }

    // ---- the multi-task policy ρ^T, evaluated on every task of the sequence ----
    let mut outputs = cx.progress.outputs.clone();
    if let Some(ht) = &hyper_task {
        let hyper_task_path = cx.dir.join("hyper_actor_task.safetensors");
        let header = cx.header(Role::HyperActorTask, *tasks.last().expect("tasks"), None).at(spec.steps, 0, ht.updates);
        save_actor(&ht.actor, &hyper_task_path, &header)?;
        let mut pt = ActorPolicy::new(arch, ht.actor.clone(), seed);
        for &task in tasks {
            let mut env = env_config(task, None).build()?;
            outputs.push((output_key(Role::HyperActorTask, task), evaluate(&mut env, &mut pt, n, EVAL_SEED)?));
        }
    }
    write_json(&out.join("evaluations.json"), &outputs)?;

    // ---- summary: HASAC's curve (docs/compare.md) on the last task of the sequence ----
    let rows = read_rows(&metrics)?;
    let last = tasks.last().expect("tasks").name();
    let evals: Vec<(u64, EvalResult)> = rows
        .iter()
        .filter(|r| r.task == last && r.phase.parse().is_ok_and(|ph| r.policy == curve_policy(ph, hc.hyper_actors).name()))
        .map(row_eval)
        .collect();
    let (succ, ret) = curves(&evals);
    let reports = cx.progress.reports.clone();
    let env_steps = spec.steps * tasks.len() as u64;
    let train_s: f64 = reports.iter().map(|r| r.env_steps as f64 / r.train_steps_per_s.max(1e-9)).sum();
    let summary = Summary {
        agent: Algorithm::Hasac,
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
            .find(|(k, _)| *k == output_key(Role::TaskActor, *tasks.last().expect("tasks")))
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

/// Evaluates a saved policy checkpoint (any role) on a task.
pub fn evaluate_checkpoint(
    path: &Path,
    task: Task,
    module: Option<Module>,
    episodes: usize,
    seed: u64,
) -> Result<EvalResult, AgentError> {
    let (mut p, _) = load_policy(path, seed)?;
    let mut env = env_config(task, module).build()?;
    evaluate(&mut env, p.as_mut() as &mut dyn Policy, episodes, EVAL_SEED)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::{SacConfig, TransferConfig};

    fn hc(transfer: TransferConfig) -> HasacConfig {
        HasacConfig { sac: SacConfig { net_arch: vec![64, 64], ..SacConfig::default() }, transfer, ..HasacConfig::default() }
    }

    /// A source learner whose α and optimiser states differ from a fresh learner's.
    fn trained_source(cfg: &SacConfig) -> Learner {
        let mut src = Learner::new(cfg.clone(), 5);
        src.log_alpha = -2.5;
        src.alpha_opt.t = 7;
        src.alpha_opt.m = 0.3;
        src.actor_adam.t = 11;
        src.actor_adam.m.iter_mut().for_each(|m| *m = 0.01);
        src.critic_adams[1].t = 13;
        src
    }

    #[test]
    fn each_transfer_option_carries_what_it_says() {
        let all =
            hc(TransferConfig { skip_random_warmup: true, carry_entropy: true, carry_optimiser: true, critic_warmup_steps: 40 });
        let src = trained_source(&all.sac);
        // between modules: actor and critics transferred, with their optimiser states and α
        let l = transferred_learner(&all, 1, src.actor.clone(), &src.actor_adam, &src, true);
        assert_eq!((l.log_alpha, l.alpha_opt), (src.log_alpha, src.alpha_opt));
        assert_eq!(l.actor_adam, src.actor_adam);
        assert_eq!(l.critic_adams, src.critic_adams);
        assert_eq!(l.critics[0], src.critics[0]);
        assert_eq!(l.critic_warmup_left, 0, "critics were transferred: no critic warm-up");
        // into the task stage: fresh critics (fresh Adam), the warm-up armed
        let l = transferred_learner(&all, 1, src.actor.clone(), &src.actor_adam, &src, false);
        assert_ne!(l.critics[0], src.critics[0]);
        assert_eq!(l.critic_adams[1].t, 0);
        assert_eq!(l.critic_warmup_left, 40);
        assert_eq!(l.log_alpha, -2.5);
        // every option off: α from ent_coef_init, fresh Adam states, no warm-up
        let none = hc(TransferConfig::none());
        let l = transferred_learner(&none, 1, src.actor.clone(), &src.actor_adam, &src, true);
        assert_eq!(l.log_alpha, none.sac.ent_coef_init.ln());
        assert_eq!((l.alpha_opt.t, l.actor_adam.t, l.critic_adams[1].t), (0, 0, 0));
        assert_eq!(l.actor, src.actor, "the weights are transferred in any case");
        let l = transferred_learner(&none, 1, src.actor.clone(), &src.actor_adam, &src, false);
        assert_eq!(l.critic_warmup_left, 0);
    }

    #[test]
    fn the_curve_policy_of_each_stage() {
        assert_eq!(curve_policy(Phase::Module(Module::Reach), true), EvalPolicy::HyperActorModule);
        assert_eq!(curve_policy(Phase::Module(Module::PullLever), false).name(), "module_actor_on_task");
        assert_eq!(curve_policy(Phase::Task, true), EvalPolicy::TaskActor);
        assert_eq!(curve_policy(Phase::Task, false), EvalPolicy::TaskActor);
        assert_eq!("module:pull-lever".parse::<Phase>().unwrap(), Phase::Module(Module::PullLever));
        assert_eq!(Phase::Module(Module::Reach).to_string(), "module:reach");
        assert!("modul:reach".parse::<Phase>().is_err());
    }
}
