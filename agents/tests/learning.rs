//! SAC learns: seeded runs reach ≥ 90 % evaluation success on a module of each kind within
//! CI-sized budgets (docs/agents.md, "Learning", has the measurements).
//!
//! * drawer-open "reach" (from the task's start to the pre-grasp pose above the handle): SAC 2×64,
//!   lr 1e-3, seed 0 reaches 10/10 at 30 000 env steps and holds it to 60 000 (docs/agents.md also
//!   lists the seeds that are slower).
//! * window-open "pull-lever" (the hand starts at the handle; push the window open): 10/10 from
//!   4 000 env steps for seeds 0 and 1. (Drawer-open's pull-lever now starts at the pre-grasp pose
//!   and includes the descent onto the handle; SAC does not learn it within 20 000 steps, so it is
//!   no CI-sized test: docs/agents.md.)

use rapierworld_agents::config::SacConfig;
use rapierworld_agents::{train, TrainSpec};

fn learn(task: &str, module: &str, steps: u64, eval_every: u64) -> rapierworld_agents::train::Summary {
    let out = std::env::temp_dir().join(format!("rw-learning-{task}-{module}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let mut spec = TrainSpec::new("sac", task, steps, 0, &out);
    spec.module = Some(module.into());
    spec.sac = Some(SacConfig { hidden: 64, layers: 2, learning_rate: 1e-3, ..SacConfig::default() });
    spec.eval_every = eval_every;
    spec.eval_episodes = 10;
    let s = train(&spec).unwrap();
    let _ = std::fs::remove_dir_all(&out);
    s
}

#[test]
fn sac_learns_the_drawer_open_reach_module() {
    let s = learn("drawer-open", "reach", 40_000, 10_000);
    let evals = &s.phases[0].evals;
    let (first, last) = (&evals[0].1, &evals.last().unwrap().1);
    assert_eq!((evals[0].0, evals.last().unwrap().0), (0, 40_000));
    assert!(first.success_rate <= 0.2, "the untrained policy already succeeds: {}", first.success_rate);
    assert!(last.success_rate >= 0.9, "SAC did not learn reach in 40 000 steps: {:?}",
        evals.iter().map(|e| (e.0, e.1.success_rate)).collect::<Vec<_>>());
    assert!(last.mean_return > 4.0 * first.mean_return);
}

#[test]
fn sac_learns_the_window_open_pull_lever_module() {
    let s = learn("window-open", "pull-lever", 8000, 2000);
    let evals = &s.phases[0].evals;
    let (first, last) = (&evals[0].1, &evals.last().unwrap().1);
    assert_eq!(evals[0].0, 0);
    assert!(first.success_rate <= 0.2, "the untrained policy already succeeds: {}", first.success_rate);
    assert!(last.success_rate >= 0.9, "SAC did not learn pull-lever in 8000 steps: {:?}",
        evals.iter().map(|e| (e.0, e.1.success_rate)).collect::<Vec<_>>());
    assert!(last.mean_return > 4.0 * first.mean_return);
}
