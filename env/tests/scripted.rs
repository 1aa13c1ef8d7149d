//! Meta-World's scripted controllers solve the rebuilt tasks as they solve MuJoCo's
//! (docs/reference/metaworld.md, Scripted policies: 20/20 success, first success at steps 78-89).

mod common;
use common::*;
use rapierworld_env::{handle_pose, reach_point, HANDLE_TOLERANCE, REACH_SUCCESS_RADIUS};
use rapierworld_env::{Env, Module, ModuleVersion, Task};

#[test]
fn scripted_controllers_solve_every_task() {
    for task in TASKS {
        let mut env = env(task, None);
        let episodes = 50;
        let mut solved = 0;
        let mut firsts = vec![];
        for seed in 0..episodes {
            let steps = scripted_episode(&mut env, seed);
            assert_eq!(steps.len(), 500);
            if let Some(i) = steps.iter().position(|s| s.info.success > 0.0) {
                solved += 1;
                firsts.push(i + 1);
            }
        }
        assert!(solved * 100 >= 95 * episodes as usize, "{task}: {solved}/{episodes} solved");
        let mean = firsts.iter().sum::<usize>() as f64 / firsts.len() as f64;
        assert!((60.0..=130.0).contains(&mean), "{task}: mean first success {mean}");
        assert!(firsts.iter().all(|&f| (40..=200).contains(&f)), "{task}: {firsts:?}");
    }
}

#[test]
fn scripted_returns_are_close_to_metaworld() {
    // docs/reference/metaworld.md, Scripted policies mean returns over 20 MT1 episodes: 4035, 4247, 1967, 3604; random-action baselines are
    // 226-722, so being within 20 % of MuJoCo's returns means the same behaviour, step by step.
    let reference = [4035.43, 4247.12, 1967.37, 3603.79];
    for (task, mw) in TASKS.into_iter().zip(reference) {
        let mut env = env(task, None);
        let mean: f64 =
            (0..10).map(|seed| scripted_episode(&mut env, seed).iter().map(|s| s.reward).sum::<f64>()).sum::<f64>() / 10.0;
        assert!((mean - mw).abs() / mw < 0.2, "{task}: mean return {mean}, Meta-World {mw}");
    }
}

#[test]
fn module_environments_are_solvable() {
    for (task, version) in TASKS.into_iter().flat_map(|t| ModuleVersion::ALL.map(|v| (t, v))) {
        for module in Module::ALL {
            let mut env = versioned_env(task, Some(module), version);
            let mut solved = 0;
            for seed in 0..20 {
                let steps = scripted_episode(&mut env, seed);
                // version 3's reach pays R_reach − 1 and ends at its first success
                let shortest_path = module == Module::Reach && version.reach_ends_at_success();
                let shift = if shortest_path { 1.0 } else { 0.0 };
                for s in &steps {
                    assert!((0.0..=1.0).contains(&(s.reward + shift)), "{task}/{module}: reward {}", s.reward);
                    let term = if module == Module::Reach { s.info.reach_reward } else { s.info.pull_reward };
                    assert!((s.reward + shift - term).abs() < 1e-12, "{task}/{module}: reward {} against {term}", s.reward);
                    assert_eq!(s.info.active_module, module);
                }
                if steps.iter().any(|s| s.info.success > 0.0) {
                    solved += 1;
                    let last = steps.iter().find(|s| s.info.success > 0.0).unwrap();
                    if shortest_path {
                        assert!(std::ptr::eq(last, steps.last().unwrap()), "{task}/{module} ({version:?}): not the last step");
                    }
                    if module == Module::Reach {
                        // the peaked term 5 cm from r (the success radius) is above 0.3 for every margin here
                        let term = last.reward + shift;
                        assert!(term > 0.3 && term < 1.0, "{task}/{module}: reward at success {}", last.reward);
                        assert_eq!(last.terminated, shortest_path, "{task}/{module} ({version:?})");
                    } else {
                        assert_eq!(last.reward, 1.0, "{task}/{module}: reward at success");
                    }
                }
            }
            assert!(solved >= 19, "{task}/{module} ({version:?}): {solved}/20");
        }
    }
}

fn dist_between(a: [f64; 3], b: [f64; 3]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum::<f64>().sqrt()
}

