//! What a run is: the phases it trains, in order, each with where its learner comes from, what it
//! evaluates and what it saves. SAC's run is one phase ([`RunPlan::single`]); HASAC's is the list its
//! curriculum produces (`crate::hasac::curriculum`).

use std::path::PathBuf;

use rapierworld_env::{FingerModel, Module, ModuleVersion, Task};

use super::envs::Envs;
use super::files;
use super::seeds::Seeds;
use crate::checkpoint::Role;
use crate::config::{Algorithm, EliteConfig, SacConfig, TransferConfig};
use crate::error::AgentError;
use crate::nn::Dims;
use crate::phase::{EvalPolicy, Phase};
use crate::spec::TrainSpec;

/// One of a run's hyper-actors (HASAC): ρ^{M_i} of the i-th task of the sequence, or ρ^T.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum HyperId {
    Module(usize),
    Task,
}

/// Where a phase's learner comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LearnerFrom {
    /// Fresh networks, a random warm-up (stable-baselines3's start).
    Fresh,
    /// The learner an earlier phase (by index in [`RunPlan::phases`]) ended with, carried as the
    /// run's [`TransferConfig`] says (docs/design/hasac.md, "Transfer at phase boundaries").
    Transfer {
        from: usize,
        /// The actor (and its optimiser state): the source learner's, or a hyper-actor's.
        actor: ActorFrom,
        /// Keep the source's critics (and their optimiser states), or start fresh critics.
        keep_critics: bool,
    },
}

/// Whose actor a transferred learner starts from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ActorFrom {
    Source,
    Hyper(HyperId),
}

/// A network a phase evaluates or saves: its learner, or one of the run's hyper-actors (the one it
/// trains, or another).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Subject {
    Learner,
    Hyper(HyperId),
}

/// The env an evaluation runs on: the phase's own (a module's env in a module phase) or the full task.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EvalEnv {
    Phase,
    Task,
}

/// One policy evaluated at each of a phase's evaluation points: a metrics.csv row.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PhaseEval {
    pub policy: EvalPolicy,
    pub of: Subject,
    pub on: EvalEnv,
}

/// A file a phase writes when it ends.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Save {
    /// The whole agent (networks, optimisers, α): what a later phase transfers from and what a resumed
    /// run reloads.
    Agent(PathBuf),
    /// The learner's actor alone, as a policy file of `role`.
    Actor { role: Role, path: PathBuf },
    /// A hyper-actor: with its optimiser state (`actor_only = false`, reloaded on resume) or as a
    /// policy file.
    Hyper { id: HyperId, role: Role, path: PathBuf, actor_only: bool },
}

/// A policy evaluated once on the full task when its phase ends (HASAC's outputs, evaluations.json).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Output {
    /// Its name in evaluations.json and summary.json, e.g. `task_actor:drawer-open`.
    pub name: String,
    pub of: Subject,
}

/// A hyper-actor saved and evaluated on every task when the run ends (ρ^T, the multi-task policy).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FinalOutput {
    pub id: HyperId,
    pub role: Role,
    pub path: PathBuf,
    /// The task its file's header names.
    pub task: String,
    /// Evaluated on each of these, as `<role>:<task>`.
    pub on: Vec<String>,
}

/// One phase of a run.
#[derive(Debug, Clone)]
pub struct PhasePlan {
    /// The task's name (a RapierWorld task, or the name of the env an external source builds): what
    /// its envs are built from and metrics.csv's `task`.
    pub task: String,
    pub phase: Phase,
    pub steps: u64,
    /// metrics.csv's step at the phase's start (HASAC: env steps of the task's earlier phases).
    pub step_offset: u64,
    /// The learner's seed and the env's first reset seed.
    pub seed: u64,
    pub learner: LearnerFrom,
    /// The hyper-actor trained alongside the learner, against its critics.
    pub hyper: Option<HyperId>,
    /// The role of the agent's files (checkpoints, [`Save::Agent`]).
    pub role: Role,
    /// The policies evaluated at each evaluation point, the primary first.
    pub evals: Vec<PhaseEval>,
    /// The policy whose evaluations are the run's curve in this phase (docs/reference/compare.md).
    pub curve: EvalPolicy,
    /// Mid-phase checkpoints (every `checkpoint_every` steps), from which the phase resumes; without,
    /// an interrupted phase starts again.
    pub checkpoint: Option<PathBuf>,
    pub saves: Vec<Save>,
    pub outputs: Vec<Output>,
}

impl PhasePlan {
    pub fn module(&self) -> Option<Module> {
        match self.phase {
            Phase::Module(m) => Some(m),
            Phase::Task => None,
        }
    }

    /// The run step at its end.
    pub fn end(&self) -> u64 {
        self.step_offset + self.steps
    }

    /// The file its whole agent is saved to (what a resumed run reloads), if it saves one.
    pub fn agent_file(&self) -> Option<&PathBuf> {
        self.saves.iter().find_map(|s| match s {
            Save::Agent(p) => Some(p),
            _ => None,
        })
    }

