//! `VecEnv`: N environments stepped in parallel, with Gymnasium 1.x "next-step" autoreset: the step
//! after an episode ends resets that sub-env (its action is ignored) and returns the reset
//! observation with reward 0 and both flags false.
//!
//! The envs are split into one shard per thread. The calling thread steps shard 0 itself; each other
//! shard has a long-lived worker thread that spins briefly, then parks, waiting for the next batch.
//! A general-purpose pool (rayon) costs tens of microseconds to wake per batch, more than a whole
//! batch of steps here; this hand-off costs well under a microsecond while batches keep coming.

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};
use std::thread::{self, JoinHandle};
use std::time::{Duration, Instant};

use crate::api::{Env, StepInfo, ACT_DIM, OBS_DIM};
use crate::config::EnvConfig;
use crate::env::RapierWorldEnv;
use crate::error::{panic_to_error, EnvError};

/// How long a waiting thread spins before it parks.
const SPIN: Duration = Duration::from_micros(200);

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
        Self {
            obs: vec![0.0; n * OBS_DIM],
            rewards: vec![0.0; n],
            terminated: vec![false; n],
            truncated: vec![false; n],
            infos: vec![StepInfo::BLANK; n],
            reset: vec![false; n],
        }
    }

    fn copy_rows(&mut self, from: &VecStep, offset: usize) {
        let n = from.rewards.len();
        self.obs[offset * OBS_DIM..(offset + n) * OBS_DIM].copy_from_slice(&from.obs);
        self.rewards[offset..offset + n].copy_from_slice(&from.rewards);
        self.terminated[offset..offset + n].copy_from_slice(&from.terminated);
        self.truncated[offset..offset + n].copy_from_slice(&from.truncated);
        self.infos[offset..offset + n].copy_from_slice(&from.infos);
        self.reset[offset..offset + n].copy_from_slice(&from.reset);
    }
}

#[derive(Debug, Clone, Copy)]
enum Job {
    Step,
    /// Reset every env of the shard with its entry of `Shard::seeds`.
    Reset,
}

/// A contiguous group of sub-envs handled by one thread.
struct Shard {
    first: usize,
    envs: Vec<RapierWorldEnv>,
    needs_reset: Vec<bool>,
    actions: Vec<f32>,
    out: VecStep,
    /// Per-env reset seeds for the next `Job::Reset`.
    seeds: Vec<Option<u64>>,
    job: Job,
    error: Option<EnvError>,
}

impl Shard {
    /// Runs the job; a panic inside (a bug) becomes `EnvError::Internal` and every env of the shard
    /// is marked for reset, so the caller gets an error instead of a dead worker.
    fn run(&mut self) {
        self.error = None;
        let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| self.run_job()));
        if let Err(payload) = result {
            self.error = Some(panic_to_error(payload));
            self.needs_reset.iter_mut().for_each(|r| *r = true);
        }
    }

    fn run_job(&mut self) {
        match self.job {
            Job::Reset => {
                for (i, env) in self.envs.iter_mut().enumerate() {
                    match env.reset(self.seeds[i]) {
                        Ok(o) => self.out.obs[i * OBS_DIM..(i + 1) * OBS_DIM].copy_from_slice(&o),
                        Err(e) => self.error = Some(e),
                    }
                    self.needs_reset[i] = false;
                }
            }
            Job::Step => {
                for (i, env) in self.envs.iter_mut().enumerate() {
                    let obs = &mut self.out.obs[i * OBS_DIM..(i + 1) * OBS_DIM];
                    if self.needs_reset[i] {
                        match env.reset(None) {
                            Ok(o) => obs.copy_from_slice(&o),
                            Err(e) => self.error = Some(e),
                        }
                        self.out.rewards[i] = 0.0;
                        self.out.terminated[i] = false;
                        self.out.truncated[i] = false;
                        self.out.infos[i] = StepInfo::BLANK;
                        self.out.reset[i] = true;
                        self.needs_reset[i] = false;
                        continue;
                    }
                    match env.step(&self.actions[i * ACT_DIM..(i + 1) * ACT_DIM]) {
                        Ok(s) => {
                            obs.copy_from_slice(&s.obs);
                            self.out.rewards[i] = s.reward;
                            self.out.terminated[i] = s.terminated;
                            self.out.truncated[i] = s.truncated;
                            self.out.infos[i] = s.info;
                            self.out.reset[i] = false;
                            self.needs_reset[i] = s.terminated || s.truncated;
                        }
                        Err(e) => {
                            // e.g. physics divergence: that sub-env is reset on the next step.
                            self.needs_reset[i] = true;
                            self.error = Some(e);
                        }
                    }
                }
            }
        }
    }
}

