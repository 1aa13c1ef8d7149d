//! Checkpoint files: one safetensors file, its tensors flat, with a JSON [`Header`] in the
//! safetensors metadata (key `rapierworld`). This module is serialisation only: what an agent
//! stores, and under which tensor names, is the agent's business (`sac::state`).
//!
//! Files are written to a temporary name, synced and renamed, so a crash never leaves a
//! half-written file. Reading checks the header, the config and the tensor data before anything
//! is handed out.
//!
//! Format 2 describes the networks by `net_arch` (hidden widths). Format 1 files (written before
//! `net_arch`, with `hidden` and `layers`) are read as format 2 with `net_arch = [hidden; layers]`:
//! the parameter order did not change, so they load unchanged.

use std::collections::HashMap;
use std::fmt;
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

use rapierworld_env::{FingerModel, ModuleVersion};
use safetensors::tensor::{Dtype, SafeTensors, TensorView};
use serde::{Deserialize, Serialize};

use crate::config::{Algorithm, SacConfig};
use crate::error::AgentError;
use crate::nn::Dims;

pub const FORMAT: &str = "rapierworld-checkpoint/2";
/// The format before `net_arch`; read and converted.
const FORMAT_V1: &str = "rapierworld-checkpoint/1";
const META_KEY: &str = "rapierworld";

/// What a checkpoint holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CheckpointKind {
    /// A whole SAC learner: networks, targets, optimiser and entropy state (resumable).
    Sac,
    /// An actor (for evaluation or to initialise another learner), possibly with its optimiser.
    Policy,
}

/// The part a network plays in a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Role {
    /// A SAC run's agent.
    Agent,
    /// HASAC: the learner of a module phase.
    ModuleAgent,
    /// HASAC: the learner of a task stage.
    TaskAgent,
    /// HASAC: the task stage's actor.
    TaskActor,
    /// HASAC: ρ^{M_i}, a task's Hyper-Actor-Module.
    HyperActorModule,
    /// HASAC: ρ^T, the Hyper-Actor-Task kept across the sequence.
    HyperActorTask,
}

impl Role {
    pub fn name(self) -> &'static str {
        match self {
            Role::Agent => "agent",
            Role::ModuleAgent => "module_agent",
            Role::TaskAgent => "task_agent",
            Role::TaskActor => "task_actor",
            Role::HyperActorModule => "hyper_actor_module",
            Role::HyperActorTask => "hyper_actor_task",
        }
    }
}

impl fmt::Display for Role {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// What a checkpoint says about itself.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Header {
    pub format: String,
    pub kind: CheckpointKind,
    pub algorithm: Algorithm,
    pub role: Role,
    pub config: SacConfig,
    /// The observation and action sizes of the env the networks were built for. Written only where they
    /// are not RapierWorld's (39 and 4), so RapierWorld's files stay as they were before the sizes became
    /// runtime values; a file without them is RapierWorld's.
    #[serde(default = "rapierworld_dims", skip_serializing_if = "is_rapierworld")]
    pub dims: Dims,
    /// The bounds of the env's actions, where the agent's [-1, 1] actions were rescaled to them (an
    /// external env's; stable-baselines3 stores the action space with a model too). RapierWorld's actions
    /// are [-1, 1] and its files carry none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub action_bounds: Option<ActionBounds>,
    /// The finger model of the RapierWorld env the networks trained on, where it is not the kinematic
    /// one (docs/design/physics.md): a file without it is from the kinematic model, as every file before
    /// the model became a choice.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fingers: Option<String>,
    /// The module version of the module env the networks trained on, where it is not v1 (docs/design/rewards.md,
    /// "Module versions"): a file without it is from v1 or from a whole task, which no version changes.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub module_version: Option<String>,
    pub task: String,
    pub module: Option<String>,
    pub seed: u64,
    /// Env steps of the run when written: metrics.csv's `step` (HASAC: within the task, its
    /// modules included).
    pub run_step: u64,
    /// Env steps the network's learner observed (0 for a hyper-actor, which acts in no env).
    pub num_timesteps: u64,
    /// Gradient steps the network took.
    pub updates: u64,
    pub episodes: u64,
}

fn rapierworld_dims() -> Dims {
    Dims::RAPIERWORLD
}

fn is_rapierworld(d: &Dims) -> bool {
    *d == Dims::RAPIERWORLD
}

/// An env's action bounds, per component.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ActionBounds {
    pub low: Vec<f64>,
    pub high: Vec<f64>,
}

impl Header {
    /// A header for a policy file of networks for envs of `dims`; savers of other kinds set `kind`.
    pub fn new(
        algorithm: Algorithm,
        role: Role,
        config: &SacConfig,
        dims: Dims,
        task: &str,
        module: Option<&str>,
        seed: u64,
    ) -> Self {
        Self {
            format: FORMAT.into(),
            kind: CheckpointKind::Policy,
            algorithm,
            role,
            config: config.clone(),
            dims,
            action_bounds: None,
            fingers: None,
            module_version: None,
            task: task.into(),
            module: module.map(String::from),
            seed,
            run_step: 0,
            num_timesteps: 0,
            updates: 0,
            episodes: 0,
        }
    }

