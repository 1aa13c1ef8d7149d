//! The training loop end to end: outputs, resume, non-finite losses, HASAC's curriculum.

use std::path::{Path, PathBuf};

use rapierworld_agents::{
    evaluate, read_rows, run_phase, train, Agent, AgentError, Algorithm, CheckpointKind, EliteThreshold, EvalPolicy, HasacConfig,
    Loaded, MetricsLog, Phase, PhaseConfig, Replay, Role, Sac, SacConfig, TrainSpec, TransferConfig, CSV_HEADER, EVAL_SEED,
};
use rapierworld_env::{BoxSpace, Env, EnvConfig, EnvError, FingerModel, ModuleVersion, Obs, RapierWorldEnv, Step};

const D: rapierworld_agents::Dims = rapierworld_agents::Dims::RAPIERWORLD;

fn small() -> SacConfig {
    SacConfig { net_arch: vec![64, 64], batch_size: 32, learning_starts: 50, ..SacConfig::default() }
}

fn out(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("rw-train-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn spec(agent: Algorithm, task: &str, steps: u64, dir: &Path) -> TrainSpec {
    let mut s = TrainSpec::new(agent, task, steps, 3, dir);
    s.sac = Some(small());
    s.eval_every = 400;
    s.eval_episodes = 1;
    s.checkpoint_every = 400;
    s
}

/// A one-task HASAC run of 400 steps (modules 100 + 100, task stage 200), evaluated every 100.
fn hasac_spec(task: &str, dir: &Path, hc: HasacConfig) -> TrainSpec {
    let mut s = spec(Algorithm::Hasac, task, 400, dir);
    s.eval_every = 100;
    s.hasac = Some(hc);
    s
}

/// The actor tensor of a checkpoint.
fn actor_of(path: &Path) -> Vec<f32> {
    Loaded::read(path).unwrap().f32s("actor").unwrap()
}

/// Every file below `dir` with its bytes.
/// A run's config.json.
fn config_of(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("config.json")).unwrap()).unwrap()
}

fn snapshot(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let mut files: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .filter(|e| e.path().is_file())
        .map(|e| (e.path(), std::fs::read(e.path()).unwrap()))
        .collect();
    files.sort();
    files
}

#[test]
fn a_repeated_train_is_refused_unless_overwrite_and_loses_nothing() {
    let dir = out("repeat");
    let mut s = spec(Algorithm::Sac, "drawer-open", 800, &dir);
    train(&s).unwrap();
    std::fs::write(dir.join("notes.txt"), "mine").unwrap();
    let before = snapshot(&dir);
    // The same command with another budget: refused, naming both ways on, every byte kept.
    s.steps = 400;
    let err = train(&s).unwrap_err().to_string();
    assert!(err.contains("already holds a run") && err.contains("--resume") && err.contains("--overwrite"), "{err}");
    assert!(err.contains("metrics.csv") && err.contains("nothing was changed"), "{err}");
    assert_eq!(snapshot(&dir), before);
    // HASAC into a SAC run's directory: refused too.
    let h = hasac_spec("drawer-open", &dir, HasacConfig::default());
    assert!(train(&h).unwrap_err().to_string().contains("already holds a run"));
    assert_eq!(snapshot(&dir), before);
    // --overwrite replaces the run (a 400-step run's rows only) and keeps files that are not the run's.
    s.overwrite = true;
    let replaced = train(&s).unwrap();
    assert_eq!(replaced.env_steps, 400);
    let steps: Vec<u64> = read_rows(&dir.join("metrics.csv")).unwrap().iter().map(|r| r.step).collect();
    assert_eq!(steps, vec![0, 400]);
    assert_eq!(std::fs::read_to_string(dir.join("notes.txt")).unwrap(), "mine");
    // An empty or missing directory needs neither flag.
    let fresh = out("repeat-fresh");
    std::fs::create_dir_all(&fresh).unwrap();
    train(&spec(Algorithm::Sac, "drawer-open", 400, &fresh)).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    let _ = std::fs::remove_dir_all(&fresh);
}

