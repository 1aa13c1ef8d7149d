//! SAC learns: seeded runs on modules within CI-sized budgets (docs/design/rewards.md, "Why this reach", and
//! docs/reference/agents.md, "Learning", have the measurements these assertions are drawn from).
//!
//! Every run here uses the studies' settings: SAC 2×64, stable-baselines3's defaults (lr 3e-4),
//! `learning_starts` 1 000, and the reach pilot's evaluation (every 5 000 env steps, 20 deterministic
//! episodes), so each run repeats one run of the committed pilot (`docs/data/pilot/reach/peak`, seeds
//! 100-104) bit for bit on the machine that measured it. The pilot ran on the kinematic finger model and module
//! version v1, the defaults until 2026-12-24, so these runs name them; the defaults since, the compliant model and
//! module version v3 (window-close's reach point 4 cm lower, the reach module's gripper held in the task's state, its
//! reward R_reach − 1 and its episode ended at the first success), have their own pilot
//! (`docs/data/pilot/reach/v2-cost-terminal`, AMD Zen 3, AVX2; docs/design/rewards.md, "Module versions") and their own
//! runs below.
//!
//! * `make test`: the reach module of every task, one pilot seed each, for as many steps as that seed
//!   needed in the pilot to reach the success it is asserted to reach. The numbers depend on the
//!   instruction set of the matrix products (gemm's AVX-512 or AVX2 kernels round differently), so
//!   each budget is the larger of the two measured: window-open seed 103 reached ≥ 0.9 at 25 000 env
//!   steps on AVX-512 (Sapphire Rapids) and 30 000 on AVX2 (Zen 3), drawer-open seed 100 at 15 000 and
//!   drawer-close seed 102 at 25 000 on both. window-close does not meet issue 23's goal (3 of 5 pilot
//!   seeds reach 0.9, none holds it): every seed finds the ball by 15 000 steps (0.25–0.55 on AVX-512,
//!   seed 101 0.40 on AVX2) and loses it by 20 000, so its short test asserts what holds, ≥ 0.25 by
//!   15 000. Seeds differ a lot at this budget (the pilot table), so one seed per task shows that the
//!   module is learnable and that nothing in the agent or the env broke it; the 5-seed picture is
//!   `make test-learning` (learning_seeds.rs).
//! * drawer-close "pull-lever" (from anywhere clear in the reach success ball in front of the handle;
//!   push the drawer shut): the pilot's seed 101 solved it (1.0) at 6 000 steps
//!   (`docs/data/pilot/pull-lever/peak/`; the windows' pull-lever, now started over the 5 cm ball, takes
//!   longer and is reported in docs/design/rewards.md).

mod learning_support;

use learning_support::{learn, learn_on, DEFAULTS, EVAL_EVERY};
use rapierworld_env::{FingerModel, ModuleVersion};

/// (task, pilot seed, env steps, the success that seed reached within them at some evaluation in the pilot).
const SHORT_RUNS: [(&str, u64, u64, f64); 4] = [
    ("window-open", 103, 30_000, 0.9),
    ("window-close", 101, 15_000, 0.25),
    ("drawer-open", 100, 15_000, 0.9),
    ("drawer-close", 102, 25_000, 0.9),
];

#[test]
#[ignore = "slow (a learning run): make test runs it, make check does not"]
fn sac_learns_the_reach_module_of_every_task() {
    for (task, seed, steps, need) in SHORT_RUNS {
        let curve = learn(task, "reach", steps, EVAL_EVERY, seed);
        assert!(curve[0].1 <= 0.2, "{task} seed {seed}: the untrained policy already succeeds: {curve:?}");
        let best = curve.iter().map(|(_, s)| *s).fold(0.0, f64::max);
        assert!(best >= need, "{task} seed {seed}: success not at {need} within {steps} steps: {curve:?}");
    }
}

#[test]
#[ignore = "slow (a learning run): make test runs it, make check does not"]
fn sac_learns_window_closes_reach_on_the_defaults() {
    // The lowered window-close reach point (module versions 2 and 3), on the compliant model: in the pilots every one
    // of the 10 seeds (100-109; AMD Zen 3) is at 0.50-1.00 at 20 000 steps, on version 3 (`v2-cost-terminal`), on
    // version 2 (`peak-low4-holdgrip-compliant`) and on the lowered point alone (`peak-low4-compliant`), where all 10
    // on module version 1 are at 0 (`peak-compliant-zen3`): the one property every seed shares, chosen so that it
    // holds on AVX-512 too, where gemm rounds otherwise and these seeds train differently (not yet measured there)
    assert_eq!((FingerModel::default(), ModuleVersion::default()), DEFAULTS, "the pilot below is the defaults'");
    let curve = learn_on(DEFAULTS, "window-close", "reach", 20_000, EVAL_EVERY, 100);
    assert!(curve[0].1 <= 0.2, "the untrained policy already succeeds: {curve:?}");
    let best = curve.iter().map(|(_, s)| *s).fold(0.0, f64::max);
    assert!(best >= 0.5, "window-close reach on the defaults: success not at 0.5 within 20 000 steps: {curve:?}");
}

#[test]
#[ignore = "slow (a learning run): make test runs it, make check does not"]
fn sac_learns_the_drawer_close_pull_lever_module() {
    let curve = learn("drawer-close", "pull-lever", 6000, 2000, 101);
    assert!(curve[0].1 <= 0.2, "the untrained policy already succeeds: {curve:?}");
    assert!(curve.last().unwrap().1 >= 0.9, "SAC did not learn pull-lever in 6000 steps: {curve:?}");
}