struct Shared {
    shard: Mutex<Shard>,
    requested: AtomicU64,
    completed: AtomicU64,
    shutdown: AtomicBool,
}

fn lock(m: &Mutex<Shard>) -> MutexGuard<'_, Shard> {
    // A panic inside a shard (a bug) must not make every later call panic too.
    m.lock().unwrap_or_else(|p| p.into_inner())
}

struct Worker {
    shared: Arc<Shared>,
    handle: Option<JoinHandle<()>>,
}

fn worker_loop(shared: Arc<Shared>) {
    let mut seen = 0u64;
    loop {
        let start = Instant::now();
        loop {
            if shared.shutdown.load(Ordering::Acquire) {
                return;
            }
            if shared.requested.load(Ordering::Acquire) > seen {
                break;
            }
            if start.elapsed() < SPIN {
                std::hint::spin_loop();
            } else {
                thread::park_timeout(Duration::from_millis(5));
            }
        }
        seen = shared.requested.load(Ordering::Acquire);
        lock(&shared.shard).run();
        shared.completed.store(seen, Ordering::Release);
    }
}

/// N independent environments of one configuration, stepped on `threads` threads.
pub struct VecEnv {
    num_envs: usize,
    local: Shard,
    workers: Vec<Worker>,
    out: VecStep,
    started: bool,
}

impl VecEnv {
    /// `num_envs` copies of `config`, stepped on `threads` threads (the caller's included;
    /// 0 = one per available core; never more threads than envs).
    pub fn new(config: EnvConfig, num_envs: usize, threads: usize) -> Result<Self, EnvError> {
        if num_envs == 0 {
            return Err(EnvError::InvalidConfig("num_envs must be at least 1".into()));
        }
        let threads = if threads == 0 { thread::available_parallelism().map_or(1, |n| n.get()) } else { threads };
        let threads = threads.min(num_envs);
        let mut shards = Vec::with_capacity(threads);
        let mut first = 0;
        for t in 0..threads {
            let n = num_envs / threads + usize::from(t < num_envs % threads);
            let envs = (0..n).map(|_| config.clone().build()).collect::<Result<Vec<_>, _>>()?;
            shards.push(Shard {
                first,
                envs,
                needs_reset: vec![false; n],
                seeds: vec![None; n],
                actions: vec![0.0; n * ACT_DIM],
                out: VecStep::new(n),
                job: Job::Step,
                error: None,
            });
            first += n;
        }
        let local = shards.remove(0);
        let mut workers = Vec::new();
        for (i, shard) in shards.into_iter().enumerate() {
            let shared = Arc::new(Shared {
                shard: Mutex::new(shard),
                requested: AtomicU64::new(0),
                completed: AtomicU64::new(0),
                shutdown: AtomicBool::new(false),
            });
            let s = Arc::clone(&shared);
            let handle = thread::Builder::new()
                .name(format!("rapierworld-vec-{}", i + 1))
                .spawn(move || worker_loop(s))
                .map_err(|e| EnvError::InvalidConfig(format!("cannot start a worker thread: {e}")))?;
            workers.push(Worker { shared, handle: Some(handle) });
        }
        Ok(Self { num_envs, local, workers, out: VecStep::new(num_envs), started: false })
    }

    pub fn num_envs(&self) -> usize {
        self.num_envs
    }

    /// Number of threads stepping the envs (the caller's included).
    pub fn num_threads(&self) -> usize {
        1 + self.workers.len()
    }

    /// Runs `f` on sub-env `index` (e.g. to fix its task vector or read its state).
    pub fn with_env<R>(&mut self, index: usize, f: impl FnOnce(&mut RapierWorldEnv) -> R) -> Result<R, EnvError> {
        if index >= self.num_envs {
            return Err(EnvError::InvalidConfig(format!("env index {index} out of range 0..{}", self.num_envs)));
        }
        if index < self.local.envs.len() {
            return Ok(f(&mut self.local.envs[index]));
        }
        for w in &self.workers {
            let mut shard = lock(&w.shared.shard);
            if index < shard.first + shard.envs.len() {
                let first = shard.first;
                return Ok(f(&mut shard.envs[index - first]));
            }
        }
        unreachable!("index checked above")
    }

