//! Golden runs: tiny SAC and HASAC runs whose files must stay the same, bit for bit, across
//! refactors of the run code (the run contract, issue 21). What a run writes is compared with
//! `tests/data/golden/<run>.json`, recorded before the refactor:
//! - metrics.csv in full, less its `wall_s` column;
//! - every JSON file (summary.json, config.json, evaluations.json, hasac/progress.json) in full, less
//!   its wall-clock fields (`wall_s`, `train_steps_per_s`), with the output path written `<out>`;
//! - every checkpoint as the FNV-1a hash of its bytes (weights, optimiser states, replay, header).
//!
//! The numbers depend on the instruction set that `gemm` picks at run time (another one sums in another
//! order and rounds differently), so each has its own record, `tests/data/golden/<isa>/`: `x86-64-v4`
//! (AVX-512, recorded on Intel Sapphire Rapids) and `x86-64-v3` (AVX2 + FMA, recorded on AMD Zen 3 at
//! the same code). A machine of another instruction set fails with the command that records its set;
//! comparing each set only with itself keeps the test exact. A change of behaviour that is meant
//! re-records the files (on a machine of each set): `RAPIERWORLD_BLESS=1 cargo test --release -p
//! rapierworld-agents --test golden`, and the commit says why the numbers moved. The runs name the kinematic
//! finger model and module version v1, the ones they were recorded on (the defaults until 2026-12-24): they pin the run
//! code, not the physics or the module definitions (env/tests/golden.rs pins every finger model's physics; the env's
//! module tests pin both module versions).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use rapierworld_agents::{train, Algorithm, EliteConfig, HasacConfig, SacConfig, TrainSpec};
use rapierworld_env::{FingerModel, ModuleVersion};

/// JSON keys that hold wall-clock measurements, which no two runs share.
const TIMING_KEYS: [&str; 2] = ["wall_s", "train_steps_per_s"];

fn out(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("rw-golden-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn small() -> SacConfig {
    SacConfig { net_arch: vec![64, 64], batch_size: 16, learning_starts: 20, ..SacConfig::default() }
}

fn spec(agent: Algorithm, task: &str, steps: u64, dir: &Path) -> TrainSpec {
    let mut s =
        TrainSpec::new(agent, task, steps, 7, dir).with_fingers(FingerModel::Kinematic).with_module_version(ModuleVersion::V1);
    s.sac = Some(small());
    s.eval_every = 200;
    s.eval_episodes = 2;
    s.checkpoint_every = 200;
    s
}

/// 64-bit FNV-1a: a stable hash (std's hasher may change between Rust releases).
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3))
}

fn strip_timing(v: &mut serde_json::Value, out: &str) {
    match v {
        serde_json::Value::Object(m) => {
            for k in TIMING_KEYS {
                m.remove(k);
            }
            m.values_mut().for_each(|v| strip_timing(v, out));
        }
        serde_json::Value::Array(a) => a.iter_mut().for_each(|v| strip_timing(v, out)),
        serde_json::Value::String(s) if s == out => *s = "<out>".into(),
        _ => {}
    }
}

/// metrics.csv less its wall_s column.
fn strip_wall_column(csv: &str) -> String {
    let header: Vec<&str> = csv.lines().next().unwrap_or_default().split(',').collect();
    let wall = header.iter().position(|c| *c == "wall_s").expect("metrics.csv has a wall_s column");
    csv.lines()
        .map(|l| l.split(',').enumerate().filter(|(i, _)| *i != wall).map(|(_, c)| c).collect::<Vec<_>>().join(","))
        .collect::<Vec<_>>()
        .join("\n")
}

/// What a run directory holds, as the golden files record it: relative path → content or hash.
fn fingerprint(dir: &Path) -> BTreeMap<String, serde_json::Value> {
    fn walk(d: &Path, base: &Path, out: &str, into: &mut BTreeMap<String, serde_json::Value>) {
        for e in std::fs::read_dir(d).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                walk(&p, base, out, into);
                continue;
            }
            let rel = p.strip_prefix(base).unwrap().display().to_string();
            let bytes = std::fs::read(&p).unwrap();
            let value = match p.extension().and_then(|x| x.to_str()) {
                Some("json") => {
                    let mut v: serde_json::Value = serde_json::from_slice(&bytes).unwrap();
                    strip_timing(&mut v, out);
                    v
                }
                Some("csv") => serde_json::Value::String(strip_wall_column(std::str::from_utf8(&bytes).unwrap())),
                _ => serde_json::Value::String(format!("fnv1a64:{:016x}", fnv1a(&bytes))),
            };
            into.insert(rel, value);
        }
    }
    let mut files = BTreeMap::new();
    walk(dir, dir, &dir.display().to_string(), &mut files);
    files
}

