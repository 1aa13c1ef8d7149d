//! Golden runs: tiny SAC and HASAC runs whose files must stay the same, bit for bit, across
//! refactors of the run code (the run contract). What a run writes is compared with
//! `tests/data/golden/<isa>/<run>.json`:
//! - metrics.csv in full, less its `wall_s` column;
//! - every JSON file (summary.json, config.json, evaluations.json, hasac/progress.json) in full, less
//!   its wall-clock fields (`wall_s`, `train_steps_per_s`), with the output path written `<out>`;
//! - every checkpoint as the FNV-1a hash of its bytes (weights, optimiser states, replay, header).
//!
//! The numbers depend on the instruction set that `gemm` picks at run time (another one sums in another
//! order and rounds differently), so each recorded set has its own record, `tests/data/golden/<isa>/`: today
//! `x86-64-v3` (AVX2 + FMA), where the comparison is exact. On any other (AVX-512, gemm's portable kernels, NEON on
//! ARM), the test says so and compares what rounding cannot change with the `x86-64-v3` record: the same files, every
//! string, integer and flag equal (configs, step counts, episode counts, phase and policy names, the CSV's rows), and
//! every float within [`RTOL`] of the record's (two instruction sets' runs of one build differ by at most 1.1 %,
//! `tests/data/golden/tolerance/`); the checkpoints' hashes are not comparable there. An AVX-512 machine adds its
//! exact record with the command below (the `x86-64-v4` directory it writes is then compared exactly). A change of behaviour that is meant re-records the files (on a machine of each recorded
//! set): `RAPIERWORLD_BLESS=1 cargo test --release -p rapierworld-agents --test golden`, and the commit says why the
//! numbers moved. The runs name the kinematic finger model and module version v1, the ones they were recorded on: they
//! pin the run code, not the physics or the module definitions (env/tests/golden.rs pins every finger model's physics;
//! the env's module tests pin every module version).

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
/// x86-64-v4 needs AVX-512 F, BW, CD, DQ and VL; x86-64-v3 AVX2 and FMA; below that gemm's portable kernels run
/// ("x86-64-portable"); another architecture is named as Rust names it (aarch64: NEON).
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
        // below x86-64-v3 gemm runs its portable kernels
        "x86-64-portable"
    }
    #[cfg(not(target_arch = "x86_64"))]
    std::env::consts::ARCH
}

/// Where no record of this machine's instruction set exists, floats may differ from the reference record's by this
/// fraction of the larger magnitude (plus [`ATOL`]). Measured: the x86-64-v3 and x86-64-v4 runs of one build
/// (`tolerance/`) differ by at most 1.03 % (the SAC run's last evaluation returns, after 580 gradient steps) and
/// mostly by under 1e-5.
const RTOL: f64 = 0.05;
/// The absolute part of the tolerance, for values near 0.
const ATOL: f64 = 1e-6;
/// The record an unrecorded instruction set is compared with (within [`RTOL`]).
const REFERENCE_ISA: &str = "x86-64-v3";

type Record = BTreeMap<String, serde_json::Value>;

fn record(isa: &str, name: &str) -> Record {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/golden").join(isa).join(format!("{name}.json"));
    serde_json::from_str(&std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))).unwrap()
}

/// Compares a run's files with its golden record (or records them under RAPIERWORLD_BLESS=1): exactly on a recorded
/// instruction set, within [`RTOL`] of the reference record on any other.
fn check(name: &str, dir: &Path) {
    let got = fingerprint(dir);
    let set = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/golden").join(isa());
    if std::env::var_os("RAPIERWORLD_BLESS").is_some() {
        let path = set.join(format!("{name}.json"));
        std::fs::create_dir_all(&set).unwrap();
        std::fs::write(&path, serde_json::to_string_pretty(&got).unwrap() + "\n").unwrap();
        return;
    }
    if !set.is_dir() {
        eprintln!(
            "{name}: no golden record for this machine's instruction set ({}): compared with the {REFERENCE_ISA} record \
             within {RTOL} relative (files, strings, integers exact; checkpoint hashes not compared)",
            isa()
        );
        if let Err(e) = compare_within_tolerance(&got, &record(REFERENCE_ISA, name)) {
            panic!("{name}: {e} (against the {REFERENCE_ISA} record, on the unrecorded {})", isa());
        }
        return;
    }
    let want = record(isa(), name);
    let names = |m: &Record| m.keys().cloned().collect::<Vec<_>>();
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
            "{name}: {file} differs from the {} record, first at line {}:\n  got:  {}\n  want: {}",
            isa(),
            line + 1,
            gs.lines().nth(line).unwrap_or("<end>"),
            ws.lines().nth(line).unwrap_or("<end>")
        );
    }
}

