//! Same seed and actions give bit-identical trajectories; VecEnv equals N single envs.

mod common;
use common::*;
use rapierworld_env::Rng;
use rapierworld_env::{Env, EnvConfig, Module, Step, VecEnv};

/// Up to `n` steps, fewer where the episode ends first (module version 3's reach ends at its first success).
fn random_rollout(task: rapierworld_env::Task, module: Option<Module>, seed: u64, n: usize) -> (Vec<f32>, Vec<Step>) {
    let mut env = env(task, module);
    let obs = env.reset(Some(seed)).unwrap().to_vec();
    let mut rng = Rng::seed_from_u64(seed ^ 0xABCD);
    let mut steps = vec![];
    for i in 0..n {
        // mix scripted and random actions so that contacts happen
        let a = if i % 3 == 0 {
            [0; 4].map(|_| (rng.next_f64() * 2.0 - 1.0) as f32)
        } else {
            let last = steps.last().map_or_else(|| obs.clone(), |s: &Step| s.obs.clone());
            controller(task, module, &last)
        };
        let s = env.step(&a).unwrap();
        let end = s.terminated || s.truncated;
        steps.push(s);
        if end {
            break;
        }
    }
    (obs, steps)
}

#[test]
fn same_seed_same_actions_bit_identical() {
    for task in TASKS {
        for module in [None, Some(Module::Reach), Some(Module::PullLever)] {
            let (o1, s1) = random_rollout(task, module, 11, 300);
            let (o2, s2) = random_rollout(task, module, 11, 300);
            assert_eq!(o1, o2);
            for (a, b) in s1.iter().zip(&s2) {
                assert_eq!(bits(&a.obs), bits(&b.obs));
                assert_eq!(a.reward.to_bits(), b.reward.to_bits());
                assert_eq!(a.info, b.info);
            }
            let (o3, _) = random_rollout(task, module, 12, 1);
            if task.task_vector_box().0 != task.task_vector_box().1 {
                assert_ne!(o1, o3, "{task}: different seeds must give different tasks");
            }
        }
    }
}

#[test]
fn reset_history_does_not_leak_into_the_episode() {
    // An env that ran other episodes gives the same trajectory for a seed as a fresh one.
    let task = rapierworld_env::Task::DrawerOpen;
    let mut used = env(task, None);
    scripted_episode(&mut used, 5);
    let a = scripted_episode(&mut used, 9);
    let b = scripted_episode(&mut env(task, None), 9);
    assert_eq!(a, b);
    // reset(None) continues the seeded stream reproducibly.
    let mut e1 = env(task, None);
    let mut e2 = env(task, None);
    e1.reset(Some(4)).unwrap();
    e2.reset(Some(4)).unwrap();
    for _ in 0..5 {
        assert_eq!(e1.reset(None).unwrap(), e2.reset(None).unwrap());
    }
}

#[test]
fn vec_env_equals_single_envs_with_autoreset() {
    let n = 3;
    let horizon = 40;
    let cfg = EnvConfig::for_task(rapierworld_env::Task::WindowOpen).horizon(horizon);
    let mut venv = VecEnv::new(cfg.clone(), n, 2).unwrap();
    let mut singles: Vec<_> = (0..n).map(|_| cfg.clone().build().unwrap()).collect();
    let vobs = venv.reset(Some(100)).unwrap().to_vec();
    let mut sobs: Vec<_> = singles.iter_mut().enumerate().map(|(i, e)| e.reset(Some(100 + i as u64)).unwrap()).collect();
    for i in 0..n {
        assert_eq!(&vobs[i * 39..(i + 1) * 39], &sobs[i][..]);
    }
    let mut rng = Rng::seed_from_u64(3);
    let mut pending_reset = vec![false; n];
    let mut resets_seen = 0;
    for _t in 0..(2 * horizon as usize + 5) {
        let actions: Vec<f32> = (0..n * 4).map(|_| (rng.next_f64() * 2.0 - 1.0) as f32).collect();
        let out = venv.step(&actions).unwrap().clone();
        for i in 0..n {
            if pending_reset[i] {
                // next-step autoreset: reset obs, reward 0, flags false
                sobs[i] = singles[i].reset(None).unwrap();
                assert!(out.reset[i]);
                assert_eq!(out.rewards[i], 0.0);
                assert!(!out.truncated[i] && !out.terminated[i]);
                assert_eq!(&out.obs[i * 39..(i + 1) * 39], &sobs[i][..]);
                pending_reset[i] = false;
                resets_seen += 1;
                continue;
            }
            let s = singles[i].step(&actions[i * 4..(i + 1) * 4]).unwrap();
            assert!(!out.reset[i]);
            assert_eq!(&out.obs[i * 39..(i + 1) * 39], &s.obs[..]);
            assert_eq!(out.rewards[i].to_bits(), s.reward.to_bits());
            assert_eq!(out.truncated[i], s.truncated);
            assert_eq!(out.infos[i], s.info);
            pending_reset[i] = s.truncated || s.terminated;
            sobs[i] = s.obs;
        }
    }
    assert_eq!(resets_seen, 2 * n);
}

#[test]
fn all_public_types_are_send() {
    fn is_send<T: Send>() {}
    is_send::<rapierworld_env::RapierWorldEnv>();
    is_send::<VecEnv>();
    is_send::<Box<dyn Env>>();
    is_send::<rapierworld_env::EnvError>();
}

#[test]
fn vec_env_reset_each_uses_one_seed_per_env() {
    let cfg = EnvConfig::new("window-open").unwrap();
    let n = 5;
    let mut venv = VecEnv::new(cfg.clone(), n, 2).unwrap();
    let seeds = [Some(7), None, Some(1 << 40), Some(7), Some(3)];
    let vobs = venv.reset_each(&seeds).unwrap().to_vec();
    for (i, seed) in seeds.iter().enumerate() {
        if let Some(s) = seed {
            let mut single = cfg.clone().build().unwrap();
            assert_eq!(&vobs[i * 39..(i + 1) * 39], &single.reset(Some(*s)).unwrap()[..], "env {i}");
        }
    }
    // same seed -> same start, different seeds -> different starts
    assert_eq!(&vobs[0..39], &vobs[3 * 39..4 * 39]);
    assert_ne!(&vobs[0..39], &vobs[4 * 39..5 * 39]);
    assert!(matches!(venv.reset_each(&[Some(1)]), Err(rapierworld_env::EnvError::InvalidConfig(_))));
}

fn bits(v: &[f32]) -> Vec<u32> {
    v.iter().map(|x| x.to_bits()).collect()
}
