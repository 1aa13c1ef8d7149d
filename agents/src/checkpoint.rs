//! Checkpoints: one safetensors file per agent or policy, with a JSON header in the safetensors
//! metadata (key `rapierworld`): format, kind, algorithm, role, config, task, counters.
//!
//! Tensors (flat, in dfdx's parameter order): `actor` (f32) always; for kind "sac" also `critic0`,
//! `critic1`, `target0`, `target1` (f32), `entropy` (f64: log α, Adam m, v, t), the networks' Adam
//! moments `adam_{actor,critic0,critic1}_{m,v}` (f32) and `adam_steps` (f64); a HASAC hyper-actor's
//! file (kind "policy") also holds its optimiser, `adam_actor_{m,v}` and `adam_steps` (one count), so
//! that a resumed run carries the same Adam state into the task stage. The replay buffer and the
//! noise stream are not stored (docs/agents.md: what resuming restores).
//! Files are written to a temporary name and renamed, so a crash never leaves a half-written file.

use std::collections::HashMap;
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

use safetensors::tensor::{Dtype, SafeTensors, TensorView};
use serde::{Deserialize, Serialize};

use crate::agent::{ActorPolicy, Policy};
use crate::config::SacConfig;
use crate::error::AgentError;
use crate::nets::Actor;
use crate::sac::{HyperActor, Sac};

pub const FORMAT: &str = "rapierworld-checkpoint/1";
const META_KEY: &str = "rapierworld";

/// What a checkpoint says about itself.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Header {
    pub format: String,
    /// "sac" (a whole agent, resumable) or "policy" (an actor only).
    pub kind: String,
    /// "sac" or "hasac".
    pub algorithm: String,
    /// "agent", "task_actor", "hyper_actor_module" or "hyper_actor_task".
    pub role: String,
    pub config: SacConfig,
    pub task: String,
    pub module: Option<String>,
    pub seed: u64,
    /// Env steps of the run when written (HASAC: of the whole curriculum).
    pub run_step: u64,
    pub num_timesteps: u64,
    pub updates: u64,
    pub episodes: u64,
}

impl Header {
    pub fn new(algorithm: &str, role: &str, config: &SacConfig, task: &str, module: Option<&str>, seed: u64) -> Self {
        Self {
            format: FORMAT.into(),
            kind: String::new(),
            algorithm: algorithm.into(),
            role: role.into(),
            config: config.clone(),
            task: task.into(),
            module: module.map(String::from),
            seed,
            run_step: 0,
            num_timesteps: 0,
            updates: 0,
            episodes: 0,
        }
    }
}

