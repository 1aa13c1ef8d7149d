//! "No per-step allocation": once warmed up, SAC's gradient steps (and the whole observe → sample →
//! update cycle) allocate nothing on the heap. Counted with a global allocator wrapper. (gemm's
//! packing buffers are reused per thread: the vendored gemm-common patch, vendor/README.md.)

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use rapierworld_agents::config::SacConfig;
use rapierworld_agents::replay::{Batch, Replay, Transition};
use rapierworld_agents::sac::{Learner, Sac};
use rapierworld_env::rng::Rng;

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

#[test]
fn warmed_up_training_allocates_nothing() {
    // as `train` runs it: on a thread of rayon's pool (joins stay local, nothing goes through the
    // global injector queue)
    rapierworld_agents::train::on_pool(check);
}

fn check() {
    // the pool's other threads may still be starting (and allocating their own state) when this
    // runs: wait until each has run something, so that only the training is counted
    rayon::broadcast(|_| ());
    // both code paths: two threads and one
    for parallel in [false, true] {
        let cfg = SacConfig { hidden: 64, layers: 2, batch_size: 64, learning_starts: 100, parallel_critics: parallel, ..SacConfig::default() };
        let mut rng = Rng::seed_from_u64(1);

        // the learner alone
        let mut replay = Replay::plain(1000);
        for _ in 0..300 {
            let (o, a, r, o2) = transition(&mut rng);
            replay.push(&Transition { obs: &o, action: &a, reward: r, next_obs: &o2, terminated: false });
        }
        let mut learner = Learner::<64, 1>::new(cfg.clone(), 0);
        let mut b = Batch::with_capacity(64);
        // warm-up: every thread's GEMM buffers reach their size (which pool thread runs which pass varies)
        for _ in 0..20 {
            replay.sample(&mut rng, 64, &mut b);
            learner.gradient_step(&b, None).unwrap();
        }
        let before = ALLOCS.load(Ordering::Relaxed);
        for _ in 0..20 {
            replay.sample(&mut rng, 64, &mut b);
            learner.gradient_step(&b, None).unwrap();
        }
        let n = ALLOCS.load(Ordering::Relaxed) - before;
        assert_eq!(n, 0, "parallel {parallel}: {n} allocations in 20 gradient steps");

        // the agent: explore, observe (replay push, sampling, gradient step)
        let mut sac = Sac::<64, 1>::new(cfg, Replay::plain(10_000), 3);
        let step = |sac: &mut Sac<64, 1>, rng: &mut Rng| {
            let (o, _, r, o2) = transition(rng);
            let a = sac.explore(&o);
            sac.observe(&Transition { obs: &o, action: &a, reward: r, next_obs: &o2, terminated: false }).unwrap();
        };
        for _ in 0..130 {
            step(&mut sac, &mut rng);
        }
        assert!(sac.learner.updates >= 20);
        let before = ALLOCS.load(Ordering::Relaxed);
        for _ in 0..30 {
            step(&mut sac, &mut rng);
        }
        let n = ALLOCS.load(Ordering::Relaxed) - before;
        assert_eq!(n, 0, "parallel {parallel}: {n} allocations in 30 env steps of training");
    }
}
