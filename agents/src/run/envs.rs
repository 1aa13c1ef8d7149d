//! Where a run's envs come from: RapierWorld's tasks and modules ([`Envs::rapierworld`]), or any
//! [`Env`] a caller supplies through an [`EnvSource`] (the Python bindings wrap a Gymnasium env so).

use std::fmt;
use std::sync::Arc;

use rapierworld_env::{Env, EnvConfig, Module, ModuleVersion, PhysicsConfig, Task};

use crate::checkpoint::ActionBounds;
use crate::error::AgentError;
use crate::nn::Dims;

/// What an env is built for: training (the phase's exploration) or its evaluations.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Purpose {
    Train,
    Evaluate,
}

/// Builds the envs of a run: one for a phase's training, one for each env its evaluations run on.
pub trait EnvSource: Send + Sync {
    /// The env of `task` (a phase's task name) and `module` (None: the full task), for `purpose`.
    fn build(&self, task: &str, module: Option<Module>, purpose: Purpose) -> Result<Box<dyn Env>, AgentError>;
    /// The env's own action bounds, where its envs rescale the agent's [-1, 1] actions to them (written
    /// into the run's checkpoints, so a loaded policy acts in the env's units); None: the env's actions are
    /// the agent's.
    fn action_bounds(&self) -> Option<ActionBounds> {
        None
    }
}

/// RapierWorld's own tasks: the task (and module) by name, with the env config's defaults but for the
/// run's physics and module version.
struct RapierWorldEnvs {
    physics: PhysicsConfig,
    module_version: ModuleVersion,
}

impl EnvSource for RapierWorldEnvs {
    fn build(&self, task: &str, module: Option<Module>, _: Purpose) -> Result<Box<dyn Env>, AgentError> {
        let config = EnvConfig::for_task(task.parse::<Task>()?).module(module).module_version(self.module_version);
        Ok(Box::new(config.physics(self.physics).build()?))
    }
}

/// A run's env source, with a name for its plan's debug output.
#[derive(Clone)]
pub struct Envs {
    name: String,
    source: Arc<dyn EnvSource>,
}

impl Envs {
    /// RapierWorld's tasks and modules with `physics`, the modules of version `module_version`.
    pub fn rapierworld(physics: PhysicsConfig, module_version: ModuleVersion) -> Self {
        Self { name: "rapierworld".into(), source: Arc::new(RapierWorldEnvs { physics, module_version }) }
    }

    /// Envs from `source`, named `name` (e.g. the Gymnasium id it makes).
    pub fn external(name: &str, source: Arc<dyn EnvSource>) -> Self {
        Self { name: name.into(), source }
    }

    /// The env's own action bounds (see [`EnvSource::action_bounds`]).
    pub fn action_bounds(&self) -> Option<ActionBounds> {
        self.source.action_bounds()
    }

    /// The env of `task` and `module` for `purpose`, checked against the run's sizes: an env of other
    /// sizes than the run's networks is refused with both named.
    pub fn build(&self, task: &str, module: Option<Module>, purpose: Purpose, dims: Dims) -> Result<Box<dyn Env>, AgentError> {
        let env = self.source.build(task, module, purpose)?;
        let got = dims_of(env.as_ref());
        if got != dims {
            return Err(AgentError::Config(format!(
                "the {purpose:?} env of {task} has {} observation and {} action components; the run's networks take {} \
                 and {}",
                got.obs, got.act, dims.obs, dims.act
            )));
        }
        Ok(env)
    }
}

/// The observation and action sizes of `env`, from its spaces.
pub fn dims_of(env: &dyn Env) -> Dims {
    Dims { obs: env.observation_space().dim(), act: env.action_space().dim() }
}

impl fmt::Debug for Envs {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Envs({})", self.name)
    }
}
