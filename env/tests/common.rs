#![allow(dead_code)]
use rapierworld_env::{Env, EnvConfig, Module, RapierWorldEnv, Step, Task};

pub const TASKS: [Task; 4] = [Task::DrawerOpen, Task::DrawerClose, Task::WindowOpen, Task::WindowClose];

pub fn env(task: Task, module: Option<Module>) -> RapierWorldEnv {
    EnvConfig::for_task(task).module(module).build().expect("valid config")
}

/// The scripted action appropriate for `module` (the task policy for the full task and pull-lever).
pub fn controller(task: Task, module: Option<Module>, obs: &[f32]) -> [f32; 4] {
    rapierworld_env::scripted_policy(task, module, obs)
}

/// Runs a whole scripted episode; returns the steps.
pub fn scripted_episode(env: &mut RapierWorldEnv, seed: u64) -> Vec<Step> {
    let task = env.config().task;
    let module = env.config().module;
    let mut obs = env.reset(Some(seed)).unwrap();
    let mut out = vec![];
    loop {
        let s = env.step(&controller(task, module, &obs)).unwrap();
        obs = s.obs.clone();
        let end = s.truncated || s.terminated;
        out.push(s);
        if end {
            return out;
        }
    }
}
