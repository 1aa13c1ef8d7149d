//! HASAC (Hyper-Actor Soft Actor-Critic) as docs/design/hasac.md reads the paper (Algorithm 1), top to bottom:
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
//! [`curriculum`] writes this down as the run's list of phases (`crate::run`); resume works at phase
//! granularity: completed phases are reloaded, the interrupted one restarts.

use std::path::PathBuf;

use rapierworld_env::{Module, Task};

use crate::checkpoint::Role;
use crate::config::{Algorithm, HasacConfig};
use crate::error::AgentError;
use crate::nn::Dims;
use crate::phase::{EvalPolicy, Phase};
use crate::run::files;
use crate::run::{
    ActorFrom, Envs, EvalEnv, FinalEval, FinalOutput, HyperId, LearnerFrom, Output, PhaseEval, PhasePlan, RunPlan, Save, Seeds,
    Subject,
};
use crate::spec::TrainSpec;

const MODULES: [Module; 2] = [Module::Reach, Module::PullLever];

/// HASAC's run (one task, or `task = "all"` for the configured sequence) as its list of phases: for
/// each task its two module phases, then its task stage, as the pseudocode above.
pub fn curriculum(spec: &TrainSpec) -> Result<RunPlan, AgentError> {
    let hc = checked_config(spec)?;
    let tasks: Vec<Task> = hc.tasks.iter().map(|t| t.parse()).collect::<Result<_, _>>()?;
    let last = *tasks.last().expect("validated: at least one task");
    let b = Phases { seeds: Seeds::of(spec.seed), dir: spec.out.join(files::HASAC_DIR), hyper: hc.hyper_actors };
    let (reach_steps, pull_steps, task_steps) = split_budget(spec.steps, &hc);
    let mut hypers = if b.hyper { vec![(HyperId::Task, b.seeds.hyper_task())] } else { vec![] };
    let mut phases: Vec<PhasePlan> = vec![];
    let mut last_of_module: [Option<usize>; 2] = [None, None]; // the phase that last trained each module kind

    for (ti, &task) in tasks.iter().enumerate() {
        if b.hyper {
            hypers.push((HyperId::Module(ti), b.seeds.hyper_module(ti))); // ρ^{M_i}
        }
        let (mut offset, mut prev_in_task) = (0, None);
        for (mi, (module, steps)) in MODULES.into_iter().zip([reach_steps, pull_steps]).enumerate() {
            // the most related earlier module: the same module of the previous task, else this task's previous one
            let source = last_of_module[mi].or(prev_in_task);
            phases.push(b.module(ti, task, module, steps, offset, source));
            (last_of_module[mi], prev_in_task) = (Some(phases.len() - 1), Some(phases.len() - 1));
            offset += steps;
        }
        phases.push(b.task_stage(ti, task, task_steps, offset, prev_in_task.expect("two module phases")));
    }

    // the multi-task policy ρ^T, saved and evaluated on every task of the sequence
    let finals = if b.hyper {
        let path = b.dir.join("hyper_actor_task.safetensors");
        let on = tasks.iter().map(|t| t.name().to_string()).collect();
        vec![FinalOutput { id: HyperId::Task, role: Role::HyperActorTask, path, task: last.name().into(), on }]
    } else {
        vec![]
    };
    let physics = spec.physics()?;
    let module_version = spec.module_version()?;
    Ok(RunPlan {
        agent: Algorithm::Hasac,
        envs: Envs::rapierworld(physics, module_version),
        fingers: physics.fingers,
        module_version,
        dims: Dims::RAPIERWORLD,
        label: spec.label.clone().unwrap_or_else(|| if b.hyper { "hasac" } else { "curriculum" }.into()),
        sac: hc.sac.clone(),
        transfer: hc.transfer.clone(),
        elite: Some(hc.elite.clone()),
        hypers,
        phases,
        progress_file: Some(b.dir.join(files::HASAC_PROGRESS)),
        finals,
        // HASAC's final evaluation: the last task's task actor
        final_eval: FinalEval::Output(output_key(Role::TaskActor, last)),
        task: if tasks.len() == 1 { last.name().into() } else { "all".into() },
        module: None,
        config_key: "hasac",
        config: serde_json::to_value(&hc).map_err(|e| AgentError::Config(e.to_string()))?,
    })
}

