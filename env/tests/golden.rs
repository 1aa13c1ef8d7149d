//! Golden trajectories: per task and finger model, a fixed seed and two policies, hashed bit for bit: a fixed action
//! sequence (which touches little), and Meta-World's scripted controller (which grips, presses and pulls, so that the
//! contact models' differences show).
//!
//! `tests/data/golden_trajectories.txt` is checked here and by `python_tests/test_determinism.py`
//! through the Python package, so the Gymnasium envs are proven to reproduce the Rust crate's
//! trajectories exactly (a separately compiled library). Every finger model has its lines, the kinematic one too,
//! so that a change of the default model (2026-12-24: kinematic → compliant) cannot move the dynamics that earlier
//! studies ran on. A deliberate change of the dynamics regenerates it with `RAPIERWORLD_UPDATE_GOLDEN=1 cargo test
//! --release --test golden`, and the commit says why the numbers moved.

use rapierworld_env::{scripted_action, Env, EnvConfig, FingerModel, PhysicsConfig, Task};

const SEED: u64 = 12345;
const STEPS: u32 = 300;
const FILE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/golden_trajectories.txt");

/// Action component j at step t: a rational in [-1, 1], exact in float32 in any language.
fn action(t: u32, j: u32) -> f32 {
    ((t * 7 + j * 13) % 21) as f32 / 10.0 - 1.0
}

struct Fnv(u64);
impl Fnv {
    fn eat(&mut self, bytes: &[u8]) {
        for b in bytes {
            self.0 ^= u64::from(*b);
            self.0 = self.0.wrapping_mul(0x100000001b3);
        }
    }
}

/// The two policies of the file: `"fixed"` plays [`action`], `"scripted"` Meta-World's controller.
const POLICIES: [&str; 2] = ["fixed", "scripted"];

fn trajectory_line(task: Task, fingers: FingerModel, policy: &str) -> String {
    let mut env = EnvConfig::for_task(task).physics(PhysicsConfig::with_fingers(fingers)).build().unwrap();
    let (mut obs_h, mut rew_h) = (Fnv(0xcbf29ce484222325), Fnv(0xcbf29ce484222325));
    let mut obs = env.reset(Some(SEED)).unwrap();
    obs.iter().for_each(|x| obs_h.eat(&x.to_bits().to_le_bytes()));
    let mut ret = 0.0f64;
    for t in 0..STEPS {
        let a: Vec<f32> =
            if policy == "scripted" { scripted_action(task, &obs).to_vec() } else { (0..4).map(|j| action(t, j)).collect() };
        let s = env.step(&a).unwrap();
        s.obs.iter().for_each(|x| obs_h.eat(&x.to_bits().to_le_bytes()));
        rew_h.eat(&s.reward.to_bits().to_le_bytes());
        ret += s.reward;
        obs = s.obs;
    }
    format!("{} {} {policy} {SEED} {STEPS} {:016x} {:016x} {ret:.12}", task.name(), fingers.name(), obs_h.0, rew_h.0)
}

#[test]
fn trajectories_match_the_golden_file() {
    let tasks = [Task::DrawerOpen, Task::DrawerClose, Task::WindowOpen, Task::WindowClose];
    let mut lines = Vec::new();
    for policy in POLICIES {
        for fingers in FingerModel::ALL {
            lines.extend(tasks.iter().map(|t| trajectory_line(*t, fingers, policy)));
        }
    }
    let header = "# task fingers policy seed steps fnv1a64(obs f32 bits, reset + every step) fnv1a64(reward f64 bits) return\n\
                  # policy fixed: action[t][j] = ((7t + 13j) mod 21) / 10 - 1 (float32); scripted: Meta-World's controller; see env/tests/golden.rs";
    let text = format!("{header}\n{}\n", lines.join("\n"));
    if std::env::var_os("RAPIERWORLD_UPDATE_GOLDEN").is_some() {
        std::fs::write(FILE, &text).unwrap();
        return;
    }
    let stored = std::fs::read_to_string(FILE).expect("golden file missing: run with RAPIERWORLD_UPDATE_GOLDEN=1");
    let stored: Vec<&str> = stored.lines().filter(|l| !l.starts_with('#')).collect();
    assert_eq!(stored, lines, "trajectories changed; if intended, regenerate (see the module docs)");
}
