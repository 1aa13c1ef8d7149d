//! `make test-learning` (not in `make test`: 20 runs of 50 000 env steps): the reach module of every task on the
//! defaults, on the pilot seeds 100-104, asserting the pilot's counts with a margin of one seed. A test target of its
//! own with `test = false` (agents/Cargo.toml), so `cargo test` builds it only when it is named.

mod learning_support;

use learning_support::{first_solved, learn_on, DEFAULTS, EVAL_EVERY};

/// Seeds (of 100-104) whose reach success first reached ≥ 0.9 within 50 000 steps in the defaults' pilot (compliant
/// model, module version v3), the smallest count of its three sets: `v3-vmath` (AVX2, this build's arithmetic: 3, 4,
/// 5, 4), and on the build before the policy's exp, tanh, ln and noise changed, `v2-cost-terminal` (AVX2: 5, 5, 5, 5)
/// and `v3-avx512` (AVX-512: 4, 3, 5, 5).
const PILOT_SOLVED: [(&str, usize); 4] = [("window-open", 3), ("window-close", 3), ("drawer-open", 5), ("drawer-close", 4)];

#[test]
fn sac_learns_the_reach_module_over_the_pilot_seeds() {
    for (task, measured) in PILOT_SOLVED {
        let solved = (100..105)
            .filter(|&seed| first_solved(&learn_on(DEFAULTS, task, "reach", 50_000, EVAL_EVERY, seed)).is_some())
            .count();
        assert!(solved + 1 >= measured, "{task}: {solved} of 5 seeds reached 0.9 within 50 000 steps (pilot: {measured})");
    }
}
