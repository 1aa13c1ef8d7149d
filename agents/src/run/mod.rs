//! A run as a list of phases: the plan ([`RunPlan`], [`PhasePlan`]), the seeds it derives
//! ([`Seeds`]) and its execution ([`execute`]), generic over what the phases are. SAC's run is one
//! phase; HASAC's curriculum (`crate::hasac`) is a list of them.

mod envs;
mod execute;
pub mod files;
mod plan;
mod seeds;

pub use envs::{dims_of, EnvSource, Envs, Purpose};
pub use execute::execute;
#[cfg(test)]
pub(crate) use execute::transferred_learner;
pub use plan::{
    ActorFrom, EvalEnv, FinalEval, FinalOutput, HyperId, LearnerFrom, Output, PhaseEval, PhasePlan, RunPlan, Save, Subject,
};
pub use seeds::Seeds;
