//! The `rapierworld` command as a user meets it: names Meta-World's task names accept, repeated commands
//! that lose nothing, and errors that name the fix.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn rapierworld(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rapierworld")).args(args).output().unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn out(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("rw-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// A 200-step SAC run with tiny networks into `dir` (plus `extra` arguments).
fn train(task: &str, dir: &Path, extra: &[&str]) -> Output {
    let d = dir.to_str().unwrap();
    let mut args = vec!["train", "--agent", "sac", "--task", task, "--steps", "200", "--out", d, "--eval-every", "200"];
    args.extend(["--eval-episodes", "1", "--net-arch", "16,16", "--learning-starts", "100", "--quiet"]);
    args.extend(extra);
    rapierworld(&args)
}

#[test]
fn metaworld_task_names_are_accepted_and_a_repeated_train_loses_nothing() {
    let dir = out("repeat");
    let first = train("drawer-open-v3", &dir, &[]);
    assert!(first.status.success(), "{}", stderr(&first));
    let summary = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    assert!(summary.contains("\"task\": \"drawer-open\""), "{summary}");
    let metrics = std::fs::read(dir.join("metrics.csv")).unwrap();
    let again = train("drawer-open", &dir, &["--seed", "7"]);
    assert_eq!(again.status.code(), Some(2));
    let e = stderr(&again);
    assert!(e.contains("already holds a run") && e.contains("--resume") && e.contains("--overwrite"), "{e}");
    assert_eq!(std::fs::read(dir.join("metrics.csv")).unwrap(), metrics, "the first run's metrics changed");
    let replaced = train("drawer-open", &dir, &["--overwrite"]);
    assert!(replaced.status.success(), "{}", stderr(&replaced));
    // --resume and --overwrite together make no sense
    let both = train("drawer-open", &dir, &["--overwrite", "--resume"]);
    assert!(!both.status.success() && stderr(&both).contains("cannot be used with"), "{}", stderr(&both));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_eval_and_budget_arguments_name_the_fix() {
    let dir = out("eval");
    assert!(train("drawer-close", &dir, &[]).status.success());
    let policy = dir.join("policy.safetensors");
    let zero = rapierworld(&["eval", "--checkpoint", policy.to_str().unwrap(), "--episodes", "0"]);
    assert_eq!(zero.status.code(), Some(2));
    assert!(stderr(&zero).contains("at least 1 episode"), "{}", stderr(&zero));
    let ok = rapierworld(&["eval", "--checkpoint", policy.to_str().unwrap(), "--episodes", "1", "--task", "window-open-v3"]);
    assert!(ok.status.success(), "{}", stderr(&ok));
    // HASAC's default 5 000-step evaluation grid does not fit 2 000 steps per task: the error says
    // which budgets and which --eval-every would
    let h = out("hasac");
    let o = rapierworld(&["train", "--agent", "hasac", "--task", "drawer-open", "--steps", "2000", "--out", h.to_str().unwrap()]);
    let e = stderr(&o);
    assert!(e.contains("--eval-every 5000: none below, 20000 above") && e.contains("--eval-every 500"), "{e}");
    assert!(!h.exists(), "a refused run leaves no directory behind");
    let unknown = rapierworld(&["train", "--agent", "sac", "--task", "door-open", "--steps", "10", "--out", "x"]);
    assert!(stderr(&unknown).contains("expected one of drawer-open"), "{}", stderr(&unknown));
    // a negative count is a bad value of its option, not an unexpected argument
    for (flag, words) in [("--steps", "positive"), ("--eval-every", "positive"), ("--seed", "non-negative")] {
        let mut args = vec!["train", "--agent", "sac", "--task", "drawer-open", "--out", "x", flag, "-5"];
        if flag != "--steps" {
            args.extend(["--steps", "10"]);
        }
        let e = stderr(&rapierworld(&args));
        assert!(
            e.contains(&format!("invalid value '-5' for '{flag}")) && e.contains(&format!("expected a {words} integer")),
            "{e}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// `eval --video`: the suffix picks GIF or MP4 (through ffmpeg: IMAGEIO_FFMPEG_EXE, else PATH), and whatever would
/// refuse the file (the suffix, no ffmpeg, an unwritable place) is found before the episodes run, leaving nothing.
#[test]
fn eval_video_writes_gif_or_mp4_through_ffmpeg_and_refuses_before_rendering() {
    let dir = out("video");
    assert!(train("drawer-close", &dir, &[]).status.success());
    let policy = dir.join("policy.safetensors");
    let eval = |video: &Path, ffmpeg: Option<&Path>| {
        let mut c = Command::new(env!("CARGO_BIN_EXE_rapierworld"));
        c.args(["eval", "--checkpoint", policy.to_str().unwrap(), "--episodes", "1", "--video-size", "16", "--video"]);
        c.arg(video).env("PATH", "/nonexistent").env_remove("IMAGEIO_FFMPEG_EXE");
        if let Some(f) = ffmpeg {
            c.env("IMAGEIO_FFMPEG_EXE", f);
        }
        c.output().unwrap()
    };
    let gif = dir.join("a.gif");
    let o = eval(&gif, None);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(&std::fs::read(&gif).unwrap()[..6], b"GIF89a");
    // MP4 without an ffmpeg: refused with the fix, before the evaluation (nothing printed), nothing written
    let mp4 = dir.join("a.mp4");
    let o = eval(&mp4, None);
    let e = stderr(&o);
    assert!(o.status.code() == Some(2) && e.contains("MP4 needs ffmpeg") && e.contains("pip install imageio-ffmpeg"), "{e}");
    assert!(o.stdout.is_empty() && !mp4.exists() && !dir.join("a.part.mp4").exists());
    // with one (a stand-in that stores what it is fed): every frame goes to it as raw 16 x 16 RGB, and its output
    // becomes the file
    let fake = dir.join("ffmpeg");
    std::fs::write(&fake, "#!/bin/sh\nfor last; do :; done\n/bin/cat > \"$last\"\n").unwrap();
    std::process::Command::new("chmod").args(["+x", fake.to_str().unwrap()]).status().unwrap();
    let o = eval(&mp4, Some(&fake));
    assert!(o.status.success(), "{}", stderr(&o));
    let frames: usize =
        String::from_utf8_lossy(&o.stdout).split("rendered").next().unwrap().rsplit(' ').nth(1).unwrap().parse().unwrap();
    assert_eq!(std::fs::metadata(&mp4).unwrap().len() as usize, frames * 16 * 16 * 3);
    assert!(!dir.join("a.part.mp4").exists());
    // another suffix, an unwritable place: refused before the evaluation
    for (bad, words) in [(dir.join("a.png"), "must end in .gif or .mp4"), (PathBuf::from("/proc/a.gif"), "cannot write there")] {
        let o = eval(&bad, None);
        assert!(o.status.code() == Some(2) && stderr(&o).contains(words) && o.stdout.is_empty(), "{}", stderr(&o));
        assert!(!bad.exists());
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// `--precision bf16` with the bf16 instructions switched off (`RAPIERWORLD_BF16_KERNEL=none`, as on a CPU
/// without AMX or AVX-512-BF16) is refused before anything is written, naming what is missing; with AMX
/// switched off it trains and checkpoints on AVX-512-BF16 where the CPU has it.
#[test]
fn bf16_names_what_the_cpu_lacks_and_falls_back_to_avx512_bf16() {
    let with_kernel = |choice: &str, dir: &Path| {
        let d = dir.to_str().unwrap();
        let mut args = vec!["train", "--agent", "sac", "--task", "drawer-close", "--steps", "200", "--out", d];
        args.extend(["--eval-every", "200", "--eval-episodes", "1", "--net-arch", "16,16", "--learning-starts", "100"]);
        args.extend(["--quiet", "--precision", "bf16"]);
        Command::new(env!("CARGO_BIN_EXE_rapierworld")).args(&args).env("RAPIERWORLD_BF16_KERNEL", choice).output().unwrap()
    };
    let off = out("bf16-off");
    let o = with_kernel("none", &off);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(e.contains("AMX-BF16") && e.contains("AVX-512-BF16") && e.contains("precision fp32"), "{e}");
    assert!(!off.exists(), "a refused run leaves no directory behind");
    #[cfg(target_arch = "x86_64")]
    let detected = std::arch::is_x86_feature_detected!("avx512f") && std::arch::is_x86_feature_detected!("avx512bf16");
    #[cfg(not(target_arch = "x86_64"))]
    let detected = false;
    if !detected {
        eprintln!("no AVX-512-BF16 here: the fallback is not exercised");
        return;
    }
    let dir = out("bf16-avx512");
    let o = with_kernel("avx512bf16", &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    let config = std::fs::read_to_string(dir.join("config.json")).unwrap();
    assert!(config.contains("\"precision\": \"bf16\"") && dir.join("checkpoint.safetensors").exists(), "{config}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_finger_model_is_chosen_by_name_compliant_by_default_and_config_json_names_it_only_where_it_is_not_kinematic() {
    let bad = train("drawer-open", &out("fingers-bad"), &["--fingers", "soft"]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(stderr(&bad).contains("kinematic") && stderr(&bad).contains("contact-driven"), "{}", stderr(&bad));
    let dir = out("fingers");
    let run = train("drawer-open", &dir, &["--fingers", "contact-driven"]);
    assert!(run.status.success(), "{}", stderr(&run));
    let config = std::fs::read_to_string(dir.join("config.json")).unwrap();
    assert!(config.contains("\"fingers\": \"contact-driven\""), "{config}");
    // the compliant model is the default: naming it writes the same config.json as leaving it out; the kinematic
    // model (the default until 2026-12-24) is the one config.json leaves unnamed, as every file before the choice
    let (named, plain, kinematic) = (out("fingers-compliant"), out("fingers-default"), out("fingers-kinematic"));
    assert!(train("drawer-open", &named, &["--fingers", "compliant"]).status.success());
    assert!(train("drawer-open", &plain, &[]).status.success());
    assert!(train("drawer-open", &kinematic, &["--fingers", "kinematic"]).status.success());
    let spec = |d: &Path| {
        let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(d.join("config.json")).unwrap()).unwrap();
        let mut s = v["spec"].clone();
        s.as_object_mut().unwrap().remove("out");
        s
    };
    assert_eq!(spec(&named), spec(&plain));
    assert_eq!(spec(&plain)["fingers"], "compliant");
    assert_eq!(spec(&kinematic).get("fingers"), None);
    let policy = dir.join("policy.safetensors");
    let eval = rapierworld(&["eval", "--checkpoint", policy.to_str().unwrap(), "--episodes", "1"]);
    assert!(eval.status.success(), "{}", stderr(&eval));
    for d in [dir, named, plain, kinematic] {
        let _ = std::fs::remove_dir_all(&d);
    }
}

#[test]
fn the_module_version_is_chosen_by_name_v3_by_default_and_eval_runs_a_module_policy_on_its_own() {
    let bad = train("window-close", &out("mv-bad"), &["--module", "reach", "--module-version", "v9"]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(stderr(&bad).contains("v1") && stderr(&bad).contains("v3"), "{}", stderr(&bad));
    let (v1, v3) = (out("mv-v1"), out("mv-v3"));
    assert!(train("window-close", &v1, &["--module", "reach", "--module-version", "v1"]).status.success());
    assert!(train("window-close", &v3, &["--module", "reach"]).status.success());
    let config = |d: &Path| std::fs::read_to_string(d.join("config.json")).unwrap();
    assert!(config(&v3).contains("\"module_version\": \"v3\"") && !config(&v1).contains("module_version"));
    // `eval` meets the definition each policy trained on: the same returns as the run's own last evaluation
    for d in [&v1, &v3] {
        let policy = d.join("policy.safetensors");
        let eval = rapierworld(&["eval", "--checkpoint", policy.to_str().unwrap(), "--episodes", "1"]);
        assert!(eval.status.success(), "{}", stderr(&eval));
        let metrics = std::fs::read_to_string(d.join("metrics.csv")).unwrap();
        let header: Vec<&str> = metrics.lines().next().unwrap().split(',').collect();
        let last: Vec<&str> = metrics.lines().last().unwrap().split(',').collect();
        let ret: f64 = last[header.iter().position(|c| *c == "eval_return").unwrap()].parse().unwrap();
        let printed = String::from_utf8_lossy(&eval.stdout).to_string();
        assert!(printed.contains(&format!("mean return {ret:.1}")), "{}: {printed} (metrics: {ret})", d.display());
    }
    for d in [v1, v3] {
        let _ = std::fs::remove_dir_all(&d);
    }
}

#[test]
fn train_help_states_the_defaults_the_runs_use() {
    use rapierworld_env::{FingerModel, ModuleVersion};
    let help = rapierworld(&["train", "--help"]);
    assert!(help.status.success());
    let text = String::from_utf8_lossy(&help.stdout);
    let fingers = format!("[default: {}]", FingerModel::default().name());
    let version = format!("[default: {}]", ModuleVersion::default().name());
    assert!(text.contains(&fingers) && text.contains(&version), "{text}");
    for v in ModuleVersion::ALL {
        assert!(text.contains(v.name()), "--module-version's help names {}: {text}", v.name());
    }
    // the help says what the flags are, not when they changed
    assert!(!text.contains("since 20") && !text.contains("before;"), "{text}");
}

#[test]
fn a_hasac_config_files_sac_block_is_what_trains_and_the_flags_override_it_one_by_one() {
    use rapierworld_agents::HasacConfig;
    let dir = out("hasac-config");
    std::fs::create_dir_all(&dir).unwrap();
    let mut hc = HasacConfig::default();
    (hc.reach_fraction, hc.pull_fraction) = (0.25, 0.25);
    (hc.sac.net_arch, hc.sac.learning_starts) = (vec![24, 24], 150);
    let file = dir.join("hasac.json");
    std::fs::write(&file, serde_json::to_string(&hc).unwrap()).unwrap();
    let run = |name: &str, extra: &[&str]| {
        let d = dir.join(name);
        let mut args = vec!["train", "--agent", "hasac", "--task", "drawer-close", "--steps", "400", "--eval-every", "100"];
        args.extend(["--eval-episodes", "1", "--quiet", "--hasac-config", file.to_str().unwrap(), "--out"]);
        args.push(d.to_str().unwrap());
        args.extend(extra);
        (rapierworld(&args), d)
    };
    let (o, d) = run("file", &["--batch-size", "32"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let config: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(d.join("config.json")).unwrap()).unwrap();
    let sac = &config["hasac"]["sac"];
    // the file's networks and warm-up, the flag's batch size
    assert_eq!(sac["net_arch"], serde_json::json!([24, 24]), "{config}");
    assert_eq!((sac["learning_starts"].as_u64(), sac["batch_size"].as_u64()), (Some(150), Some(32)), "{config}");
    // --preset and a sac block both set SAC's hyperparameters: refused, naming both, before anything is written
    let (o, d) = run("preset", &["--preset", "sb3"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--preset") && stderr(&o).contains("sac"), "{}", stderr(&o));
    assert!(!d.exists());
}
