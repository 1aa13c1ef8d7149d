//! The 39-value observation (docs/reference/metaworld.md, Observation) and its declared bounds, fixed so that every real
//! observation lies inside them (docs/reference/metaworld.md, Observation).

use crate::api::{BoxSpace, Obs, OBS_DIM};
use crate::task::{MOCAP_HIGH, MOCAP_LOW};

/// `_HAND_SPACE` (docs/reference/metaworld.md, Observation): bounds of obs 0-2 and 18-20.
pub const HAND_SPACE_LOW: [f32; 3] = [-0.525, 0.348, -0.0525];
pub const HAND_SPACE_HIGH: [f32; 3] = [0.525, 1.025, 0.7];

/// Bounds of the object point: the table-top region every object point of the four tasks stays in.
const OBJ_LOW: [f32; 3] = [-1.0, -0.5, -0.5];
const OBJ_HIGH: [f32; 3] = [1.0, 1.5, 1.0];

/// One 18-value frame: hand (3), gripper (1), object point (3), quaternion (4), padding (7).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame(pub [f32; 18]);

impl Frame {
    pub fn new(hand: [f64; 3], gripper: f64, obj: [f64; 3], quat: [f64; 4]) -> Self {
        let mut f = [0.0f32; 18];
        for i in 0..3 {
            f[i] = (hand[i] as f32).clamp(HAND_SPACE_LOW[i], HAND_SPACE_HIGH[i]);
            f[4 + i] = (obj[i] as f32).clamp(OBJ_LOW[i], OBJ_HIGH[i]);
        }
        f[3] = gripper as f32;
        for i in 0..4 {
            f[7 + i] = quat[i] as f32;
        }
        Frame(f)
    }
}

/// Assembles an observation: current frame, previous frame, goal (zeros when hidden).
pub fn assemble(current: &Frame, previous: &Frame, goal: Option<[f64; 3]>) -> Obs {
    let mut o = vec![0.0f32; OBS_DIM];
    o[..18].copy_from_slice(&current.0);
    o[18..36].copy_from_slice(&previous.0);
    if let Some(g) = goal {
        for i in 0..3 {
            o[36 + i] = g[i] as f32;
        }
    }
    o
}

/// Declared observation bounds. Unlike Meta-World's, they contain every observation: the goal block
/// has the goal box when the goal is visible (Meta-World declares [0, 0] there), and every bound is
/// finite.
pub fn observation_space(goal_observable: bool) -> BoxSpace {
    let mut low = vec![0.0f32; OBS_DIM];
    let mut high = vec![0.0f32; OBS_DIM];
    for base in [0, 18] {
        for i in 0..3 {
            low[base + i] = HAND_SPACE_LOW[i];
            high[base + i] = HAND_SPACE_HIGH[i];
            low[base + 4 + i] = OBJ_LOW[i];
            high[base + 4 + i] = OBJ_HIGH[i];
        }
        low[base + 3] = -1.0;
        high[base + 3] = 1.0;
        for i in 7..18 {
            low[base + i] = -1.0;
            high[base + i] = 1.0;
        }
    }
    for i in 0..3 {
        if goal_observable {
            low[36 + i] = MOCAP_LOW[i] as f32;
            high[36 + i] = MOCAP_HIGH[i] as f32;
        } else {
            low[36 + i] = -1.0;
            high[36 + i] = 1.0;
        }
    }
    BoxSpace { low, high }
}

/// The action space: [-1, 1]⁴.
pub fn action_space() -> BoxSpace {
    BoxSpace { low: vec![-1.0; 4], high: vec![1.0; 4] }
}