#[test]
fn sac_run_writes_its_outputs_and_resume_continues_the_step_count() {
    let dir = out("resume");
    let mut s = spec(Algorithm::Sac, "window-open", 1200, &dir);
    s.module = Some("reach".into());
    let first = train(&s).unwrap();
    assert_eq!(first.env_steps, 1200);
    for f in ["metrics.csv", "summary.json", "config.json", "checkpoint.safetensors", "policy.safetensors"] {
        assert!(dir.join(f).is_file(), "{f} missing");
    }
    let text = std::fs::read_to_string(dir.join("metrics.csv")).unwrap();
    assert_eq!(text.lines().next(), Some(CSV_HEADER));
    let steps: Vec<u64> = read_rows(&dir.join("metrics.csv")).unwrap().iter().map(|r| r.step).collect();
    assert_eq!(steps, vec![0, 400, 800, 1200]);

    s.steps = 2000;
    s.resume = true;
    let resumed = train(&s).unwrap();
    assert_eq!(resumed.env_steps, 2000);
    let rows = read_rows(&dir.join("metrics.csv")).unwrap();
    let steps: Vec<u64> = rows.iter().map(|r| r.step).collect();
    assert_eq!(steps, vec![0, 400, 800, 1200, 1600, 2000]);
    assert!(rows.windows(2).all(|w| w[1].wall_s >= w[0].wall_s && w[1].episodes >= w[0].episodes));
    let ck = Loaded::read(&dir.join("checkpoint.safetensors")).unwrap();
    assert_eq!((ck.header.run_step, ck.header.num_timesteps), (2000, 2000));
    // updates once the replay holds more than learning_starts = 50: steps 51..=1200, then (the replay
    // is not checkpointed) 50 more transitions after the resume before updates continue
    assert_eq!(ck.header.updates, (1200 - 50) + (800 - 50));
    // summary curve metrics come from the CSV's evaluations
    assert_eq!(resumed.success.curve.initial, Some(rows[0].eval_success_rate));

    // resuming with another configuration is refused
    s.sac = Some(SacConfig { learning_rate: 1e-3, ..small() });
    s.steps = 3000;
    let e = train(&s).unwrap_err().to_string();
    // the error names the field that differs, with both values, and only that field
    assert!(e.contains("another SAC config: learning_rate 0.0003 in the checkpoint, 0.001 in this run ("), "{e}");
}

#[test]
fn the_finger_model_is_part_of_a_run_and_a_resume_keeps_it() {
    let dir = out("fingers");
    let mut s = spec(Algorithm::Sac, "drawer-open", 800, &dir);
    s.fingers = Some("contact-driven".into());
    let contact = train(&s).unwrap();
    let config = config_of(&dir);
    assert_eq!(config["spec"]["fingers"], "contact-driven");
    for f in ["checkpoint.safetensors", "policy.safetensors"] {
        assert_eq!(Loaded::read(&dir.join(f)).unwrap().header.fingers.as_deref(), Some("contact-driven"), "{f}");
    }
    // the same run on the kinematic fingers: files that name no finger model, as every file before the choice
    let kin_dir = out("fingers-kinematic");
    let kinematic = train(&spec(Algorithm::Sac, "drawer-open", 800, &kin_dir).with_fingers(FingerModel::Kinematic)).unwrap();
    let config = config_of(&kin_dir);
    assert_eq!(config["spec"].get("fingers"), None);
    assert_eq!(Loaded::read(&kin_dir.join("policy.safetensors")).unwrap().header.fingers, None);
    assert_eq!((contact.env_steps, kinematic.env_steps), (800, 800));

    // a resume on other fingers is refused with both named, and nothing is changed
    let before = snapshot(&dir);
    s.fingers = None; // what a config.json without the field means: the kinematic model
    s.steps = 1200;
    s.resume = true;
    let e = train(&s).unwrap_err().to_string();
    assert!(e.contains("was trained with contact-driven fingers; this run has kinematic fingers"), "{e}");
    assert_eq!(snapshot(&dir), before);
    // an unknown name is refused before anything runs
    s.fingers = Some("soft".into());
    let e = train(&s).unwrap_err().to_string();
    assert!(e.contains("unknown finger model 'soft'"), "{e}");
}

