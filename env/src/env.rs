//! `RapierWorldEnv`: one task (or one module of a task) as an [`Env`].

use crate::api::{BoxSpace, Env, Image, Obs, Step, StepInfo, ACT_DIM};
use crate::config::{EnvConfig, Module, ModuleVersion, PhysicsConfig, RewardMode, Task};
use crate::error::EnvError;
use crate::fingers::Fingers;
use crate::modules::{reach_point, ModuleConstants, ModuleRewards, REACH_SUCCESS_RADIUS};
use crate::obs::{self, Frame};
use crate::reward::{metaworld_reward, RewardConstants, RewardInput};
use crate::rng::Rng;
use crate::scene::{Scene, HAND_SAG};
use crate::task::{ACTION_SCALE, MOCAP_HIGH, MOCAP_LOW};

/// Per-episode state.
struct Episode {
    scene: Scene,
    task_vector: [f64; 3],
    target: [f64; 3],
    reward_constants: RewardConstants,
    module_constants: ModuleConstants,
    steps: u32,
    over: Option<&'static str>,
    frame: Frame,
}

/// A Meta-World v3 task (or module) on rapier. Build it with [`EnvConfig`].
pub struct RapierWorldEnv {
    config: EnvConfig,
    observation_space: BoxSpace,
    action_space: BoxSpace,
    rng: Option<Rng>,
    fixed_task_vector: Option<[f64; 3]>,
    episode: Option<Episode>,
}

impl std::fmt::Debug for RapierWorldEnv {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RapierWorldEnv")
            .field("config", &self.config)
            .field("fixed_task_vector", &self.fixed_task_vector)
            .field("steps", &self.episode.as_ref().map(|e| e.steps))
            .finish()
    }
}

/// The hand's rest position at the start of a task: `hand_init_pos` minus the gravity sag.
pub fn nominal_start_hand(task: Task) -> [f64; 3] {
    let h = task.hand_init();
    [h[0], h[1], h[2] - HAND_SAG]
}

/// The current 18-value frame of `scene` for `task` with task vector `v`.
fn frame_of(task: Task, scene: &Scene, v: [f64; 3]) -> Frame {
    Frame::new(scene.hand_pos(), scene.fingers.opening(), task.object_point(v, scene.slide()), task.object_quat())
}

/// Gap (m) the gripper must keep from every other collider where a pull-lever episode starts.
const START_CLEARANCE: f64 = 0.003;
/// Draws before a pull-lever start falls back to the reach point itself (always clear; tested).
const START_DRAWS: usize = 64;

/// The scene a pull-lever episode starts in: the hand at rest where a successful reach can end,
/// anywhere in the reach success ball around r with the gripper clear of everything (uniform in
/// the ball, rejection-sampled with the env's generator, so the start is fixed by the seed), fingers
/// in the task's gripper state.
fn pull_lever_start(task: Task, version: ModuleVersion, v: [f64; 3], rng: &mut Rng, physics: PhysicsConfig) -> Scene {
    let q0 = task.initial_slide();
    let r = reach_point(task, version, task.object_point(v, q0));
    let fingers = if task.gripper_effort() > 0.0 { Fingers::closed() } else { Fingers::open() };
    let build = |hand: [f64; 3]| Scene::new(task.articulation(v), q0, hand, fingers, physics);
    for _ in 0..START_DRAWS {
        let u = [0; 3].map(|_| 2.0 * rng.next_f64() - 1.0);
        if u.iter().map(|x| x * x).sum::<f64>() > 1.0 {
            continue;
        }
        let hand = [0, 1, 2].map(|i| r[i] + REACH_SUCCESS_RADIUS * u[i]);
        let scene = build(hand);
        if scene.gripper_clearance() >= START_CLEARANCE {
            return scene;
        }
    }
    build(r)
}

impl RapierWorldEnv {
    /// Builds an environment from a validated configuration. It must be reset before stepping.
    pub fn new(config: EnvConfig) -> Result<Self, EnvError> {
        config.validate()?;
        Ok(Self {
            observation_space: obs::observation_space(config.goal_observable),
            action_space: obs::action_space(),
            config,
            rng: None,
            fixed_task_vector: None,
            episode: None,
        })
    }

    /// The configuration this environment was built from.
    pub fn config(&self) -> &EnvConfig {
        &self.config
    }

