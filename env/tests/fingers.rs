//! The contact-driven finger model (`FingerModel::ContactDriven`, docs/design/physics.md, "Fingers"): a finger
//! pressed onto an edge holds against its servo where a kinematic one slides off, and Meta-World's scripted
//! controllers still solve every task with it, drawer-open's deepest pull now MuJoCo's.

mod common;
use common::*;
use rapierworld_env::{mt1_task_vectors, Env, EnvConfig, FingerModel, PhysicsConfig, RapierWorldEnv, Task};

fn env_with(task: Task, fingers: FingerModel) -> RapierWorldEnv {
    EnvConfig::for_task(task).physics(PhysicsConfig::with_fingers(fingers)).build().unwrap()
}

/// drawer-close on MT1 seed 0's third drawer (handle x = −0.083): at the start the left finger's tip is 1 mm above
/// the drawer front's top edge and overlaps it by 3 mm in y. Pushing forward, down and right while closing the
/// gripper (a trained policy's action there, docs/studies/fidelity.md, "What remains" 3): returns the left finger's
/// slide q_l and the hand's z after each of `steps` steps.
fn press_onto_the_drawer_front(fingers: FingerModel, steps: usize) -> Vec<(f64, f64)> {
    let mut env = env_with(Task::DrawerClose, fingers);
    env.set_task_vector(Some(mt1_task_vectors(Task::DrawerClose, 0)[2])).unwrap();
    env.reset(Some(0)).unwrap();
    (0..steps)
        .map(|_| {
            let s = env.step(&[0.96, 0.97, -0.98, 0.99]).unwrap();
            (env.scene().unwrap().fingers.q[1], f64::from(s.obs[2]))
        })
        .collect()
}

#[test]
fn a_contact_driven_finger_pressed_onto_an_edge_holds_where_a_kinematic_one_slides_off() {
    let held = press_onto_the_drawer_front(FingerModel::ContactDriven, 8);
    let free = press_onto_the_drawer_front(FingerModel::Kinematic, 8);
    // measured: the kinematic left finger closes 2.7 mm in 3 steps and 4.6 mm in 4, more than its 3 mm on the
    // edge, drops off, and the hand falls 4.5 cm by step 8
    assert!(free[3].0 < -0.004, "the kinematic finger should close freely: {free:?}");
    assert!(free[7].1 < 0.17, "the kinematic finger should slide off and the hand fall: {free:?}");
    // the contact-driven finger closes while the pressing force builds up (84, 206, 313 N over the first steps:
    // friction 2 × N passes the 400 N servo at the third), then sticks 2.6 mm in, still on the edge
    assert!(held[7].0 > -0.003, "the pressed finger should stop on the edge: {held:?}");
    assert!(held[4..].iter().all(|(q, _)| *q == held[4].0), "the pressed finger should stick: {held:?}");
    assert!(held.iter().all(|(_, z)| *z > 0.19), "the hand should stay on the edge: {held:?}");
}

#[test]
fn scripted_controllers_solve_every_task_with_contact_driven_fingers() {
    for task in TASKS {
        let mut env = env_with(task, FingerModel::ContactDriven);
        let mut deepest: f64 = 0.0;
        for seed in 0..20 {
            let mut obs = env.reset(Some(seed)).unwrap();
            let mut solved = false;
            for _ in 0..500 {
                let s = env.step(&controller(task, None, &obs)).unwrap();
                solved |= s.info.success > 0.0;
                deepest = deepest.min(env.scene().unwrap().slide());
                obs = s.obs;
            }
            assert!(solved, "{task} seed {seed}: the scripted controller failed with contact-driven fingers");
        }
        if task == Task::DrawerOpen {
            // MuJoCo's scripted pull reaches q_d ≈ −0.2026 (docs/reference/metaworld.md, Tasks); kinematic
            // fingers reach −0.1988
            assert!((deepest + 0.2026).abs() < 0.001, "drawer-open's deepest pull {deepest}");
        }
    }
}

#[test]
fn the_default_fingers_are_the_kinematic_model_every_study_ran_on() {
    assert_eq!(PhysicsConfig::default().fingers, FingerModel::Kinematic);
}
