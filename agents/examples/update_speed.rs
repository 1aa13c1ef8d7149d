//! Gradient steps per second of the SAC learner alone (no env), for a network shape.
//! `cargo run --release -p rapierworld-agents --example update_speed -- 256 3 [steps] [serial]`
use rapierworld_agents::config::SacConfig;
use rapierworld_agents::replay::{Replay, Transition};
use rapierworld_agents::sac::Learner;
use rapierworld_env::rng::Rng;
use std::time::Instant;

fn run<const H: usize, const R: usize>(cfg: SacConfig, steps: usize) {
    let mut learner = Learner::<H, R>::new(cfg.clone(), 0);
    let mut replay = Replay::plain(10_000);
    let mut rng = Rng::seed_from_u64(1);
    for _ in 0..5000 {
        let o: Vec<f32> = (0..39).map(|_| rng.next_f64() as f32).collect();
        let a: Vec<f32> = (0..4).map(|_| rng.next_f64() as f32 * 2.0 - 1.0).collect();
        replay.push(&Transition { obs: &o, action: &a, reward: rng.next_f64() as f32, next_obs: &o, terminated: false });
    }
    let mut b = rapierworld_agents::replay::Batch::with_capacity(cfg.batch_size);
    for _ in 0..20 {
        replay.sample(&mut rng, cfg.batch_size, &mut b);
        learner.gradient_step(&b, None).unwrap();
    }
    let t = Instant::now();
    let mut last = None;
    for _ in 0..steps {
        replay.sample(&mut rng, cfg.batch_size, &mut b);
        last = Some(learner.gradient_step(&b, None).unwrap());
    }
    let dt = t.elapsed().as_secs_f64();
    println!("{}x{} batch {} parallel_critics {}: {:.1} gradient steps/s ({:.2} ms each) last {:?}", R + 1, H, cfg.batch_size, cfg.parallel_critics, steps as f64 / dt, dt * 1000.0 / steps as f64, last);
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let hidden: usize = args.get(1).map_or(256, |s| s.parse().unwrap());
    let layers: usize = args.get(2).map_or(3, |s| s.parse().unwrap());
    let steps: usize = args.get(3).map_or(200, |s| s.parse().unwrap());
    let serial = args.get(4).is_some_and(|s| s == "serial");
    let cfg = SacConfig { hidden, layers, parallel_critics: !serial, ..SacConfig::default() };
    match (hidden, layers) {
        (256, 3) => run::<256, 2>(cfg, steps),
        (256, 2) => run::<256, 1>(cfg, steps),
        (64, 2) => run::<64, 1>(cfg, steps),
        _ => panic!("unsupported"),
    }
}
