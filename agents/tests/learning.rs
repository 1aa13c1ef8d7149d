//! SAC learns: one seeded run per module and task on the defaults (the compliant finger model, module version v3),
//! within a CI-sized budget, with the studies' settings (SAC 2×64, stable-baselines3's defaults, `learning_starts`
//! 1 000) and the module pilot's evaluation (every 5 000 env steps, 20 deterministic episodes). Each run repeats the
//! first steps of one run of the committed pilot, bit for bit on the instruction set that measured it.
//!
//! A run's numbers depend on the instruction set of the matrix products (gemm's AVX-512, AVX2 + FMA, portable or NEON
//! kernels round differently, and the rounding changes a run as much as another seed does). So each assertion is a
//! property that every pilot run of the module met on every measured build and instruction set, not the curve of one
//! run: it then holds for a run whose rounding is new. The reach module's pilot is seeds 100-109 on AVX2 (AMD Zen 3)
//! with this build's arithmetic (`docs/data/pilot/reach/v3-vmath`), and on the build before the policy's exp, tanh,
//! ln and Gaussian noise changed, seeds 100-109 on AVX2 (`v2-cost-terminal`, which module version v3 repeats bit for
//! bit) and 100-104 (105 on three tasks) on AVX-512 (AMD Zen 5, `v3-avx512`); its lowest best success by each budget
//! (`python docs/data/pilot/reach/ci_thresholds.py`):
//!
//! | task | budget | AVX2 | AVX2, build before | AVX-512, build before | asserted |
//! |---|---|---|---|---|---|
//! | window-open | 40 000 | 0.65 | 0.90 | 0.65 | ≥ 0.6 |
//! | window-close | 20 000 | 0.45 | 0.50 | 0.50 | ≥ 0.45 |
//! | drawer-open | 50 000 | 0.35 | 0.75 | 0.65 | ≥ 0.35 |
//! | drawer-close | 40 000 | 0.70 | 1.00 | 0.90 | ≥ 0.7 |
//!
//! Window-close's reach success sits at 0.45-0.55 from 20 000 steps in every run until a seed leaves it (the half of
//! its starts whose straight path is clear), so its assertion is that plateau.
//!
//! The pull-lever module is asserted on drawer-close, the task whose pull-lever is learned soonest, but no single-seed
//! property holds there at a CI budget: of its 10 pilot runs (seeds 100-109, AVX2: `docs/data/pilot/pull-lever/
//! v3-handoff` and `v3-ci`; not measured on AVX-512) 5 are at ≥ 0.9 by 10 000 steps, 9 at ≥ 0.8 by 30 000, and seed
//! 104 at 0 throughout. So its test asserts that one of two seeds reaches 0.8 within 30 000 steps, which every pair
//! of pilot runs does (the second trains only where the first does not; on this build's arithmetic only the test's
//! own seeds have run). `make test-learning` (learning_seeds.rs) is the five-seed picture of reach.

mod learning_support;

use learning_support::{best_success, learn_on, DEFAULTS, EVAL_EVERY};
use rapierworld_env::{FingerModel, ModuleVersion};

/// The success curve of SAC on `module` of `task` for `steps` env steps on the defaults, asserting that the untrained
/// policy does not succeed.
fn learn_from_scratch(task: &str, module: &str, steps: u64, seed: u64) -> Vec<(u64, f64)> {
    assert_eq!((FingerModel::default(), ModuleVersion::default()), DEFAULTS, "the pilot is the defaults'");
    let curve = learn_on(DEFAULTS, task, module, steps, EVAL_EVERY, seed);
    // on stderr (shown with --nocapture) to compare with the pilot's metrics.csv of this task and seed
    eprintln!("{task} {module}, seed {seed}: {curve:?}");
    assert!(curve[0].1 <= 0.2, "{task} {module}, seed {seed}: the untrained policy already succeeds: {curve:?}");
    curve
}

/// Asserts that SAC on the reach module of `task`, pilot seed 100, reaches `need` at some evaluation within `steps`.
fn assert_learns_reach(task: &str, steps: u64, need: f64) {
    let curve = learn_from_scratch(task, "reach", steps, 100);
    assert!(best_success(&curve) >= need, "{task} reach, seed 100: success not at {need} within {steps} env steps");
}

#[test]
#[ignore = "slow (a learning run): make test runs it, make check does not"]
fn sac_learns_window_opens_reach() {
    assert_learns_reach("window-open", 40_000, 0.6);
}

#[test]
#[ignore = "slow (a learning run): make test runs it, make check does not"]
fn sac_learns_window_closes_reach() {
    assert_learns_reach("window-close", 20_000, 0.45);
}

#[test]
#[ignore = "slow (a learning run): make test runs it, make check does not"]
fn sac_learns_drawer_opens_reach() {
    assert_learns_reach("drawer-open", 50_000, 0.35);
}

#[test]
#[ignore = "slow (a learning run): make test runs it, make check does not"]
fn sac_learns_drawer_closes_reach() {
    assert_learns_reach("drawer-close", 40_000, 0.7);
}

#[test]
#[ignore = "slow (a learning run): make test runs it, make check does not"]
fn sac_learns_drawer_closes_pull_lever() {
    // seed 101 trains only where seed 100 does not get there (`any` stops at the first that does)
    let reaches = |seed| best_success(&learn_from_scratch("drawer-close", "pull-lever", 30_000, seed)) >= 0.8;
    assert!([100, 101].into_iter().any(reaches), "drawer-close pull-lever: neither seed reached 0.8 within 30 000 env steps");
}