/// The instruction set of `gemm`'s kernels on this machine, as pulp (gemm's dispatch) names its levels:
/// x86-64-v4 needs AVX-512 F, BW, CD, DQ and VL; x86-64-v3 AVX2 and FMA.
fn isa() -> &'static str {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::is_x86_feature_detected as has;
        if has!("avx512f") && has!("avx512bw") && has!("avx512cd") && has!("avx512dq") && has!("avx512vl") {
            return "x86-64-v4";
        }
        if has!("avx2") && has!("fma") {
            return "x86-64-v3";
        }
    }
    std::env::consts::ARCH
}

/// Compares a run's files with its golden record (or records them under RAPIERWORLD_BLESS=1).
fn check(name: &str, dir: &Path) {
    let got = fingerprint(dir);
    let set = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/golden").join(isa());
    let path = set.join(format!("{name}.json"));
    assert!(
        set.is_dir() || std::env::var_os("RAPIERWORLD_BLESS").is_some(),
        "no golden record for this machine's instruction set ({}): record one at a commit whose behaviour the \
         existing sets pin, with RAPIERWORLD_BLESS=1 cargo test --release -p rapierworld-agents --test golden",
        isa()
    );
    if std::env::var_os("RAPIERWORLD_BLESS").is_some() {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(&path, serde_json::to_string_pretty(&got).unwrap() + "\n").unwrap();
        return;
    }
    let want: BTreeMap<String, serde_json::Value> =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))).unwrap();
    let names = |m: &BTreeMap<String, serde_json::Value>| m.keys().cloned().collect::<Vec<_>>();
    assert_eq!(names(&got), names(&want), "{name}: the run's files");
    for (file, w) in &want {
        let g = &got[file];
        if g == w {
            continue;
        }
        // the first differing line, for a readable failure
        let (gs, ws) = (serde_json::to_string_pretty(g).unwrap(), serde_json::to_string_pretty(w).unwrap());
        let (gs, ws) = match (g.as_str(), w.as_str()) {
            (Some(a), Some(b)) => (a.to_string(), b.to_string()),
            _ => (gs, ws),
        };
        let line = gs.lines().zip(ws.lines()).position(|(a, b)| a != b).unwrap_or(0);
        panic!(
            "{name}: {file} differs from {}, first at line {}:\n  got:  {}\n  want: {}",
            path.display(),
            line + 1,
            gs.lines().nth(line).unwrap_or("<end>"),
            ws.lines().nth(line).unwrap_or("<end>")
        );
    }
}

#[test]
fn a_sac_run_and_its_resume_write_the_golden_files() {
    let dir = out("sac");
    let mut s = spec(Algorithm::Sac, "drawer-close", 400, &dir);
    train(&s).unwrap();
    s.steps = 600;
    s.resume = true;
    train(&s).unwrap();
    check("sac", &dir);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_sac_run_with_elite_replay_writes_the_golden_files() {
    let dir = out("sac-elite");
    let mut s = spec(Algorithm::Sac, "window-open", 400, &dir);
    s.elite = Some(EliteConfig::default());
    train(&s).unwrap();
    check("sac-elite", &dir);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_hasac_sequence_run_writes_the_golden_files() {
    // the four tasks, 200 env steps each (reach 50, pull-lever 50, task 100), evaluated every 50; every
    // phase takes gradient steps (its fresh replay holds more than learning_starts = 20)
    let dir = out("hasac");
    let mut s = spec(Algorithm::Hasac, "all", 200, &dir);
    s.eval_every = 50;
    s.eval_episodes = 1;
    train(&s).unwrap();
    check("hasac", &dir);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_resumed_curriculum_run_writes_the_golden_files() {
    // the curriculum ablation (no hyper-actors) on two tasks, interrupted after its third phase
    let dir = out("curriculum");
    let mut s = spec(Algorithm::Hasac, "all", 200, &dir);
    s.eval_every = 50;
    s.eval_episodes = 1;
    let tasks = vec!["drawer-close".to_string(), "window-close".to_string()];
    s.hasac = Some(HasacConfig { tasks, hyper_actors: false, ..HasacConfig::default() });
    train(&s).unwrap();
    let progress_path = dir.join("hasac/progress.json");
    let mut p: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&progress_path).unwrap()).unwrap();
    p["done"].as_array_mut().unwrap().truncate(3);
    p["reports"].as_array_mut().unwrap().truncate(3);
    p["outputs"].as_array_mut().unwrap().truncate(1);
    std::fs::write(&progress_path, p.to_string()).unwrap();
    s.resume = true;
    train(&s).unwrap();
    check("curriculum", &dir);
    let _ = std::fs::remove_dir_all(&dir);
}
