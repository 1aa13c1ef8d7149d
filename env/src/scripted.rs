//! Meta-World's scripted controllers for the four tasks (docs/reference/metaworld.md, Scripted policies, `metaworld.policies`), reading
//! only the observation, plus a "reach" controller per task that stops at the handle pose.
//! Each returns the raw action Δ = K (p − h) with a fixed gripper effort; the env clips it.

use crate::config::{ModuleVersion, Task};
use crate::modules::reach_point;

fn v(o: &[f32], i: usize) -> [f64; 3] {
    [o[i] as f64, o[i + 1] as f64, o[i + 2] as f64]
}

fn norm_xy(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
}

fn add(a: [f64; 3], d: [f64; 3]) -> [f64; 3] {
    [a[0] + d[0], a[1] + d[1], a[2] + d[2]]
}

fn act(h: [f64; 3], p: [f64; 3], k: f64, grip: f64) -> [f32; 4] {
    [(k * (p[0] - h[0])) as f32, (k * (p[1] - h[1])) as f32, (k * (p[2] - h[2])) as f32, grip as f32]
}

/// Meta-World's scripted policy for `task` (docs/reference/metaworld.md, Scripted policies), from an observation (obs 0-2 hand, 4-6 object).
pub fn scripted_action(task: Task, obs: &[f32]) -> [f32; 4] {
    let h = v(obs, 0);
    let o = v(obs, 4);
    match task {
        Task::DrawerOpen => {
            let o2 = add(o, [0.0, 0.0, -0.02]);
            if norm_xy(h, o2) > 0.06 {
                act(h, add(o2, [0.0, 0.0, 0.3]), 4.0, -1.0)
            } else if (h[2] - o2[2]).abs() > 0.04 {
                act(h, o2, 4.0, -1.0)
            } else {
                act(h, add(o2, [0.0, -0.06, 0.0]), 50.0, -1.0)
            }
        }
        Task::DrawerClose => {
            let o2 = add(o, [0.0, 0.0, -0.02]);
            let p = if h[1] > o2[1] {
                if h[2] < o2[2] + 0.23 {
                    [h[0], h[1], o2[2] + 0.5]
                } else {
                    add(o2, [0.0, -0.075, 0.23])
                }
            } else if (h[2] - o2[2]).abs() > 0.04 {
                add(o2, [0.0, -0.075, 0.0])
            } else {
                o2
            };
            act(h, p, 25.0, 1.0)
        }
        Task::WindowOpen | Task::WindowClose => {
            let (dx, lift, push) = if task == Task::WindowOpen { (-0.03, 0.3, 0.1) } else { (0.03, 0.25, -0.1) };
            let w = add(o, [dx, -0.03, -0.08]);
            let p = if norm_xy(h, w) > 0.04 {
                add(w, [0.0, 0.0, lift])
            } else if (h[2] - w[2]).abs() > 0.02 {
                w
            } else {
                add(w, [push, 0.0, 0.0])
            };
            act(h, p, 25.0, 1.0)
        }
    }
}

/// A controller for the "reach" module of module version `version`: approaches the reach point from
/// above (as the task policy does) and holds it, with the task's gripper effort.
pub fn scripted_reach_action(task: Task, version: ModuleVersion, obs: &[f32]) -> [f32; 4] {
    let h = v(obs, 0);
    let r = reach_point(task, version, v(obs, 4));
    let grip = task.gripper_effort();
    // drawer-close approaches from the robot side: come down in front of the handle.
    let far = norm_xy(h, r) > 0.02;
    if far && h[2] < r[2] + 0.12 && (task != Task::DrawerClose || h[1] > r[1] + 0.01) {
        act(h, [h[0], h[1], r[2] + 0.2], 10.0, grip)
    } else if far {
        act(h, [r[0], r[1], r[2] + 0.15], 10.0, grip)
    } else {
        act(h, r, 10.0, grip)
    }
}

/// The scripted controller for an environment of `task` with `module` in module version `version`: the
/// reach controller for the "reach" module, Meta-World's task controller otherwise (it also solves "pull-lever").
pub fn scripted_policy(task: Task, module: Option<crate::Module>, version: ModuleVersion, obs: &[f32]) -> [f32; 4] {
    match module {
        Some(crate::Module::Reach) => scripted_reach_action(task, version, obs),
        _ => scripted_action(task, obs),
    }
}