#[test]
fn the_module_version_is_part_of_a_module_run_and_a_resume_keeps_it() {
    // a reach-module run on the default version (v3): config.json and the module networks' headers name it
    let dir = out("module-version");
    let mut s = spec(Algorithm::Sac, "window-close", 800, &dir);
    s.module = Some("reach".into());
    train(&s).unwrap();
    let config = config_of(&dir);
    assert_eq!(config["spec"]["module_version"], "v3");
    for f in ["checkpoint.safetensors", "policy.safetensors"] {
        assert_eq!(Loaded::read(&dir.join(f)).unwrap().header.module_version.as_deref(), Some("v3"), "{f}");
    }
    // v1: files that name no version, as every file before the choice; a whole task's networks name none either
    let v1_dir = out("module-version-v1");
    let mut v1 = spec(Algorithm::Sac, "window-close", 800, &v1_dir).with_module_version(ModuleVersion::V1);
    v1.module = Some("reach".into());
    train(&v1).unwrap();
    let config = config_of(&v1_dir);
    assert_eq!(config["spec"].get("module_version"), None);
    assert_eq!(Loaded::read(&v1_dir.join("policy.safetensors")).unwrap().header.module_version, None);
    let task_dir = out("module-version-task");
    train(&spec(Algorithm::Sac, "window-close", 400, &task_dir)).unwrap();
    assert_eq!(Loaded::read(&task_dir.join("policy.safetensors")).unwrap().header.module_version, None);
    // the two versions train differently (window-close's reach point and the held gripper)
    assert_ne!(std::fs::read(dir.join("metrics.csv")).unwrap(), std::fs::read(v1_dir.join("metrics.csv")).unwrap());

    // a resume on the other version is refused with both named, and nothing is changed
    let before = snapshot(&dir);
    s.module_version = None; // what a config.json without the field means: v1
    s.steps = 1200;
    s.resume = true;
    let e = train(&s).unwrap_err().to_string();
    assert!(e.contains("was trained on module version v3; this run has module version v1"), "{e}");
    assert_eq!(snapshot(&dir), before);
    // an unknown name is refused before anything runs
    s.module_version = Some("v9".into());
    let e = train(&s).unwrap_err().to_string();
    assert!(e.contains("unknown module version 'v9'"), "{e}");
}

#[test]
fn a_sac_run_stopped_after_its_last_checkpoint_is_finished_from_it_without_training() {
    let dir = out("after-last");
    let mut s = spec(Algorithm::Sac, "drawer-close", 800, &dir);
    let full = train(&s).unwrap();
    let policy = std::fs::read(dir.join("policy.safetensors")).unwrap();
    let metrics = std::fs::read(dir.join("metrics.csv")).unwrap();
    // stopped after the checkpoint at step 800, before its policy file and summary were written
    std::fs::remove_file(dir.join("policy.safetensors")).unwrap();
    std::fs::remove_file(dir.join("summary.json")).unwrap();
    s.resume = true;
    let finished = train(&s).unwrap();
    assert_eq!(std::fs::read(dir.join("policy.safetensors")).unwrap(), policy, "the same final policy, bit for bit");
    assert_eq!(std::fs::read(dir.join("metrics.csv")).unwrap(), metrics, "no evaluation redone or added");
    assert_eq!(finished.phases[0].env_steps, 0, "nothing trained");
    assert!(finished.train_steps_per_s.is_nan());
    assert_eq!((finished.success, finished.eval_return.area), (full.success.clone(), full.eval_return.area));
    assert_eq!(finished.final_eval.success_rate, full.final_eval.success_rate);
    // a checkpoint beyond the run's budget is refused
    s.steps = 400;
    assert!(train(&s).unwrap_err().to_string().contains("past this run's 400 steps"));
}

