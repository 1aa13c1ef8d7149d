//! The contact-driven finger model (`FingerModel::ContactDriven`, docs/design/physics.md, "Fingers"): a finger
//! pressed onto an edge holds against its servo where a kinematic one slides off, and Meta-World's scripted
//! controllers still solve every task with it, drawer-open's deepest pull now MuJoCo's. With the compliant gripper
//! base (`FingerModel::Compliant`, "Gripper base") the hand pressed into the window gets as far as MuJoCo's. With
//! each finger split into claw and pad (`FingerModel::KinematicClaws`, `CompliantClaws`) it no longer jams at the
//! window frame's base.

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
    scripted_controllers_solve_every_task(FingerModel::ContactDriven);
}

#[test]
fn scripted_controllers_solve_every_task_with_the_compliant_base() {
    scripted_controllers_solve_every_task(FingerModel::Compliant);
}

fn scripted_controllers_solve_every_task(fingers: FingerModel) {
    for task in TASKS {
        let mut env = env_with(task, fingers);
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
            assert!(solved, "{task} seed {seed}: the scripted controller failed with {} fingers", fingers.name());
        }
        if task == Task::DrawerOpen {
            // MuJoCo's scripted pull reaches q_d ≈ −0.2026 (docs/reference/metaworld.md, Tasks), contact-driven
            // fingers too; kinematic fingers reach −0.1988
            let expected = if fingers.contact_driven_fingers() { -0.2026 } else { -0.1988 };
            assert!((deepest - expected).abs() < 0.001, "drawer-open's deepest pull {deepest} ({})", fingers.name());
        }
    }
}

#[test]
fn the_default_fingers_are_the_compliant_model_with_both_fixes() {
    // kinematic until 2026-12-24 (every study before ran on it, and names it since)
    assert_eq!(PhysicsConfig::default().fingers, FingerModel::Compliant);
    assert_eq!(EnvConfig::for_task(Task::WindowOpen).build().unwrap().config().physics.fingers, FingerModel::Compliant);
}

/// window-open on MT1 seed 0's first window: the hand goes to x = handle x + `dx` at height `z` with the gripper at
/// `grip`, then moves +y at full speed for 60 steps (docs/data/fidelity/reach_in_y.py). Returns how far past the
/// handle's y it ends (m) and the gripper base's offset from its place on the hand then.
fn push_into_the_window(fingers: FingerModel, dx: f32, z: f32, grip: f32) -> (f32, [f64; 3]) {
    let mut env = env_with(Task::WindowOpen, fingers);
    env.set_task_vector(Some(mt1_task_vectors(Task::WindowOpen, 0)[0])).unwrap();
    let mut obs = env.reset(Some(0)).unwrap();
    let (handle_x, handle_y) = (obs[4], obs[5]);
    let target = [handle_x + dx, obs[1], z];
    for _ in 0..150 {
        let d: Vec<f32> = (0..3).map(|i| target[i] - obs[i]).collect();
        if d.iter().map(|x| x * x).sum::<f32>().sqrt() < 0.004 {
            break;
        }
        obs = env.step(&[d[0] * 25.0, d[1] * 25.0, d[2] * 25.0, grip].map(|a| a.clamp(-1.0, 1.0))).unwrap().obs;
    }
    for _ in 0..60 {
        obs = env.step(&[0.0, 1.0, 0.0, grip]).unwrap().obs;
    }
    (obs[1] - handle_y, env.scene().unwrap().base_offset())
}

