//! The module decomposition of every task (HASAC's "reach" and "pull-lever") and the dense module
//! rewards (docs/design/rewards.md has the formulas).
//!
//! * reach point r = o + Δ_task, where o is the object point (obs 4-6) and Δ_task the hand pose the
//!   Meta-World scripted controller takes before it pulls or pushes ([`Task::handle_pose_offset`]),
//!   except drawer-open: the pre-grasp pose 20 cm above it (5 cm in module version 4), and from module version 2 on
//!   ([`ModuleVersion`]) window-close: 4 cm below it ([`Task::reach_pose_offset`]).
//! * R_reach = T(‖hand − r‖; [0, 0], m_reach, long-tail) (in [0, 1]), success ‖hand − r‖ ≤ 0.05,
//!   Meta-World reach-v3's radius. m_reach = max(‖hand₀ − r₀‖, 0.05) measured from the task's nominal
//!   start (so the term is 0.1 there). The term peaks at r itself, so it still pulls the hand
//!   toward r inside the success ball: a term flat over the ball (Meta-World's) left SAC hovering
//!   at its edge, a 2 cm ball with a +1 bonus (the previous definition) was rarely entered
//!   (docs/design/rewards.md, "Why this reach").
//! * the reach module's gripper: in version 2 the env holds it in the task's state (closed, drawer-open
//!   open: [`Task::gripper_effort`]) whatever a₄ says, the state the pull-lever module starts in; in
//!   version 1 a₄ drives it as in the task.
//! * the pull-lever module starts where reach ends: anywhere in the reach success ball around r
//!   where the gripper touches nothing (drawn at reset), with the fingers as the task's scripted
//!   policy holds them. Its job is to take the hand from r to the handle pose
//!   h = o + [`Task::handle_pose_offset`] and work the joint. For every task but drawer-open (and
//!   version 2's window-close) r = h; drawer-open's r is 20 cm above h (5 cm in version 4; window-close's 4 cm
//!   below), so the move onto the handle belongs to pull-lever.
//! * R_joint = T(q; I_success, m_pull, long-tail): q is the slide joint, I_success the task's success
//!   interval in joint terms, m_pull the distance from the initial slide position to I_success.
//! * R_pull (the pull-lever module's reward, in [0, 1]) = R_joint where r = h. Where r ≠ h
//!   (drawer-open, version 2's window-close) it is staged like the modular mode: ½ T(‖hand − h‖; [0, 0], ‖r₀ − h₀‖, LT) until
//!   the stage is engaged (below), ½ + ½ R_joint after, so the descent is rewarded and every engaged
//!   value exceeds every descent value.
//! * modular reward (full task) = 10 · ½ T(‖hand − h‖; [0, 0], m_h, LT) in the reach stage,
//!   10 · (½ + ½ R_joint) in the pull-lever stage; the pull-lever stage holds when the hand is within
//!   2 cm of the handle pose h or the joint has moved ≥ 1 cm toward I_success. Every pull-lever-stage
//!   value (> 5, since R_pull > 0) exceeds every reach-stage value (< 5), so the reward is monotone
//!   across stages. (It leads to h, not to drawer-open's pre-grasp pose: the full task includes the
//!   descent.)

use crate::config::{Module, ModuleVersion, Task};
use crate::reward::{dist, tolerance, Sigmoid};

/// Radius (m) of the reach module's success ball around the reach point: Meta-World reach-v3's
/// `_TARGET_RADIUS` (docs/reference/metaworld.md, Rewards).
pub const REACH_SUCCESS_RADIUS: f64 = 0.05;
/// Distance (m) within which the hand counts as at the handle pose (the full task's and drawer-open
/// pull-lever's stage switch: the fingers must be around the handle to work it).
pub const HANDLE_TOLERANCE: f64 = 0.02;
/// Joint progress (m) toward the success interval that switches the full task to the pull-lever stage.
pub const ENGAGE_PROGRESS: f64 = 0.01;