/// An env whose reward turns NaN after `after` steps (a broken reward, for the divergence guard).
struct NanRewardAfter {
    inner: RapierWorldEnv,
    steps: u32,
    after: u32,
}

impl Env for NanRewardAfter {
    fn observation_space(&self) -> &BoxSpace {
        self.inner.observation_space()
    }
    fn action_space(&self) -> &BoxSpace {
        self.inner.action_space()
    }
    fn reset(&mut self, seed: Option<u64>) -> Result<Obs, EnvError> {
        self.inner.reset(seed)
    }
    fn step(&mut self, action: &[f32]) -> Result<Step, EnvError> {
        self.steps += 1;
        let mut s = self.inner.step(action)?;
        if self.steps > self.after {
            s.reward = f64::NAN;
        }
        Ok(s)
    }
    fn horizon(&self) -> u32 {
        self.inner.horizon()
    }
}

#[test]
fn a_non_finite_loss_stops_training_and_keeps_the_last_good_checkpoint() {
    let dir = out("nan");
    std::fs::create_dir_all(&dir).unwrap();
    let ck = dir.join("checkpoint.safetensors");
    let mut env = NanRewardAfter { inner: EnvConfig::new("drawer-close").unwrap().build().unwrap(), steps: 0, after: 350 };
    let mut eval_env = EnvConfig::new("drawer-close").unwrap().build().unwrap();
    let mut agent = Sac::new(small(), D, Replay::plain(10_000, D), 0);
    let mut log = MetricsLog::create(&dir.join("metrics.csv")).unwrap();
    let header = rapierworld_agents::Header::new(Algorithm::Sac, Role::Agent, &small(), D, "drawer-close", None, 0);
    let cfg = PhaseConfig {
        steps: 1000,
        step_offset: 0,
        eval_every: 1000,
        eval_episodes: 1,
        eval_at_start: false,
        checkpoint_every: 200,
        checkpoint: Some(ck.clone()),
        header,
        label: "sac".into(),
        task: "drawer-close".into(),
        phase: Phase::Task,
        seed: 0,
        episodes_before: 0,
        progress: false,
        wall_offset: 0.0,
    };
    let mut eval = |a: &mut dyn Agent| Ok(vec![(EvalPolicy::Agent, evaluate(&mut eval_env, a, 1, EVAL_SEED)?)]);
    let err = run_phase(&mut env, &mut agent, &cfg, &mut log, &mut eval).unwrap_err();
    match &err {
        AgentError::NonFinite { step, what } => {
            assert!(*step > 350 && *step <= 400, "{err}");
            assert!(what.contains("critic loss"), "{err}");
        }
        other => panic!("expected NonFinite, got {other}"),
    }
    assert!(err.to_string().contains("last good checkpoint is kept"));
    let kept = Loaded::read(&ck).unwrap();
    assert_eq!(kept.header.run_step, 200);
    // and it is loadable: its actions are finite
    let (mut p, _) = rapierworld_agents::load_policy(&ck, 0).unwrap();
    assert!(p.act(&[0.1; 39], true).iter().all(|x| x.is_finite()));
}

