//! Environment configuration: which task, which module, which reward, how long an episode is.

use std::fmt;
use std::str::FromStr;

use crate::error::EnvError;

/// The four Meta-World v3 tasks rebuilt here.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Task {
    DrawerOpen,
    DrawerClose,
    WindowOpen,
    WindowClose,
}

impl Task {
    /// All tasks, in the HASAC paper's curriculum order (window-open, window-close, drawer-open, drawer-close).
    pub const ALL: [Task; 4] = [Task::WindowOpen, Task::WindowClose, Task::DrawerOpen, Task::DrawerClose];

    /// The short name, e.g. `"drawer-open"`.
    pub fn name(self) -> &'static str {
        match self {
            Task::DrawerOpen => "drawer-open",
            Task::DrawerClose => "drawer-close",
            Task::WindowOpen => "window-open",
            Task::WindowClose => "window-close",
        }
    }

    /// Meta-World's name, e.g. `"drawer-open-v3"`.
    pub fn metaworld_name(self) -> String {
        format!("{}-v3", self.name())
    }

    /// Whether the task uses the drawer scene (else the window scene).
    pub fn is_drawer(self) -> bool {
        matches!(self, Task::DrawerOpen | Task::DrawerClose)
    }
}

impl fmt::Display for Task {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Task {
    type Err = EnvError;
    /// Accepts `"drawer-open"` and Meta-World's `"drawer-open-v3"` (also with underscores).
    fn from_str(s: &str) -> Result<Self, EnvError> {
        let norm = s.trim().to_ascii_lowercase().replace('_', "-");
        let base = norm.strip_suffix("-v3").unwrap_or(&norm);
        Ok(match base {
            "drawer-open" => Task::DrawerOpen,
            "drawer-close" => Task::DrawerClose,
            "window-open" => Task::WindowOpen,
            "window-close" => Task::WindowClose,
            _ => return Err(EnvError::UnknownTask(s.to_string())),
        })
    }
}

/// The two modules every task is split into (the HASAC paper's names).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Module {
    /// Bring the gripper to the handle in the pose the task needs.
    Reach,
    /// With the gripper at the handle, move the drawer/window to the goal.
    PullLever,
}

impl Module {
    /// Both modules, in curriculum order.
    pub const ALL: [Module; 2] = [Module::Reach, Module::PullLever];

    /// `"reach"` or `"pull-lever"`.
    pub fn name(self) -> &'static str {
        match self {
            Module::Reach => "reach",
            Module::PullLever => "pull-lever",
        }
    }
}

impl fmt::Display for Module {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Module {
    type Err = EnvError;
    fn from_str(s: &str) -> Result<Self, EnvError> {
        match s.trim().to_ascii_lowercase().replace('_', "-").as_str() {
            "reach" => Ok(Module::Reach),
            "pull-lever" | "pull" | "pull-lever-module" => Ok(Module::PullLever),
            _ => Err(EnvError::UnknownModule(s.to_string())),
        }
    }
}

/// Which reward a full-task environment returns.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum RewardMode {
    /// Meta-World v3's own reward, formula for formula (range [0, 10]).
    #[default]
    MetaWorld,
    /// The staged dense reward built from the module rewards (range [0, 10], see docs/design/rewards.md).
    Modular,
}

impl RewardMode {
    pub const ALL: [RewardMode; 2] = [RewardMode::MetaWorld, RewardMode::Modular];

    /// `"metaworld"` or `"modular"`.
    pub fn name(self) -> &'static str {
        match self {
            RewardMode::MetaWorld => "metaworld",
            RewardMode::Modular => "modular",
        }
    }
}

impl FromStr for RewardMode {
    type Err = EnvError;
    fn from_str(s: &str) -> Result<Self, EnvError> {
        match s.trim().to_ascii_lowercase().replace(['_', '-'], "").as_str() {
            "metaworld" => Ok(RewardMode::MetaWorld),
            "modular" => Ok(RewardMode::Modular),
            _ => Err(EnvError::UnknownRewardMode(s.to_string())),
        }
    }
}

/// Simulated time of one env step, s (docs/reference/metaworld.md, Simulation: 5 × 0.0025 s).
pub const ENV_DT: f64 = 0.0125;

/// Meta-World's episode length (`max_path_length`), in env steps: the default horizon.
pub const MAX_EPISODE_STEPS: u32 = 500;