fn f32_bytes(v: &[f32]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

fn f64_bytes(v: &[f64]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

/// Writes `tensors` and `header` to `path` atomically (temporary file, fsync, rename).
fn write(path: &Path, header: &Header, tensors: Vec<(&str, Dtype, Vec<u8>)>) -> Result<(), AgentError> {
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
        let (_, meta) = SafeTensors::read_metadata(&bytes)
            .map_err(|e| bad(format!("not a safetensors file or corrupt ({e:?})")))?;
        let json = meta
            .metadata()
            .as_ref()
            .and_then(|m| m.get(META_KEY))
            .ok_or_else(|| bad("no RapierWorld header: not a RapierWorld checkpoint".into()))?;
        let header: Header = serde_json::from_str(json).map_err(|e| bad(format!("unreadable header: {e}")))?;
        if header.format != FORMAT {
            return Err(bad(format!("format '{}' is not '{FORMAT}'", header.format)));
        }
        header.config.validate().map_err(|e| bad(format!("header config: {e}")))?;
        SafeTensors::deserialize(&bytes).map_err(|e| bad(format!("corrupt tensor data ({e:?})")))?;
        Ok(Self { path: path.to_path_buf(), header, bytes })
    }

    fn tensor_bytes(&self, name: &str, dtype: Dtype) -> Result<Vec<u8>, AgentError> {
        let st = SafeTensors::deserialize(&self.bytes).map_err(|e| AgentError::checkpoint(&self.path, format!("{e:?}")))?;
        let t = st.tensor(name).map_err(|_| AgentError::checkpoint(&self.path, format!("missing tensor '{name}'")))?;
        if t.dtype() != dtype {
            return Err(AgentError::checkpoint(&self.path, format!("tensor '{name}' has dtype {:?}, expected {dtype:?}", t.dtype())));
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

    /// Loads tensor `name` into a flat parameter vector of the same length.
    pub fn load_into(&self, name: &str, params: &mut Vec<f32>) -> Result<(), AgentError> {
        let v = self.f32s(name)?;
        if v.len() != params.len() {
            let msg = format!("tensor '{name}': expected {} parameters, found {} (network shape mismatch?)", params.len(), v.len());
            return Err(AgentError::checkpoint(&self.path, msg));
        }
        if v.iter().any(|x| !x.is_finite()) {
            return Err(AgentError::checkpoint(&self.path, format!("tensor '{name}' holds non-finite values")));
        }
        *params = v;
        Ok(())
    }

    fn require_kind(&self, kind: &str) -> Result<(), AgentError> {
        if self.header.kind != kind {
            return Err(AgentError::checkpoint(
                &self.path,
                format!("is a '{}' checkpoint, a '{kind}' checkpoint is needed (only full agents can resume)", self.header.kind),
            ));
        }
        Ok(())
    }
}

/// Saves a whole SAC agent (resumable).
pub fn save_sac<const H: usize, const R: usize>(sac: &Sac<H, R>, path: &Path, header: &Header) -> Result<(), AgentError> {
    let l = &sac.learner;
    let mut h = header.clone();
    h.kind = "sac".into();
    h.config = l.cfg.clone();
    h.num_timesteps = sac.num_timesteps;
    h.updates = l.updates;
    let a = &l.alpha_opt;
    write(
        path,
        &h,
        vec![
            ("actor", Dtype::F32, f32_bytes(&l.actor.params)),
            ("critic0", Dtype::F32, f32_bytes(&l.critics[0].params)),
            ("critic1", Dtype::F32, f32_bytes(&l.critics[1].params)),
            ("target0", Dtype::F32, f32_bytes(&l.targets[0].params)),
            ("target1", Dtype::F32, f32_bytes(&l.targets[1].params)),
            ("entropy", Dtype::F64, f64_bytes(&[l.log_alpha, a.m, a.v, a.t as f64])),
            ("adam_actor_m", Dtype::F32, f32_bytes(&l.actor_adam.m)),
            ("adam_actor_v", Dtype::F32, f32_bytes(&l.actor_adam.v)),
            ("adam_critic0_m", Dtype::F32, f32_bytes(&l.critic_adams[0].m)),
            ("adam_critic0_v", Dtype::F32, f32_bytes(&l.critic_adams[0].v)),
            ("adam_critic1_m", Dtype::F32, f32_bytes(&l.critic_adams[1].m)),
            ("adam_critic1_v", Dtype::F32, f32_bytes(&l.critic_adams[1].v)),
            ("adam_steps", Dtype::F64, f64_bytes(&[l.actor_adam.t, l.critic_adams[0].t, l.critic_adams[1].t].map(|t| t as f64))),
        ],
    )
}

/// Saves an actor alone (a policy for evaluation or for initialising another learner).
pub fn save_actor<const H: usize, const R: usize>(actor: &Actor<H, R>, path: &Path, header: &Header) -> Result<(), AgentError> {
    let mut h = header.clone();
    h.kind = "policy".into();
    write(path, &h, vec![("actor", Dtype::F32, f32_bytes(&actor.params))])
}

/// Saves a hyper-actor: its actor (loadable as a policy like any actor file) and its Adam state.
pub fn save_hyper<const H: usize, const R: usize>(h: &HyperActor<H, R>, path: &Path, header: &Header) -> Result<(), AgentError> {
    let mut hd = header.clone();
    hd.kind = "policy".into();
    hd.updates = h.updates;
    write(
        path,
        &hd,
        vec![
            ("actor", Dtype::F32, f32_bytes(&h.actor.params)),
            ("adam_actor_m", Dtype::F32, f32_bytes(&h.adam.m)),
            ("adam_actor_v", Dtype::F32, f32_bytes(&h.adam.v)),
            ("adam_steps", Dtype::F64, f64_bytes(&[h.adam.t as f64])),
        ],
    )
}

/// Loads a hyper-actor saved by [`save_hyper`] into `h` (same shape): weights, Adam state, updates.
/// Everything is read and checked first: on an error `h` is left as it was.
pub fn load_hyper_into<const H: usize, const R: usize>(path: &Path, h: &mut HyperActor<H, R>) -> Result<(), AgentError> {
    let ck = Loaded::read(path)?;
    let (mut actor, mut m, mut v) = (h.actor.params.clone(), h.adam.m.clone(), h.adam.v.clone());
    ck.load_into("actor", &mut actor)?;
    ck.load_into("adam_actor_m", &mut m)?;
    ck.load_into("adam_actor_v", &mut v)?;
    let t = ck.f64s("adam_steps")?;
    if t.len() != 1 || !(t[0].is_finite() && t[0] >= 0.0) {
        return Err(AgentError::checkpoint(&ck.path, "tensor 'adam_steps' of a hyper-actor must hold 1 step count"));
    }
    (h.actor.params, h.adam.m, h.adam.v, h.adam.t, h.updates) = (actor, m, v, t[0] as u64, ck.header.updates);
    Ok(())
}

/// Loads a saved SAC agent's networks, entropy state and counters into `sac` (same shape).
pub fn load_sac_into<const H: usize, const R: usize>(ck: &Loaded, sac: &mut Sac<H, R>) -> Result<(), AgentError> {
    ck.require_kind("sac")?;
    let l = &mut sac.learner;
    ck.load_into("actor", &mut l.actor.params)?;
    for i in 0..2 {
        ck.load_into(&format!("critic{i}"), &mut l.critics[i].params)?;
        ck.load_into(&format!("target{i}"), &mut l.targets[i].params)?;
    }
    let e = ck.f64s("entropy")?;
    if e.len() != 4 || e.iter().any(|x| !x.is_finite()) {
        return Err(AgentError::checkpoint(&ck.path, "tensor 'entropy' must hold 4 finite numbers"));
    }
    l.log_alpha = e[0];
    l.alpha_opt.m = e[1];
    l.alpha_opt.v = e[2];
    l.alpha_opt.t = e[3] as u64;
    ck.load_into("adam_actor_m", &mut l.actor_adam.m)?;
    ck.load_into("adam_actor_v", &mut l.actor_adam.v)?;
    for i in 0..2 {
        ck.load_into(&format!("adam_critic{i}_m"), &mut l.critic_adams[i].m)?;
        ck.load_into(&format!("adam_critic{i}_v"), &mut l.critic_adams[i].v)?;
    }
    let t = ck.f64s("adam_steps")?;
    if t.len() != 3 || t.iter().any(|x| !(x.is_finite() && *x >= 0.0)) {
        return Err(AgentError::checkpoint(&ck.path, "tensor 'adam_steps' must hold 3 step counts"));
    }
    l.actor_adam.t = t[0] as u64;
    l.critic_adams[0].t = t[1] as u64;
    l.critic_adams[1].t = t[2] as u64;
    l.updates = ck.header.updates;
    sac.num_timesteps = ck.header.num_timesteps;
    Ok(())
}

/// A policy (the actor of any checkpoint) for evaluation; `seed` seeds its action noise.
pub fn load_policy(path: &Path, seed: u64) -> Result<(Box<dyn Policy>, Header), AgentError> {
    let ck = Loaded::read(path)?;
    let header = ck.header.clone();
    let policy = crate::with_shape!(&header.config, |H, R| {
        let mut actor = Actor::<H, R>::from_params(vec![0.0; Actor::<H, R>::layout().len]).expect("layout length");
        ck.load_into("actor", &mut actor.params)?;
        Ok(Box::new(ActorPolicy::new(actor, seed)) as Box<dyn Policy>)
    })?;
    Ok((policy, header))
}

/// Loads the actor of a checkpoint into `actor` (same shape).
pub fn load_actor_into<const H: usize, const R: usize>(path: &Path, actor: &mut Actor<H, R>) -> Result<Header, AgentError> {
    let ck = Loaded::read(path)?;
    ck.load_into("actor", &mut actor.params)?;
    Ok(ck.header)
}
