//! Every seed a run derives from its own seed, in one place. A phase's seed seeds its learner (fresh
//! networks, action noise, replay sampling: `crate::sac`) and its env's first reset; evaluations use
//! `crate::phase::EVAL_SEED`, the same for every run.

/// The seeds of a run with seed `run`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Seeds {
    run: u64,
}

/// Phases of one task in HASAC's sequence are seeded `TASK_STRIDE` apart (room for its modules).
const TASK_STRIDE: u64 = 1000;
/// A task's module phases are `MODULE_STRIDE` apart from its first.
const MODULE_STRIDE: u64 = 10;
/// A task's task stage, past its modules.
const TASK_STAGE: u64 = 500;
/// Mixed into the seeds of the hyper-actors, so that none shares a learner's networks.
const HYPER_TASK: u64 = 0x5EED_7A5C;
const HYPER_MODULE: u64 = 0x5EED_3000;

impl Seeds {
    pub fn of(run: u64) -> Self {
        Self { run }
    }

    /// A SAC run's one phase: the run's seed itself.
    pub fn single_phase(self) -> u64 {
        self.run
    }

    /// HASAC: module `module_index` (reach 0, pull-lever 1) of the `task_index`-th task.
    pub fn module_phase(self, task_index: usize, module_index: usize) -> u64 {
        self.run.wrapping_add(TASK_STRIDE * task_index as u64 + MODULE_STRIDE * module_index as u64)
    }

    /// HASAC: the task stage of the `task_index`-th task.
    pub fn task_phase(self, task_index: usize) -> u64 {
        self.run.wrapping_add(TASK_STRIDE * task_index as u64 + TASK_STAGE)
    }

    /// HASAC: ρ^T (weights and noise stream).
    pub fn hyper_task(self) -> u64 {
        self.run ^ HYPER_TASK
    }

    /// HASAC: ρ^{M_i} of the `task_index`-th task.
    pub fn hyper_module(self, task_index: usize) -> u64 {
        self.run.wrapping_add(task_index as u64) ^ HYPER_MODULE
    }

    /// The action-noise seed of an output policy evaluated once (deterministic actions: unused by
    /// the evaluation, fixed so that nothing depends on it).
    pub fn output_policy(self) -> u64 {
        self.run
    }

    /// The first reset of a phase resumed after `steps_done` of its steps: a seed no earlier part of
    /// the phase used for its first reset.
    pub fn resumed_reset(phase_seed: u64, steps_done: u64) -> u64 {
        phase_seed.wrapping_add(steps_done)
    }
}