/// Physics resolution and model choices. The defaults are the documented, tested choice (docs/design/physics.md).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PhysicsConfig {
    /// rapier solver substeps per env step (one rapier step of 0.0125 s per env step).
    pub substeps: usize,
    /// How the fingers respond to what they touch (docs/design/physics.md, "Fingers").
    pub fingers: FingerModel,
}

impl Default for PhysicsConfig {
    fn default() -> Self {
        Self { substeps: 4, fingers: FingerModel::default() }
    }
}

impl PhysicsConfig {
    /// The default physics with the finger model `fingers`.
    pub fn with_fingers(fingers: FingerModel) -> Self {
        Self { fingers, ..Self::default() }
    }
}

/// How the gripper responds to what it touches (the fingers, and with `Compliant` the base too). `Compliant`, the
/// default, carries both measured fixes of the fidelity study (docs/studies/fidelity.md, "What remains"): contact-driven
/// fingers (drawer-close's gap, item 3) on a gripper base that yields (how far the hand gets into the window,
/// window-open's gap, item 1). `Kinematic` is the model of the committed studies that name no finger model (their
/// presets pin it, so that they reproduce their data); `ContactDriven` is the first fix alone.
/// `KinematicClaws` and `CompliantClaws` are `Kinematic` and `Compliant` with each finger split into Meta-World's claw
/// and pad, the claw with its own lower friction: the candidate fix of the jam at the window frame's base (the same
/// page, "What remains" 4), which changed nothing measurable.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FingerModel {
    /// The fingers follow their servo whatever they touch; the gripper base is rigid on the hand.
    Kinematic,
    /// The contact force on each finger from the last step enters its servo: its component along the slide as a
    /// force, and Coulomb friction (the pads' coefficient times the normal force across the slide) that can stop
    /// the slide or slow it, as MuJoCo's finger joints in its contact solve. The base is rigid.
    ContactDriven,
    /// Contact-driven fingers, and a gripper base that yields by F / k to the contact force F pressing it, so that
    /// the hand sinks into what it presses as MuJoCo's soft contact lets it (docs/design/physics.md, "Gripper base").
    #[default]
    Compliant,
    /// `Kinematic` with each finger two boxes, the outer claw (friction `CLAW_FRICTION`, 1) and the inner pad
    /// (`FINGER_FRICTION`, 2), as Meta-World's fingers are, instead of one box with the pads' friction
    /// (docs/design/physics.md, "Claws and pads").
    KinematicClaws,
    /// `Compliant` with the fingers split into claw and pad as `KinematicClaws`'.
    CompliantClaws,
}

impl FingerModel {
    pub const ALL: [FingerModel; 5] = [
        FingerModel::Kinematic,
        FingerModel::ContactDriven,
        FingerModel::Compliant,
        FingerModel::KinematicClaws,
        FingerModel::CompliantClaws,
    ];

    /// `"kinematic"`, `"contact-driven"`, `"compliant"`, `"kinematic-claws"` or `"compliant-claws"`.
    pub fn name(self) -> &'static str {
        match self {
            FingerModel::Kinematic => "kinematic",
            FingerModel::ContactDriven => "contact-driven",
            FingerModel::Compliant => "compliant",
            FingerModel::KinematicClaws => "kinematic-claws",
            FingerModel::CompliantClaws => "compliant-claws",
        }
    }

    /// Every model's name, comma-separated (for messages that list the choices).
    pub fn names() -> String {
        Self::ALL.map(Self::name).join(", ")
    }

    /// Whether the fingers' servo takes the contact forces (every model but the kinematic ones).
    pub fn contact_driven_fingers(self) -> bool {
        !matches!(self, FingerModel::Kinematic | FingerModel::KinematicClaws)
    }

    /// Whether the gripper base yields to the contact force pressing it (by F / k, moved on the hand).
    pub fn compliant_base(self) -> bool {
        matches!(self, FingerModel::Compliant | FingerModel::CompliantClaws)
    }

    /// Whether each finger is a claw and a pad with their own friction rather than one box.
    pub fn split_claws(self) -> bool {
        matches!(self, FingerModel::KinematicClaws | FingerModel::CompliantClaws)
    }
}

