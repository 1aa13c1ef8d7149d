//! How often a trained policy succeeds on the 50 task vectors of one MT1 seed, under a chosen physics model: the
//! check behind docs/studies/fidelity.md, "What remains" 3 (the same policies replayed with kinematic and with
//! contact-driven fingers; `docs/data/pilot/cross_replay.py` gives MuJoCo's count for the same vectors).
//! `cargo run --release -p rapierworld-agents --example mt1_success -- POLICY [mt1-seed] [FINGER-MODEL: kinematic|contact-driven|compliant|kinematic-claws|compliant-claws] [substeps]`
//! prints the successes and, for each failure, the vector's index and the object's x.
use rapierworld_agents::load_policy;
use rapierworld_env::{mt1_task_vectors, Env, EnvConfig, FingerModel, PhysicsConfig};

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let Some(path) = a.get(1) else {
        eprintln!("usage: mt1_success POLICY [mt1-seed] [FINGER-MODEL: kinematic|contact-driven|compliant|kinematic-claws|compliant-claws] [substeps]");
        std::process::exit(2);
    };
    let (mut policy, header) = load_policy(std::path::Path::new(path), 0).unwrap();
    let seed: u32 = a.get(2).map_or(0, |s| s.parse().expect("mt1-seed: an integer"));
    // "contact" is kept as the short name the recorded commands (docs/data/pilot/drawer-close-physics) use
    let fingers = match a.get(3).map(String::as_str) {
        None => FingerModel::Kinematic,
        Some("contact") => FingerModel::ContactDriven,
        Some(name) => name.parse::<FingerModel>().unwrap_or_else(|e| panic!("{e}")),
    };
    let substeps = a.get(4).map_or(PhysicsConfig::default().substeps, |s| s.parse().expect("substeps: an integer"));
    let config = EnvConfig::new(&header.task).unwrap().physics(PhysicsConfig { substeps, fingers });
    let task = config.task;
    let mut env = config.build().unwrap();
    let vectors = mt1_task_vectors(task, seed);
    let mut failures = Vec::new();
    for (i, &v) in vectors.iter().enumerate() {
        env.set_task_vector(Some(v)).unwrap();
        let mut obs = env.reset(Some(i as u64)).unwrap();
        let mut solved = false;
        for _ in 0..500 {
            let s = env.step(&policy.act(&obs, true)).unwrap();
            solved |= s.info.success > 0.5;
            obs = s.obs;
        }
        if !solved {
            failures.push(format!("{i} (x {:+.3})", v[0]));
        }
    }
    println!(
        "{path}: {}/{} on MT1 seed {seed}; failures: {}",
        vectors.len() - failures.len(),
        vectors.len(),
        failures.join(", ")
    );
}
