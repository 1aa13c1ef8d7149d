//! SAC learns: seeded runs on a module of each kind within CI-sized budgets (docs/agents.md,
//! "Learning", has the measurements these assertions are drawn from).
//!
//! * drawer-open "reach" (from the task's start to the pre-grasp pose above the handle): SAC 2×64,
//!   lr 1e-3, 40 000 env steps. One seed would not say much: at this budget the outcome depends on
//!   the seed (measured final success for seeds 0–5: 0.8, 1.0, 0.4, 0.0, 1.0, 0.5). The test runs
//!   seeds 0–3 and asserts what those measured with margin: every run starts at ≤ 0.2, the mean final
//!   success is ≥ 0.4 (measured 0.55) and at least one seed reaches ≥ 0.9 (seed 1: 1.0).
//! * window-open "pull-lever" (the hand starts at the handle; push the window open): 10/10 from
//!   4 000 env steps for seeds 0 and 1. (Drawer-open's pull-lever now starts at the pre-grasp pose
//!   and includes the descent onto the handle; SAC does not learn it within 20 000 steps, so it is
//!   no CI-sized test: docs/agents.md.)

use rapierworld_agents::{train, Algorithm, SacConfig, TrainSpec};

fn learn(task: &str, module: &str, steps: u64, eval_every: u64, seed: u64) -> rapierworld_agents::Summary {
    let out = std::env::temp_dir().join(format!("rw-learning-{task}-{module}-{seed}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let mut spec = TrainSpec::new(Algorithm::Sac, task, steps, seed, &out);
    spec.module = Some(module.into());
    spec.sac = Some(SacConfig { net_arch: vec![64, 64], learning_rate: 1e-3, ..SacConfig::default() });
    spec.eval_every = eval_every;
    spec.eval_episodes = 10;
    let s = train(&spec).unwrap();
    let _ = std::fs::remove_dir_all(&out);
    s
}

#[test]
fn sac_learns_the_drawer_open_reach_module_over_seeds() {
    let mut finals = vec![];
    for seed in 0..4 {
        let s = learn("drawer-open", "reach", 40_000, 10_000, seed);
        let evals = &s.phases[0].evals;
        assert_eq!((evals[0].0, evals.last().unwrap().0), (0, 40_000));
        assert!(
            evals[0].1.success_rate <= 0.2,
            "seed {seed}: the untrained policy already succeeds: {}",
            evals[0].1.success_rate
        );
        finals.push(evals.last().unwrap().1.success_rate);
    }
    let mean = finals.iter().sum::<f64>() / finals.len() as f64;
    assert!(mean >= 0.4, "mean final success over seeds 0-3 is {mean} (measured 0.55): {finals:?}");
    assert!(finals.iter().any(|f| *f >= 0.9), "no seed reached 90 % within 40 000 steps: {finals:?}");
}

#[test]
fn sac_learns_the_window_open_pull_lever_module() {
    let s = learn("window-open", "pull-lever", 8000, 2000, 0);
    let evals = &s.phases[0].evals;
    let (first, last) = (&evals[0].1, &evals.last().unwrap().1);
    assert_eq!(evals[0].0, 0);
    assert!(first.success_rate <= 0.2, "the untrained policy already succeeds: {}", first.success_rate);
    assert!(
        last.success_rate >= 0.9,
        "SAC did not learn pull-lever in 8000 steps: {:?}",
        evals.iter().map(|e| (e.0, e.1.success_rate)).collect::<Vec<_>>()
    );
    assert!(last.mean_return > 4.0 * first.mean_return);
}
