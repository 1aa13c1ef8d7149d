//! What a training run is asked to do ([`TrainSpec`]) and what it reports ([`Summary`]).

use std::path::PathBuf;

use rapierworld_env::{FingerModel, ModuleVersion, PhysicsConfig};
use serde::{Deserialize, Serialize};

use crate::checkpoint;
use crate::config::{Algorithm, EliteConfig, HasacConfig, SacConfig};
use crate::error::AgentError;
use crate::metrics::{CurveMetrics, SuccessMetrics};
use crate::phase::{EvalResult, PhaseReport};

/// What `train` is asked to do.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TrainSpec {
    pub agent: Algorithm,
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
    /// Continue the run in `out` from its checkpoint.
    pub resume: bool,
    /// Replace the run `out` holds (its files are deleted first). Without it, or `resume`, `train`
    /// refuses an `out` that holds a run, so a repeated command loses nothing. Not written to
    /// config.json: it says what to do with the directory, not what the run is.
    #[serde(default, skip_serializing)]
    pub overwrite: bool,
    pub progress: bool,
    /// Overrides of the SAC config (e.g. smaller networks for tests).
    pub sac: Option<SacConfig>,
    /// HASAC's curriculum overrides.
    pub hasac: Option<HasacConfig>,
    /// SAC only: replay with HASAC's elite buffer D_e (the "SAC + elite replay" ablation).
    #[serde(default)]
    pub elite: Option<EliteConfig>,
    /// Success rate at which `time_to_threshold` is measured.
    pub success_threshold: f64,
    /// metrics.csv's `agent` column where it is not the algorithm's own name (the comparison's arm, e.g.
    /// `sac-mujoco`); None: `sac`, `sac-elite`, `hasac` or `curriculum`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub label: Option<String>,
    /// The finger model of RapierWorld's envs in this run (one of `FingerModel::ALL`'s names,
    /// docs/design/physics.md; [`TrainSpec::new`] names the default, `FingerModel::default()`). None is the
    /// kinematic model, the one of every file that predates this field; config.json names the model only where it
    /// is not the kinematic one, so that those files read as what they were. An external env's spec ([`crate::train_on`]) has None: its physics is its own.
    #[serde(default, skip_serializing_if = "names_kinematic")]
    pub fingers: Option<String>,
    /// The module version of RapierWorld's module envs in this run (one of `ModuleVersion::ALL`'s names,
    /// docs/design/rewards.md, "Module versions"; [`TrainSpec::new`] names the default). None is v1, the one every
    /// run had before this field existed; config.json names the version only where it is not v1, so that earlier
    /// files read as what they were. Only module envs differ between versions (a `module`, HASAC's module phases).
    #[serde(default, skip_serializing_if = "names_v1")]
    pub module_version: Option<String>,
}

impl TrainSpec {
    /// Env steps between evaluations, unless a run says otherwise (CLI, Python and the comparison read it here).
    pub const EVAL_EVERY: u64 = 5000;
    /// Deterministic episodes per evaluation.
    pub const EVAL_EPISODES: usize = 10;
    /// Env steps between checkpoints.
    pub const CHECKPOINT_EVERY: u64 = 10_000;
    /// The success rate at which "time to threshold" is measured.
    pub const SUCCESS_THRESHOLD: f64 = 0.9;

    pub fn new(agent: Algorithm, task: &str, steps: u64, seed: u64, out: impl Into<PathBuf>) -> Self {
        Self {
            agent,
            task: task.into(),
            module: None,
            steps,
            seed,
            out: out.into(),
            preset: None,
            eval_every: Self::EVAL_EVERY,
            eval_episodes: Self::EVAL_EPISODES,
            checkpoint_every: Self::CHECKPOINT_EVERY,
            resume: false,
            overwrite: false,
            progress: false,
            sac: None,
            hasac: None,
            elite: None,
            success_threshold: Self::SUCCESS_THRESHOLD,
            label: None,
            fingers: Some(FingerModel::default().name().to_string()),
            module_version: Some(ModuleVersion::default().name().to_string()),
        }
    }

    /// This spec with RapierWorld's module version `version`.
    pub fn with_module_version(mut self, version: ModuleVersion) -> Self {
        self.module_version = Some(version.name().to_string());
        self
    }

    /// This spec with RapierWorld's finger model `fingers`.
    pub fn with_fingers(mut self, fingers: FingerModel) -> Self {
        self.fingers = Some(fingers.name().to_string());
        self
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
        self.finger_model()?;
        self.module_version()?;
        Ok(())
    }

    /// The finger model `fingers` names (None: the kinematic one).
    pub fn finger_model(&self) -> Result<FingerModel, AgentError> {
        checkpoint::finger_model(self.fingers.as_deref())
    }

    /// The module version `module_version` names (None: v1).
    pub fn module_version(&self) -> Result<ModuleVersion, AgentError> {
        checkpoint::module_version(self.module_version.as_deref())
    }

    /// The physics of the run's RapierWorld envs: the default, with the spec's finger model.
    pub fn physics(&self) -> Result<PhysicsConfig, AgentError> {
        Ok(PhysicsConfig::with_fingers(self.finger_model()?))
    }
}

/// Whether `fingers` is the kinematic model (None, or its name in any spelling `FingerModel` parses).
fn names_kinematic(fingers: &Option<String>) -> bool {
    matches!(checkpoint::finger_model(fingers.as_deref()), Ok(FingerModel::Kinematic))
}

/// Whether `version` is module version 1 (None, or its name in any spelling `ModuleVersion` parses).
fn names_v1(version: &Option<String>) -> bool {
    matches!(checkpoint::module_version(version.as_deref()), Ok(ModuleVersion::V1))
}

/// Result of a whole run, written to summary.json.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Summary {
    pub agent: Algorithm,
    pub task: String,
    pub module: Option<String>,
    pub seed: u64,
    pub env_steps: u64,
    pub wall_s: f64,
    pub train_steps_per_s: f64,
    pub success: SuccessMetrics,
    pub eval_return: CurveMetrics,
    pub final_eval: EvalResult,
    pub phases: Vec<PhaseReport>,
    /// HASAC: evaluations of every output policy (name → result).
    pub outputs: Vec<(String, EvalResult)>,
    pub config: serde_json::Value,
    pub version: String,
}
