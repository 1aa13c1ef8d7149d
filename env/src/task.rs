//! Per-task facts: reset sampling box, initial joint state, target, the observed object point and
//! the success test (docs/reference/metaworld.md, Tasks). Every Meta-World number of a task lives here.

use crate::config::{ModuleVersion, Task};
use crate::scene::Articulation;

/// Mocap box = hand box of all four tasks (docs/reference/metaworld.md, Action).
pub const MOCAP_LOW: [f64; 3] = [-0.5, 0.40, 0.05];
pub const MOCAP_HIGH: [f64; 3] = [0.5, 1.0, 0.5];
/// Hand translation per unit action per env step, m (docs/reference/metaworld.md, Simulation).
pub const ACTION_SCALE: f64 = 0.01;

impl Task {
    /// `hand_init_pos` (docs/reference/metaworld.md, Tasks).
    pub fn hand_init(self) -> [f64; 3] {
        if self.is_drawer() {
            [0.0, 0.6, 0.2]
        } else {
            [0.0, 0.4, 0.2]
        }
    }

    /// The random reset box (`obj_low`, `obj_high`) of the task vector (docs/reference/metaworld.md, Tasks).
    pub fn task_vector_box(self) -> ([f64; 3], [f64; 3]) {
        match self {
            Task::DrawerOpen | Task::DrawerClose => ([-0.1, 0.9, 0.0], [0.1, 0.9, 0.0]),
            Task::WindowOpen => ([-0.1, 0.7, 0.16], [0.1, 0.9, 0.16]),
            Task::WindowClose => ([0.0, 0.75, 0.2], [0.0, 0.9, 0.2]),
        }
    }

    /// The articulated object placed at the task vector (drawer body P or window body W).
    pub fn articulation(self, v: [f64; 3]) -> Articulation {
        if self.is_drawer() {
            Articulation::Drawer { p: v }
        } else {
            Articulation::Window { w: v }
        }
    }

    /// Slide position at reset: q_d = 0 / −0.15, q_w = 0 / 0.2 (docs/reference/metaworld.md, Tasks).
    pub fn initial_slide(self) -> f64 {
        match self {
            Task::DrawerOpen | Task::WindowOpen => 0.0,
            Task::DrawerClose => -0.15,
            Task::WindowClose => 0.2,
        }
    }

    /// The goal G for task vector v (docs/reference/metaworld.md, Tasks).
    pub fn target(self, v: [f64; 3]) -> [f64; 3] {
        match self {
            Task::DrawerOpen => [v[0], v[1] - 0.36, v[2] + 0.09],
            Task::DrawerClose => [v[0], v[1] - 0.16, v[2] + 0.09],
            Task::WindowOpen => [v[0] + 0.2, v[1], v[2]],
            Task::WindowClose => v,
        }
    }

    /// The observed object point (obs 4-6) for task vector v and slide position q (docs/reference/metaworld.md, Tasks).
    pub fn object_point(self, v: [f64; 3], q: f64) -> [f64; 3] {
        match self {
            Task::DrawerOpen => [v[0], v[1] - 0.17 + q, v[2] + 0.09],
            Task::DrawerClose => [v[0], v[1] - 0.17 + q, v[2] + 0.14],
            Task::WindowOpen => [v[0] + q - 0.04, v[1] - 0.095, v[2]],
            Task::WindowClose => [v[0] + q + 0.01, v[1] - 0.095, v[2]],
        }
    }

    /// The object quaternion slot (obs 7-10): drawer-open reports the drawer's (1, 0, 0, 0), the
    /// others (0, 0, 0, 0) (docs/reference/metaworld.md, Observation, kept for layout compatibility).
    pub fn object_quat(self) -> [f64; 4] {
        if self == Task::DrawerOpen {
            [1.0, 0.0, 0.0, 0.0]
        } else {
            [0.0; 4]
        }
    }

    /// `obj_init_pos` as the reward uses it: drawer-close o₀, window tasks W, drawer-open P.
    pub fn obj_init_pos(self, v: [f64; 3]) -> [f64; 3] {
        match self {
            Task::DrawerClose => self.object_point(v, self.initial_slide()),
            _ => v,
        }
    }

    /// The window handle reference at reset (o₀): window-open W + (−0.04, −0.095, 0),
    /// window-close W + (0.21, −0.095, 0). Drawer tasks: the object point at reset.
    pub fn handle_init(self, v: [f64; 3]) -> [f64; 3] {
        self.object_point(v, self.initial_slide())
    }

