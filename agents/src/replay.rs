//! Replay buffers: a preallocated FIFO ring (stable-baselines3's `ReplayBuffer`, capacity 1e6 by
//! default) and HASAC's elite buffer pair (Algorithm 1: transitions whose reward passes a threshold
//! go to D_e, the others to D; batches mix both with a fixed elite fraction).
//!
//! Nothing here allocates after construction: pushes copy into the rings, batches are written into a
//! reused [`Batch`]. The ring storage is allocated zeroed, so untouched capacity costs no memory.

use rapierworld_env::Rng;
use serde::{Deserialize, Serialize};

use crate::nn::Dims;

/// One transition. `terminated` is the true terminal flag: a time-limit truncation is not terminal
/// (the target bootstraps from `next_obs`), as stable-baselines3's `handle_timeout_termination`.
#[derive(Debug, Clone, Copy)]
pub struct Transition<'a> {
    pub obs: &'a [f32],
    pub action: &'a [f32],
    pub reward: f32,
    pub next_obs: &'a [f32],
    pub terminated: bool,
}

/// A sampled minibatch, row-major, reused across updates.
#[derive(Debug, Clone, Default)]
pub struct Batch {
    pub rows: usize,
    pub obs: Vec<f32>,
    pub action: Vec<f32>,
    pub reward: Vec<f32>,
    pub next_obs: Vec<f32>,
    /// 1.0 where the transition was terminal.
    pub done: Vec<f32>,
    /// How many of the rows came from the elite buffer.
    pub elite_rows: usize,
}

impl Batch {
    pub fn with_capacity(rows: usize, dims: Dims) -> Self {
        Self {
            rows: 0,
            obs: Vec::with_capacity(rows * dims.obs),
            action: Vec::with_capacity(rows * dims.act),
            reward: Vec::with_capacity(rows),
            next_obs: Vec::with_capacity(rows * dims.obs),
            done: Vec::with_capacity(rows),
            elite_rows: 0,
        }
    }

    fn clear(&mut self) {
        self.rows = 0;
        self.elite_rows = 0;
        self.obs.clear();
        self.action.clear();
        self.reward.clear();
        self.next_obs.clear();
        self.done.clear();
    }
}

/// A FIFO ring of transitions with uniform sampling (with replacement, as stable-baselines3).
#[derive(Debug, Clone)]
pub struct ReplayBuffer {
    dims: Dims,
    capacity: usize,
    len: usize,
    next: usize,
    obs: Vec<f32>,
    action: Vec<f32>,
    reward: Vec<f32>,
    next_obs: Vec<f32>,
    done: Vec<f32>,
}

impl ReplayBuffer {
    pub fn new(capacity: usize, dims: Dims) -> Self {
        assert!(capacity > 0, "replay capacity must be positive");
        Self {
            dims,
            capacity,
            len: 0,
            next: 0,
            obs: vec![0.0; capacity * dims.obs],
            action: vec![0.0; capacity * dims.act],
            reward: vec![0.0; capacity],
            next_obs: vec![0.0; capacity * dims.obs],
            done: vec![0.0; capacity],
        }
    }

    pub fn len(&self) -> usize {
        self.len
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Stores `t`, overwriting the oldest transition once full.
    pub fn push(&mut self, t: &Transition<'_>) {
        let (i, Dims { obs: o, act: a }) = (self.next, self.dims);
        self.obs[i * o..(i + 1) * o].copy_from_slice(t.obs);
        self.action[i * a..(i + 1) * a].copy_from_slice(t.action);
        self.reward[i] = t.reward;
        self.next_obs[i * o..(i + 1) * o].copy_from_slice(t.next_obs);
        self.done[i] = if t.terminated { 1.0 } else { 0.0 };
        self.next = (i + 1) % self.capacity;
        self.len = (self.len + 1).min(self.capacity);
    }

    /// The reward stored at ring slot `i` (for the tests).
    #[cfg(test)]
    fn reward_at(&self, i: usize) -> f32 {
        self.reward[i]
    }

    /// Appends `n` uniformly drawn transitions to `out`.
    pub fn sample_into(&self, rng: &mut Rng, n: usize, out: &mut Batch) {
        assert!(self.len > 0, "cannot sample from an empty buffer");
        let Dims { obs: o, act: a } = self.dims;
        for _ in 0..n {
            let i = rng.below(self.len as u64) as usize;
            out.obs.extend_from_slice(&self.obs[i * o..(i + 1) * o]);
            out.action.extend_from_slice(&self.action[i * a..(i + 1) * a]);
            out.reward.push(self.reward[i]);
            out.next_obs.extend_from_slice(&self.next_obs[i * o..(i + 1) * o]);
            out.done.push(self.done[i]);
        }
        out.rows += n;
    }
}

/// Rewards a quantile threshold needs before it is first set.
pub const ELITE_MIN_REWARDS: usize = 1000;

/// How the elite threshold ζ is set.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EliteThreshold {
    /// A fixed reward: r > ζ goes to the elite buffer.
    Absolute(f64),
    /// The q-quantile of the last `window` rewards: first set once min(window, 1000) rewards are seen
    /// (nothing is elite before), then recomputed every window/16 pushes.
    Quantile { q: f64, window: usize },
}

