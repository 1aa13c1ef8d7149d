//! SAC learns: a seeded run reaches ≥ 90 % evaluation success on a module within a CI-sized budget.
//!
//! The module is drawer-open's "pull-lever" (the hand starts at the handle; pull the drawer open).
//! Measured (docs/agents.md, "Learning"): SAC 2×64, lr 1e-3 reaches 10/10 at 5000 env steps for seeds
//! 0 and 1. The "reach" modules are much harder for SAC at these budgets (the 2 cm handle pose: with
//! closed fingers the hand stops 2.7 cm short of drawer-open's handle), see the same section.

use rapierworld_agents::config::SacConfig;
use rapierworld_agents::{train, TrainSpec};

#[test]
fn sac_learns_the_drawer_open_pull_lever_module() {
    let out = std::env::temp_dir().join(format!("rw-learning-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let mut spec = TrainSpec::new("sac", "drawer-open", 8000, 0, &out);
    spec.module = Some("pull-lever".into());
    spec.sac = Some(SacConfig { hidden: 64, layers: 2, learning_rate: 1e-3, ..SacConfig::default() });
    spec.eval_every = 2000;
    spec.eval_episodes = 10;
    let s = train(&spec).unwrap();
    let evals = &s.phases[0].evals;
    let (first, last) = (&evals[0].1, &evals.last().unwrap().1);
    assert_eq!(evals[0].0, 0);
    assert!(first.success_rate <= 0.2, "the untrained policy already succeeds: {}", first.success_rate);
    assert!(last.success_rate >= 0.9, "SAC did not learn pull-lever in 8000 steps: {:?}",
        evals.iter().map(|e| (e.0, e.1.success_rate)).collect::<Vec<_>>());
    assert!(last.mean_return > 4.0 * first.mean_return);
    let _ = std::fs::remove_dir_all(&out);
}
