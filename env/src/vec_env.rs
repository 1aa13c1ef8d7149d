//! `VecEnv`: N environments stepped in parallel on a thread pool, with Gymnasium 1.x "next-step"
//! autoreset: the step after an episode ends resets that sub-env (its action is ignored) and
//! returns the reset observation with reward 0 and both flags false.

use rayon::prelude::*;

use crate::api::{Env, StepInfo, ACT_DIM, OBS_DIM};
use crate::config::{EnvConfig, Module};
use crate::env::RapierWorldEnv;
use crate::error::EnvError;

/// Batched results of one `VecEnv::step`; `obs` is row-major (num_envs × 39).
#[derive(Debug, Clone, PartialEq)]
pub struct VecStep {
    pub obs: Vec<f32>,
    pub rewards: Vec<f64>,
    pub terminated: Vec<bool>,
    pub truncated: Vec<bool>,
    pub infos: Vec<StepInfo>,
    /// Sub-envs that were reset (autoreset) by this step.
    pub reset: Vec<bool>,
}

impl VecStep {
    fn new(n: usize) -> Self {
        let blank = StepInfo {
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
        Self {
            obs: vec![0.0; n * OBS_DIM],
            rewards: vec![0.0; n],
            terminated: vec![false; n],
            truncated: vec![false; n],
            infos: vec![blank; n],
            reset: vec![false; n],
        }
    }
}

/// N independent environments of one configuration, stepped on `threads` worker threads.
pub struct VecEnv {
    envs: Vec<RapierWorldEnv>,
    needs_reset: Vec<bool>,
    pool: rayon::ThreadPool,
    out: VecStep,
    started: bool,
}

impl VecEnv {
    /// `num_envs` copies of `config`, stepped on `threads` threads (0 = one per core).
    pub fn new(config: EnvConfig, num_envs: usize, threads: usize) -> Result<Self, EnvError> {
        if num_envs == 0 {
            return Err(EnvError::InvalidConfig("num_envs must be at least 1".into()));
        }
        let envs = (0..num_envs).map(|_| config.clone().build()).collect::<Result<Vec<_>, _>>()?;
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .thread_name(|i| format!("rapierworld-vec-{i}"))
            .build()
            .map_err(|e| EnvError::InvalidConfig(format!("cannot start the thread pool: {e}")))?;
        Ok(Self { envs, needs_reset: vec![false; num_envs], pool, out: VecStep::new(num_envs), started: false })
    }

    pub fn num_envs(&self) -> usize {
        self.envs.len()
    }

    /// The sub-environments (read-only).
    pub fn envs(&self) -> &[RapierWorldEnv] {
        &self.envs
    }

    /// Mutable access to the sub-environments (e.g. to fix task vectors).
    pub fn envs_mut(&mut self) -> &mut [RapierWorldEnv] {
        &mut self.envs
    }

    /// Resets every sub-env; with `Some(seed)`, sub-env i gets seed + i (Gymnasium's convention).
    /// Returns the observations, row-major.
    pub fn reset(&mut self, seed: Option<u64>) -> Result<Vec<f32>, EnvError> {
        let results: Vec<Result<_, EnvError>> = self.pool.install(|| {
            self.envs
                .par_iter_mut()
                .enumerate()
                .map(|(i, e)| e.reset(seed.map(|s| s.wrapping_add(i as u64))))
                .collect()
        });
        let mut obs = Vec::with_capacity(self.envs.len() * OBS_DIM);
        for r in results {
            obs.extend_from_slice(&r?);
        }
        self.needs_reset.iter_mut().for_each(|x| *x = false);
        self.started = true;
        Ok(obs)
    }

    /// Steps every sub-env with its row of `actions` (num_envs × 4, row-major). Inputs are checked
    /// before anything moves, so a bad batch changes nothing.
    pub fn step(&mut self, actions: &[f32]) -> Result<&VecStep, EnvError> {
        let n = self.envs.len();
        if actions.len() != n * ACT_DIM {
            return Err(EnvError::ActionLength { expected: n * ACT_DIM, got: actions.len() });
        }
        if let Some((index, &value)) = actions.iter().enumerate().find(|(_, a)| !a.is_finite()) {
            return Err(EnvError::NonFiniteAction { index, value });
        }
        if !self.started {
            return Err(EnvError::NotReset);
        }
        let out = &mut self.out;
        let needs_reset = &mut self.needs_reset;
        let envs = &mut self.envs;
        let results: Vec<Result<(), EnvError>> = self.pool.install(|| {
            envs.par_iter_mut()
                .zip(needs_reset.par_iter_mut())
                .zip(actions.par_chunks(ACT_DIM))
                .zip(out.obs.par_chunks_mut(OBS_DIM))
                .zip(out.rewards.par_iter_mut())
                .zip(out.terminated.par_iter_mut())
                .zip(out.truncated.par_iter_mut())
                .zip(out.infos.par_iter_mut())
                .zip(out.reset.par_iter_mut())
                .map(|((((((((env, nr), a), obs), rew), term), trunc), info), was_reset)| {
                    if *nr {
                        let o = env.reset(None)?;
                        obs.copy_from_slice(&o);
                        *rew = 0.0;
                        *term = false;
                        *trunc = false;
                        *was_reset = true;
                        *nr = false;
                        return Ok(());
                    }
                    let s = match env.step(a) {
                        Ok(s) => s,
                        Err(e) => {
                            *nr = true;
                            return Err(e);
                        }
                    };
                    obs.copy_from_slice(&s.obs);
                    *rew = s.reward;
                    *term = s.terminated;
                    *trunc = s.truncated;
                    *info = s.info;
                    *was_reset = false;
                    *nr = s.terminated || s.truncated;
                    Ok(())
                })
                .collect()
        });
        for r in results {
            r?;
        }
        Ok(&self.out)
    }
}