/// The replay of one learner: D alone (SAC), or D and the elite buffer D_e (HASAC).
#[derive(Debug, Clone)]
pub struct Replay {
    main: ReplayBuffer,
    elite: Option<EliteState>,
}

#[derive(Debug, Clone)]
struct EliteState {
    buffer: ReplayBuffer,
    threshold: EliteThreshold,
    fraction: f64,
    current: f64,
    recent: Vec<f32>,
    recent_next: usize,
    recent_len: usize,
    since_update: usize,
    scratch: Vec<f32>,
}

impl Replay {
    /// A plain FIFO buffer D of transitions of `dims`.
    pub fn plain(capacity: usize, dims: Dims) -> Self {
        Self { main: ReplayBuffer::new(capacity, dims), elite: None }
    }

    /// D plus an elite buffer D_e of `elite_capacity`; batches take `fraction` of their rows from D_e
    /// (when it holds anything).
    pub fn with_elite(dims: Dims, capacity: usize, elite_capacity: usize, threshold: EliteThreshold, fraction: f64) -> Self {
        assert!((0.0..=1.0).contains(&fraction), "elite fraction must be in [0, 1]");
        let window = match threshold {
            EliteThreshold::Quantile { window, q } => {
                assert!(window > 0 && (0.0..=1.0).contains(&q), "quantile threshold needs window > 0 and q in [0, 1]");
                window
            }
            EliteThreshold::Absolute(_) => 0,
        };
        let current = match threshold {
            EliteThreshold::Absolute(z) => z,
            EliteThreshold::Quantile { .. } => f64::INFINITY,
        };
        Self {
            main: ReplayBuffer::new(capacity, dims),
            elite: Some(EliteState {
                buffer: ReplayBuffer::new(elite_capacity, dims),
                threshold,
                fraction,
                current,
                recent: vec![0.0; window],
                recent_next: 0,
                recent_len: 0,
                since_update: 0,
                scratch: Vec::with_capacity(window),
            }),
        }
    }

    /// The sizes of the transitions it stores.
    pub fn dims(&self) -> Dims {
        self.main.dims
    }

