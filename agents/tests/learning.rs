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
//!   module is learnable and that nothing in the agent or the env broke it; the 5-seed picture is the
//!   `#[ignore]`d test below.
//! * `make test-learning`: the reach module of every task on the 5 pilot seeds for 50 000 env steps,
//!   asserting the pilot's counts with a margin of one seed.
//! * drawer-close "pull-lever" (from anywhere clear in the reach success ball in front of the handle;
//!   push the drawer shut): the pilot's seed 101 solved it (1.0) at 6 000 steps
//!   (`docs/data/pilot/pull-lever/peak/`; the windows' pull-lever, now started over the 5 cm ball, takes
//!   longer and is reported in docs/design/rewards.md).

use rapierworld_agents::{train, Algorithm, SacConfig, TrainSpec};
use rapierworld_env::{FingerModel, ModuleVersion};

const EVAL_EVERY: u64 = 5000;

/// The finger model and module version a run is on.
type Defs = (FingerModel, ModuleVersion);
/// The kinematic model and module version v1, which the `peak` pilot measured.
const PEAK: Defs = (FingerModel::Kinematic, ModuleVersion::V1);
/// The defaults since 2026-12-24: the compliant model and module version v3.
const DEFAULTS: Defs = (FingerModel::Compliant, ModuleVersion::V3);

/// Success rate at each evaluation (step, rate) of a SAC run on a module, the studies' settings, on the kinematic model
/// and module version v1 the pilot measured.
fn learn(task: &str, module: &str, steps: u64, eval_every: u64, seed: u64) -> Vec<(u64, f64)> {
    learn_on(PEAK, task, module, steps, eval_every, seed)
}

/// [`learn`] on the finger model and module version `defs`.
fn learn_on(defs: Defs, task: &str, module: &str, steps: u64, eval_every: u64, seed: u64) -> Vec<(u64, f64)> {
    let (fingers, version) = defs;
    let name = format!("rw-learning-{task}-{module}-{seed}-{}-{}-{}", fingers.name(), version.name(), std::process::id());
    let out = std::env::temp_dir().join(name);
    let _ = std::fs::remove_dir_all(&out);
    let mut spec = TrainSpec::new(Algorithm::Sac, task, steps, seed, &out).with_fingers(fingers).with_module_version(version);
    spec.module = Some(module.into());
    spec.sac = Some(SacConfig { net_arch: vec![64, 64], learning_starts: 1000, ..SacConfig::default() });
    spec.eval_every = eval_every;
    spec.eval_episodes = 20;
    spec.checkpoint_every = steps;
    spec.progress = false;
    let s = train(&spec).unwrap();
    let _ = std::fs::remove_dir_all(&out);
    s.phases[0].evals.iter().map(|(step, e)| (*step, e.success_rate)).collect()
}

/// The first evaluation step with success ≥ 0.9.
fn first_solved(curve: &[(u64, f64)]) -> Option<u64> {
    curve.iter().find(|(_, s)| *s >= 0.9).map(|(step, _)| *step)
}

/// (task, pilot seed, env steps, the success that seed reached within them at some evaluation in the pilot).
const SHORT_RUNS: [(&str, u64, u64, f64); 4] = [
    ("window-open", 103, 30_000, 0.9),
    ("window-close", 101, 15_000, 0.25),
    ("drawer-open", 100, 15_000, 0.9),
    ("drawer-close", 102, 25_000, 0.9),
];

#[test]
fn sac_learns_the_reach_module_of_every_task() {
    for (task, seed, steps, need) in SHORT_RUNS {
        let curve = learn(task, "reach", steps, EVAL_EVERY, seed);
        assert!(curve[0].1 <= 0.2, "{task} seed {seed}: the untrained policy already succeeds: {curve:?}");
        let best = curve.iter().map(|(_, s)| *s).fold(0.0, f64::max);
        assert!(best >= need, "{task} seed {seed}: success not at {need} within {steps} steps: {curve:?}");
    }
}

#[test]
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

/// Seeds (of 100-104) whose reach success first reached ≥ 0.9 within 50 000 steps in the pilot: `peak` (kinematic
/// model, module version v1; AVX-512) and `v2-cost-terminal` (the defaults, module version v3; AMD Zen 3, AVX2; not
/// yet measured on AVX-512). The compliant model on module version v1 (`peak-py-compliant`, AVX-512: 3, 0, 5, 5;
/// `peak-compliant-zen3`: 2, 1, 4, 5) and on v2 (`peak-low4-holdgrip-compliant`: 4, 2, 5, 5) is neither the studies'
/// before 2026-12-24 nor the default, so it has no row.
const PILOT_SOLVED: [(Defs, [(&str, usize); 4]); 2] = [
    (PEAK, [("window-open", 5), ("window-close", 3), ("drawer-open", 4), ("drawer-close", 5)]),
    (DEFAULTS, [("window-open", 5), ("window-close", 5), ("drawer-open", 5), ("drawer-close", 5)]),
];

#[test]
#[ignore = "26 min per row measured on this machine: make test-learning"]
fn sac_learns_the_reach_module_over_the_pilot_seeds() {
    for (defs, counts) in PILOT_SOLVED {
        for (task, measured) in counts {
            let solved = (100..105)
                .filter(|&seed| first_solved(&learn_on(defs, task, "reach", 50_000, EVAL_EVERY, seed)).is_some())
                .count();
            assert!(
                solved + 1 >= measured,
                "{task}, {} fingers, module version {}: {solved} of 5 seeds reached 0.9 within 50 000 steps (pilot: {measured})",
                defs.0.name(),
                defs.1.name()
            );
        }
    }
}

#[test]
fn sac_learns_the_drawer_close_pull_lever_module() {
    let curve = learn("drawer-close", "pull-lever", 6000, 2000, 101);
    assert!(curve[0].1 <= 0.2, "the untrained policy already succeeds: {curve:?}");
    assert!(curve.last().unwrap().1 >= 0.9, "SAC did not learn pull-lever in 6000 steps: {curve:?}");
}