#[test]
fn pull_lever_starts_where_reach_ends_and_reach_starts_at_task_start() {
    for (task, version) in TASKS.into_iter().flat_map(|t| ModuleVersion::ALL.map(|v| (t, v))) {
        let mut reach = versioned_env(task, Some(Module::Reach), version);
        let mut full = env(task, None);
        assert_eq!(reach.reset(Some(3)).unwrap(), full.reset(Some(3)).unwrap());
        let mut pull = versioned_env(task, Some(Module::PullLever), version);
        let mut offsets = vec![];
        for seed in 0..20 {
            pull.reset(Some(seed)).unwrap();
            // The gripper starts clear of every collider, anywhere in the reach success ball.
            let clearance = pull.scene().unwrap().gripper_clearance();
            assert!(clearance >= 0.003, "{task} seed {seed}: clearance {clearance}");
            // One zero-gripper-change step: the hand is where a successful reach can end (around
            // the handle pose for drawer-close; drawer-open's and the windows' reach points are
            // above it, in free space, so their pull-lever starts with the descent).
            let s = pull.step(&[0.0, 0.0, 0.0, task.gripper_effort() as f32]).unwrap();
            let hand = [s.obs[0], s.obs[1], s.obs[2]].map(f64::from);
            let obj = [s.obs[4], s.obs[5], s.obs[6]].map(f64::from);
            let dist = |p: [f64; 3]| hand.iter().zip(p).map(|(a, b)| (a - b) * (a - b)).sum::<f64>().sqrt();
            let (r, h) = (reach_point(task, version, obj), handle_pose(task, obj));
            assert!(dist(r) <= REACH_SUCCESS_RADIUS, "{task}: {} from the reach point", dist(r));
            assert!(s.info.reach_success > 0.0, "{task}: {:?}", s.info);
            offsets.push([0, 1, 2].map(|i| hand[i] - r[i]));
            let descent = dist_between(task.reach_pose_offset(version), task.handle_pose_offset());
            if descent > 0.0 {
                // ½ T(‖g − h‖; [0, 0], descent, LT) with ‖g − h‖ within the ball's radius of the descent: below ½
                // (drawer-open's 20 cm: 0.02-0.11), unless the start is already at the handle pose (within 2 cm:
                // engaged, ½ + ½ R_joint), as a start in version 2's window-close ball (4 cm below h) or version 4's
                // drawer-open ball (5 cm above h) can be
                assert!((dist(h) - descent).abs() <= REACH_SUCCESS_RADIUS + 0.005, "{task}: {} from the handle pose", dist(h));
                let p = s.info.pull_reward;
                if dist(h) > HANDLE_TOLERANCE + 0.001 {
                    assert!(p > 0.005 && p < 0.5, "{task} {version:?}: descent term, {:?}", s.info);
                } else if dist(h) < HANDLE_TOLERANCE - 0.001 {
                    assert!(p >= 0.5, "{task} {version:?}: engaged at the start, {:?}", s.info);
                }
                if task == Task::DrawerOpen && !version.lowers_drawer_open_reach() {
                    assert!(p > 0.02 && p < 0.11, "{task}: descent term, {:?}", s.info);
                }
            } else {
                assert!((s.info.pull_reward - 0.1).abs() < 0.02, "{task}: {:?}", s.info);
            }
        }
        // Spread over the ball, not one point: both signs on every axis (toward the handle bar the
        // clearance leaves about 1 cm in window-close), starts cm apart.
        for i in 0..3 {
            let (lo, hi) = offsets.iter().fold((f64::MAX, f64::MIN), |(lo, hi), o| (lo.min(o[i]), hi.max(o[i])));
            assert!(lo < -0.005 && hi > 0.005 && hi - lo > 0.03, "{task}: axis {i} offsets in [{lo}, {hi}]");
        }
    }
}

