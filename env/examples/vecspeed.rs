//! VecEnv vs sequential single envs: `cargo run --release -p rapierworld-env --example vecspeed`
use rapierworld_env::Rng;
use rapierworld_env::{Env, EnvConfig, Task, VecEnv};
use std::time::Instant;

fn main() {
    let n: usize = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(16);
    let iters = 3000;
    let mut rng = Rng::seed_from_u64(0);
    let actions: Vec<f32> = (0..n * 4 * 500).map(|_| (rng.next_f64() * 2.0 - 1.0) as f32).collect();
    let cfg = EnvConfig::for_task(Task::DrawerOpen);
    let mut singles: Vec<_> = (0..n).map(|_| cfg.clone().build().unwrap()).collect();
    for (i, e) in singles.iter_mut().enumerate() {
        e.reset(Some(i as u64)).unwrap();
    }
    let t0 = Instant::now();
    for t in 0..iters {
        let k = (t % 500) * n * 4;
        for (i, e) in singles.iter_mut().enumerate() {
            let s = e.step(&actions[k + i * 4..k + i * 4 + 4]).unwrap();
            if s.truncated {
                e.reset(None).unwrap();
            }
        }
    }
    let seq = (n * iters) as f64 / t0.elapsed().as_secs_f64();
    println!("sequential singles: {seq:.0} steps/s");
    for threads in [1, 2] {
        let mut v = VecEnv::new(cfg.clone(), n, threads).unwrap();
        v.reset(Some(0)).unwrap();
        let t0 = Instant::now();
        for t in 0..iters {
            let k = (t % 500) * n * 4;
            v.step(&actions[k..k + n * 4]).unwrap();
        }
        let r = (n * iters) as f64 / t0.elapsed().as_secs_f64();
        println!("VecEnv {threads} thread(s): {r:.0} steps/s ({:.2}x sequential)", r / seq);
    }
}
