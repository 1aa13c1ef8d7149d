//! Meta-World v3 reward primitives and the four task rewards, formula for formula
//! (docs/reference/metaworld.md, Rewards; docs/design/rewards.md). Everything here is pure `f64` arithmetic so that it can
//! be unit-tested against reward vectors measured on Meta-World (docs/reference/metaworld.md, Rewards).

use crate::config::Task;

/// Shape of the tolerance function outside its interval; both give 0.1 at one margin.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sigmoid {
    /// σ(u) = 1 / (1 + 9u²)
    LongTail,
    /// σ(u) = 0.1^(u²)
    Gaussian,
}

/// Meta-World's `reward_utils.tolerance` with `value_at_margin = 0.1`:
/// 1 inside `[lo, hi]`; outside, σ(δ / margin) where δ is the distance to the interval
/// (and 0 when `margin == 0`).
pub fn tolerance(x: f64, lo: f64, hi: f64, margin: f64, sigmoid: Sigmoid) -> f64 {
    if lo <= x && x <= hi {
        return 1.0;
    }
    if margin <= 0.0 {
        return 0.0;
    }
    let d = if x < lo { lo - x } else { x - hi } / margin;
    match sigmoid {
        Sigmoid::LongTail => {
            // scale = sqrt(1 / 0.1 - 1) = 3
            let scale = (1.0f64 / 0.1 - 1.0).sqrt();
            1.0 / ((d * scale) * (d * scale) + 1.0)
        }
        Sigmoid::Gaussian => {
            let scale = (-2.0 * 0.1f64.ln()).sqrt();
            (-0.5 * (d * scale) * (d * scale)).exp()
        }
    }
}

/// Hamacher product of two values in [0, 1]: ab / (a + b − ab), and 0 when the denominator is 0.
pub fn hamacher_product(a: f64, b: f64) -> f64 {
    let denominator = a + b - a * b;
    if denominator > 0.0 {
        a * b / denominator
    } else {
        0.0
    }
}

/// Euclidean norm of a 3-vector difference.
pub fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// Per-episode constants of a task's reward (fixed at reset).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RewardConstants {
    /// `_target_pos`, the goal G.
    pub target: [f64; 3],
    /// TCP position right after the reset (c₀).
    pub init_tcp: [f64; 3],
    /// `obj_init_pos`: drawer-close o₀; window tasks W (the window body position); drawer-open P.
    pub obj_init_pos: [f64; 3],
    /// Window tasks: the handle reference point at reset (o₀, `window_handle_pos_init`).
    pub handle_init: [f64; 3],
}

/// The per-step inputs of a reward.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RewardInput {
    /// obs 0-2, the hand body position.
    pub hand: [f64; 3],
    /// obs 3, the gripper opening.
    pub grip_obs: f64,
    /// obs 4-6, the task's object point.
    pub obj: [f64; 3],
    /// The live tool-centre point (midpoint of the fingertips).
    pub tcp: [f64; 3],
    /// The raw 4th action component (before clipping), as Meta-World's rewards see it.
    pub grip_action: f64,
}

/// Meta-World's reward and info fields for one step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MetaWorldReward {
    pub reward: f64,
    pub success: f64,
    pub near_object: f64,
    pub grasp_success: f64,
    pub grasp_reward: f64,
    pub in_place_reward: f64,
    pub obj_to_target: f64,
}

/// Meta-World v3's reward of `task` (docs/reference/metaworld.md, Tasks), with its info fields.
pub fn metaworld_reward(task: Task, k: &RewardConstants, x: &RewardInput) -> MetaWorldReward {
    match task {
        Task::DrawerOpen => drawer_open(k, x),
        Task::DrawerClose => drawer_close(k, x),
        Task::WindowOpen => window(k, x, Sigmoid::LongTail, 0.05),
        Task::WindowClose => window(k, x, Sigmoid::Gaussian, 0.05),
    }
}