/// What every phase of a curriculum shares: the run's seeds, its directory, whether it has hyper-actors.
struct Phases {
    seeds: Seeds,
    dir: PathBuf,
    hyper: bool,
}

fn on(policy: EvalPolicy, of: Subject, on: EvalEnv) -> PhaseEval {
    PhaseEval { policy, of, on }
}

impl Phases {
    /// Module `module` of the `ti`-th task: SAC on the module env from `source`'s learner (its actor and
    /// critics; fresh for the very first), ρ^{M_i} trained alongside.
    fn module(&self, ti: usize, task: Task, module: Module, steps: u64, offset: u64, source: Option<usize>) -> PhasePlan {
        let mi = MODULES.iter().position(|m| *m == module).expect("one of MODULES");
        let (tdir, rho_m) = (self.dir.join(task.name()), HyperId::Module(ti));
        let mut saves = vec![Save::Agent(tdir.join(format!("{}.safetensors", module.name())))];
        let mut evals = vec![
            on(EvalPolicy::ModuleActorOnTask, Subject::Learner, EvalEnv::Task),
            on(EvalPolicy::ModuleActor, Subject::Learner, EvalEnv::Phase),
        ];
        if self.hyper {
            let after = tdir.join(format!("hyper_actor_module.after-{}.safetensors", module.name()));
            saves.push(Save::Hyper { id: rho_m, role: Role::HyperActorModule, path: after, actor_only: false });
            if mi + 1 == MODULES.len() {
                // "the final action design for task i"
                let path = tdir.join("hyper_actor_module.safetensors");
                saves.push(Save::Hyper { id: rho_m, role: Role::HyperActorModule, path, actor_only: true });
            }
            evals.insert(0, on(EvalPolicy::HyperActorModule, Subject::Hyper(rho_m), EvalEnv::Task));
            evals.push(on(EvalPolicy::HyperActorTask, Subject::Hyper(HyperId::Task), EvalEnv::Task));
        }
        let phase = Phase::Module(module);
        PhasePlan {
            task: task.name().into(),
            phase,
            steps,
            step_offset: offset,
            seed: self.seeds.module_phase(ti, mi),
            learner: source.map_or(LearnerFrom::Fresh, |from| LearnerFrom::Transfer {
                from,
                actor: ActorFrom::Source,
                keep_critics: true,
            }),
            hyper: self.hyper.then_some(rho_m),
            role: Role::ModuleAgent,
            evals,
            curve: curve_policy(phase, self.hyper),
            checkpoint: None,
            saves,
            outputs: vec![],
        }
    }

    /// The `ti`-th task's task stage: its actor from ρ^{M_i} (without hyper-actors: the last module's actor, phase
    /// `last_module`), fresh critics, ρ^T trained alongside; its outputs evaluated at its end.
    fn task_stage(&self, ti: usize, task: Task, steps: u64, offset: u64, last_module: usize) -> PhasePlan {
        let (tdir, rho_m, rho_t) = (self.dir.join(task.name()), HyperId::Module(ti), HyperId::Task);
        let mut saves = vec![
            Save::Agent(tdir.join("task_agent.safetensors")),
            Save::Actor { role: Role::TaskActor, path: tdir.join("task_actor.safetensors") },
        ];
        let mut evals = vec![on(EvalPolicy::TaskActor, Subject::Learner, EvalEnv::Task)];
        let mut outputs = vec![];
        if self.hyper {
            let path = self.dir.join(format!("hyper_actor_task.after-{}.safetensors", task.name()));
            saves.push(Save::Hyper { id: rho_t, role: Role::HyperActorTask, path, actor_only: false });
            evals.push(on(EvalPolicy::HyperActorTask, Subject::Hyper(rho_t), EvalEnv::Task));
            evals.push(on(EvalPolicy::HyperActorModule, Subject::Hyper(rho_m), EvalEnv::Task));
            outputs.push(Output { name: output_key(Role::HyperActorModule, task), of: Subject::Hyper(rho_m) });
        }
        outputs.push(Output { name: output_key(Role::TaskActor, task), of: Subject::Learner });
        PhasePlan {
            task: task.name().into(),
            phase: Phase::Task,
            steps,
            step_offset: offset,
            seed: self.seeds.task_phase(ti),
            learner: LearnerFrom::Transfer {
                from: last_module,
                actor: if self.hyper { ActorFrom::Hyper(rho_m) } else { ActorFrom::Source },
                keep_critics: false,
            },
            hyper: self.hyper.then_some(rho_t),
            role: Role::TaskAgent,
            evals,
            curve: curve_policy(Phase::Task, self.hyper),
            checkpoint: None,
            saves,
            outputs,
        }
    }
}

