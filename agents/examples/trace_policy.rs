//! Prints where a trained policy's hand goes relative to the object point, and what the gripper touches (static
//! geometry: table, case, frame; the moving object), for diagnosis.
//! `cargo run --release -p rapierworld-agents --example trace_policy -- CHECKPOINT [task] [module] [episodes] [every]`
//! (a line every `every` steps, default 50, and at the last)
use rapierworld_agents::load_policy;
use rapierworld_env::{Env, EnvConfig, Module, PhysicsConfig};

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let (mut p, h) = load_policy(std::path::Path::new(&a[1]), 0).unwrap();
    let task = a.get(2).cloned().unwrap_or(h.task.clone());
    let module = a.get(3).cloned().or(h.module.clone()).filter(|m| m != "none").map(|m| m.parse::<Module>().unwrap());
    // the finger model the networks trained on (a header without one: the kinematic model)
    let physics = PhysicsConfig::with_fingers(h.finger_model().unwrap());
    let mut env = EnvConfig::new(&task).unwrap().module(module).physics(physics).build().unwrap();
    let episodes: u64 = a.get(4).map_or(1, |e| e.parse().unwrap());
    let every: usize = a.get(5).map_or(50, |e| e.parse().unwrap());
    for e in 0..episodes {
        println!("episode {e}");
        let mut obs = env.reset(Some(1_000_000 + e)).unwrap();
        for t in 0..500 {
            let act = p.act(&obs, true);
            let s = env.step(&act).unwrap();
            if t % every == 0 || t == 499 {
                let d: Vec<f32> = (0..3).map(|i| s.obs[i] - s.obs[4 + i]).collect();
                let c = env.scene().map(|sc| sc.gripper_contacts()).unwrap_or_default();
                println!(
                    "t {t:3} hand {:?} hand-obj {:?} grip {:.2} act {:?} r {:.3} reach_succ {} touches static {} object {}",
                    &s.obs[..3],
                    d,
                    s.obs[3],
                    act,
                    s.reward,
                    s.info.reach_success,
                    c.static_geometry,
                    c.object
                );
            }
            obs = s.obs;
        }
    }
}