/// docs/reference/metaworld.md, Rewards: r = 5 (R_cage + R_open).
fn drawer_open(k: &RewardConstants, x: &RewardInput) -> MetaWorldReward {
    let g = x.hand;
    let h = x.obj;
    let e = dist(h, k.target);
    let r_open = tolerance(e, 0.0, 0.02, 0.2, Sigmoid::LongTail);
    // h₀ = G + (0, maxDist, 0); caging distances weighted by S = diag(3, 3, 1).
    let h0 = [k.target[0], k.target[1] + 0.2, k.target[2]];
    let scaled = |a: [f64; 3], b: [f64; 3]| {
        let d = [3.0 * (a[0] - b[0]), 3.0 * (a[1] - b[1]), a[2] - b[2]];
        (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
    };
    let caging_margin = scaled(h0, k.init_tcp);
    let r_cage = tolerance(scaled(h, g), 0.0, 0.01, caging_margin, Sigmoid::LongTail);
    MetaWorldReward {
        reward: 5.0 * (r_cage + r_open),
        success: f64::from(e <= 0.03),
        near_object: f64::from(dist(h, g) <= 0.03),
        grasp_success: f64::from(x.grip_obs > 0.0),
        grasp_reward: r_cage,
        in_place_reward: r_open,
        obj_to_target: e,
    }
}

/// docs/reference/metaworld.md, Rewards: r = 10 · (1 if d ≤ 0.065 else H(R_reach, R_place)).
fn drawer_close(k: &RewardConstants, x: &RewardInput) -> MetaWorldReward {
    let o = x.obj;
    let c = x.tcp;
    let target_radius = 0.05;
    let d = dist(o, k.target);
    let d0 = dist(k.obj_init_pos, k.target);
    let r_place = tolerance(d, 0.0, target_radius, (d0 - target_radius).abs(), Sigmoid::LongTail);
    let t = dist(o, c);
    let t0 = dist(k.obj_init_pos, k.init_tcp);
    let reach_radius = 0.005;
    let reach = tolerance(t, 0.0, reach_radius, (t0 - reach_radius).abs(), Sigmoid::Gaussian);
    let effort = x.grip_action.clamp(0.0, 1.0); // np.clip(action[-1], 0, 1); actions are finite here
    let r_reach = hamacher_product(reach, effort);
    let success = d <= target_radius + 0.015;
    let reward = if success { 10.0 } else { 10.0 * hamacher_product(r_reach, r_place) };
    MetaWorldReward {
        reward,
        success: f64::from(success),
        near_object: f64::from(t <= 0.01),
        grasp_success: 1.0,
        grasp_reward: r_reach,
        in_place_reward: r_place,
        obj_to_target: d,
    }
}

/// docs/reference/metaworld.md, Rewards: r = 10 · H(R_reach, R_place); the two windows differ only in the reach shape.
fn window(k: &RewardConstants, x: &RewardInput, reach_shape: Sigmoid, target_radius: f64) -> MetaWorldReward {
    let o = x.obj;
    let c = x.tcp;
    let d = (o[0] - k.target[0]).abs();
    // window-open: d₀ uses the window body x (obj_init_pos = W); window-close: the handle's x.
    let d0 = match reach_shape {
        Sigmoid::LongTail => (k.obj_init_pos[0] - k.target[0]).abs(),
        Sigmoid::Gaussian => (k.handle_init[0] - k.target[0]).abs(),
    };
    let r_place = tolerance(d, 0.0, target_radius, (d0 - target_radius).abs(), Sigmoid::LongTail);
    let t = dist(o, c);
    let t0 = dist(k.handle_init, k.init_tcp);
    let reach_radius = 0.02;
    let r_reach = tolerance(t, 0.0, reach_radius, (t0 - reach_radius).abs(), reach_shape);
    MetaWorldReward {
        reward: 10.0 * hamacher_product(r_reach, r_place),
        success: f64::from(d <= target_radius),
        near_object: f64::from(t <= 0.05),
        grasp_success: 1.0,
        grasp_reward: r_reach,
        in_place_reward: r_place,
        obj_to_target: d,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn primitives() {
        assert_eq!(tolerance(0.5, 0.0, 1.0, 0.0, Sigmoid::LongTail), 1.0);
        assert_eq!(tolerance(2.0, 0.0, 1.0, 0.0, Sigmoid::LongTail), 0.0);
        assert!((tolerance(2.0, 0.0, 1.0, 1.0, Sigmoid::LongTail) - 0.1).abs() < 1e-12);
        assert!((tolerance(-1.0, 0.0, 1.0, 1.0, Sigmoid::Gaussian) - 0.1).abs() < 1e-12);
        assert!((tolerance(0.85, 0.0, 0.0, 1.0, Sigmoid::LongTail) - 1.0 / (1.0 + 9.0 * 0.85 * 0.85)).abs() < 1e-12);
        assert_eq!(hamacher_product(0.3, 0.0), 0.0);
        assert!((hamacher_product(0.3, 1.0) - 0.3).abs() < 1e-15);
        assert_eq!(hamacher_product(0.0, 0.0), 0.0);
    }
}