impl FromStr for FingerModel {
    type Err = EnvError;
    /// Any of [`FingerModel::name`]'s names, whatever the case and with `_`, `-` or neither between words.
    fn from_str(s: &str) -> Result<Self, EnvError> {
        let key = |name: &str| name.trim().to_ascii_lowercase().replace(['_', '-'], "");
        Self::ALL
            .into_iter()
            .find(|m| key(m.name()) == key(s))
            .ok_or_else(|| EnvError::UnknownFingerModel(s.to_string(), Self::names()))
    }
}

/// Which definition of the "reach" and "pull-lever" modules an environment uses (docs/design/rewards.md, "Module
/// versions"). The whole tasks are the same in every version; only module environments (and the scripted reach
/// controller) differ. `V1` is the definition of files that name no version (they read as it, so they reproduce
/// their data); `V2` and `V3` redesign the modules for the compliant model (docs/design/rewards.md says what each
/// changes and why), `V3` the default; `V4` moves drawer-open's reach point onto the handle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ModuleVersion {
    /// The reach point r is the task's handle pose (drawer-open: 20 cm above it); the reach module's gripper follows
    /// the action's a₄.
    V1,
    /// As `V1`, except: window-close's reach point lies 4 cm below the handle pose, at window-open's height above
    /// the hand's floor; and the reach module holds the gripper in the task's state (a₄ ignored), the state the
    /// pull-lever module starts in.
    V2,
    /// As `V2`, except that the reach module is a shortest-path problem: its reward is the reach term less one
    /// (R_reach − 1 ∈ [−1, 0]), and its episode terminates at the first success, where the module's job, handing
    /// over to pull-lever, is done.
    #[default]
    V3,
    /// As `V3`, except that drawer-open's reach point is 5 cm above the handle pose instead of 20 cm: the reach
    /// module makes the move down onto the handle bar, and pull-lever starts within reach of it (from 20 cm above,
    /// pull-lever is not learned in 50 000 steps; docs/design/rewards.md, "Module versions").
    V4,
}

impl ModuleVersion {
    pub const ALL: [ModuleVersion; 4] = [ModuleVersion::V1, ModuleVersion::V2, ModuleVersion::V3, ModuleVersion::V4];

    /// `"v1"` … `"v4"`.
    pub fn name(self) -> &'static str {
        match self {
            ModuleVersion::V1 => "v1",
            ModuleVersion::V2 => "v2",
            ModuleVersion::V3 => "v3",
            ModuleVersion::V4 => "v4",
        }
    }

    /// Every version's name, comma-separated (for messages that list the choices).
    pub fn names() -> String {
        Self::ALL.map(Self::name).join(", ")
    }

    /// Whether window-close's reach point lies 4 cm below its handle pose (`Task::reach_pose_offset`).
    pub fn lowers_window_close_reach(self) -> bool {
        self != ModuleVersion::V1
    }

    /// Whether the reach module holds the gripper in the task's state whatever a₄ says.
    pub fn reach_holds_gripper(self) -> bool {
        self != ModuleVersion::V1
    }

    /// Whether the reach module's reward is R_reach − 1 and its episode terminates at the first reach success.
    pub fn reach_ends_at_success(self) -> bool {
        matches!(self, ModuleVersion::V3 | ModuleVersion::V4)
    }

    /// Whether drawer-open's reach point is 5 cm above its handle pose rather than 20 cm (`Task::reach_pose_offset`).
    pub fn lowers_drawer_open_reach(self) -> bool {
        self == ModuleVersion::V4
    }
}

impl FromStr for ModuleVersion {
    type Err = EnvError;
    /// `"v1"` … `"v4"` (or `"1"` … `"4"`), whatever the case.
    fn from_str(s: &str) -> Result<Self, EnvError> {
        let key = s.trim().to_ascii_lowercase();
        let key = key.strip_prefix('v').unwrap_or(&key);
        Self::ALL
            .into_iter()
            .find(|m| &m.name()[1..] == key)
            .ok_or_else(|| EnvError::UnknownModuleVersion(s.to_string(), Self::names()))
    }
}

/// Everything that defines an environment. Build with [`EnvConfig::new`] and the setters,
/// then call [`EnvConfig::build`].
///
/// ```
/// use rapierworld_env::{EnvConfig, Module};
/// let env = EnvConfig::new("drawer-open-v3").unwrap().module(Some(Module::Reach)).horizon(200).build().unwrap();
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct EnvConfig {
    pub task: Task,
    /// `None`: the whole task; `Some(m)`: the module environment `m`.
    pub module: Option<Module>,
    pub reward_mode: RewardMode,
    /// Episode length in env steps (Meta-World: 500). The last step is `truncated`.
    pub horizon: u32,
    /// End the episode (`terminated = true`) at the first success. Meta-World default: off.
    pub terminate_on_success: bool,
    /// Put the goal into obs 36-38 (Meta-World MT1 behaviour, default) or zeros (ML1 behaviour).
    pub goal_observable: bool,
    pub physics: PhysicsConfig,
    /// The definition of the modules (module environments and the scripted reach controller only).
    pub module_version: ModuleVersion,
}