/// Per-episode constants of the module rewards.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModuleConstants {
    /// Margin of the reach reward, ‖hand₀ − r₀‖ (at least the success radius): 0.1 at the start.
    pub reach_margin: f64,
    /// Margin of the modular mode's approach term (distance from the nominal start to the handle pose).
    pub handle_margin: f64,
    pub pull_margin: f64,
    /// Margin of the pull-lever module's descent term, ‖r₀ − h₀‖ (0 where the reach point is the
    /// handle pose: no descent, R_pull = R_joint).
    pub descent_margin: f64,
    /// The reach point's offset from the object point, Δ_task of the env's module version.
    pub reach_offset: [f64; 3],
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
    pub fn new(task: Task, version: ModuleVersion, nominal_hand0: [f64; 3], obj0: [f64; 3]) -> Self {
        let reach_offset = task.reach_pose_offset(version);
        let r0 = offset(obj0, reach_offset);
        Self {
            reach_margin: dist(nominal_hand0, r0).max(REACH_SUCCESS_RADIUS),
            handle_margin: dist(nominal_hand0, handle_pose(task, obj0)).max(0.05),
            pull_margin: interval_distance(task.initial_slide(), task.success_interval()),
            descent_margin: dist(r0, handle_pose(task, obj0)),
            reach_offset,
        }
    }
}

/// The "reach" module's target in module version `version`: r = o + Δ_task (the handle pose; drawer-open's
/// pre-grasp pose; from `V2` on window-close's 4 cm lower).
pub fn reach_point(task: Task, version: ModuleVersion, obj: [f64; 3]) -> [f64; 3] {
    offset(obj, task.reach_pose_offset(version))
}

/// The hand position at which the handle can be worked (where the pull-lever module starts).
pub fn handle_pose(task: Task, obj: [f64; 3]) -> [f64; 3] {
    offset(obj, task.handle_pose_offset())
}

fn offset(p: [f64; 3], d: [f64; 3]) -> [f64; 3] {
    [p[0] + d[0], p[1] + d[1], p[2] + d[2]]
}

/// Module quantities of one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModuleRewards {
    pub reach_reward: f64,
    pub reach_success: bool,
    /// R_joint: progress of the joint toward the success interval, in [0, 1].
    pub joint_reward: f64,
    /// R_pull: the pull-lever module's reward, in [0, 1] (R_joint where there is no descent).
    pub pull_reward: f64,
    pub pull_success: bool,
    /// Stage of the full task: pull-lever once the hand is at the handle pose or the joint has moved.
    pub stage: Module,
    /// The modular mode's reach-stage term T(‖hand − h‖; [0, 0], m_h, LT), h the handle pose (equal
    /// to the reach module's shaping term where r = h, i.e. except drawer-open and version 2's window-close).
    pub approach_reward: f64,
}

impl ModuleRewards {
    /// Computes the module rewards from the hand position, object point and slide position.
    pub fn compute(task: Task, k: &ModuleConstants, hand: [f64; 3], obj: [f64; 3], q: f64) -> Self {
        let d_reach = dist(hand, offset(obj, k.reach_offset));
        let reach_success = d_reach <= REACH_SUCCESS_RADIUS;
        let reach_reward = tolerance(d_reach, 0.0, 0.0, k.reach_margin, Sigmoid::LongTail);
        let interval = task.success_interval();
        let [lo, hi] = interval;
        let joint_reward = tolerance(q, lo, hi, k.pull_margin, Sigmoid::LongTail);
        let progress = k.pull_margin - interval_distance(q, interval);
        let d_handle = dist(hand, handle_pose(task, obj));
        let approach_reward = tolerance(d_handle, 0.0, 0.0, k.handle_margin, Sigmoid::LongTail);
        let engaged = d_handle <= HANDLE_TOLERANCE || progress >= ENGAGE_PROGRESS;
        let stage = if engaged { Module::PullLever } else { Module::Reach };
        let pull_reward = if k.descent_margin == 0.0 {
            joint_reward
        } else if engaged {
            0.5 + 0.5 * joint_reward
        } else {
            0.5 * tolerance(d_handle, 0.0, 0.0, k.descent_margin, Sigmoid::LongTail)
        };
        let pull_success = lo <= q && q <= hi;
        Self { reach_reward, reach_success, joint_reward, pull_reward, pull_success, stage, approach_reward }
    }