    /// This header for networks trained on RapierWorld's envs with the finger model `fingers`.
    pub fn on_fingers(mut self, fingers: FingerModel) -> Self {
        self.fingers = (fingers != FingerModel::Kinematic).then(|| fingers.name().to_string());
        self
    }

    /// The finger model of the env the networks trained on.
    pub fn finger_model(&self) -> Result<FingerModel, AgentError> {
        finger_model(self.fingers.as_deref())
    }

    /// This header for networks trained in a run of RapierWorld's module version `version`: named where the
    /// networks trained on a module (`module` set) of a version other than v1.
    pub fn on_module_version(mut self, version: ModuleVersion) -> Self {
        self.module_version = (self.module.is_some() && version != ModuleVersion::V1).then(|| version.name().to_string());
        self
    }

    /// The module version to run the networks' module envs with: the one they trained on (v1 where the header names
    /// none), or for networks of a whole task, which no version changes, the default.
    pub fn module_version(&self) -> Result<ModuleVersion, AgentError> {
        match self.module {
            Some(_) => module_version(self.module_version.as_deref()),
            None => Ok(ModuleVersion::default()),
        }
    }

    /// This header stamped with when it was written and what the network did: every file a run
    /// writes says it (a saver of a whole agent or hyper-actor overwrites the counts with its own).
    pub fn at(mut self, run_step: u64, num_timesteps: u64, updates: u64) -> Self {
        (self.run_step, self.num_timesteps, self.updates) = (run_step, num_timesteps, updates);
        self
    }
}

/// The finger model a header or spec names; None: the kinematic model (both leave it out for that one).
pub(crate) fn finger_model(name: Option<&str>) -> Result<FingerModel, AgentError> {
    Ok(name.map(str::parse::<FingerModel>).transpose()?.unwrap_or(FingerModel::Kinematic))
}

/// The module version a header or spec names; None: v1 (both leave it out for that one).
pub(crate) fn module_version(name: Option<&str>) -> Result<ModuleVersion, AgentError> {
    Ok(name.map(str::parse::<ModuleVersion>).transpose()?.unwrap_or(ModuleVersion::V1))
}

/// One tensor to write: name, dtype, little-endian bytes.
pub type TensorData<'a> = (&'a str, Dtype, Vec<u8>);

