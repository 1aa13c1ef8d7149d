//! What the learning tests share (`learning.rs`, in `make test`, and `learning_seeds.rs`, `make test-learning`): a SAC
//! run on a module with the studies' settings and the reach pilot's evaluation, and its success curve.
// Each test binary uses a part of it.
#![allow(dead_code)]

use rapierworld_agents::{train, Algorithm, SacConfig, TrainSpec};
use rapierworld_env::{FingerModel, ModuleVersion};

pub const EVAL_EVERY: u64 = 5000;

/// The finger model and module version a run is on.
pub type Defs = (FingerModel, ModuleVersion);
/// The defaults: the compliant model and module version v3.
pub const DEFAULTS: Defs = (FingerModel::Compliant, ModuleVersion::V3);

/// Success rate at each evaluation (step, rate) of a SAC run on a module with the studies' settings, on the finger
/// model and module version `defs`.
pub fn learn_on(defs: Defs, task: &str, module: &str, steps: u64, eval_every: u64, seed: u64) -> Vec<(u64, f64)> {
    let (fingers, version) = defs;
    let name = format!("rw-learning-{task}-{module}-{seed}-{}-{}-{}", fingers.name(), version.name(), std::process::id());
    let out = std::env::temp_dir().join(name);
    let _ = std::fs::remove_dir_all(&out);
    let mut spec = TrainSpec::new(Algorithm::Sac, task, steps, seed, &out).with_fingers(fingers).with_module_version(version);
    spec.module = Some(module.into());
    spec.sac = Some(SacConfig { net_arch: vec![64, 64], learning_starts: 1000, ..SacConfig::default() });
    spec.eval_every = eval_every;
    spec.eval_episodes = 20;
    spec.checkpoint_every = steps;
    spec.progress = false;
    let s = train(&spec).unwrap();
    let _ = std::fs::remove_dir_all(&out);
    s.phases[0].evals.iter().map(|(step, e)| (*step, e.success_rate)).collect()
}

/// The highest success rate of any evaluation after the untrained one.
pub fn best_success(curve: &[(u64, f64)]) -> f64 {
    curve.iter().skip(1).map(|(_, s)| *s).fold(0.0, f64::max)
}

/// The first evaluation step with success ≥ 0.9.
pub fn first_solved(curve: &[(u64, f64)]) -> Option<u64> {
    curve.iter().find(|(_, s)| *s >= 0.9).map(|(step, _)| *step)
}
