//! Golden trajectories: a fixed seed and action sequence per task, hashed bit for bit.
//!
//! `tests/data/golden_trajectories.txt` is checked here and by `python_tests/test_determinism.py`
//! through the Python package, so the Gymnasium envs are proven to reproduce the Rust crate's
//! trajectories exactly (a separately compiled library). A deliberate change of the dynamics
//! regenerates it with `RAPIERWORLD_UPDATE_GOLDEN=1 cargo test --release --test golden`.

use rapierworld_env::{Env, EnvConfig, Task};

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

fn trajectory_line(task: Task) -> String {
    let mut env = EnvConfig::for_task(task).build().unwrap();
    let (mut obs_h, mut rew_h) = (Fnv(0xcbf29ce484222325), Fnv(0xcbf29ce484222325));
    let obs = env.reset(Some(SEED)).unwrap();
    obs.iter().for_each(|x| obs_h.eat(&x.to_bits().to_le_bytes()));
    let mut ret = 0.0f64;
    for t in 0..STEPS {
        let a: Vec<f32> = (0..4).map(|j| action(t, j)).collect();
        let s = env.step(&a).unwrap();
        s.obs.iter().for_each(|x| obs_h.eat(&x.to_bits().to_le_bytes()));
        rew_h.eat(&s.reward.to_bits().to_le_bytes());
        ret += s.reward;
    }
    format!("{} {SEED} {STEPS} {:016x} {:016x} {ret:.12}", task.name(), obs_h.0, rew_h.0)
}

#[test]
fn trajectories_match_the_golden_file() {
    let tasks = [Task::DrawerOpen, Task::DrawerClose, Task::WindowOpen, Task::WindowClose];
    let lines: Vec<String> = tasks.iter().map(|t| trajectory_line(*t)).collect();
    let header = "# task seed steps fnv1a64(obs f32 bits, reset + every step) fnv1a64(reward f64 bits) return\n\
                  # action[t][j] = ((7t + 13j) mod 21) / 10 - 1 (float32); see env/tests/golden.rs";
    let text = format!("{header}\n{}\n", lines.join("\n"));
    if std::env::var_os("RAPIERWORLD_UPDATE_GOLDEN").is_some() {
        std::fs::write(FILE, &text).unwrap();
        return;
    }
    let stored = std::fs::read_to_string(FILE).expect("golden file missing: run with RAPIERWORLD_UPDATE_GOLDEN=1");
    let stored: Vec<&str> = stored.lines().filter(|l| !l.starts_with('#')).collect();
    assert_eq!(stored, lines, "trajectories changed; if intended, regenerate (see the module docs)");
}