pub fn f32_bytes(v: &[f32]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

pub fn f64_bytes(v: &[f64]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

/// Writes `tensors` and `header` to `path` atomically (temporary file, fsync, rename).
pub fn write(path: &Path, header: &Header, tensors: Vec<TensorData<'_>>) -> Result<(), AgentError> {
    let meta = serde_json::to_string(header).map_err(|e| AgentError::checkpoint(path, e.to_string()))?;
    let views: Vec<(String, TensorView<'_>)> = tensors
        .iter()
        .map(|(name, dtype, bytes)| {
            let n = bytes.len() / dtype.size();
            TensorView::new(*dtype, vec![n], bytes).map(|v| (name.to_string(), v))
        })
        .collect::<Result<_, _>>()
        .map_err(|e| AgentError::checkpoint(path, format!("{e:?}")))?;
    let info = Some(HashMap::from([(META_KEY.to_string(), meta)]));
    let data = safetensors::serialize(views, &info).map_err(|e| AgentError::checkpoint(path, format!("{e:?}")))?;
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        fs::create_dir_all(dir).map_err(|e| AgentError::io(dir, e))?;
    }
    let tmp = PathBuf::from(format!("{}.tmp-{}", path.display(), std::process::id()));
    let result = (|| {
        let mut f = fs::File::create(&tmp)?;
        f.write_all(&data)?;
        f.sync_all()?;
        fs::rename(&tmp, path)
    })();
    if let Err(e) = result {
        let _ = fs::remove_file(&tmp);
        return Err(AgentError::io(path, e));
    }
    Ok(())
}

/// A format-1 header as format 2: `hidden` and `layers` become `net_arch`.
fn upgrade_v1(mut v: serde_json::Value) -> Result<serde_json::Value, String> {
    let cfg = v.get_mut("config").and_then(|c| c.as_object_mut()).ok_or("format 1 header without a config")?;
    let (hidden, layers) = match (cfg.remove("hidden"), cfg.remove("layers")) {
        (Some(h), Some(l)) => (h.as_u64().ok_or("hidden is not a number")?, l.as_u64().ok_or("layers is not a number")?),
        _ => return Err("format 1 config without hidden and layers".into()),
    };
    cfg.insert("net_arch".into(), serde_json::json!(vec![hidden; layers as usize]));
    v["format"] = FORMAT.into();
    Ok(v)
}

/// A checkpoint read into memory and checked.
pub struct Loaded {
    pub path: PathBuf,
    pub header: Header,
    bytes: Vec<u8>,
}

impl Loaded {
    pub fn read(path: &Path) -> Result<Self, AgentError> {
        let bytes = fs::read(path).map_err(|e| AgentError::io(path, e))?;
        let bad = |r: String| AgentError::checkpoint(path, r);
        let (_, meta) =
            SafeTensors::read_metadata(&bytes).map_err(|e| bad(format!("not a safetensors file or corrupt ({e:?})")))?;
        let json = meta
            .metadata()
            .as_ref()
            .and_then(|m| m.get(META_KEY))
            .ok_or_else(|| bad("no RapierWorld header: not a RapierWorld checkpoint".into()))?;
        let mut value: serde_json::Value = serde_json::from_str(json).map_err(|e| bad(format!("unreadable header: {e}")))?;
        match value.get("format").and_then(|f| f.as_str()) {
            Some(FORMAT) => {}
            Some(FORMAT_V1) => value = upgrade_v1(value).map_err(|e| bad(format!("unreadable format 1 header: {e}")))?,
            other => return Err(bad(format!("format {other:?} is not '{FORMAT}' (or '{FORMAT_V1}')"))),
        }
        let header: Header = serde_json::from_value(value).map_err(|e| bad(format!("unreadable header: {e}")))?;
        header.config.validate().map_err(|e| bad(format!("header config: {e}")))?;
        if header.dims.obs == 0 || header.dims.act == 0 {
            return Err(bad(format!("header dims {:?}: observation and action sizes must be positive", header.dims)));
        }
        if let Some(b) = &header.action_bounds {
            let ok = b.low.len() == header.dims.act
                && b.high.len() == header.dims.act
                && b.low.iter().zip(&b.high).all(|(l, h)| l.is_finite() && h.is_finite() && l < h);
            if !ok {
                return Err(bad(format!("header action_bounds {b:?}: {} finite pairs with low < high needed", header.dims.act)));
            }
        }
        SafeTensors::deserialize(&bytes).map_err(|e| bad(format!("corrupt tensor data ({e:?})")))?;
        Ok(Self { path: path.to_path_buf(), header, bytes })
    }

    fn tensor_bytes(&self, name: &str, dtype: Dtype) -> Result<Vec<u8>, AgentError> {
        let st = SafeTensors::deserialize(&self.bytes).map_err(|e| AgentError::checkpoint(&self.path, format!("{e:?}")))?;
        let t = st.tensor(name).map_err(|_| AgentError::checkpoint(&self.path, format!("missing tensor '{name}'")))?;
        if t.dtype() != dtype {
            return Err(AgentError::checkpoint(
                &self.path,
                format!("tensor '{name}' has dtype {:?}, expected {dtype:?}", t.dtype()),
            ));
        }
        Ok(t.data().to_vec())
    }

    pub fn f32s(&self, name: &str) -> Result<Vec<f32>, AgentError> {
        let b = self.tensor_bytes(name, Dtype::F32)?;
        Ok(b.chunks_exact(4).map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect())
    }

    pub fn f64s(&self, name: &str) -> Result<Vec<f64>, AgentError> {
        let b = self.tensor_bytes(name, Dtype::F64)?;
        Ok(b.chunks_exact(8).map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes"))).collect())
    }

    /// Tensor `name` as a flat f32 vector of exactly `len` finite values.
    pub fn f32s_of_len(&self, name: &str, len: usize) -> Result<Vec<f32>, AgentError> {
        let v = self.f32s(name)?;
        if v.len() != len {
            let msg = format!("tensor '{name}': expected {len} values, found {} (network shape mismatch?)", v.len());
            return Err(AgentError::checkpoint(&self.path, msg));
        }
        if v.iter().any(|x| !x.is_finite()) {
            return Err(AgentError::checkpoint(&self.path, format!("tensor '{name}' holds non-finite values")));
        }
        Ok(v)
    }

    /// Step counts stored as f64 (tensor `name`): exactly `n`, finite, non-negative.
    pub fn counts(&self, name: &str, n: usize) -> Result<Vec<u64>, AgentError> {
        let t = self.f64s(name)?;
        if t.len() != n || t.iter().any(|x| !(x.is_finite() && *x >= 0.0)) {
            return Err(AgentError::checkpoint(&self.path, format!("tensor '{name}' must hold {n} step counts")));
        }
        Ok(t.into_iter().map(|x| x as u64).collect())
    }

    pub fn require_kind(&self, kind: CheckpointKind) -> Result<(), AgentError> {
        if self.header.kind != kind {
            return Err(AgentError::checkpoint(
                &self.path,
                format!("is a {:?} checkpoint, a {kind:?} checkpoint is needed (only full agents can resume)", self.header.kind),
            ));
        }
        Ok(())
    }
}