/// What rounding cannot change, compared exactly, and every float within [`RTOL`]: the first difference, or Ok.
fn compare_within_tolerance(got: &Record, want: &Record) -> Result<(), String> {
    let names = |m: &Record| m.keys().cloned().collect::<Vec<_>>();
    if names(got) != names(want) {
        return Err(format!("the run's files differ: {:?} against {:?}", names(got), names(want)));
    }
    for (file, w) in want {
        let g = &got[file];
        match (g.as_str(), w.as_str()) {
            // a checkpoint's hash: every weight's last bits differ on another instruction set
            (Some(a), Some(b)) if a.starts_with("fnv1a64:") && b.starts_with("fnv1a64:") => {}
            (Some(a), Some(b)) => csv_within_tolerance(a, b).map_err(|e| format!("{file}: {e}"))?,
            _ => json_within_tolerance(g, w, "").map_err(|e| format!("{file}: {e}"))?,
        }
    }
    Ok(())
}

fn floats_close(a: f64, b: f64) -> bool {
    (a.is_nan() && b.is_nan()) || a == b || (a - b).abs() <= RTOL * a.abs().max(b.abs()) + ATOL
}

/// metrics.csv: the same header and rows, every cell equal as text or, where both are floats, within tolerance.
fn csv_within_tolerance(got: &str, want: &str) -> Result<(), String> {
    let (g, w): (Vec<&str>, Vec<&str>) = (got.lines().collect(), want.lines().collect());
    if g.len() != w.len() || g.first() != w.first() {
        return Err(format!("{} rows with header {:?}, the record {} with {:?}", g.len(), g.first(), w.len(), w.first()));
    }
    for (i, (gl, wl)) in g.iter().zip(&w).enumerate().skip(1) {
        let cells = gl.split(',').zip(wl.split(','));
        let same = gl.split(',').count() == wl.split(',').count()
            && cells.into_iter().all(|(a, b)| match (a.parse::<f64>(), b.parse::<f64>()) {
                (Ok(x), Ok(y)) if a.contains('.') || b.contains('.') => floats_close(x, y),
                _ => a == b,
            });
        if !same {
            return Err(format!("row {i} is {gl:?}, the record's {wl:?}"));
        }
    }
    Ok(())
}

/// A JSON value: the same structure, strings, flags and integers, floats within tolerance.
fn json_within_tolerance(got: &serde_json::Value, want: &serde_json::Value, at: &str) -> Result<(), String> {
    use serde_json::Value as V;
    let differ = || Err(format!("{at}: {got} against the record's {want}"));
    match (got, want) {
        (V::Object(g), V::Object(w)) => {
            if g.keys().ne(w.keys()) {
                return differ();
            }
            g.iter().try_for_each(|(k, v)| json_within_tolerance(v, &w[k], &format!("{at}/{k}")))
        }
        (V::Array(g), V::Array(w)) if g.len() == w.len() => {
            g.iter().zip(w).enumerate().try_for_each(|(i, (a, b))| json_within_tolerance(a, b, &format!("{at}[{i}]")))
        }
        (V::Number(g), V::Number(w)) if g.is_f64() || w.is_f64() => {
            if floats_close(g.as_f64().unwrap(), w.as_f64().unwrap()) {
                Ok(())
            } else {
                differ()
            }
        }
        _ if got == want => Ok(()),
        _ => differ(),
    }
}

#[test]
fn the_tolerant_comparison_accepts_another_instruction_sets_run_and_rejects_real_changes() {
    // `tolerance/` holds two instruction sets' runs of one earlier build (x86-64-v3 and x86-64-v4, recorded on the
    // same commit): each passes the other's tolerant check
    for name in ["sac", "sac-elite", "hasac", "curriculum"] {
        let (v3, v4) = (record("tolerance/x86-64-v3", name), record("tolerance/x86-64-v4", name));
        assert_ne!(v3, v4, "{name}: the sets differ in their last bits");
        compare_within_tolerance(&v4, &v3).unwrap_or_else(|e| panic!("{name}: {e}"));
    }
    let want = record("x86-64-v3", "sac");
    // a return 10 % off, a changed step count, a config change, a missing file: each is refused
    let csv = want["metrics.csv"].as_str().unwrap();
    let row: Vec<&str> = csv.lines().nth(2).unwrap().split(',').collect();
    let ret: f64 = row[3].parse().unwrap();
    let changes: [(&str, Change); 4] = [
        ("a return 10 % off", Box::new(|r| edit_csv(r, row[3], &format!("{}", ret * 1.1)))),
        ("another step", Box::new(|r| edit_csv(r, &format!("\n{},", row[0]), "\n201,"))),
        ("another batch size", Box::new(|r| r.get_mut("config.json").unwrap()["sac"]["batch_size"] = 17.into())),
        ("a missing file", Box::new(|r| drop(r.remove("policy.safetensors")))),
    ];
    for (what, change) in changes {
        let mut got = want.clone();
        change(&mut got);
        assert_ne!(got, want, "{what}: the change took");
        assert!(compare_within_tolerance(&got, &want).is_err(), "{what} passed the tolerant comparison");
    }
}

/// An edit of a record, for the test of the tolerant comparison.
type Change<'a> = Box<dyn Fn(&mut Record) + 'a>;

fn edit_csv(r: &mut Record, from: &str, to: &str) {
    let csv = r["metrics.csv"].as_str().unwrap().replacen(from, to, 1);
    r.insert("metrics.csv".into(), csv.into());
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
