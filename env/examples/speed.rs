//! Quick single-thread throughput check: `cargo run --release -p rapierworld-env --example speed`
use rapierworld_env::{Env, EnvConfig, Task};
use std::time::Instant;

fn main() {
    for task in [Task::DrawerOpen, Task::DrawerClose, Task::WindowOpen, Task::WindowClose] {
        let mut env = EnvConfig::for_task(task).build().unwrap();
        let mut rng = rapierworld_env::rng::Rng::seed_from_u64(1);
        env.reset(Some(0)).unwrap();
        let n = 20_000;
        let t0 = Instant::now();
        let mut resets = 0.0;
        for _ in 0..n {
            let a: Vec<f32> = (0..4).map(|_| (rng.next_f64() * 2.0 - 1.0) as f32).collect();
            let s = env.step(&a).unwrap();
            if s.truncated {
                let r0 = Instant::now();
                env.reset(None).unwrap();
                resets += r0.elapsed().as_secs_f64();
            }
        }
        let dt = t0.elapsed().as_secs_f64();
        println!("{:<13} {:>8.0} steps/s  reset {:.3} ms", task.name(), n as f64 / dt, resets / (n / 500) as f64 * 1e3);
    }
}
