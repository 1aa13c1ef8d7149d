//! `make test-learning` (not in `make test`: 26 min a row on an AMD Zen 3): the reach module of every task on the 5
//! pilot seeds 100-104 for 50 000 env steps, asserting the pilot's counts with a margin of one seed. A test target of
//! its own with `test = false` (agents/Cargo.toml), so `cargo test` builds it only when it is named.

mod learning_support;

use learning_support::{first_solved, learn_on, Defs, DEFAULTS, EVAL_EVERY, PEAK};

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
