//! # rapierworld-agents
//!
//! SAC (as stable-baselines3 implements it) and HASAC (Hyper-Actor Soft Actor-Critic, the reading
//! in docs/design/hasac.md) on the CPU, programming against `rapierworld_env::Env` only: SAC trains on any env
//! with box spaces ([`train_on`]), HASAC on RapierWorld's tasks and their modules.
//!
//! The layers, bottom to top (no module uses one above it; `tests/layers.rs` reads this table and checks):
//!
//! | layer | modules | what |
//! |---|---|---|
//! | numerics | `nn`, `roofline` | network layouts and PyTorch's initialisation, fused MLP passes, Adam, the squashed Gaussian; the core's measured fp32 peak and a SAC step's FLOPs |
//! | data | `error`, `config`, `replay`, `metrics`, `checkpoint` | errors, hyperparameters, replay and elite buffers, metrics.csv and curve metrics, checkpoint files (serialisation only) |
//! | phase | `policy`, `phase`, `spec` | the `Agent`/`Policy` traits, one training phase with evaluation and progress, what a run is asked and reports |
//! | learner | `sac` | SAC's learner, loss passes and state files; HASAC's hyper-actor |
//! | run | `run` | a run as a list of phase plans, the seeds it derives, their execution with resume and outputs |
//! | curricula | `hasac` | HASAC's curriculum as a list of phase plans, its budgets and curve |
//! | entry | `train` | `train(spec)`: SAC's one-phase plan or HASAC's curriculum, executed; the `rapierworld` CLI and the Python bindings sit above the crate |

mod checkpoint;
mod config;
mod error;
mod hasac;
mod metrics;
mod nn;
mod phase;
mod policy;
mod replay;
mod roofline;
mod run;
mod sac;
mod spec;
mod train;

// The crate's face: training (spec, configs, summary), the run plans, policies and evaluation, checkpoints and
// metrics files, HASAC's curriculum rules.
pub use checkpoint::{ActionBounds, CheckpointKind, Header, Loaded, Role, FORMAT as CHECKPOINT_FORMAT};
pub use config::{Algorithm, EliteConfig, HasacConfig, SacConfig, TransferConfig, MAX_WIDTH};
pub use error::AgentError;
pub use hasac::{curriculum, curve_policy, split_budget};
pub use metrics::{read_rows, CurveMetrics, Point, Row, SuccessMetrics, CSV_HEADER};
pub use nn::{Dims, Precision};
pub use phase::{evaluate, EvalPolicy, EvalResult, Phase, PhaseReport, EVAL_SEED};
pub use policy::{act_checked, load_policy, ActorPolicy, Agent, Policy, UpdateStats};
pub use replay::{EliteThreshold, Transition};
pub use roofline::{fp32_peak, sac_step_flops, Peak};
pub use run::files;
pub use run::{
    dims_of, execute, ActorFrom, EnvSource, Envs, EvalEnv, FinalEval, FinalOutput, HyperId, LearnerFrom, Output, PhaseEval,
    PhasePlan, Purpose, RunPlan, Save, Seeds, Subject,
};
pub use spec::{Summary, TrainSpec};
pub use train::{plan, train, train_on};

// The building blocks below the face, for the crate's own tests, examples and benchmarks (the learner and its
// buffers, the phase loop, checkpoint savers): public so that those can reach them, hidden from the docs.
#[doc(hidden)]
pub use metrics::MetricsLog;
#[doc(hidden)]
pub use nn::{bf16, matmul, Adam, Layout, View};
#[doc(hidden)]
pub use phase::{run_phase, PhaseConfig};
#[doc(hidden)]
pub use replay::{Batch, Replay};
#[doc(hidden)]
pub use sac::{load_hyper_into, load_sac_into, save_actor, save_hyper, save_sac, HyperActor, Learner, Sac};
#[doc(hidden)]
pub use train::on_pool;