    /// The staged "modular" reward of the full task, in [0, 10]: the reach stage leads to the handle
    /// pose (through drawer-open's pre-grasp pose or not), its term is below 1 until the hand is there.
    pub fn modular_reward(&self) -> f64 {
        match self.stage {
            Module::Reach => 10.0 * 0.5 * self.approach_reward,
            Module::PullLever => 10.0 * (0.5 + 0.5 * self.joint_reward),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn module_rewards_are_bounded_and_staged_monotone() {
        for (task, version) in Task::ALL.into_iter().flat_map(|t| ModuleVersion::ALL.map(|v| (t, v))) {
            let v = task.task_vector_box().0;
            let obj0 = task.object_point(v, task.initial_slide());
            let hand0 = task.hand_init();
            let k = ModuleConstants::new(task, version, hand0, obj0);
            // At the nominal start: reach reward 0.1 (one margin away), pull reward 0.1.
            let m = ModuleRewards::compute(task, &k, hand0, obj0, task.initial_slide());
            assert!((m.reach_reward - 0.1).abs() < 1e-9, "{task} {version:?}: {m:?}");
            assert!(!m.reach_success, "{task}: {m:?}");
            assert!((m.joint_reward - 0.1).abs() < 1e-9, "{task}: {m:?}");
            assert_eq!(m.stage, Module::Reach);
            // At the reach point: reach success; at the handle pose (the same point except in drawer-open and V2-V4's
            // window-close): pull stage, reward above any reach-stage value.
            let r = reach_point(task, version, obj0);
            let h = handle_pose(task, obj0);
            let descent = dist(r, h);
            let expected_descent = match (task, version) {
                (Task::DrawerOpen, v) if v.lowers_drawer_open_reach() => 0.05,
                (Task::DrawerOpen, _) => 0.2,
                (Task::WindowClose, v) if v.lowers_window_close_reach() => 0.04,
                _ => 0.0,
            };
            assert!((descent - expected_descent).abs() < 1e-9, "{task} {version:?}: ‖r − h‖ = {descent}");
            let m2 = ModuleRewards::compute(task, &k, r, obj0, task.initial_slide());
            assert!(m2.reach_success);
            assert_eq!(m2.stage == Module::PullLever, descent == 0.0, "{task} {version:?}");
            let mh = ModuleRewards::compute(task, &k, h, obj0, task.initial_slide());
            assert!(mh.stage == Module::PullLever && mh.modular_reward() > 5.0 && m.modular_reward() < 5.0);
            assert_eq!(m2.reach_reward, 1.0, "{task}");
            // Rising toward r inside the 5 cm success ball too, continuous at its edge (no bonus).
            let at = |dz: f64| ModuleRewards::compute(task, &k, [r[0], r[1], r[2] + dz], obj0, task.initial_slide());
            assert!(at(0.01).reach_reward > at(0.03).reach_reward && at(0.03).reach_reward > at(0.0499).reach_reward);
            assert!(at(0.0499).reach_success && !at(0.0501).reach_success);
            assert!((at(0.0499).reach_reward - at(0.0501).reach_reward).abs() < 5e-3, "no step at the edge");
            assert!(at(0.06).reach_reward > at(0.08).reach_reward);
            // Inside the success interval: pull reward 1 and modular reward 10.
            let [lo, hi] = task.success_interval();
            let q = if lo.is_finite() { lo } else { hi };
            let m3 = ModuleRewards::compute(task, &k, h, obj0, q);
            assert!(m3.pull_success && m3.pull_reward == 1.0 && m3.modular_reward() == 10.0);
            // The pull-lever module at its start (the reach point): R_joint where r = h; where r ≠ h the descent
            // term ½ T(‖r − h‖ = margin) = 0.05, rising on the way down, below every engaged value.
            let start = ModuleRewards::compute(task, &k, r, obj0, task.initial_slide());
            assert!((k.descent_margin - descent).abs() < 1e-12, "{k:?}");
            if descent > 0.0 {
                assert!((start.pull_reward - 0.05).abs() < 1e-9, "{start:?}");
                // a quarter of the way down (3 cm from h in window-close: outside the 2 cm that engages)
                let quarter = [0, 1, 2].map(|i| r[i] + 0.25 * (h[i] - r[i]));
                let half = ModuleRewards::compute(task, &k, quarter, obj0, task.initial_slide());
                assert!(half.pull_reward > start.pull_reward && half.pull_reward < 0.5, "{half:?}");
                assert!((mh.pull_reward - (0.5 + 0.5 * mh.joint_reward)).abs() < 1e-12);
            } else {
                assert_eq!(start.pull_reward, start.joint_reward);
            }
        }
    }
}
