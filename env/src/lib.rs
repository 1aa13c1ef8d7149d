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

pub mod api;
pub mod config;
pub mod env;
pub mod error;
pub mod modules;
pub mod mt1;
pub mod obs;
pub mod render;
pub mod reward;
pub mod rng;
pub mod rollout;
pub mod scene;
pub mod scripted;
pub mod task;
pub mod vec_env;

pub use api::{BoxSpace, Env, Image, Obs, Step, StepInfo, ACT_DIM, OBS_DIM};
pub use config::{EnvConfig, Module, PhysicsConfig, RewardMode, Task};
pub use env::RapierWorldEnv;
pub use error::EnvError;
pub use rollout::{rollout, Rollout};
pub use scripted::{scripted_action, scripted_policy, scripted_reach_action};
pub use vec_env::{VecEnv, VecStep};

/// The README's Rust example, compiled and run as a doctest.
#[cfg(doctest)]
#[doc = include_str!("../../README.md")]
pub struct ReadmeDoctests;
