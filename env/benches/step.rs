//! Criterion benchmarks of env step and reset per task, and of VecEnv on 1 vs 2 threads.
//! `cargo bench -p rapierworld-env --bench step`
use criterion::{criterion_group, criterion_main, BatchSize, Criterion, Throughput};
use rapierworld_env::Rng;
use rapierworld_env::{scripted_action, Env, EnvConfig, Task, VecEnv};

const TASKS: [Task; 4] = [Task::DrawerOpen, Task::DrawerClose, Task::WindowOpen, Task::WindowClose];

fn random_actions(n: usize) -> Vec<[f32; 4]> {
    let mut rng = Rng::seed_from_u64(0);
    (0..n).map(|_| [0; 4].map(|_| (rng.next_f64() * 2.0 - 1.0) as f32)).collect()
}

fn step(c: &mut Criterion) {
    let actions = random_actions(500);
    let mut g = c.benchmark_group("step");
    g.throughput(Throughput::Elements(1));
    for task in TASKS {
        // Random actions (like Meta-World's measurement, docs/reference/metaworld.md, Speed protocol), autoreset at the horizon.
        let mut env = EnvConfig::for_task(task).build().unwrap();
        env.reset(Some(0)).unwrap();
        let mut i = 0;
        g.bench_function(format!("{}/random", task.name()), |b| {
            b.iter(|| {
                let s = env.step(&actions[i % 500]).unwrap();
                i += 1;
                if s.truncated {
                    env.reset(None).unwrap();
                }
                s.reward
            })
        });
        // Scripted actions: the contact-heavy case (hand pulling or pushing the handle).
        let mut env = EnvConfig::for_task(task).build().unwrap();
        let mut obs = env.reset(Some(0)).unwrap();
        g.bench_function(format!("{}/scripted", task.name()), |b| {
            b.iter(|| {
                let s = env.step(&scripted_action(task, &obs)).unwrap();
                obs = if s.truncated { env.reset(None).unwrap() } else { s.obs };
                s.reward
            })
        });
    }
    g.finish();
}

fn reset(c: &mut Criterion) {
    let mut g = c.benchmark_group("reset");
    for task in TASKS {
        let mut env = EnvConfig::for_task(task).build().unwrap();
        let mut seed = 0;
        g.bench_function(task.name(), |b| {
            b.iter(|| {
                seed += 1;
                env.reset(Some(seed)).unwrap()
            })
        });
    }
    g.finish();
}

fn vec_env(c: &mut Criterion) {
    let n = 16;
    let actions: Vec<f32> = random_actions(500 * n).iter().flatten().copied().collect();
    let mut g = c.benchmark_group("vec_env_16");
    g.throughput(Throughput::Elements(n as u64));
    for threads in [1, 2] {
        let mut v = VecEnv::new(EnvConfig::for_task(Task::DrawerOpen), n, threads).unwrap();
        v.reset(Some(0)).unwrap();
        let mut i = 0;
        g.bench_function(format!("drawer-open/{threads}-threads"), |b| {
            b.iter_batched(
                || (),
                |_| {
                    let k = (i % 500) * n * 4;
                    i += 1;
                    v.step(&actions[k..k + n * 4]).unwrap().rewards[0]
                },
                BatchSize::SmallInput,
            )
        });
    }
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(30).measurement_time(std::time::Duration::from_secs(3)).warm_up_time(std::time::Duration::from_secs(1));
    targets = step, reset, vec_env
}
criterion_main!(benches);
