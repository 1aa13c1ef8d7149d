//! What a SAC learner, an actor and a hyper-actor store in a checkpoint file, under which tensor
//! names (the file format itself is `crate::checkpoint`'s):
//!
//! - kind `sac` (a whole agent, resumable): `actor`, `critic0`, `critic1`, `target0`, `target1`
//!   (f32, flat in layout order), `entropy` (f64: log α, Adam m, v, t), the networks' Adam moments
//!   `adam_{actor,critic0,critic1}_{m,v}` (f32) and `adam_steps` (f64, three counts);
//! - kind `policy`: `actor`; a hyper-actor's file also holds its optimiser, `adam_actor_{m,v}` and
//!   `adam_steps` (one count), so that a resumed HASAC run carries the same Adam state into the
//!   task stage.
//!
//! The replay buffer and the noise streams are not stored (docs/reference/agents.md: what resuming restores).

use std::path::Path;

use safetensors::tensor::Dtype;

use super::{HyperActor, Sac};
use crate::checkpoint::{self, f32_bytes, f64_bytes, CheckpointKind, Header, Loaded};
use crate::error::AgentError;

/// Saves a whole SAC agent (resumable).
pub fn save_sac(sac: &Sac, path: &Path, header: &Header) -> Result<(), AgentError> {
    let l = &sac.learner;
    let mut h = header.clone();
    h.kind = CheckpointKind::Sac;
    h.config = l.cfg.clone();
    h.num_timesteps = sac.num_timesteps;
    h.updates = l.updates;
    let a = &l.alpha_opt;
    checkpoint::write(
        path,
        &h,
        vec![
            ("actor", Dtype::F32, f32_bytes(&l.actor)),
            ("critic0", Dtype::F32, f32_bytes(&l.critics[0])),
            ("critic1", Dtype::F32, f32_bytes(&l.critics[1])),
            ("target0", Dtype::F32, f32_bytes(&l.targets[0])),
            ("target1", Dtype::F32, f32_bytes(&l.targets[1])),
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
pub fn save_actor(actor: &[f32], path: &Path, header: &Header) -> Result<(), AgentError> {
    let mut h = header.clone();
    h.kind = CheckpointKind::Policy;
    checkpoint::write(path, &h, vec![("actor", Dtype::F32, f32_bytes(actor))])
}

/// Saves a hyper-actor: its actor (loadable as a policy like any actor file) and its Adam state.
pub fn save_hyper(h: &HyperActor, path: &Path, header: &Header) -> Result<(), AgentError> {
    let mut hd = header.clone();
    hd.kind = CheckpointKind::Policy;
    hd.updates = h.updates;
    checkpoint::write(
        path,
        &hd,
        vec![
            ("actor", Dtype::F32, f32_bytes(&h.actor)),
            ("adam_actor_m", Dtype::F32, f32_bytes(&h.adam.m)),
            ("adam_actor_v", Dtype::F32, f32_bytes(&h.adam.v)),
            ("adam_steps", Dtype::F64, f64_bytes(&[h.adam.t as f64])),
        ],
    )
}

/// Loads a hyper-actor saved by [`save_hyper`] into `h` (same shape): weights, Adam state, updates.
/// Everything is read and checked first: on an error `h` is left as it was.
pub fn load_hyper_into(path: &Path, h: &mut HyperActor) -> Result<(), AgentError> {
    let ck = Loaded::read(path)?;
    let n = h.actor.len();
    let (actor, m, v) = (ck.f32s_of_len("actor", n)?, ck.f32s_of_len("adam_actor_m", n)?, ck.f32s_of_len("adam_actor_v", n)?);
    let t = ck.counts("adam_steps", 1)?;
    (h.actor, h.adam.m, h.adam.v, h.adam.t, h.updates) = (actor, m, v, t[0], ck.header.updates);
    Ok(())
}

/// Loads a saved SAC agent's networks, entropy state and counters into `sac` (same net_arch).
/// Everything is read and checked first: on an error `sac` is left as it was.
pub fn load_sac_into(ck: &Loaded, sac: &mut Sac) -> Result<(), AgentError> {
    ck.require_kind(CheckpointKind::Sac)?;
    let l = &sac.learner;
    if ck.header.config.net_arch != l.cfg.net_arch {
        return Err(AgentError::checkpoint(
            &ck.path,
            format!("holds networks of net_arch {:?}, this learner's is {:?}", ck.header.config.net_arch, l.cfg.net_arch),
        ));
    }
    let (na, nc) = (l.actor.len(), l.critics[0].len());
    let actor = ck.f32s_of_len("actor", na)?;
    let critics = [ck.f32s_of_len("critic0", nc)?, ck.f32s_of_len("critic1", nc)?];
    let targets = [ck.f32s_of_len("target0", nc)?, ck.f32s_of_len("target1", nc)?];
    let e = ck.f64s("entropy")?;
    if e.len() != 4 || e.iter().any(|x| !x.is_finite()) {
        return Err(AgentError::checkpoint(&ck.path, "tensor 'entropy' must hold 4 finite numbers"));
    }
    let actor_mv = [ck.f32s_of_len("adam_actor_m", na)?, ck.f32s_of_len("adam_actor_v", na)?];
    let critic_mv = [
        [ck.f32s_of_len("adam_critic0_m", nc)?, ck.f32s_of_len("adam_critic0_v", nc)?],
        [ck.f32s_of_len("adam_critic1_m", nc)?, ck.f32s_of_len("adam_critic1_v", nc)?],
    ];
    let t = ck.counts("adam_steps", 3)?;

    let l = &mut sac.learner;
    (l.actor, l.critics, l.targets) = (actor, critics, targets);
    (l.log_alpha, l.alpha_opt.m, l.alpha_opt.v, l.alpha_opt.t) = (e[0], e[1], e[2], e[3] as u64);
    [l.actor_adam.m, l.actor_adam.v] = actor_mv;
    for (adam, [m, v]) in l.critic_adams.iter_mut().zip(critic_mv) {
        (adam.m, adam.v) = (m, v);
    }
    (l.actor_adam.t, l.critic_adams[0].t, l.critic_adams[1].t) = (t[0], t[1], t[2]);
    l.updates = ck.header.updates;
    sac.num_timesteps = ck.header.num_timesteps;
    Ok(())
}
