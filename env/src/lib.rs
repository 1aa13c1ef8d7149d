//! # rapierworld-env
//!
//! Four Meta-World v3 manipulation tasks — drawer-open, drawer-close, window-open, window-close —
//! rebuilt on the [rapier](https://rapier.rs) physics engine, with Meta-World's observation layout,
//! rewards, success tests and scripted controllers, and HASAC's module decomposition ("reach",
//! "pull-lever") with dense module rewards.
//!
//! ```
//! use rapierworld_env::{Env, EnvConfig, scripted_action};
//! let mut env = EnvConfig::new("drawer-open").unwrap().build().unwrap();
//! let mut obs = env.reset(Some(0)).unwrap();
//! let mut solved = false;
//! for _ in 0..200 {
//!     let step = env.step(&scripted_action(env.config().task, &obs)).unwrap();
//!     solved |= step.info.success > 0.0;
//!     obs = step.obs;
//! }
//! assert!(solved);
//! ```
//!
//! Units: metres, seconds, kilograms; world z up, the table toward +y. One env step is 0.0125 s.

mod api;
mod config;
mod env;
mod error;
mod fingers;
mod geometry;
mod modules;
mod mt1;
mod obs;
mod render;
mod reward;
mod rng;
mod rollout;
mod scene;
mod scripted;
mod task;
mod vec_env;

// The crate's face: the env and its spaces, configuration, errors, the vector env and rollouts, Meta-World's
// scripted controllers and MT1 task vectors, and the formulas and constants a user checks against (rewards, module
// points, physics limits).
pub use api::{BoxSpace, Env, Image, Obs, Step, StepInfo, ACT_DIM, OBS_DIM};
pub use config::{EnvConfig, FingerModel, Module, ModuleVersion, PhysicsConfig, RewardMode, Task, ENV_DT, MAX_EPISODE_STEPS};
pub use env::{nominal_start_hand, RapierWorldEnv};
pub use error::{panic_to_error, EnvError};
pub use fingers::{FingerLoad, Fingers, FINGER_RANGE};
pub use modules::{handle_pose, reach_point, ModuleConstants, ModuleRewards, HANDLE_TOLERANCE, REACH_SUCCESS_RADIUS};
pub use mt1::{mt1_task_vectors, MT1_TASKS};
pub use reward::{metaworld_reward, RewardConstants, RewardInput};
pub use rng::Rng;
pub use rollout::{rollout, Rollout};
// `RapierWorldEnv::scene` is the physics state for inspection (tests, diagnostics): its types are exported with it
pub use scene::{Articulation, ColliderKind, GripperContacts, Scene, HAND_SAG, HARD_STOP_MARGIN};
pub use scripted::{scripted_action, scripted_policy};
pub use vec_env::{VecEnv, VecStep};

/// The README's Rust example, compiled and run as a doctest.
#[cfg(doctest)]
#[doc = include_str!("../../README.md")]
pub struct ReadmeDoctests;
