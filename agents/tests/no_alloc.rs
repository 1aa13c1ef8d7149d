//! The replay path allocates nothing once built: pushes copy into the preallocated rings and batches
//! are written into a reused `Batch` (replay.rs). Counted with a global allocator wrapper.
//!
//! The gradient step itself is not allocation-free: gemm 0.19 allocates its packing buffers on every
//! call, and no published gemm API takes a caller's buffer. The vendored gemm 0.15 patch that reused
//! them per thread was dropped after interleaved A/B runs showed it bought nothing measurable
//! (docs/studies/benchmarks.md, "gemm"); `allocations_per_gradient_step_stay_constant` keeps the count from
//! growing with the run.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use rapierworld_agents::{Batch, EliteThreshold, Learner, Replay, SacConfig, Transition};
use rapierworld_env::Rng;

const D: rapierworld_agents::Dims = rapierworld_agents::Dims::RAPIERWORLD;

struct Counting;
static ALLOCS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        ALLOCS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.alloc(l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        ALLOCS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.realloc(p, l, n) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn transition(rng: &mut Rng) -> ([f32; 39], [f32; 4], f32, [f32; 39]) {
    let o = [0; 39].map(|_| rng.next_f64() as f32);
    let a = [0; 4].map(|_| rng.next_f64() as f32 * 2.0 - 1.0);
    let o2 = [0; 39].map(|_| rng.next_f64() as f32);
    (o, a, rng.next_f64() as f32, o2)
}

/// One test function: the allocation counter is global, so two tests running on parallel test
/// threads would count each other's allocations.
#[test]
fn allocation_counts() {
    replay_push_and_sample_allocate_nothing();
    allocations_per_gradient_step_stay_constant();
}

fn replay_push_and_sample_allocate_nothing() {
    for mut replay in
        [Replay::plain(500, D), Replay::with_elite(D, 500, 100, EliteThreshold::Quantile { q: 0.9, window: 200 }, 0.25)]
    {
        let mut rng = Rng::seed_from_u64(1);
        let mut b = Batch::with_capacity(64, D);
        // fill past capacity once (the rings wrap) and size the batch
        for _ in 0..700 {
            let (o, a, r, o2) = transition(&mut rng);
            replay.push(&Transition { obs: &o, action: &a, reward: r, next_obs: &o2, terminated: false });
        }
        replay.sample(&mut rng, 64, &mut b);
        let before = ALLOCS.load(Ordering::Relaxed);
        for _ in 0..300 {
            let (o, a, r, o2) = transition(&mut rng);
            replay.push(&Transition { obs: &o, action: &a, reward: r, next_obs: &o2, terminated: r > 0.5 });
            replay.sample(&mut rng, 64, &mut b);
        }
        let n = ALLOCS.load(Ordering::Relaxed) - before;
        assert_eq!(n, 0, "{n} allocations in 300 pushes and samples");
    }
}

fn allocations_per_gradient_step_stay_constant() {
    rapierworld_agents::on_pool(|| {
        // the pool's threads may still be starting (and allocating their own state): wait for them
        rayon::broadcast(|_| ());
        let cfg = SacConfig { net_arch: vec![64, 64], batch_size: 64, parallel_critics: false, ..SacConfig::default() };
        let mut rng = Rng::seed_from_u64(1);
        let mut replay = Replay::plain(1000, D);
        for _ in 0..300 {
            let (o, a, r, o2) = transition(&mut rng);
            replay.push(&Transition { obs: &o, action: &a, reward: r, next_obs: &o2, terminated: false });
        }
        let mut learner = Learner::new(cfg, D, 0);
        let mut b = Batch::with_capacity(64, D);
        let mut per_step = vec![];
        for step in 0..30 {
            replay.sample(&mut rng, 64, &mut b);
            let before = ALLOCS.load(Ordering::Relaxed);
            learner.gradient_step(&b, None).unwrap();
            if step >= 5 {
                per_step.push(ALLOCS.load(Ordering::Relaxed) - before);
            }
        }
        // gemm's packing buffers only: the same number every step, no buffer of ours regrowing
        assert!(per_step.iter().all(|n| *n == per_step[0]), "allocations per gradient step vary: {per_step:?}");
        eprintln!("{} allocations per [64, 64] gradient step (batch 64, one thread)", per_step[0]);
    });
}
