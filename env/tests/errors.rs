//! Bad input gets a typed error and leaves the environment unchanged.

mod common;
use common::*;
use rapierworld_env::{Env, EnvConfig, EnvError, Task, VecEnv};

/// Whether an error is the one expected.
type ErrorCheck = fn(&EnvError) -> bool;

#[test]
fn bad_actions_are_rejected_without_changing_state() {
    for task in TASKS {
        let mut e = env(task, None);
        let mut reference = env(task, None);
        e.reset(Some(1)).unwrap();
        reference.reset(Some(1)).unwrap();
        let good = [0.3f32, -0.2, 0.5, 1.0];
        e.step(&good).unwrap();
        reference.step(&good).unwrap();
        let bad: Vec<(Vec<f32>, ErrorCheck)> = vec![
            (vec![0.0; 3], |e| matches!(e, EnvError::ActionLength { expected: 4, got: 3 })),
            (vec![0.0; 5], |e| matches!(e, EnvError::ActionLength { expected: 4, got: 5 })),
            (vec![], |e| matches!(e, EnvError::ActionLength { got: 0, .. })),
            (vec![0.0, f32::NAN, 0.0, 0.0], |e| matches!(e, EnvError::NonFiniteAction { index: 1, .. })),
            (vec![0.0, 0.0, f32::INFINITY, 0.0], |e| matches!(e, EnvError::NonFiniteAction { index: 2, .. })),
            (vec![0.0, 0.0, 0.0, f32::NEG_INFINITY], |e| matches!(e, EnvError::NonFiniteAction { index: 3, .. })),
        ];
        for (a, check) in &bad {
            let err = e.step(a).unwrap_err();
            assert!(check(&err), "{task}: {a:?} gave {err:?}");
            assert!(!err.to_string().is_empty());
        }
        // The env is exactly where the reference is.
        for _ in 0..20 {
            assert_eq!(e.step(&good).unwrap(), reference.step(&good).unwrap());
        }
        assert_eq!(e.elapsed_steps(), 21);
    }
}

#[test]
fn step_before_reset_and_past_the_horizon() {
    let mut e = EnvConfig::for_task(Task::DrawerOpen).horizon(5).build().unwrap();
    assert_eq!(e.step(&[0.0; 4]).unwrap_err(), EnvError::NotReset);
    e.reset(Some(0)).unwrap();
    for i in 1..=5 {
        let s = e.step(&[0.0; 4]).unwrap();
        assert_eq!(s.truncated, i == 5);
        assert!(!s.terminated);
    }
    let err = e.step(&[0.0; 4]).unwrap_err();
    assert!(matches!(err, EnvError::EpisodeOver { .. }), "{err:?}");
    assert!(err.to_string().contains("reset"));
    // Unlike Meta-World (docs/reference/metaworld.md, Quirks kept or not), the rejected step moved nothing.
    let mocap = e.scene().unwrap().mocap;
    let _ = e.step(&[1.0; 4]);
    assert_eq!(e.scene().unwrap().mocap, mocap);
    assert_eq!(e.elapsed_steps(), 5);
    e.reset(None).unwrap();
    assert!(e.step(&[0.0; 4]).is_ok());
}

#[test]
fn bad_configuration_and_names() {
    assert!(matches!(EnvConfig::new("door-open"), Err(EnvError::UnknownTask(_))));
    assert!(matches!("lift".parse::<rapierworld_env::Module>(), Err(EnvError::UnknownModule(_))));
    assert!(matches!(EnvConfig::for_task(Task::WindowOpen).horizon(0).build(), Err(EnvError::InvalidConfig(_))));
    assert!(VecEnv::new(EnvConfig::for_task(Task::WindowOpen), 0, 1).is_err());
    let mut e = env(Task::WindowOpen, None);
    let err = e.set_task_vector(Some([0.5, 0.8, 0.16])).unwrap_err();
    assert!(matches!(err, EnvError::InvalidTaskVector { .. }));
    assert!(e.set_task_vector(Some([f64::NAN, 0.8, 0.16])).is_err());
    assert!(e.set_task_vector(Some([0.05, 0.8, 0.16])).is_ok());
    assert_eq!(e.reset(Some(0)).map(|_| e.task_vector().unwrap()).unwrap(), [0.05, 0.8, 0.16]);
    assert!(e.render(0, 10).is_err());
    assert!(env(Task::DrawerOpen, None).render(8, 8).is_err(), "render before reset");
}

#[test]
fn vec_env_rejects_bad_batches_atomically() {
    let mut v = VecEnv::new(EnvConfig::for_task(Task::DrawerClose), 2, 2).unwrap();
    assert_eq!(v.step(&[0.0; 8]).unwrap_err(), EnvError::NotReset);
    v.reset(Some(0)).unwrap();
    assert!(matches!(v.step(&[0.0; 7]), Err(EnvError::ActionLength { expected: 8, got: 7 })));
    let mut a = [0.0f32; 8];
    a[6] = f32::NAN;
    assert!(matches!(v.step(&a), Err(EnvError::NonFiniteAction { index: 6, .. })));
    assert_eq!(v.elapsed_steps(), vec![0, 0]);
    assert!(v.with_env(2, |_| ()).is_err());
}

#[test]
fn render_gives_distinct_images_of_distinct_states() {
    let mut e = env(Task::DrawerOpen, None);
    e.reset(Some(0)).unwrap();
    let a = e.render(64, 48).unwrap();
    assert_eq!((a.width, a.height, a.rgb.len()), (64, 48, 64 * 48 * 3));
    for _ in 0..30 {
        e.step(&[0.0, 0.0, -1.0, 1.0]).unwrap();
    }
    let b = e.render(64, 48).unwrap();
    assert_ne!(a.rgb, b.rgb);
    // Not a blank image: several distinct colours.
    let mut colours: Vec<[u8; 3]> = a.rgb.chunks(3).map(|c| [c[0], c[1], c[2]]).collect();
    colours.sort();
    colours.dedup();
    assert!(colours.len() > 20);
}
