#![allow(dead_code)]
use rapierworld_env::{scripted_policy, Env, EnvConfig, Module, ModuleVersion, RapierWorldEnv, Step, Task};

pub const TASKS: [Task; 4] = [Task::DrawerOpen, Task::DrawerClose, Task::WindowOpen, Task::WindowClose];

pub fn env(task: Task, module: Option<Module>) -> RapierWorldEnv {
    EnvConfig::for_task(task).module(module).build().expect("valid config")
}

/// [`env`] with the module version `version`.
pub fn versioned_env(task: Task, module: Option<Module>, version: ModuleVersion) -> RapierWorldEnv {
    EnvConfig::for_task(task).module(module).module_version(version).build().expect("valid config")
}

/// The scripted action appropriate for `module` of the default module version, [`env`]'s (the task policy for the
/// full task and pull-lever).
pub fn controller(task: Task, module: Option<Module>, obs: &[f32]) -> [f32; 4] {
    scripted_policy(task, module, ModuleVersion::default(), obs)
}

/// Runs a whole scripted episode; returns the steps.
pub fn scripted_episode(env: &mut RapierWorldEnv, seed: u64) -> Vec<Step> {
    let (task, module, version) = (env.config().task, env.config().module, env.config().module_version);
    let mut obs = env.reset(Some(seed)).unwrap();
    let mut out = vec![];
    loop {
        let s = env.step(&scripted_policy(task, module, version, &obs)).unwrap();
        obs = s.obs.clone();
        let end = s.truncated || s.terminated;
        out.push(s);
        if end {
            return out;
        }
    }
}