    /// [`Env::step`] with a panic (a bug in this crate) turned into `EnvError::Internal`. The episode
    /// it happened in is over: its state is not trusted, so every later step says so until `reset`.
    /// The Python bindings step through this, so no panic crosses into Python.
    pub fn step_guarded(&mut self, action: &[f32]) -> Result<Step, EnvError> {
        match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| self.step(action))) {
            Ok(result) => result,
            Err(payload) => {
                if let Some(ep) = self.episode.as_mut() {
                    ep.over = Some("the last step failed with an internal error; call reset()");
                }
                Err(crate::error::panic_to_error(payload))
            }
        }
    }

    /// Sets the episode length (env steps before truncation). It applies from the next step on, so
    /// set it between episodes. Gymnasium's `max_episode_steps` reaches the Rust env through this.
    pub fn set_horizon(&mut self, horizon: u32) -> Result<(), EnvError> {
        if horizon == 0 {
            return Err(EnvError::InvalidConfig("horizon must be at least 1 env step".into()));
        }
        self.config.horizon = horizon;
        Ok(())
    }

    /// Fixes the task vector (drawer position P or window position W) used by the following resets,
    /// as Meta-World's `set_task` does; `None` goes back to sampling it at every reset.
    pub fn set_task_vector(&mut self, v: Option<[f64; 3]>) -> Result<(), EnvError> {
        if let Some(v) = v {
            let (low, high) = self.config.task.task_vector_box();
            let ok = (0..3).all(|i| v[i].is_finite() && v[i] >= low[i] - 1e-9 && v[i] <= high[i] + 1e-9);
            if !ok {
                return Err(EnvError::InvalidTaskVector { vector: v, low, high });
            }
        }
        self.fixed_task_vector = v;
        Ok(())
    }

    /// The task vector of the current episode.
    pub fn task_vector(&self) -> Option<[f64; 3]> {
        self.episode.as_ref().map(|e| e.task_vector)
    }

    /// The goal of the current episode.
    pub fn target(&self) -> Option<[f64; 3]> {
        self.episode.as_ref().map(|e| e.target)
    }

    /// Env steps taken in the current episode.
    pub fn elapsed_steps(&self) -> u32 {
        self.episode.as_ref().map_or(0, |e| e.steps)
    }

    /// The slide joint position (q_d or q_w, m) of the current episode.
    pub fn slide(&self) -> Option<f64> {
        self.episode.as_ref().map(|e| e.scene.slide())
    }

    /// The live tool-centre point.
    pub fn tcp(&self) -> Option<[f64; 3]> {
        self.episode.as_ref().map(|e| e.scene.tcp())
    }

    /// The physics scene of the current episode (for rendering and inspection).
    pub fn scene(&self) -> Option<&Scene> {
        self.episode.as_ref().map(|e| &e.scene)
    }

    /// Reward constants of the current episode (target, init_tcp, obj_init_pos, handle_init).
    pub fn reward_constants(&self) -> Option<RewardConstants> {
        self.episode.as_ref().map(|e| e.reward_constants)
    }

    fn goal(&self, target: [f64; 3]) -> Option<[f64; 3]> {
        self.config.goal_observable.then_some(target)
    }
}

fn f64s<const N: usize>(x: &[f32]) -> [f64; N] {
    let mut o = [0.0; N];
    for i in 0..N {
        o[i] = x[i] as f64;
    }
    o
}

impl Env for RapierWorldEnv {
    fn observation_space(&self) -> &BoxSpace {
        &self.observation_space
    }

    fn action_space(&self) -> &BoxSpace {
        &self.action_space
    }

    fn horizon(&self) -> u32 {
        self.config.horizon
    }

    fn reset(&mut self, seed: Option<u64>) -> Result<Obs, EnvError> {
        let task = self.config.task;
        let rng = match seed {
            Some(s) => self.rng.insert(Rng::seed_from_u64(s)),
            None => self.rng.get_or_insert_with(Rng::from_entropy),
        };
        // Three uniforms per reset even where low = high (as Meta-World draws them).
        let (low, high) = task.task_vector_box();
        let mut v = [0.0; 3];
        for i in 0..3 {
            v[i] = low[i] + (high[i] - low[i]) * rng.next_f64();
        }
        let v = self.fixed_task_vector.unwrap_or(v);

        let q0 = task.initial_slide();
        let obj0 = task.object_point(v, q0);
        let nominal_hand = nominal_start_hand(task);
        let physics = self.config.physics;
        let scene = match self.config.module {
            Some(Module::PullLever) => pull_lever_start(task, self.config.module_version, v, rng, physics),
            _ => Scene::new(task.articulation(v), q0, nominal_hand, Fingers::open(), physics),
        };
        let target = task.target(v);
        let reward_constants = RewardConstants {
            target,
            init_tcp: Fingers::open().tcp(nominal_hand),
            obj_init_pos: task.obj_init_pos(v),
            handle_init: task.handle_init(v),
        };
        let module_constants = ModuleConstants::new(task, self.config.module_version, nominal_hand, obj0);
        let frame = frame_of(task, &scene, v);
        let obs = obs::assemble(&frame, &frame, self.goal(target));
        self.episode =
            Some(Episode { scene, task_vector: v, target, reward_constants, module_constants, steps: 0, over: None, frame });
        Ok(obs)
    }