    /// Interval of slide positions in which the task counts as solved (docs/reference/metaworld.md, Tasks, "success in joint
    /// terms"), with infinite ends where the test is one-sided.
    pub fn success_interval(self) -> [f64; 2] {
        match self {
            Task::DrawerOpen => [-0.22, -0.16],
            Task::DrawerClose => [-(0.065f64 * 0.065 - 0.05 * 0.05).sqrt() + 0.01, f64::INFINITY],
            Task::WindowOpen => [0.19, f64::INFINITY],
            Task::WindowClose => [f64::NEG_INFINITY, 0.04],
        }
    }

    /// The gripper effort the task is solved with (the scripted controllers' constant):
    /// drawer-open hooks the handle with open fingers, the others push with closed ones.
    pub fn gripper_effort(self) -> f64 {
        if self == Task::DrawerOpen {
            -1.0
        } else {
            1.0
        }
    }

    /// Where the hand body must be relative to the object point to work the handle: the pose the
    /// Meta-World scripted controller reaches before it starts to pull/push (docs/reference/metaworld.md, Scripted policies).
    pub fn handle_pose_offset(self) -> [f64; 3] {
        match self {
            Task::DrawerOpen => [0.0, 0.0, -0.02],
            Task::DrawerClose => [0.0, -0.075, -0.02],
            Task::WindowOpen => [-0.03, -0.03, -0.08],
            Task::WindowClose => [0.03, -0.03, -0.08],
        }
    }

    /// The "reach" module's target relative to the object point. The handle pose itself, except for
    /// drawer-open: there it is the pre-grasp pose 20 cm above the handle pose (hand z = o_z + 0.18),
    /// where the fingertips (4.5 cm below the hand) are 5.7 cm above the case top (z = 0.168). The handle
    /// pose puts the open fingers on both sides of the handle bar, which can only be entered from
    /// above, and its back finger 1.7 cm from the case front (a hand that overshoots by that in y
    /// jams there); SAC does not learn it (docs/reference/agents.md, "Learning"). Meta-World's scripted
    /// drawer-open policy also first goes above the handle (30 cm), then descends.
    ///
    /// [`ModuleVersion::V4`] lowers drawer-open's to 5 cm above the handle pose (hand z = o_z + 0.03, where the
    /// fingertips are 1.5 cm below the object point, so a hand over the handle has the bar between its open fingers).
    /// From 20 cm above, pull-lever must descend onto a bar that can only be entered from above before any joint
    /// reward comes, and SAC does not learn it in 50 000 steps; from 5 cm it learns it in 10 000, and the reach module
    /// to the lower point is learned as well (docs/design/rewards.md, "Module versions").
    ///
    /// [`ModuleVersion::V2`] and later lower window-close's by 4 cm (r = o + (0.03, −0.03, −0.12)): window-close's window
    /// stands 4 cm higher than window-open's (W_z 0.20 against 0.16), so its handle pose is 7.4 cm above the lowest
    /// hand position the mocap box allows (z 0.046), where policies that lose the reach park the hand, against
    /// window-open's 3.4 cm, inside the 5 cm success ball. Lowered, it is at window-open's height, and the gripper
    /// base still covers the grip bar's lower 2.6 cm (docs/design/rewards.md, "Window-close's reach point at
    /// window-open's height").
    pub fn reach_pose_offset(self, version: ModuleVersion) -> [f64; 3] {
        match (self, version) {
            (Task::DrawerOpen, v) if v.lowers_drawer_open_reach() => [0.0, 0.0, 0.03],
            (Task::DrawerOpen, _) => [0.0, 0.0, 0.18],
            (Task::WindowClose, v) if v.lowers_window_close_reach() => [0.03, -0.03, -0.12],
            _ => self.handle_pose_offset(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derived_points_match_metaworlds_reset_observations() {
        // Task 42 of MT1 seed 0 (reset observations read from Meta-World; docs/reference/metaworld.md, Tasks).
        let px = -0.083316;
        let v = [px, 0.9, 0.0];
        let o = Task::DrawerOpen.object_point(v, 0.0);
        assert!((o[1] - 0.73).abs() < 1e-12 && (o[2] - 0.09).abs() < 1e-12);
        assert_eq!(Task::DrawerOpen.target(v)[1], 0.9 - 0.36);
        let o = Task::DrawerClose.object_point(v, -0.15);
        assert!((o[1] - 0.58).abs() < 1e-12 && (o[2] - 0.14).abs() < 1e-12);
        let w = [-0.083316, 0.810438, 0.16];
        let o = Task::WindowOpen.object_point(w, 0.0);
        assert!((o[0] - -0.123316).abs() < 1e-9 && (o[1] - 0.715438).abs() < 1e-9);
        let w = [0.0, 0.832829, 0.2];
        assert!((Task::WindowClose.handle_init(w)[0] - 0.21).abs() < 1e-12);
        // success in joint terms: drawer-close q_d >= -0.031533
        assert!((Task::DrawerClose.success_interval()[0] + 0.031533).abs() < 1e-6);
    }
}