    /// Steps taken in the current episode of every sub-env.
    pub fn elapsed_steps(&mut self) -> Vec<u32> {
        (0..self.num_envs).map(|i| self.with_env(i, |e| e.elapsed_steps()).unwrap_or(0)).collect()
    }

    fn run(&mut self, job: Job, actions: Option<&[f32]>, seeds: Option<&[Option<u64>]>) -> Result<(), EnvError> {
        for w in &self.workers {
            let mut shard = lock(&w.shared.shard);
            shard.job = job;
            if let Some(s) = seeds {
                let (first, n) = (shard.first, shard.envs.len());
                shard.seeds.copy_from_slice(&s[first..first + n]);
            }
            if let Some(a) = actions {
                let (s, n) = (shard.first * ACT_DIM, shard.envs.len() * ACT_DIM);
                shard.actions.copy_from_slice(&a[s..s + n]);
            }
            drop(shard);
            w.shared.requested.fetch_add(1, Ordering::AcqRel);
            if let Some(h) = &w.handle {
                h.thread().unpark();
            }
        }
        self.local.job = job;
        if let Some(s) = seeds {
            let n = self.local.envs.len();
            self.local.seeds.copy_from_slice(&s[..n]);
        }
        if let Some(a) = actions {
            let n = self.local.envs.len() * ACT_DIM;
            self.local.actions.copy_from_slice(&a[..n]);
        }
        self.local.run();
        self.out.copy_rows(&self.local.out, 0);
        let mut error = self.local.error.take();
        for w in &self.workers {
            let target = w.shared.requested.load(Ordering::Acquire);
            let start = Instant::now();
            while w.shared.completed.load(Ordering::Acquire) < target {
                if start.elapsed() < SPIN {
                    std::hint::spin_loop();
                } else {
                    thread::yield_now();
                }
            }
            let mut shard = lock(&w.shared.shard);
            self.out.copy_rows(&shard.out, shard.first);
            if let Some(e) = shard.error.take() {
                error.get_or_insert(e);
            }
        }
        error.map_or(Ok(()), Err)
    }

    /// Resets every sub-env; with `Some(seed)`, sub-env i gets seed + i (Gymnasium's convention).
    /// Returns the observations, row-major.
    pub fn reset(&mut self, seed: Option<u64>) -> Result<&[f32], EnvError> {
        let seeds: Vec<Option<u64>> = (0..self.num_envs).map(|i| seed.map(|s| s.wrapping_add(i as u64))).collect();
        self.reset_each(&seeds)
    }

    /// Resets every sub-env, sub-env i with `seeds[i]` (`None` continues its generator).
    pub fn reset_each(&mut self, seeds: &[Option<u64>]) -> Result<&[f32], EnvError> {
        if seeds.len() != self.num_envs {
            return Err(EnvError::InvalidConfig(format!(
                "reset needs one seed per sub-env: got {} seeds for {} envs",
                seeds.len(),
                self.num_envs
            )));
        }
        self.run(Job::Reset, None, Some(seeds))?;
        self.started = true;
        Ok(&self.out.obs)
    }

    /// The output of the last `step` (or the reset observations after `reset`).
    pub fn last_step(&self) -> &VecStep {
        &self.out
    }

    /// Steps every sub-env with its row of `actions` (num_envs × 4, row-major). Inputs are checked
    /// before anything moves, so a bad batch changes nothing.
    pub fn step(&mut self, actions: &[f32]) -> Result<&VecStep, EnvError> {
        let expected = self.num_envs * ACT_DIM;
        if actions.len() != expected {
            return Err(EnvError::ActionLength { expected, got: actions.len() });
        }
        if let Some((index, &value)) = actions.iter().enumerate().find(|(_, a)| !a.is_finite()) {
            return Err(EnvError::NonFiniteAction { index, value });
        }
        if !self.started {
            return Err(EnvError::NotReset);
        }
        self.run(Job::Step, Some(actions), None)?;
        Ok(&self.out)
    }
}

impl Drop for VecEnv {
    fn drop(&mut self) {
        for w in &mut self.workers {
            w.shared.shutdown.store(true, Ordering::Release);
            if let Some(h) = w.handle.take() {
                h.thread().unpark();
                let _ = h.join();
            }
        }
    }
}