    /// The file its hyper-actor is saved to with its optimiser state, if it trains one.
    pub fn hyper_file(&self) -> Option<&PathBuf> {
        self.saves.iter().find_map(|s| match s {
            Save::Hyper { id, path, actor_only: false, .. } if Some(*id) == self.hyper => Some(path),
            _ => None,
        })
    }
}

/// Which evaluation summary.json's `final_eval` is.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum FinalEval {
    /// The last evaluation of the last phase's primary policy (with its per-episode lists).
    LastEvaluation,
    /// The output of this name.
    Output(String),
}

/// A whole run: its phases and what surrounds them.
#[derive(Debug, Clone)]
pub struct RunPlan {
    /// The algorithm of every file's header.
    pub agent: Algorithm,
    /// Where its envs come from.
    pub envs: Envs,
    /// The finger model of its RapierWorld envs (an external env: the one its spec names, kinematic where none), in
    /// every checkpoint's header, so that a resume cannot continue on other physics.
    pub fingers: FingerModel,
    /// The module version of its RapierWorld module envs (`ModuleVersion::default()` unless the spec names one; v1
    /// for files that name none), in the
    /// header of every network a module phase trains, so that a resume cannot continue on another module definition.
    pub module_version: ModuleVersion,
    /// The observation and action sizes of its envs (every env built is checked against them).
    pub dims: Dims,
    /// metrics.csv's `agent` column: the algorithm's name, or its ablation's ("sac-elite": SAC with the elite
    /// buffer; "curriculum": HASAC without hyper-actors).
    pub label: String,
    pub sac: SacConfig,
    /// What a transferred learner keeps ([`LearnerFrom::Transfer`]).
    pub transfer: TransferConfig,
    /// Each phase's fresh replay: plain, or with this elite buffer D_e.
    pub elite: Option<EliteConfig>,
    /// The hyper-actors and their seeds, built when the run starts.
    pub hypers: Vec<(HyperId, u64)>,
    pub phases: Vec<PhasePlan>,
    /// Where finished phases are recorded (progress.json), for resuming a run of several phases at
    /// phase granularity; None: the run's one phase resumes from its checkpoint.
    pub progress_file: Option<PathBuf>,
    pub finals: Vec<FinalOutput>,
    pub final_eval: FinalEval,
    /// summary.json's task and module: what the run trained.
    pub task: String,
    pub module: Option<String>,
    /// The algorithm's config: config.json's second entry (under `config_key`) and summary.json's `config`.
    pub config_key: &'static str,
    pub config: serde_json::Value,
}

impl RunPlan {
    /// SAC on one of RapierWorld's tasks or modules, from scratch (or resumed from its checkpoint).
    pub fn single(spec: &TrainSpec) -> Result<Self, AgentError> {
        if spec.task == "all" {
            return Err(AgentError::Config("SAC trains one task: pass a task name, not 'all'".into()));
        }
        let task: Task = spec.task.parse()?;
        let module = spec.module.as_deref().map(str::parse::<Module>).transpose()?;
        let envs = Envs::rapierworld(spec.physics()?, spec.module_version()?);
        Self::single_on(spec, task.name(), module, envs, Dims::RAPIERWORLD)
    }

    /// SAC on `task` (an env's name; `module` RapierWorld's only) of `envs`, whose envs have sizes `dims`.
    pub fn single_on(spec: &TrainSpec, task: &str, module: Option<Module>, envs: Envs, dims: Dims) -> Result<Self, AgentError> {
        let sac = spec.sac_config()?;
        let out = &spec.out;
        let phase = PhasePlan {
            task: task.into(),
            phase: Phase::of(module),
            steps: spec.steps,
            step_offset: 0,
            seed: Seeds::of(spec.seed).single_phase(),
            learner: LearnerFrom::Fresh,
            hyper: None,
            role: Role::Agent,
            evals: vec![PhaseEval { policy: EvalPolicy::Agent, of: Subject::Learner, on: EvalEnv::Phase }],
            curve: EvalPolicy::Agent,
            checkpoint: Some(out.join(files::SAC_CHECKPOINT)),
            saves: vec![Save::Actor { role: Role::Agent, path: out.join(files::SAC_POLICY) }],
            outputs: vec![],
        };
        Ok(Self {
            agent: Algorithm::Sac,
            envs,
            fingers: spec.finger_model()?,
            module_version: spec.module_version()?,
            dims,
            label: spec.label.clone().unwrap_or_else(|| if spec.elite.is_some() { "sac-elite" } else { "sac" }.into()),
            config: serde_json::to_value(&sac).map_err(|e| AgentError::Config(e.to_string()))?,
            sac,
            transfer: TransferConfig::none(),
            elite: spec.elite.clone(),
            hypers: vec![],
            phases: vec![phase],
            progress_file: None,
            finals: vec![],
            final_eval: FinalEval::LastEvaluation,
            task: task.into(),
            module: module.map(|m| m.name().into()),
            config_key: "sac",
        })
    }

    /// Env steps of the whole run.
    pub fn env_steps(&self) -> u64 {
        self.phases.iter().map(|p| p.steps).sum()
    }
}