#[test]
fn hasac_smoke_run_completes_the_curriculum_and_writes_every_output() {
    let dir = out("hasac");
    let mut s = spec(Algorithm::Hasac, "all", 400, &dir);
    s.eval_every = 100;
    let summary = train(&s).unwrap();
    let tasks = ["window-open", "window-close", "drawer-open", "drawer-close"];
    assert_eq!(summary.env_steps, 4 * 400);
    let h = dir.join("hasac");
    for t in tasks {
        for f in [
            "reach.safetensors",
            "pull-lever.safetensors",
            "hyper_actor_module.safetensors",
            "task_agent.safetensors",
            "task_actor.safetensors",
        ] {
            assert!(h.join(t).join(f).is_file(), "{t}/{f} missing");
        }
    }
    assert!(h.join("hyper_actor_task.safetensors").is_file());
    for f in ["metrics.csv", "summary.json", "evaluations.json", "config.json"] {
        assert!(dir.join(f).is_file(), "{f} missing");
    }
    // every phase of every task logged, with steps counted within the task (modules 100 + 100, task
    // 200), each phase evaluated at its start and every 100 steps, every existing policy at each point
    let rows = read_rows(&dir.join("metrics.csv")).unwrap();
    let module_policies = ["hyper_actor_module", "module_actor_on_task", "module_actor", "hyper_actor_task"];
    let task_policies = ["task_actor", "hyper_actor_task", "hyper_actor_module"];
    for t in tasks {
        let got: Vec<(&str, u64, &str)> =
            rows.iter().filter(|r| r.task == t).map(|r| (r.phase.as_str(), r.step, r.policy.as_str())).collect();
        let mut want = vec![];
        for (phase, steps, policies) in [
            ("module:reach", vec![0, 100], &module_policies[..]),
            ("module:pull-lever", vec![100, 200], &module_policies[..]),
            ("task", vec![200, 300, 400], &task_policies[..]),
        ] {
            for step in steps {
                want.extend(policies.iter().map(|p| (phase, step, *p)));
            }
        }
        assert_eq!(got, want, "{t}");
    }
    // the module actor is evaluated on its module env: the reach reward is at most 1 a step
    for r in rows.iter().filter(|r| r.policy == "module_actor" && r.phase == "module:reach") {
        assert!(r.eval_return <= 500.0 + 1e-9, "{r:?}");
    }
    // transfer (defaults): no random warm-up for transferred learners (all but the first reach),
    // and critic-only gradient steps at the start of the task stages if configured
    let c = HasacConfig::default().transfer;
    assert!(c.skip_random_warmup);
    for (i, p) in summary.phases.iter().enumerate() {
        let first = i == 0;
        assert_eq!(p.random_steps, if first { 50 } else { 0 }, "phase {i} {}: random steps", p.phase);
        let updates = p.env_steps.saturating_sub(50); // learning_starts 50, one update per env step after
        let critic_only = if p.phase == Phase::Task { updates.min(c.critic_warmup_steps) } else { 0 };
        assert_eq!(p.critic_only_updates, critic_only, "phase {i} {}", p.phase);
    }
    // outputs: per task ρ^M and task actor, and ρ^T on every task
    let names: Vec<&str> = summary.outputs.iter().map(|(n, _)| n.as_str()).collect();
    for t in tasks {
        for role in ["hyper_actor_module", "task_actor", "hyper_actor_task"] {
            assert!(names.contains(&format!("{role}:{t}").as_str()), "{role}:{t} not evaluated: {names:?}");
        }
    }
    // ρ^T is trained in every task stage and kept across the sequence: after each task its file counts
    // the gradient steps so far (150 per task stage: 200 env steps, updates once the fresh replay holds
    // more than learning_starts = 50), and its weights move from task to task
    let rt = Loaded::read(&h.join("hyper_actor_task.safetensors")).unwrap();
    assert_eq!((rt.header.role, rt.header.kind), (Role::HyperActorTask, CheckpointKind::Policy));
    let mut previous: Option<Vec<f32>> = None;
    for (i, t) in tasks.iter().enumerate() {
        let after = Loaded::read(&h.join(format!("hyper_actor_task.after-{t}.safetensors"))).unwrap();
        assert_eq!(after.header.updates, 150 * (i as u64 + 1), "ρ^T's gradient steps after {t}");
        let w = after.f32s("actor").unwrap();
        if let Some(p) = &previous {
            assert_ne!(&w, p, "ρ^T did not move during {t}");
        }
        previous = Some(w);
    }
    assert_eq!(rt.f32s("actor").unwrap(), previous.unwrap(), "the final ρ^T is the one after the last task");
    // ρ^{M_i} is trained in its task's two modules: 50 gradient steps in each (100 env steps, a
    // fresh replay per phase, updates once it holds more than 50)
    for t in tasks {
        let after = Loaded::read(&h.join(t).join("hyper_actor_module.after-pull-lever.safetensors")).unwrap();
        assert_eq!(after.header.updates, 100, "ρ^M of {t}");
    }

    // phase-level resume: forget the last two phases, resume: the same files and the same
    // metrics.csv rows (task, phase, step, policy), none twice
    let files = |d: &Path| {
        fn walk(d: &Path, base: &Path, out: &mut Vec<String>) {
            for e in std::fs::read_dir(d).unwrap().flatten() {
                let p = e.path();
                if p.is_dir() {
                    walk(&p, base, out);
                } else {
                    out.push(p.strip_prefix(base).unwrap().display().to_string());
                }
            }
        }
        let mut out = vec![];
        walk(d, d, &mut out);
        out.sort();
        out
    };
    let layout_before = files(&dir);
    let keys = |rows: &[rapierworld_agents::Row]| {
        rows.iter().map(|r| (r.task.clone(), r.phase.clone(), r.step, r.policy.clone())).collect::<Vec<_>>()
    };
    let progress_path = h.join("progress.json");
    let mut p: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&progress_path).unwrap()).unwrap();
    let done = p["done"].as_array_mut().unwrap();
    assert_eq!(done.len(), 12);
    done.truncate(10);
    std::fs::write(&progress_path, p.to_string()).unwrap();
    s.resume = true;
    train(&s).unwrap();
    let rows2 = read_rows(&dir.join("metrics.csv")).unwrap();
    assert_eq!(keys(&rows2), keys(&rows), "the resumed run's metrics rows");
    assert_eq!(files(&dir), layout_before, "the resumed run's files");
    let p: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&progress_path).unwrap()).unwrap();
    assert_eq!(p["done"].as_array().unwrap().len(), 12);
}

