//! Runs Meta-World's scripted controller on every task and prints success statistics.
//!
//! `cargo run --release -p rapierworld-env --example scripted -- [episodes]`
use rapierworld_env::{scripted_action, Env, EnvConfig, Task};

fn main() {
    let episodes: u64 = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(20);
    println!("task          success  first-success mean (min-max)  mean return   final-step success  max slide");
    for task in [Task::DrawerOpen, Task::DrawerClose, Task::WindowOpen, Task::WindowClose] {
        let mut env = EnvConfig::for_task(task).build().expect("config");
        let (mut ok, mut firsts, mut returns, mut final_ok) = (0, vec![], vec![], 0);
        let mut extreme: f64 = 0.0;
        for ep in 0..episodes {
            let mut obs = env.reset(Some(ep)).expect("reset");
            let mut first = None;
            let mut ret = 0.0;
            for t in 1..=500 {
                let s = env.step(&scripted_action(task, &obs)).expect("step");
                ret += s.reward;
                if s.info.success > 0.0 && first.is_none() {
                    first = Some(t);
                }
                let q = env.slide().unwrap();
                if q.abs() > extreme.abs() {
                    extreme = q;
                }
                if t == 500 && s.info.success > 0.0 {
                    final_ok += 1;
                }
                obs = s.obs;
            }
            if let Some(f) = first {
                ok += 1;
                firsts.push(f);
            }
            returns.push(ret);
        }
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len().max(1) as f64;
        let f: Vec<f64> = firsts.iter().map(|&x| x as f64).collect();
        println!(
            "{:<13} {:>3}/{:<3}  {:>6.1} ({}-{})                 {:>8.1}     {:>3}/{:<3}            {:+.4}",
            task.name(),
            ok,
            episodes,
            mean(&f),
            firsts.iter().min().unwrap_or(&0),
            firsts.iter().max().unwrap_or(&0),
            mean(&returns),
            final_ok,
            episodes,
            extreme
        );
    }
}