/// MuJoCo Meta-World's end points for `push_into_the_window` with gripper action `grip` (cm past the handle's y), as
/// (z, x − handle x, y): the cells below the window's top (z ≤ 0.35; above it the hand passes over the pane, touching
/// nothing) of `python docs/data/fidelity/reach_in_y.py --mujoco-csv docs/data/fidelity/reach_in_y-mujoco.csv`.
fn mujoco_cells(grip: f32) -> Vec<(f32, f32, f32)> {
    let csv = include_str!("../../docs/data/fidelity/reach_in_y-mujoco.csv");
    let cells: Vec<_> = csv
        .lines()
        .skip(1)
        .map(|line| {
            let v: Vec<f32> = line.split(',').map(|x| x.parse().unwrap_or_else(|e| panic!("{line}: {e}"))).collect();
            (v[0], v[1], v[2], v[3])
        })
        .filter(|&(g, z, _, _)| g == grip && z <= 0.35)
        .map(|(_, z, dx, y)| (z, dx, y))
        .collect();
    assert_eq!(cells.len(), 24, "reach_in_y-mujoco.csv: 6 heights x 4 offsets per gripper");
    cells
}

/// The median over the 24 cells of |RapierWorld − MuJoCo| (cm), and the base offsets where the hand ended.
fn window_table_error(fingers: FingerModel, grip: f32) -> (f32, Vec<[f64; 3]>) {
    let mut errors = Vec::new();
    let mut offsets = Vec::new();
    let mut at_handle = Vec::new();
    for (z, dx, mujoco) in mujoco_cells(grip) {
        let (y, offset) = push_into_the_window(fingers, dx, z, grip);
        errors.push((100.0 * y - mujoco).abs());
        offsets.push(offset);
        // at the handle's height (z 0.16 and 0.20), within 10 cm left of it
        if (0.15..0.21).contains(&z) && dx <= 0.0 {
            at_handle.push(100.0 * offset[1].abs());
        }
    }
    errors.sort_by(f32::total_cmp);
    let median = (errors[11] + errors[12]) / 2.0;
    let (lo, hi) = at_handle.iter().fold((f64::MAX, f64::MIN), |(a, b), &y| (a.min(y), b.max(y)));
    println!(
        "{} fingers, gripper {grip:+}: median gap to MuJoCo {median:.2} cm; base yield at the handle {lo:.1}-{hi:.1} cm",
        fingers.name()
    );
    (median, offsets)
}

#[test]
fn the_compliant_base_lets_the_hand_into_the_window_as_far_as_mujocos() {
    // measured (docs/studies/fidelity.md, "What remains" 1): the rigid base stops the hand 1.2-2.5 cm past the handle
    // at the handle's height where MuJoCo's soft contact lets it sink to 2.7-6.6; the median gap over the table is
    // 1.6 cm open and 2.6 closed with contact-driven fingers on the rigid base, 0.7 and 0.5 on the compliant base
    for grip in [-1.0, 1.0] {
        let (rigid, rigid_offsets) = window_table_error(FingerModel::ContactDriven, grip);
        let (compliant, offsets) = window_table_error(FingerModel::Compliant, grip);
        let (claws, _) = window_table_error(FingerModel::CompliantClaws, grip);
        assert!(rigid > 1.4, "gripper {grip}: the rigid base should stop short of MuJoCo's: median gap {rigid} cm");
        assert!(compliant < 0.8, "gripper {grip}: the compliant base should match MuJoCo's: median gap {compliant} cm");
        assert!(claws < 0.8, "gripper {grip}: the claws should keep the compliant base's match: median gap {claws} cm");
        assert!(rigid_offsets.iter().all(|o| *o == [0.0; 3]));
        // pressed into the pane, the base yields along y by F / k of the pressing force: 1.4-1.6 cm, MuJoCo's 1.5
        assert!(offsets.iter().all(|o| o[1] <= 0.0 && o[1] > -0.025), "gripper {grip}: base offsets {offsets:?}");
        assert!(offsets.iter().filter(|o| o[1] < -0.01).count() >= 12, "gripper {grip}: base offsets {offsets:?}");
    }
}