#[test]
fn bad_specs_are_refused_with_clear_errors() {
    let dir = out("bad");
    let e = |s: &TrainSpec| train(s).unwrap_err().to_string();
    let unknown = serde_json::from_value::<Algorithm>(serde_json::json!("ppo")).unwrap_err().to_string();
    assert!(unknown.contains("unknown variant `ppo`, expected `sac` or `hasac`"), "{unknown}");
    assert!(e(&spec(Algorithm::Sac, "all", 10, &dir)).contains("SAC trains one task"));
    assert!(e(&spec(Algorithm::Sac, "door-open", 10, &dir)).contains("unknown task"));
    assert!(!dir.exists(), "a failed run left its empty output directory behind");
    let mut s = spec(Algorithm::Sac, "drawer-open", 10, &dir);
    s.sac = Some(SacConfig { net_arch: vec![], ..small() });
    assert!(e(&s).contains("net_arch must list one or more hidden-layer widths"), "{}", e(&s));
    s.sac = Some(SacConfig { net_arch: vec![64, 0], ..small() });
    assert!(e(&s).contains("[64, 0]"), "{}", e(&s));
    let mut s = spec(Algorithm::Hasac, "drawer-open", 10, &dir);
    s.hasac = Some(HasacConfig { reach_fraction: 0.6, pull_fraction: 0.5, ..HasacConfig::default() });
    assert!(e(&s).contains("module fractions"));
    let mut s = spec(Algorithm::Sac, "drawer-open", 100, &dir);
    s.resume = true;
    assert!(e(&s).contains("checkpoint.safetensors"));
    // HASAC's module budgets off the evaluation grid
    let mut s = spec(Algorithm::Hasac, "drawer-open", 1000, &dir);
    s.eval_every = 200; // reach and pull-lever get 250 each
    assert!(e(&s).contains("multiples of eval_every = 200"), "{}", e(&s));
    // the error names the fix: the nearest budgets on the grid (multiples of 800 with fractions
    // 0.25 and 0.25) and the largest eval_every that fits this budget
    assert!(e(&s).contains("--eval-every 200: 800 below, 1600 above"), "{}", e(&s));
    assert!(e(&s).contains("--eval-every 250 (Python: eval_every=250)"), "{}", e(&s));
}

