//! Property tests under random actions: observations inside the declared bounds, joints inside
//! their limits plus tolerance, nothing non-finite, rewards in range.

mod common;
use common::*;
use proptest::prelude::*;
use rapierworld_env::{Env, Module};
use rapierworld_env::{FINGER_RANGE, HARD_STOP_MARGIN};

/// How far past its range a finger may be (m). Its limit is a spring of 1.9 MN/m (0.2 mm under its own 384 N servo);
/// the default model's contact-driven fingers also take the contact force, and random actions that drive the hand
/// into the drawer press a finger up to 1.0 mm past its limit (≈ 2 kN; measured on this test's cases, drawer-open,
/// seed 14), so 1.5 mm: a finger leaving its 3–4 cm range still fails.
const FINGER_LIMIT_TOLERANCE: f64 = 0.0015;

fn module_of(i: u8) -> Option<Module> {
    match i % 3 {
        0 => None,
        1 => Some(Module::Reach),
        _ => Some(Module::PullLever),
    }
}

proptest! {
    // Fixed generator seed: CI runs the same cases every time (a failure is reproducible), no files written.
    #![proptest_config(ProptestConfig {
        cases: 64,
        rng_seed: proptest::test_runner::RngSeed::Fixed(20261213),
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn random_actions_keep_the_state_physical(
        task_i in 0usize..4,
        module_i in 0u8..3,
        seed in any::<u64>(),
        // actions well outside [-1, 1] too: the env clips them
        actions in prop::collection::vec(prop::array::uniform4(-3.0f32..3.0), 150..300),
    ) {
        let task = TASKS[task_i];
        let module = module_of(module_i);
        let mut env = env(task, module);
        let obs = env.reset(Some(seed)).unwrap();
        prop_assert!(env.observation_space().contains(&obs), "reset obs outside the space: {:?}", obs);
        let [lo, hi] = task.articulation([0.0; 3]).range();
        for a in &actions {
            let s = env.step(a).unwrap();
            prop_assert!(s.obs.iter().all(|x| x.is_finite()));
            prop_assert!(env.observation_space().contains(&s.obs), "obs outside the space: {:?}", s.obs);
            prop_assert!(s.reward.is_finite());
            // module version 3's reach pays R_reach − 1 ∈ [−1, 0]
            let shortest_path = module == Some(Module::Reach) && env.config().module_version.reach_ends_at_success();
            let range = match module {
                Some(Module::Reach) if shortest_path => -1.0..=0.0,
                Some(Module::Reach) | Some(Module::PullLever) => 0.0..=1.0,
                None => 0.0..=10.0,
            };
            prop_assert!(range.contains(&s.reward), "reward {}", s.reward);
            let q = env.slide().unwrap();
            prop_assert!(q >= lo - HARD_STOP_MARGIN - 0.01 && q <= hi + HARD_STOP_MARGIN + 0.01, "slide {q}");
            let f = env.scene().unwrap().fingers;
            for i in 0..2 {
                let (lo, hi) = (FINGER_RANGE[i][0] - FINGER_LIMIT_TOLERANCE, FINGER_RANGE[i][1] + FINGER_LIMIT_TOLERANCE);
                prop_assert!(f.q[i] >= lo && f.q[i] <= hi, "finger {i} at {} ({task:?} {module:?})", f.q[i]);
            }
            for x in [s.info.pull_reward, s.info.grasp_reward, s.info.in_place_reward] {
                prop_assert!((0.0..=1.0).contains(&x));
            }
            prop_assert!((0.0..=1.0).contains(&s.info.reach_reward), "{:?}", s.info);
            if s.terminated || s.truncated {
                break;
            }
        }
    }
}

#[test]
fn stale_observation_quirk_is_fixed() {
    // Meta-World's window-close reset observation reports the handle at q_w = 0 (docs/reference/metaworld.md, Rewards).
    let mut e = env(rapierworld_env::Task::WindowClose, None);
    let obs = e.reset(Some(0)).unwrap();
    let w = e.task_vector().unwrap();
    assert!((obs[4] as f64 - (w[0] + 0.21)).abs() < 1e-6);
    assert_eq!(obs[4], obs[22], "previous frame equals the current one at reset");
    let s = e.step(&[0.0; 4]).unwrap();
    assert!((s.obs[22] as f64 - (w[0] + 0.21)).abs() < 1e-6);
}

#[test]
fn reset_observation_layout_matches_metaworld() {
    // Meta-World MT1 seed 0 task 42 reset observations (docs/reference/metaworld.md, Tasks) (hand within 5 mm: see docs/design/differences.md).
    let cases = [
        (
            rapierworld_env::Task::DrawerOpen,
            [-0.083316, 0.9, 0.0],
            [1.0, -0.083316, 0.73, 0.09, 1.0, 0.0, 0.0, 0.0],
            [-0.083316, 0.54, 0.09],
        ),
        (
            rapierworld_env::Task::DrawerClose,
            [-0.083316, 0.9, 0.0],
            [1.0, -0.083316, 0.58, 0.14, 0.0, 0.0, 0.0, 0.0],
            [-0.083316, 0.74, 0.09],
        ),
        (
            rapierworld_env::Task::WindowOpen,
            [-0.083316, 0.810438, 0.16],
            [1.0, -0.123316, 0.715438, 0.16, 0.0, 0.0, 0.0, 0.0],
            [0.116684, 0.810438, 0.16],
        ),
        (
            rapierworld_env::Task::WindowClose,
            [0.0, 0.832829, 0.2],
            [1.0, 0.21, 0.737829, 0.2, 0.0, 0.0, 0.0, 0.0],
            [0.0, 0.832829, 0.2],
        ),
    ];
    for (task, v, obs3to10, goal) in cases {
        let mut e = env(task, None);
        e.set_task_vector(Some(v)).unwrap();
        let o = e.reset(Some(0)).unwrap();
        let hand = task.hand_init();
        for i in 0..3 {
            assert!((o[i] as f64 - hand[i]).abs() < 0.006, "{task} hand {:?}", &o[..3]);
            assert!((o[36 + i] as f64 - goal[i]).abs() < 1e-6, "{task} goal");
        }
        for (j, x) in obs3to10.iter().enumerate() {
            assert!((o[3 + j] as f64 - x).abs() < 1e-5, "{task} obs[{}] = {} != {x}", 3 + j, o[3 + j]);
        }
        assert!(o[11..18].iter().all(|&x| x == 0.0));
        assert_eq!(o[..18], o[18..36]);
    }
}
