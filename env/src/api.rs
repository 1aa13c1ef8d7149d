//! The `Env` contract every agent programs against, and the values it exchanges.

use crate::config::Module;
use crate::error::EnvError;

/// Observation length of RapierWorld's tasks (Meta-World layout, docs/reference/metaworld.md, Observation).
/// Agents read their sizes from an env's spaces instead: an [`Env`] may have any.
pub const OBS_DIM: usize = 39;
/// Action length of RapierWorld's tasks: (Δx, Δy, Δz, gripper effort).
pub const ACT_DIM: usize = 4;

/// One observation: `observation_space().dim()` numbers.
pub type Obs = Vec<f32>;

/// A box-shaped space with per-component bounds (`low[i] ≤ x[i] ≤ high[i]`).
#[derive(Debug, Clone, PartialEq)]
pub struct BoxSpace {
    pub low: Vec<f32>,
    pub high: Vec<f32>,
}

impl BoxSpace {
    /// Number of components.
    pub fn dim(&self) -> usize {
        self.low.len()
    }
    /// Whether `x` has the right length and lies inside the bounds.
    pub fn contains(&self, x: &[f32]) -> bool {
        x.len() == self.dim() && x.iter().zip(self.low.iter().zip(&self.high)).all(|(v, (l, h))| *l <= *v && *v <= *h)
    }
}

/// Meta-World's info fields plus the module decomposition, for one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepInfo {
    /// Task success (or module success in a module environment), 0.0 or 1.0.
    pub success: f64,
    /// Meta-World's `near_object`.
    pub near_object: f64,
    /// Meta-World's `grasp_success` (see docs/design/rewards.md: not meaningful in these tasks).
    pub grasp_success: f64,
    /// Meta-World's `grasp_reward` (R_cage or R_reach).
    pub grasp_reward: f64,
    /// Meta-World's `in_place_reward` (R_open or R_place).
    pub in_place_reward: f64,
    /// Meta-World's `obj_to_target`.
    pub obj_to_target: f64,
    /// Meta-World's reward of this step (identical to the returned reward in "metaworld" mode).
    pub unscaled_reward: f64,
    /// Meta-World task success, whatever the environment's module.
    pub task_success: f64,
    /// Dense "reach" module reward, in [0, 1]: 1 inside the 5 cm success ball, a long tail outside
    /// (Meta-World's reach-v3 reward; docs/design/rewards.md).
    pub reach_reward: f64,
    /// The "pull-lever" module reward R_pull, in [0, 1] (the joint term; for drawer-open staged: the
    /// descent onto the handle, then ½ + ½ joint term; docs/design/rewards.md).
    pub pull_reward: f64,
    /// "reach" module success (hand within 5 cm of the reach point), 0.0 or 1.0.
    pub reach_success: f64,
    /// The module the agent is in now: the env's module, or for a full task the current stage.
    pub active_module: Module,
}

impl StepInfo {
    /// Every field 0, the full task's first stage: what the info says of an env that reports none of
    /// these (an env outside RapierWorld sets `success` and `task_success` from its own info, the rest
    /// stays 0).
    pub const BLANK: StepInfo = StepInfo {
        success: 0.0,
        near_object: 0.0,
        grasp_success: 0.0,
        grasp_reward: 0.0,
        in_place_reward: 0.0,
        obj_to_target: 0.0,
        unscaled_reward: 0.0,
        task_success: 0.0,
        reach_reward: 0.0,
        pull_reward: 0.0,
        reach_success: 0.0,
        active_module: Module::Reach,
    };
}

/// The result of one `step`.
#[derive(Debug, Clone, PartialEq)]
pub struct Step {
    pub obs: Obs,
    pub reward: f64,
    /// True at the first success when `terminate_on_success` is on; never otherwise.
    pub terminated: bool,
    /// True on the step that reaches the horizon.
    pub truncated: bool,
    pub info: StepInfo,
}

/// An RGB image, row-major, 3 bytes per pixel.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Image {
    pub width: usize,
    pub height: usize,
    pub rgb: Vec<u8>,
}

/// A reinforcement-learning environment with Gymnasium's contract (reset / step / spaces / render).
pub trait Env: Send {
    /// Bounds of every observation this environment can return.
    fn observation_space(&self) -> &BoxSpace;
    /// Bounds of the actions (actions outside are clipped, non-finite ones rejected).
    fn action_space(&self) -> &BoxSpace;
    /// Starts an episode. `Some(seed)` reseeds the environment's generator, so the episode is fully
    /// determined by the seed; `None` continues the generator's stream.
    fn reset(&mut self, seed: Option<u64>) -> Result<Obs, EnvError>;
    /// Advances one env step (0.0125 s).
    fn step(&mut self, action: &[f32]) -> Result<Step, EnvError>;
    /// Episode horizon in env steps.
    fn horizon(&self) -> u32;
    /// Renders the current state from the default camera. Environments without a renderer return
    /// `Err(EnvError::InvalidConfig)`.
    fn render(&self, width: usize, height: usize) -> Result<Image, EnvError> {
        let _ = (width, height);
        Err(EnvError::InvalidConfig("this environment has no renderer".into()))
    }
}
