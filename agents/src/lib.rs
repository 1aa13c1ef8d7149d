//! # rapierworld-agents
//!
//! SAC (as stable-baselines3 implements it) and HASAC (Hyper-Actor Soft Actor-Critic, the reading in
//! docs/hasac.md) on the CPU (networks defined and initialised by dfdx, trained by the fused kernels
//! of [`mlp`]), programming against `rapierworld_env::Env` only; their replay
//! and elite buffers, a generic training loop with periodic evaluation, safetensors checkpoints,
//! metrics.csv / summary.json logs with transfer metrics, and the `rapierworld` CLI.

pub mod agent;
pub mod checkpoint;
pub mod config;
pub mod error;
pub mod hasac;
pub mod metrics;
pub mod mlp;
pub mod nets;
pub mod replay;
pub mod sac;
pub mod train;

pub use agent::{Agent, Policy};
pub use config::{EliteConfig, HasacConfig, SacConfig, TransferConfig};
pub use error::AgentError;
pub use train::{evaluate, train, EvalResult, Summary, TrainSpec};