#[test]
fn transfer_options_off_restore_random_warmup_and_no_critic_warmup() {
    let dir = out("transfer-off");
    let s = hasac_spec("window-open", &dir, HasacConfig { transfer: TransferConfig::none(), ..HasacConfig::default() });
    let summary = train(&s).unwrap();
    for p in &summary.phases {
        assert_eq!(p.random_steps, 50, "{}: every learner warms up with random actions", p.phase);
        assert_eq!(p.critic_only_updates, 0, "{}", p.phase);
    }
    // a critic warm-up of 30 steps: counted in the task stage only
    let dir = out("transfer-30");
    let transfer = TransferConfig { critic_warmup_steps: 30, ..TransferConfig::default() };
    let summary = train(&hasac_spec("window-open", &dir, HasacConfig { transfer, ..HasacConfig::default() })).unwrap();
    let counts: Vec<(String, u64)> = summary.phases.iter().map(|p| (p.phase.to_string(), p.critic_only_updates)).collect();
    let counts: Vec<(&str, u64)> = counts.iter().map(|(p, c)| (p.as_str(), *c)).collect();
    assert_eq!(counts, vec![("module:reach", 0), ("module:pull-lever", 0), ("task", 30)]);
    // with a critic warm-up longer than the task stage, its actor never moves: the task actor saved
    // at the end is the hyper-actor-module it started from
    let dir = out("transfer-frozen");
    let transfer = TransferConfig { critic_warmup_steps: 10_000, ..TransferConfig::default() };
    train(&hasac_spec("window-open", &dir, HasacConfig { transfer, ..HasacConfig::default() })).unwrap();
    let h = dir.join("hasac").join("window-open");
    assert_eq!(actor_of(&h.join("task_actor.safetensors")), actor_of(&h.join("hyper_actor_module.safetensors")));
}

#[test]
fn curriculum_without_hyper_actors_transfers_the_last_module_actor() {
    let dir = out("curriculum");
    let transfer = TransferConfig { critic_warmup_steps: 10_000, ..TransferConfig::default() };
    let hc = HasacConfig { hyper_actors: false, transfer, ..HasacConfig::default() };
    let summary = train(&hasac_spec("window-close", &dir, hc)).unwrap();
    let rows = read_rows(&dir.join("metrics.csv")).unwrap();
    assert!(rows.iter().all(|r| !r.policy.starts_with("hyper_actor")), "no hyper-actor may be evaluated");
    assert!(summary.outputs.iter().all(|(k, _)| !k.starts_with("hyper_actor")));
    let h = dir.join("hasac").join("window-close");
    assert!(!h.join("hyper_actor_module.safetensors").exists());
    // frozen task actor (warm-up longer than the stage) = the pull-lever module's actor
    assert_eq!(actor_of(&h.join("task_actor.safetensors")), actor_of(&h.join("pull-lever.safetensors")));
}

#[test]
fn sac_with_elite_replay_fills_the_elite_buffer() {
    use rapierworld_agents::EliteConfig;
    let dir = out("sac-elite");
    let mut s = spec(Algorithm::Sac, "drawer-close", 1200, &dir);
    // every positive reward is elite from the first step (an absolute ζ = 0)
    s.elite = Some(EliteConfig { threshold: EliteThreshold::Absolute(0.0), ..EliteConfig::default() });
    let plain_dir = out("sac-plain");
    let plain = train(&spec(Algorithm::Sac, "drawer-close", 1200, &plain_dir)).unwrap();
    let elite = train(&s).unwrap();
    // same seed: the same step-0 evaluation; then 25 % elite rows in every batch make the updates part
    assert_eq!(plain.phases[0].evals[0], elite.phases[0].evals[0], "step 0 is before any update");
    let actor = |d: &Path| actor_of(&d.join("policy.safetensors"));
    assert_ne!(actor(&plain_dir), actor(&dir), "the elite buffer changed nothing");
    let config = config_of(&dir);
    assert_eq!(config["spec"]["elite"]["fraction"], 0.25);
    // with the default quantile ζ nothing is elite before 1000 rewards are seen: at 900 steps the
    // two runs are the same run
    let (d1, d2) = (out("sac-900-plain"), out("sac-900-elite"));
    let mut s1 = spec(Algorithm::Sac, "drawer-close", 900, &d1);
    s1.eval_every = 300;
    let mut s2 = s1.clone();
    s2.out = d2.clone();
    s2.elite = Some(EliteConfig::default());
    train(&s1).unwrap();
    train(&s2).unwrap();
    assert_eq!(actor(&d1), actor(&d2), "before the threshold is set, nothing is elite");
}

