//! Gradient steps per second of the SAC learner alone (no env), for a network shape.
//! `cargo run --release -p rapierworld-agents --example update_speed -- [net_arch] [steps] [serial] [bf16]`,
//! e.g. `-- 256,256,256 200`.
use std::time::Instant;

use rapierworld_agents::{Batch, Learner, Precision, Replay, SacConfig, Transition};
use rapierworld_env::Rng;

const D: rapierworld_agents::Dims = rapierworld_agents::Dims::RAPIERWORLD;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let net_arch: Vec<usize> =
        args.get(1).map_or("256,256,256", |s| s).split(',').map(|w| w.parse().expect("net_arch: widths like 256,256")).collect();
    let steps: usize = args.get(2).map_or(200, |s| s.parse().expect("steps"));
    let serial = args.iter().any(|s| s == "serial");
    let precision = if args.iter().any(|s| s == "bf16") { Precision::Bf16 } else { Precision::Fp32 };
    let cfg = SacConfig { net_arch, parallel_critics: !serial, precision, ..SacConfig::default() };
    cfg.validate().expect("a usable config");
    let mut learner = Learner::new(cfg.clone(), D, 0);
    let mut replay = Replay::plain(10_000, D);
    let mut rng = Rng::seed_from_u64(1);
    for _ in 0..5000 {
        let o: Vec<f32> = (0..39).map(|_| rng.next_f64() as f32).collect();
        let a: Vec<f32> = (0..4).map(|_| rng.next_f64() as f32 * 2.0 - 1.0).collect();
        replay.push(&Transition { obs: &o, action: &a, reward: rng.next_f64() as f32, next_obs: &o, terminated: false });
    }
    let mut b = Batch::with_capacity(cfg.batch_size, D);
    for _ in 0..20 {
        replay.sample(&mut rng, cfg.batch_size, &mut b);
        learner.gradient_step(&b, None).expect("finite losses");
    }
    let t = Instant::now();
    let mut last = None;
    for _ in 0..steps {
        replay.sample(&mut rng, cfg.batch_size, &mut b);
        last = Some(learner.gradient_step(&b, None).expect("finite losses"));
    }
    let dt = t.elapsed().as_secs_f64();
    println!(
        "net_arch {:?} batch {} parallel_critics {}: {:.1} gradient steps/s ({:.2} ms each) last {:?}",
        cfg.net_arch,
        cfg.batch_size,
        cfg.parallel_critics,
        steps as f64 / dt,
        dt * 1000.0 / steps as f64,
        last
    );
}
