//! The module decomposition of every task (HASAC's "reach" and "pull-lever") and the dense module
//! rewards (docs/rewards.md has the formulas).
//!
//! * reach point r = o + Δ_task, where o is the object point (obs 4-6) and Δ_task the hand pose the
//!   Meta-World scripted controller takes before it pulls or pushes ([`Task::handle_pose_offset`]).
//! * R_reach = T(‖hand − r‖; [0, 0.02], m_reach, long-tail), m_reach = ‖hand₀ − r₀‖ − 0.02 measured
//!   from the task's nominal start.
//! * R_pull = T(q; I_success, m_pull, long-tail): q is the slide joint, I_success the task's success
//!   interval in joint terms, m_pull the distance from the initial slide position to I_success.
//! * modular reward (full task) = 10 · ½ R_reach in the reach stage, 10 · (½ + ½ R_pull) in the
//!   pull-lever stage; the pull-lever stage holds when the reach succeeds or the joint has moved
//!   ≥ 1 cm toward I_success. Every pull-lever-stage value (> 5, since R_pull > 0) exceeds every
//!   reach-stage value (< 5, since R_reach < 1 until the reach succeeds), so the reward is monotone
//!   across stages.

use crate::config::{Module, Task};
use crate::reward::{dist, tolerance, Sigmoid};

/// Distance (m) within which the hand counts as at the handle pose.
pub const REACH_TOLERANCE: f64 = 0.02;
/// Joint progress (m) toward the success interval that switches the full task to the pull-lever stage.
pub const ENGAGE_PROGRESS: f64 = 0.01;

/// Per-episode constants of the module rewards.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModuleConstants {
    pub reach_margin: f64,
    pub pull_margin: f64,
}

/// Distance from `q` to the interval `[lo, hi]`.
fn interval_distance(q: f64, [lo, hi]: [f64; 2]) -> f64 {
    if q < lo {
        lo - q
    } else if q > hi {
        q - hi
    } else {
        0.0
    }
}

impl ModuleConstants {
    /// Constants for `task` with the object point `obj0` at reset; margins are measured from the
    /// task's nominal start (hand at rest below `hand_init`), whichever module the episode starts in.
    pub fn new(task: Task, nominal_hand0: [f64; 3], obj0: [f64; 3]) -> Self {
        let r0 = reach_point(task, obj0);
        Self {
            reach_margin: (dist(nominal_hand0, r0) - REACH_TOLERANCE).max(0.05),
            pull_margin: interval_distance(task.initial_slide(), task.success_interval()),
        }
    }
}

/// The hand position at which the handle can be worked: r = o + Δ_task.
pub fn reach_point(task: Task, obj: [f64; 3]) -> [f64; 3] {
    let d = task.handle_pose_offset();
    [obj[0] + d[0], obj[1] + d[1], obj[2] + d[2]]
}

/// Module quantities of one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModuleRewards {
    pub reach_reward: f64,
    pub reach_success: bool,
    pub pull_reward: f64,
    pub pull_success: bool,
    /// Stage of the full task: pull-lever once the handle is reached or the joint has moved.
    pub stage: Module,
}

impl ModuleRewards {
    /// Computes the module rewards from the hand position, object point and slide position.
    pub fn compute(task: Task, k: &ModuleConstants, hand: [f64; 3], obj: [f64; 3], q: f64) -> Self {
        let d_reach = dist(hand, reach_point(task, obj));
        let reach_reward = tolerance(d_reach, 0.0, REACH_TOLERANCE, k.reach_margin, Sigmoid::LongTail);
        let interval = task.success_interval();
        let [lo, hi] = interval;
        let pull_reward = tolerance(q, lo, hi, k.pull_margin, Sigmoid::LongTail);
        let reach_success = d_reach <= REACH_TOLERANCE;
        let progress = k.pull_margin - interval_distance(q, interval);
        let stage = if reach_success || progress >= ENGAGE_PROGRESS { Module::PullLever } else { Module::Reach };
        Self { reach_reward, reach_success, pull_reward, pull_success: lo <= q && q <= hi, stage }
    }

    /// The staged "modular" reward of the full task, in [0, 10].
    pub fn modular_reward(&self) -> f64 {
        match self.stage {
            Module::Reach => 10.0 * 0.5 * self.reach_reward,
            Module::PullLever => 10.0 * (0.5 + 0.5 * self.pull_reward),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn module_rewards_are_bounded_and_staged_monotone() {
        for task in Task::ALL {
            let v = task.task_vector_box().0;
            let obj0 = task.object_point(v, task.initial_slide());
            let hand0 = task.hand_init();
            let k = ModuleConstants::new(task, hand0, obj0);
            // At the nominal start: reach reward 0.1 (one margin away), pull reward 0.1.
            let m = ModuleRewards::compute(task, &k, hand0, obj0, task.initial_slide());
            assert!((m.reach_reward - 0.1).abs() < 1e-9 || k.reach_margin == 0.05, "{task}: {m:?}");
            assert!((m.pull_reward - 0.1).abs() < 1e-9, "{task}: {m:?}");
            assert_eq!(m.stage, Module::Reach);
            // At the handle: reach success, pull stage, reward above any reach-stage value.
            let r = reach_point(task, obj0);
            let m2 = ModuleRewards::compute(task, &k, r, obj0, task.initial_slide());
            assert!(m2.reach_success && m2.stage == Module::PullLever);
            assert!(m2.modular_reward() > 5.0 && m.modular_reward() < 5.0);
            // Inside the success interval: pull reward 1 and modular reward 10.
            let [lo, hi] = task.success_interval();
            let q = if lo.is_finite() { lo } else { hi };
            let m3 = ModuleRewards::compute(task, &k, r, obj0, q);
            assert!(m3.pull_success && m3.pull_reward == 1.0 && m3.modular_reward() == 10.0);
        }
    }
}