    fn step(&mut self, action: &[f32]) -> Result<Step, EnvError> {
        if action.len() != ACT_DIM {
            return Err(EnvError::ActionLength { expected: ACT_DIM, got: action.len() });
        }
        if let Some((index, &value)) = action.iter().enumerate().find(|(_, a)| !a.is_finite()) {
            return Err(EnvError::NonFiniteAction { index, value });
        }
        let task = self.config.task;
        let goal_observable = self.config.goal_observable;
        let Some(ep) = self.episode.as_mut() else {
            return Err(EnvError::NotReset);
        };
        if let Some(reason) = ep.over {
            return Err(EnvError::EpisodeOver { reason: reason.to_string() });
        }

        // docs/reference/metaworld.md, Action: move the mocap target, clip it to the mocap box; then simulate one env step.
        let scene = &mut ep.scene;
        for i in 0..3 {
            let d = (action[i] as f64).clamp(-1.0, 1.0) * ACTION_SCALE;
            scene.mocap[i] = (scene.mocap[i] + d).clamp(MOCAP_LOW[i], MOCAP_HIGH[i]);
        }
        // Version 2's reach module holds the gripper in the task's state: the state the pull-lever module starts in,
        // so what the reach hands over needs no gripper move (docs/design/rewards.md, "Module versions").
        let holds_gripper = self.config.module == Some(Module::Reach) && self.config.module_version.reach_holds_gripper();
        scene.step(if holds_gripper { task.gripper_effort() } else { action[3] as f64 });
        ep.steps += 1;
        if !scene.is_finite() {
            let step = ep.steps;
            self.episode = None;
            return Err(EnvError::PhysicsDiverged { step, what: "hand, fingers or articulation" });
        }

        let q = scene.slide();
        let frame = frame_of(task, scene, ep.task_vector);
        let obs = obs::assemble(&frame, &ep.frame, goal_observable.then_some(ep.target));
        ep.frame = frame;

        // Rewards are computed from the observation values (so they can be recomputed from obs),
        // the live TCP and the raw gripper action, as in Meta-World (docs/reference/metaworld.md, Step and reset step 9).
        let input = RewardInput {
            hand: f64s(&obs[0..3]),
            grip_obs: obs[3] as f64,
            obj: f64s(&obs[4..7]),
            tcp: scene.tcp(),
            grip_action: action[3] as f64,
        };
        let mw = metaworld_reward(task, &ep.reward_constants, &input);
        let m = ModuleRewards::compute(task, &ep.module_constants, input.hand, input.obj, q);
        let (reward, success, active_module) = match self.config.module {
            Some(Module::Reach) => (m.reach_reward, f64::from(m.reach_success), Module::Reach),
            Some(Module::PullLever) => (m.pull_reward, mw.success, Module::PullLever),
            None => match self.config.reward_mode {
                RewardMode::MetaWorld => (mw.reward, mw.success, m.stage),
                RewardMode::Modular => (m.modular_reward(), mw.success, m.stage),
            },
        };
        // Version 3's reach module is a shortest-path problem: R_reach − 1 ∈ [−1, 0] a step until the first success,
        // which ends the episode, so reaching the ball once is the whole job and holding there earns nothing
        // (docs/design/rewards.md, "Module versions").
        let ends_at_success = self.config.module == Some(Module::Reach) && self.config.module_version.reach_ends_at_success();
        let reward = if ends_at_success { reward - 1.0 } else { reward };
        let terminated = (self.config.terminate_on_success || ends_at_success) && success > 0.0;
        let truncated = ep.steps >= self.config.horizon;
        if terminated {
            ep.over = Some("terminated on success");
        } else if truncated {
            ep.over = Some("horizon reached");
        }
        Ok(Step {
            obs,
            reward,
            terminated,
            truncated,
            info: StepInfo {
                success,
                near_object: mw.near_object,
                grasp_success: mw.grasp_success,
                grasp_reward: mw.grasp_reward,
                in_place_reward: mw.in_place_reward,
                obj_to_target: mw.obj_to_target,
                unscaled_reward: mw.reward,
                task_success: mw.success,
                reach_reward: m.reach_reward,
                pull_reward: m.pull_reward,
                reach_success: f64::from(m.reach_success),
                active_module,
            },
        })
    }

    fn render(&self, width: usize, height: usize) -> Result<Image, EnvError> {
        let ep = self.episode.as_ref().ok_or(EnvError::NotReset)?;
        crate::render::render(&ep.scene, self.config.task, ep.target, width, height)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn non_finite_physics_is_an_error_not_garbage() {
        let mut env = EnvConfig::for_task(Task::WindowClose).build().unwrap();
        env.reset(Some(0)).unwrap();
        env.step(&[0.0; 4]).unwrap();
        // Corrupt the physics state as a solver blow-up would.
        env.episode.as_mut().unwrap().scene.corrupt_hand_velocity();
        let err = env.step(&[0.0; 4]).unwrap_err();
        assert!(matches!(err, EnvError::PhysicsDiverged { step: 2, .. }), "{err:?}");
        assert!(err.to_string().contains("reset"));
        // The broken episode is gone: stepping asks for a reset, and a reset recovers.
        assert_eq!(env.step(&[0.0; 4]).unwrap_err(), EnvError::NotReset);
        env.reset(Some(0)).unwrap();
        assert!(env.step(&[0.0; 4]).unwrap().obs.iter().all(|x| x.is_finite()));
    }
}