/// bf16 runs are as deterministic as fp32 ones: the same seed gives the same weights, bit for bit, and the same
/// evaluations; a bf16 run's checkpoints hold fp32 tensors that load as any other (the kernel's summation order is
/// fixed, so nothing depends on timing). Skipped where there is no bf16 kernel.
#[test]
fn bf16_runs_with_the_same_seed_are_identical() {
    if rapierworld_agents::bf16::kernel().is_err() {
        eprintln!("no bf16 kernel here: nothing to check");
        return;
    }
    let run = |name: &str| {
        let dir = out(name);
        let mut s = spec(Algorithm::Sac, "drawer-close", 800, &dir);
        s.sac = Some(SacConfig { precision: rapierworld_agents::Precision::Bf16, ..small() });
        train(&s).unwrap();
        let evals: Vec<(f64, f64)> =
            read_rows(&dir.join("metrics.csv")).unwrap().iter().map(|r| (r.eval_return, r.eval_success_rate)).collect();
        let files = ["checkpoint.safetensors", "policy.safetensors"].map(|f| std::fs::read(dir.join(f)).unwrap());
        let loaded = Loaded::read(&dir.join("checkpoint.safetensors")).unwrap();
        let _ = std::fs::remove_dir_all(&dir);
        (evals, files, loaded.header.updates)
    };
    let (a, b) = (run("bf16-a"), run("bf16-b"));
    assert_eq!(a.0, b.0, "evaluations differ between two bf16 runs with one seed");
    assert!(a.1 == b.1, "checkpoints differ between two bf16 runs with one seed");
    assert!(a.2 > 0, "no gradient step was taken: the check would prove nothing");
}

#[test]
fn a_sac_run_is_the_same_on_one_thread_and_on_two() {
    // a study sets the threads per run (`compare run --threads`); the two-thread splits are fixed halves joined in
    // order, so the thread count changes the speed and nothing else
    let run = |threads: usize| {
        let dir = out(&format!("threads-{threads}"));
        let s = spec(Algorithm::Sac, "drawer-close", 800, &dir);
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            assert_eq!(rayon::current_num_threads(), threads);
            train(&s).unwrap();
        });
        let rows: Vec<_> = read_rows(&dir.join("metrics.csv"))
            .unwrap()
            .iter()
            // bits, so that a row without a training episode yet (NaN) compares equal to itself
            .map(|r| (r.step, r.episodes, [r.train_return, r.eval_return, r.eval_success_rate].map(f64::to_bits)))
            .collect();
        let files = ["checkpoint.safetensors", "policy.safetensors"].map(|f| std::fs::read(dir.join(f)).unwrap());
        let updates = Loaded::read(&dir.join("checkpoint.safetensors")).unwrap().header.updates;
        let _ = std::fs::remove_dir_all(&dir);
        (rows, files, updates)
    };
    let (one, two) = (run(1), run(2));
    assert!(one.2 > 0, "no gradient step was taken: the check would prove nothing");
    assert_eq!(one.0, two.0, "metrics differ between one thread and two");
    assert!(one.1 == two.1, "checkpoints differ between one thread and two");
}
