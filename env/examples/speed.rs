//! Single-thread throughput of every task under the docs/reference/metaworld.md, Speed protocol protocol (2000 random-action steps after an
//! untimed reset, autoreset every 500 steps inside the timed loop, median of 5 runs).
//!
//! `cargo run --release -p rapierworld-env --example speed -- [--json] [--fingers MODEL] [steps] [runs]` (MODEL: a
//! finger model's name, default the default model's)
use rapierworld_env::Rng;
use rapierworld_env::{Env, EnvConfig, FingerModel, PhysicsConfig, Task};
use std::time::Instant;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let json = args.iter().any(|a| a == "--json");
    let fingers = match args.iter().position(|a| a == "--fingers") {
        Some(i) => args.get(i + 1).expect("--fingers needs a model's name").parse().unwrap_or_else(|e| panic!("{e}")),
        None => FingerModel::default(),
    };
    let nums: Vec<usize> = args.iter().filter_map(|a| a.parse().ok()).collect();
    let steps = nums.first().copied().unwrap_or(2000);
    let runs = nums.get(1).copied().unwrap_or(5);
    let mut rng = Rng::seed_from_u64(0);
    let actions: Vec<[f32; 4]> = (0..steps).map(|_| [0; 4].map(|_| (rng.next_f64() * 2.0 - 1.0) as f32)).collect();
    let mut out = vec![];
    for task in [Task::DrawerOpen, Task::DrawerClose, Task::WindowOpen, Task::WindowClose] {
        let mut env = EnvConfig::for_task(task).physics(PhysicsConfig::with_fingers(fingers)).build().expect("config");
        let (mut rates, mut resets) = (vec![], vec![]);
        for run in 0..runs {
            env.reset(Some(run as u64)).expect("reset");
            let t0 = Instant::now();
            let mut reset_time = 0.0;
            for (i, a) in actions.iter().enumerate() {
                env.step(a).expect("step");
                if (i + 1) % 500 == 0 {
                    let r0 = Instant::now();
                    env.reset(None).expect("reset");
                    reset_time += r0.elapsed().as_secs_f64();
                }
            }
            rates.push(steps as f64 / t0.elapsed().as_secs_f64());
            resets.push(reset_time * 1e3 / (steps / 500).max(1) as f64);
        }
        out.push((task, median(rates), median(resets)));
    }
    if json {
        let items: Vec<String> = out
            .iter()
            .map(|(t, r, ms)| format!("\"{}\": {{\"steps_per_s\": {r:.1}, \"reset_ms\": {ms:.5}}}", t.name()))
            .collect();
        println!("{{{}}}", items.join(", "));
    } else {
        for (t, r, ms) in out {
            println!("{:<13} {:>9.0} steps/s (median of {runs})  reset {:.4} ms", t.name(), r, ms);
        }
    }
}