#[test]
fn the_compliant_base_changes_nothing_where_it_touches_nothing() {
    // a free move at full speed, nothing touched: the base stays in its place and the trajectory is the rigid base's,
    // bit for bit (the base yields only to a contact force)
    let mut rigid = env_with(Task::WindowOpen, FingerModel::ContactDriven);
    let mut compliant = env_with(Task::WindowOpen, FingerModel::Compliant);
    assert_eq!(rigid.reset(Some(3)).unwrap(), compliant.reset(Some(3)).unwrap());
    for t in 0..40 {
        let action = [if t < 20 { 1.0 } else { -1.0 }, -0.5, 0.3, 0.0];
        assert_eq!(rigid.step(&action).unwrap().obs, compliant.step(&action).unwrap().obs, "step {t}");
        assert_eq!(compliant.scene().unwrap().base_offset(), [0.0; 3], "step {t}");
    }
}

#[test]
fn scripted_controllers_solve_every_task_with_claws_and_pads() {
    scripted_controllers_solve_every_task(FingerModel::KinematicClaws);
    scripted_controllers_solve_every_task(FingerModel::CompliantClaws);
}

/// window-close on MT1 seed 0's first window: 80 steps of a failing reach policy's action (toward the window and
/// down, the gripper open; docs/data/pilot/reach/jam_probe.py), then 40 steps of full +z. Returns how far the +z
/// lifts the hand (m).
fn lift_after_pressing_into_the_frame(fingers: FingerModel) -> f32 {
    let mut env = env_with(Task::WindowClose, fingers);
    env.set_task_vector(Some(mt1_task_vectors(Task::WindowClose, 0)[0])).unwrap();
    env.reset(Some(0)).unwrap();
    let toward = [0.82f32, 1.45, -1.5, -1.96].map(f32::tanh);
    let mut z = 0.0;
    for _ in 0..80 {
        z = env.step(&toward).unwrap().obs[2];
    }
    let mut lifted = z;
    for _ in 0..40 {
        lifted = env.step(&[0.0, 0.0, 1.0, toward[3]]).unwrap().obs[2];
    }
    lifted - z
}

#[test]
fn a_finger_with_the_claws_friction_does_not_jam_at_the_window_frames_base() {
    // measured (docs/design/rewards.md, "The window-close jam"): the merged finger (friction 2) is held against the
    // front face of the frame's base slab by the mocap lead, and +z lifts the hand 0.8 cm; MuJoCo's claws (friction
    // 1) creep up that face and over it; with the claw's friction the hand comes free
    let merged = lift_after_pressing_into_the_frame(FingerModel::Kinematic);
    let claws = lift_after_pressing_into_the_frame(FingerModel::KinematicClaws);
    let compliant_claws = lift_after_pressing_into_the_frame(FingerModel::CompliantClaws);
    println!("lift after the press: merged {merged:.3}, claws {claws:.3}, compliant claws {compliant_claws:.3} m");
    assert!(merged < 0.03, "the merged finger should jam: lifted {merged} m");
    assert!(claws > 0.1 && compliant_claws > 0.1, "the claws should come free: lifted {claws}, {compliant_claws} m");
}

#[test]
fn the_claws_change_nothing_where_they_touch_nothing() {
    // a free move, nothing touched: the split finger's trajectory is the merged finger's. Not bit for bit: the
    // hand body's mass properties come out of rapier rounded differently with two more colliders on it (the hand's z
    // differs by 1 ulp after the first step, measured)
    for (merged, split) in
        [(FingerModel::Kinematic, FingerModel::KinematicClaws), (FingerModel::Compliant, FingerModel::CompliantClaws)]
    {
        let (mut merged, mut split) = (env_with(Task::WindowOpen, merged), env_with(Task::WindowOpen, split));
        assert_eq!(merged.reset(Some(3)).unwrap(), split.reset(Some(3)).unwrap());
        for t in 0..40 {
            let action = [if t < 20 { 1.0 } else { -1.0 }, -0.5, 0.3, if t < 30 { 1.0 } else { -1.0 }];
            let (a, b) = (merged.step(&action).unwrap().obs, split.step(&action).unwrap().obs);
            let gap = a.iter().zip(&b).map(|(x, y)| (x - y).abs()).fold(0.0, f32::max);
            assert!(gap < 1e-5, "step {t}: the trajectories part by {gap}");
        }
    }
}