impl EnvConfig {
    /// A configuration for `task` ("drawer-open" or "drawer-open-v3", ...), with Meta-World's defaults.
    pub fn new(task: &str) -> Result<Self, EnvError> {
        Ok(Self::for_task(task.parse()?))
    }

    /// A configuration for `task` with Meta-World's defaults.
    pub fn for_task(task: Task) -> Self {
        Self {
            task,
            module: None,
            reward_mode: RewardMode::MetaWorld,
            horizon: MAX_EPISODE_STEPS,
            terminate_on_success: false,
            goal_observable: true,
            physics: PhysicsConfig::default(),
            module_version: ModuleVersion::default(),
        }
    }

    pub fn module(mut self, module: Option<Module>) -> Self {
        self.module = module;
        self
    }
    pub fn reward_mode(mut self, mode: RewardMode) -> Self {
        self.reward_mode = mode;
        self
    }
    pub fn horizon(mut self, horizon: u32) -> Self {
        self.horizon = horizon;
        self
    }
    pub fn terminate_on_success(mut self, on: bool) -> Self {
        self.terminate_on_success = on;
        self
    }
    pub fn goal_observable(mut self, on: bool) -> Self {
        self.goal_observable = on;
        self
    }
    pub fn physics(mut self, physics: PhysicsConfig) -> Self {
        self.physics = physics;
        self
    }
    pub fn module_version(mut self, version: ModuleVersion) -> Self {
        self.module_version = version;
        self
    }

    /// Checks the configuration.
    pub fn validate(&self) -> Result<(), EnvError> {
        if self.horizon == 0 {
            return Err(EnvError::InvalidConfig("horizon must be at least 1 env step".into()));
        }
        if self.module.is_some() && self.reward_mode == RewardMode::Modular {
            return Err(EnvError::InvalidConfig(
                "reward_mode 'modular' applies to full-task environments; a module environment always returns its module reward"
                    .into(),
            ));
        }
        if !(1..=64).contains(&self.physics.substeps) {
            return Err(EnvError::InvalidConfig("physics substeps must be in 1..=64".into()));
        }
        Ok(())
    }

    /// Builds the environment (not yet reset).
    pub fn build(self) -> Result<crate::RapierWorldEnv, EnvError> {
        crate::RapierWorldEnv::new(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_parse_both_spellings_and_reject_unknown() {
        for t in Task::ALL {
            assert_eq!(t.name().parse::<Task>().unwrap(), t);
            assert_eq!(t.metaworld_name().parse::<Task>().unwrap(), t);
        }
        assert_eq!("Drawer_Open-v3".parse::<Task>().unwrap(), Task::DrawerOpen);
        let e = "door-open".parse::<Task>().unwrap_err();
        assert!(e.to_string().contains("door-open"));
        assert_eq!("pull-lever".parse::<Module>().unwrap(), Module::PullLever);
        assert!("grasp".parse::<Module>().is_err());
        assert_eq!("modular".parse::<RewardMode>().unwrap(), RewardMode::Modular);
        assert!("sparse".parse::<RewardMode>().is_err());
        for f in FingerModel::ALL {
            assert_eq!(f.name().parse::<FingerModel>().unwrap(), f);
        }
        assert_eq!("Contact_Driven".parse::<FingerModel>().unwrap(), FingerModel::ContactDriven);
        let e = "soft".parse::<FingerModel>().unwrap_err();
        assert!(e.to_string().contains("'soft'") && e.to_string().contains("contact-driven"), "{e}");
    }

    #[test]
    fn invalid_configs_are_rejected() {
        let c = EnvConfig::for_task(Task::DrawerOpen);
        assert!(c.clone().horizon(0).validate().is_err());
        assert!(c.clone().module(Some(Module::Reach)).reward_mode(RewardMode::Modular).validate().is_err());
        assert!(c.validate().is_ok());
    }
}