#[test]
fn modular_reward_is_staged_and_reaches_ten() {
    use rapierworld_env::{EnvConfig, RewardMode};
    for task in TASKS {
        let mut env = EnvConfig::for_task(task).reward_mode(RewardMode::Modular).build().unwrap();
        let steps = scripted_episode(&mut env, 1);
        let mut seen_pull = false;
        for s in &steps {
            assert!((0.0..=10.0).contains(&s.reward));
            match s.info.active_module {
                Module::Reach => {
                    assert!(s.reward < 5.0);
                    // the reach module's reward, where its target is the handle pose (drawer-close)
                    if task == Task::DrawerClose {
                        assert!((s.reward - 5.0 * s.info.reach_reward).abs() < 1e-12);
                    }
                }
                Module::PullLever => {
                    seen_pull = true;
                    assert!(s.reward > 5.0);
                    // 10 (½ + ½ R_joint); where r ≠ h (drawer-open, version 2's window-close) the pull-lever module
                    // reward is ½ + ½ R_joint once engaged
                    let staged = task.reach_pose_offset(ModuleVersion::default()) != task.handle_pose_offset();
                    let joint = if staged { 2.0 * s.info.pull_reward - 1.0 } else { s.info.pull_reward };
                    assert!((s.reward - 5.0 - 5.0 * joint).abs() < 1e-9, "{task}: {} vs {:?}", s.reward, s.info);
                }
            }
            // Meta-World's reward stays available in every mode.
            assert!((0.0..=10.0).contains(&s.info.unscaled_reward));
        }
        assert!(seen_pull, "{task}: never reached the pull-lever stage");
        assert!(steps.iter().any(|s| s.reward == 10.0), "{task}: never full reward");
    }
}

#[test]
fn terminate_on_success_ends_the_episode() {
    use rapierworld_env::{EnvConfig, EnvError};
    let mut env = EnvConfig::for_task(rapierworld_env::Task::DrawerClose).terminate_on_success(true).build().unwrap();
    let steps = scripted_episode(&mut env, 0);
    let last = steps.last().unwrap();
    assert!(last.terminated && !last.truncated && last.info.success > 0.0);
    assert!(steps.len() < 130);
    assert!(matches!(env.step(&[0.0; 4]), Err(EnvError::EpisodeOver { .. })));
}

#[test]
fn version_three_reach_is_a_shortest_path_that_ends_at_success() {
    // The same scripted reach in versions 2 and 3: one trajectory, step for step, with version 3's reward one less,
    // until the first success, which terminates version 3's episode (stepping on is refused) and not version 2's.
    use rapierworld_env::EnvError;
    for task in TASKS {
        let mut v3 = versioned_env(task, Some(Module::Reach), ModuleVersion::V3);
        let shortest = scripted_episode(&mut v3, 4);
        let last = shortest.last().unwrap();
        assert!(last.terminated && !last.truncated && last.info.reach_success > 0.0, "{task}");
        assert!(shortest[..shortest.len() - 1].iter().all(|s| s.info.reach_success == 0.0 && !s.terminated), "{task}");
        assert!(matches!(v3.step(&[0.0; 4]), Err(EnvError::EpisodeOver { .. })), "{task}");
        let mut v2 = versioned_env(task, Some(Module::Reach), ModuleVersion::V2);
        let held = scripted_episode(&mut v2, 4);
        assert!(held.len() > shortest.len() && !held[shortest.len() - 1].terminated, "{task}");
        for (a, b) in shortest.iter().zip(&held) {
            assert_eq!((&a.obs, a.info.reach_success, a.info.reach_reward), (&b.obs, b.info.reach_success, b.reward), "{task}");
            assert_eq!(a.reward, b.reward - 1.0, "{task}");
        }
    }
}

#[test]
fn version_two_reach_holds_the_gripper_in_the_tasks_state() {
    // The same moves with a₄ at −1 and at +1: one trajectory in version 2's reach module (the gripper held as the task
    // holds it), two in version 1's and in the whole task, where a₄ drives the fingers (obs 3 is their opening).
    for task in TASKS {
        let run = |module: Option<Module>, version: ModuleVersion, grip: f32| {
            let mut e = versioned_env(task, module, version);
            e.reset(Some(5)).unwrap();
            (0..30).map(|i| e.step(&[0.3 * ((i as f32) * 0.4).sin(), -0.2, -0.3, grip]).unwrap().obs).collect::<Vec<_>>()
        };
        let reach = Some(Module::Reach);
        assert_eq!(run(reach, ModuleVersion::V2, -1.0), run(reach, ModuleVersion::V2, 1.0), "{task}: version 2");
        assert_eq!(run(reach, ModuleVersion::V3, -1.0), run(reach, ModuleVersion::V3, 1.0), "{task}: version 3");
        let held = run(reach, ModuleVersion::V2, task.gripper_effort() as f32);
        assert_eq!(held, run(reach, ModuleVersion::V1, task.gripper_effort() as f32), "{task}: a₄ = the task's effort");
        assert_ne!(run(reach, ModuleVersion::V1, -1.0), run(reach, ModuleVersion::V1, 1.0), "{task}: version 1");
        assert_ne!(run(None, ModuleVersion::V2, -1.0), run(None, ModuleVersion::V2, 1.0), "{task}: the whole task");
    }
}