/// HASAC's config for `spec`, checked: the spec's SAC config, its task (or the sequence for "all"),
/// and budgets on the evaluation grid.
fn checked_config(spec: &TrainSpec) -> Result<HasacConfig, AgentError> {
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
    Ok(hc)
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

/// The policy whose evaluations are "HASAC's curve" in a phase (docs/reference/compare.md): ρ^{M_i} on the
/// full task in the module stages (without hyper-actors: the module's actor on the full task), the
/// task actor in the task stage.
pub fn curve_policy(phase: Phase, hyper_actors: bool) -> EvalPolicy {
    match (phase, hyper_actors) {
        (Phase::Task, _) => EvalPolicy::TaskActor,
        (_, true) => EvalPolicy::HyperActorModule,
        (_, false) => EvalPolicy::ModuleActorOnTask,
    }
}

/// The name of one of HASAC's output policies on a task in evaluations.json (e.g. `task_actor:drawer-open`).
fn output_key(role: Role, task: Task) -> String {
    format!("{}:{}", role.name(), task.name())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::{SacConfig, TransferConfig};
    use crate::run::transferred_learner;
    use crate::sac::Learner;

    const D: Dims = Dims::RAPIERWORLD;

    fn hc(transfer: TransferConfig) -> HasacConfig {
        HasacConfig { sac: SacConfig { net_arch: vec![64, 64], ..SacConfig::default() }, transfer, ..HasacConfig::default() }
    }

    /// A source learner whose α and optimiser states differ from a fresh learner's.
    fn trained_source(cfg: &SacConfig) -> Learner {
        let mut src = Learner::new(cfg.clone(), D, 5);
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
        let l = transferred_learner(&all.sac, &all.transfer, 1, src.actor.clone(), &src.actor_adam, &src, true);
        assert_eq!((l.log_alpha, l.alpha_opt), (src.log_alpha, src.alpha_opt));
        assert_eq!(l.actor_adam, src.actor_adam);
        assert_eq!(l.critic_adams, src.critic_adams);
        assert_eq!(l.critics[0], src.critics[0]);
        assert_eq!(l.critic_warmup_left, 0, "critics were transferred: no critic warm-up");
        // into the task stage: fresh critics (fresh Adam), the warm-up armed
        let l = transferred_learner(&all.sac, &all.transfer, 1, src.actor.clone(), &src.actor_adam, &src, false);
        assert_ne!(l.critics[0], src.critics[0]);
        assert_eq!(l.critic_adams[1].t, 0);
        assert_eq!(l.critic_warmup_left, 40);
        assert_eq!(l.log_alpha, -2.5);
        // every option off: α from ent_coef_init, fresh Adam states, no warm-up
        let none = hc(TransferConfig::none());
        let l = transferred_learner(&none.sac, &none.transfer, 1, src.actor.clone(), &src.actor_adam, &src, true);
        assert_eq!(l.log_alpha, none.sac.ent_coef_init.ln());
        assert_eq!((l.alpha_opt.t, l.actor_adam.t, l.critic_adams[1].t), (0, 0, 0));
        assert_eq!(l.actor, src.actor, "the weights are transferred in any case");
        let l = transferred_learner(&none.sac, &none.transfer, 1, src.actor.clone(), &src.actor_adam, &src, false);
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