    /// Transitions in D and D_e together.
    pub fn len(&self) -> usize {
        self.main.len() + self.elite.as_ref().map_or(0, |e| e.buffer.len())
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The plain buffer D (for the tests).
    #[cfg(test)]
    fn main(&self) -> &ReplayBuffer {
        &self.main
    }

    pub fn elite(&self) -> Option<&ReplayBuffer> {
        self.elite.as_ref().map(|e| &e.buffer)
    }

    /// The current elite threshold ζ (None without an elite buffer).
    pub fn elite_threshold(&self) -> Option<f64> {
        self.elite.as_ref().map(|e| e.current)
    }

    /// Routes `t` to D_e if its reward passes the threshold, to D otherwise.
    pub fn push(&mut self, t: &Transition<'_>) {
        match &mut self.elite {
            None => self.main.push(t),
            Some(e) => {
                if f64::from(t.reward) > e.current {
                    e.buffer.push(t);
                } else {
                    self.main.push(t);
                }
                e.observe(t.reward);
            }
        }
    }

    /// Fills `out` with `n` rows: round(fraction · n) from D_e (if non-empty), the rest from D (or
    /// all from D_e while D is empty).
    pub fn sample(&self, rng: &mut Rng, n: usize, out: &mut Batch) {
        out.clear();
        let (elite_n, elite) = match &self.elite {
            Some(e) if !e.buffer.is_empty() => {
                let k = if self.main.is_empty() { n } else { (e.fraction * n as f64).round() as usize };
                (k, Some(&e.buffer))
            }
            _ => (0, None),
        };
        if let Some(b) = elite {
            b.sample_into(rng, elite_n, out);
        }
        if n > elite_n {
            self.main.sample_into(rng, n - elite_n, out);
        }
        out.elite_rows = elite_n;
    }
}

impl EliteState {
    fn observe(&mut self, r: f32) {
        if let EliteThreshold::Quantile { q, window } = self.threshold {
            self.recent[self.recent_next] = r;
            self.recent_next = (self.recent_next + 1) % window;
            self.recent_len = (self.recent_len + 1).min(window);
            self.since_update += 1;
            // ζ is first set once min(window, 1000) rewards are seen (short runs get elite data too),
            // then refreshed every window/16 pushes over the rewards in the window
            let warm = self.recent_len >= window.min(ELITE_MIN_REWARDS);
            if warm && (self.current.is_infinite() || self.since_update >= (window / 16).max(1)) {
                self.since_update = 0;
                self.scratch.clear();
                self.scratch.extend_from_slice(&self.recent[..self.recent_len]);
                let k = ((self.recent_len - 1) as f64 * q).round() as usize;
                let (_, v, _) = self.scratch.select_nth_unstable_by(k, f32::total_cmp);
                self.current = f64::from(*v);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const D: Dims = Dims::RAPIERWORLD;
    const OBS_DIM: usize = D.obs;
    const ACT_DIM: usize = D.act;

    fn t(r: f32, obs: &[f32; OBS_DIM]) -> Transition<'_> {
        Transition { obs, action: &[0.1, 0.2, 0.3, 0.4], reward: r, next_obs: obs, terminated: r > 100.0 }
    }

    #[test]
    fn ring_wraps_around_and_keeps_the_newest() {
        let mut b = ReplayBuffer::new(3, D);
        let o = [0.0; OBS_DIM];
        for r in 0..5 {
            b.push(&t(r as f32, &o));
        }
        assert_eq!(b.len(), 3);
        // slots: 3, 4, 2 (slot 0 and 1 overwritten by rewards 3 and 4)
        assert_eq!([b.reward_at(0), b.reward_at(1), b.reward_at(2)], [3.0, 4.0, 2.0]);
        let mut rng = Rng::seed_from_u64(0);
        let mut out = Batch::with_capacity(64, D);
        b.sample_into(&mut rng, 64, &mut out);
        assert!(out.reward.iter().all(|r| [2.0, 3.0, 4.0].contains(r)));
        assert_eq!((out.rows, out.obs.len(), out.action.len()), (64, 64 * OBS_DIM, 64 * ACT_DIM));
    }

    #[test]
    fn samples_cover_the_buffer_uniformly() {
        let mut b = ReplayBuffer::new(4, D);
        let o = [0.0; OBS_DIM];
        for r in 0..4 {
            b.push(&t(r as f32, &o));
        }
        let mut rng = Rng::seed_from_u64(1);
        let mut out = Batch::with_capacity(8000, D);
        b.sample_into(&mut rng, 8000, &mut out);
        for r in 0..4 {
            let c = out.reward.iter().filter(|x| **x == r as f32).count();
            assert!((1800..2200).contains(&c), "reward {r} drawn {c} times of 8000");
        }
    }

    #[test]
    fn elite_routing_and_batch_mix() {
        let mut rp = Replay::with_elite(D, 100, 100, EliteThreshold::Absolute(5.0), 0.25);
        let o = [0.0; OBS_DIM];
        for r in [1.0, 6.0, 2.0, 9.0, 5.0] {
            rp.push(&t(r, &o));
        }
        // strictly greater than the threshold is elite; 5.0 is not
        assert_eq!(rp.main().len(), 3);
        assert_eq!(rp.elite().unwrap().len(), 2);
        let mut rng = Rng::seed_from_u64(2);
        let mut out = Batch::with_capacity(16, D);
        rp.sample(&mut rng, 16, &mut out);
        assert_eq!((out.rows, out.elite_rows), (16, 4));
        assert!(out.reward[..4].iter().all(|r| *r > 5.0));
        assert!(out.reward[4..].iter().all(|r| *r <= 5.0));
        assert_eq!(out.done.iter().filter(|d| **d == 1.0).count(), 0);
    }

    #[test]
    fn elite_quantile_threshold_follows_recent_rewards() {
        let mut rp = Replay::with_elite(D, 1000, 1000, EliteThreshold::Quantile { q: 0.9, window: 100 }, 0.5);
        let o = [0.0; OBS_DIM];
        for i in 0..100 {
            rp.push(&t(i as f32, &o));
        }
        // nothing elite before the window filled; then ζ = the 0.9-quantile of 0..99
        assert_eq!(rp.elite().unwrap().len(), 0);
        assert_eq!(rp.elite_threshold(), Some(89.0));
        rp.push(&t(95.0, &o));
        rp.push(&t(50.0, &o));
        assert_eq!(rp.elite().unwrap().len(), 1);
    }

    #[test]
    fn elite_quantile_starts_before_a_long_window_fills() {
        let mut rp = Replay::with_elite(D, 5000, 5000, EliteThreshold::Quantile { q: 0.9, window: 10_000 }, 0.5);
        let o = [0.0; OBS_DIM];
        for i in 0..999 {
            rp.push(&t(i as f32, &o));
        }
        assert_eq!(rp.elite_threshold(), Some(f64::INFINITY));
        rp.push(&t(999.0, &o));
        assert_eq!(rp.elite_threshold(), Some(899.0)); // 0.9-quantile of 0..=999
        rp.push(&t(950.0, &o));
        assert_eq!(rp.elite().unwrap().len(), 1);
    }

    #[test]
    fn plain_replay_never_uses_an_elite_buffer() {
        let mut rp = Replay::plain(10, D);
        let o = [0.0; OBS_DIM];
        rp.push(&t(1e9, &o));
        assert!(rp.elite().is_none() && rp.elite_threshold().is_none());
        let mut out = Batch::with_capacity(4, D);
        rp.sample(&mut Rng::seed_from_u64(0), 4, &mut out);
        assert_eq!((out.rows, out.elite_rows), (4, 0));
        assert!(out.done.iter().all(|d| *d == 1.0)); // r > 100 marked terminal in the helper
    }
}
