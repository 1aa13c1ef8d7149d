//! `rapierworld`: train SAC or HASAC on a RapierWorld task, evaluate a checkpoint.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::builder::PossibleValuesParser;
use clap::{Parser, Subcommand};

use rapierworld_agents::{
    evaluate, load_policy, AgentError, Algorithm, EliteConfig, HasacConfig, Precision, SacConfig, TrainSpec, EVAL_SEED,
};
use rapierworld_env::{Env, EnvConfig, FingerModel, Module, ModuleVersion, PhysicsConfig, Task};

mod video;
use video::VideoFile;

/// A task name as `Task` parses it (RapierWorld's "drawer-open" or Meta-World's "drawer-open-v3"), stored
/// as RapierWorld's name.
fn parse_task(s: &str) -> Result<String, String> {
    s.parse::<Task>().map(|t| t.name().to_string()).map_err(|e| e.to_string())
}

/// A count of at least 1 (env steps, an interval). Negative numbers reach it as values (the commands allow them),
/// so `--steps -5` says what is wrong with -5 instead of calling it an unexpected argument.
fn positive(s: &str) -> Result<u64, String> {
    match s.parse::<i128>() {
        Ok(v) if (1..=u64::MAX as i128).contains(&v) => Ok(v as u64),
        _ => Err(format!("expected a positive integer, got '{s}'")),
    }
}

/// A count or seed of 0 or more.
fn non_negative(s: &str) -> Result<u64, String> {
    match s.parse::<i128>() {
        Ok(v) if (0..=u64::MAX as i128).contains(&v) => Ok(v as u64),
        _ => Err(format!("expected a non-negative integer, got '{s}'")),
    }
}

/// A task name, or "all" (HASAC's sequence).
fn parse_task_or_all(s: &str) -> Result<String, String> {
    if s == "all" {
        Ok(s.to_string())
    } else {
        parse_task(s)
    }
}

/// The module names (`Module::ALL`), and "none" (the whole task) where a checkpoint's module can be overridden.
fn module_names(with_none: bool) -> PossibleValuesParser {
    let mut names: Vec<&'static str> = Module::ALL.iter().map(|m| m.name()).collect();
    if with_none {
        names.push("none");
    }
    PossibleValuesParser::new(names)
}

fn finger_names() -> PossibleValuesParser {
    PossibleValuesParser::new(FingerModel::ALL.map(FingerModel::name))
}

fn module_version_names() -> PossibleValuesParser {
    PossibleValuesParser::new(ModuleVersion::ALL.map(ModuleVersion::name))
}

/// `--fingers`' help, its default read from the env crate (the flag stays optional, so that a resumed run keeps
/// its recorded model unless the flag names one).
fn fingers_help() -> String {
    format!("The envs' finger model (docs/design/physics.md) [default: {}]", FingerModel::default().name())
}

/// `--module-version`'s help, its default read from the env crate (optional for the same reason as `--fingers`).
fn module_version_help() -> String {
    format!(
        "The modules' definition (docs/design/rewards.md, \"Module versions\"); only module envs differ: a --module, \
         or hasac's module phases [default: {}]",
        ModuleVersion::default().name()
    )
}

#[derive(Parser)]
#[command(
    name = "rapierworld",
    version,
    about = "Train and evaluate SAC / HASAC agents on RapierWorld's Meta-World tasks (Rust, rapier physics)"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Train an agent; writes metrics.csv, summary.json, config.json and checkpoints into --out.
    Train(Box<TrainArgs>),
    /// Evaluate a checkpoint (any agent or policy file) with deterministic actions.
    Eval(EvalArgs),
}

#[derive(Parser)]
#[command(allow_negative_numbers = true)]
struct TrainArgs {
    /// The algorithm.
    #[arg(long, value_enum)]
    agent: Algorithm,
    /// The task: drawer-open, drawer-close, window-open or window-close (Meta-World's "-v3" names too); for
    /// hasac also "all" (the paper's sequence window-open, window-close, drawer-open, drawer-close, with transfer
    /// between tasks).
    #[arg(long, value_parser = parse_task_or_all)]
    task: String,
    /// SAC only: train one module as its own environment.
    #[arg(long, value_parser = module_names(false))]
    module: Option<String>,
    #[arg(long, value_parser = finger_names(), help = fingers_help())]
    fingers: Option<String>,
    #[arg(long, value_parser = module_version_names(), help = module_version_help())]
    module_version: Option<String>,
    /// Env-step budget (for hasac per task, module steps included).
    #[arg(long, value_parser = positive)]
    steps: u64,
    /// Seed of networks, exploration, replay sampling and training episodes.
    #[arg(long, default_value_t = 0, value_parser = non_negative)]
    seed: u64,
    /// Output directory.
    #[arg(long)]
    out: PathBuf,
    /// Hyperparameters: "sb3" (stable-baselines3's SAC defaults, the default) or "paper" (HASAC paper Table 1).
    #[arg(long)]
    preset: Option<String>,
    /// Continue the run in --out from its last checkpoint (SAC: the step count and networks; HASAC: from
    /// the last finished phase).
    #[arg(long, conflicts_with = "overwrite")]
    resume: bool,
    /// Replace the run --out holds (its run files are deleted first). Without this or --resume, an --out that
    /// holds a run is refused and nothing is changed.
    #[arg(long)]
    overwrite: bool,
    /// Env steps between evaluations.
    #[arg(long, default_value_t = TrainSpec::EVAL_EVERY, value_parser = positive)]
    eval_every: u64,
    /// Deterministic episodes per evaluation (fixed start seeds, the same for every agent).
    #[arg(long, default_value_t = TrainSpec::EVAL_EPISODES)]
    eval_episodes: usize,
    /// Env steps between checkpoints.
    #[arg(long, default_value_t = TrainSpec::CHECKPOINT_EVERY, value_parser = positive)]
    checkpoint_every: u64,
    /// Override: hidden-layer widths of actor and critics, as stable-baselines3's net_arch (e.g. 400,300).
    #[arg(long, value_delimiter = ',', num_args = 1..)]
    net_arch: Option<Vec<usize>>,
    /// Override: env steps of random actions before learning.
    #[arg(long, value_parser = non_negative)]
    learning_starts: Option<u64>,
    /// Override: minibatch size.
    #[arg(long)]
    batch_size: Option<usize>,
    /// Override: learning rate.
    #[arg(long)]
    learning_rate: Option<f64>,
    /// Override: the entropy target H̄ of the automatic entropy coefficient (default −|A| = −4).
    #[arg(long, allow_hyphen_values = true)]
    target_entropy: Option<f64>,
    /// Override: the entropy coefficient α as stable-baselines3's ent_coef: `auto` (learned from 1.0, the default),
    /// `auto_<init>` (learned from init) or a fixed number.
    #[arg(long, value_parser = SacConfig::parse_ent_coef)]
    ent_coef: Option<(bool, f64)>,
    /// Override: a floor under the learned α (not in stable-baselines3; default none).
    #[arg(long)]
    ent_coef_min: Option<f64>,
    /// Override: gradient steps during which the learned α stays at its initial value (`--ent-coef auto_<init>`)
    /// before it is tuned (not in stable-baselines3; default none).
    #[arg(long, value_parser = non_negative)]
    ent_coef_hold: Option<u64>,
    /// The matrix products of training: fp32, or bf16 operands with fp32 sums on AMX (opt-in; refused where the
    /// CPU or Linux lacks AMX; docs/reference/agents.md, "bf16").
    #[arg(long, value_enum, default_value_t = Precision::Fp32)]
    precision: Precision,
    /// Success rate at which "time to threshold" is measured.
    #[arg(long, default_value_t = TrainSpec::SUCCESS_THRESHOLD)]
    success_threshold: f64,
    /// SAC only: replay with HASAC's elite buffer (default elite settings; the "SAC + elite" ablation).
    #[arg(long)]
    elite: bool,
    /// HASAC only: a JSON file with a HASAC config (`python -c "from rapierworld import agents;
    /// print(agents.hasac_config())"` prints the defaults): module fractions, transfer options, hyper-actors, and
    /// in its `sac` block SAC's hyperparameters, which the SAC flags above override one by one (with --preset:
    /// refused, both would set them).
    #[arg(long)]
    hasac_config: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

#[derive(Parser)]
#[command(allow_negative_numbers = true)]
struct EvalArgs {
    /// A .safetensors checkpoint written by `train` (agent, task actor or hyper-actor).
    #[arg(long)]
    checkpoint: PathBuf,
    /// Episodes (deterministic actions, start seeds 1000000 + k as in training evaluations).
    #[arg(long, default_value_t = TrainSpec::EVAL_EPISODES)]
    episodes: usize,
    /// Task to evaluate on (default: the checkpoint's task; Meta-World's "-v3" names too).
    #[arg(long, value_parser = parse_task)]
    task: Option<String>,
    /// Module to evaluate on (default: the checkpoint's module; "none" for the whole task).
    #[arg(long, value_parser = module_names(true))]
    module: Option<String>,
    /// Write the first episode as a video: .gif, or .mp4 through ffmpeg (IMAGEIO_FFMPEG_EXE, else ffmpeg on PATH).
    #[arg(long)]
    video: Option<PathBuf>,
    /// Video frame size in pixels.
    #[arg(long, default_value_t = 240)]
    video_size: usize,
}

fn train(a: TrainArgs) -> Result<(), AgentError> {
    let mut spec = TrainSpec::new(a.agent, &a.task, a.steps, a.seed, &a.out);
    spec.module = a.module;
    if a.fingers.is_some() {
        spec.fingers = a.fingers;
    }
    if a.module_version.is_some() {
        spec.module_version = a.module_version;
    }
    spec.preset = a.preset;
    spec.resume = a.resume;
    spec.overwrite = a.overwrite;
    spec.eval_every = a.eval_every;
    spec.eval_episodes = a.eval_episodes;
    spec.checkpoint_every = a.checkpoint_every;
    spec.progress = !a.quiet;
    spec.success_threshold = a.success_threshold;
    // HASAC's config file: its `sac` block, where it has one, is the base of SAC's hyperparameters (the flags below
    // still override what they name), so that a file written by `agents.hasac_config()` trains what it says
    let hasac = a.hasac_config.as_deref().map(read_hasac_config).transpose()?;
    let file_sac = hasac.as_ref().and_then(|(hc, has_sac)| has_sac.then(|| hc.sac.clone()));
    if file_sac.is_some() && spec.preset.is_some() {
        return Err(AgentError::Config(
            "--preset and the `sac` block of --hasac-config both set SAC's hyperparameters: drop one".into(),
        ));
    }
    let mut cfg: SacConfig = match file_sac {
        Some(c) => {
            c.validate()?;
            c
        }
        None => spec.sac_config()?,
    };
    if let Some(arch) = a.net_arch {
        cfg.net_arch = arch;
    }
    if let Some(l) = a.learning_starts {
        cfg.learning_starts = l;
    }
    if let Some(b) = a.batch_size {
        cfg.batch_size = b;
    }
    if let Some(lr) = a.learning_rate {
        cfg.learning_rate = lr;
    }
    if let Some(h) = a.target_entropy {
        cfg.target_entropy = Some(h);
    }
    if let Some((auto, init)) = a.ent_coef {
        (cfg.auto_entropy, cfg.ent_coef_init) = (auto, init);
    }
    cfg.ent_coef_min = a.ent_coef_min.or(cfg.ent_coef_min);
    cfg.ent_coef_hold = a.ent_coef_hold.or(cfg.ent_coef_hold);
    cfg.precision = a.precision;
    spec.sac = Some(cfg);
    if a.elite {
        spec.elite = Some(EliteConfig::default());
    }
    spec.hasac = hasac.map(|(hc, _)| hc);
    let s = rapierworld_agents::train(&spec)?;
    println!(
        "{} on {}: {} env steps in {:.1} s ({:.1} train steps/s); final eval success {:.2}, return {:.1}; outputs in {}",
        s.agent,
        s.task,
        s.env_steps,
        s.wall_s,
        s.train_steps_per_s,
        s.final_eval.success_rate,
        s.final_eval.mean_return,
        a.out.display()
    );
    Ok(())
}

/// A HASAC config file, and whether it has a `sac` block of its own (absent, the defaults fill it in).
fn read_hasac_config(path: &std::path::Path) -> Result<(HasacConfig, bool), AgentError> {
    let text = std::fs::read_to_string(path).map_err(|e| AgentError::io(path, e))?;
    let not_config = |e: serde_json::Error| AgentError::Config(format!("{}: not a HASAC config: {e}", path.display()));
    let value: serde_json::Value = serde_json::from_str(&text).map_err(not_config)?;
    let has_sac = value.get("sac").is_some();
    Ok((serde_json::from_value(value).map_err(not_config)?, has_sac))
}

fn eval(a: EvalArgs) -> Result<(), AgentError> {
    let (mut policy, header) = load_policy(&a.checkpoint, 0)?;
    // what would refuse the video file (its format, ffmpeg, the place) is found before anything runs
    let video = a.video.as_deref().map(VideoFile::create).transpose().map_err(AgentError::InvalidInput)?;
    let task: Task = a.task.as_deref().unwrap_or(&header.task).parse()?;
    let module = match a.module.as_deref() {
        Some("none") => None,
        Some(m) => Some(m.parse::<Module>()?),
        None => header.module.as_deref().map(str::parse::<Module>).transpose()?,
    };
    // on the physics (and module definition) the networks trained on
    let physics = PhysicsConfig::with_fingers(header.finger_model()?);
    let mut env = EnvConfig::for_task(task).module(module).module_version(header.module_version()?).physics(physics).build()?;
    let r = evaluate(&mut env, policy.as_mut(), a.episodes, EVAL_SEED)?;
    println!(
        "{} ({} {}) on {}{}: success {:.2} over {} episodes, mean return {:.1}, mean first success {}",
        a.checkpoint.display(),
        header.algorithm,
        header.role,
        task.name(),
        module.map_or(String::new(), |m| format!(" / {}", m.name())),
        r.success_rate,
        r.episodes,
        r.mean_return,
        r.mean_first_success.map_or("-".into(), |t| format!("{t:.1}")),
    );
    if let Some(video) = video {
        let n = a.video_size;
        let mut obs = env.reset(Some(EVAL_SEED))?;
        let mut frames = vec![env.render(n, n)?];
        for t in 0.. {
            let s = env.step(&policy.act(&obs, true))?;
            obs = s.obs;
            if t % 2 == 1 {
                frames.push(env.render(n, n)?);
            }
            if s.terminated || s.truncated {
                break;
            }
        }
        let rendered = frames.len();
        let path = video.path().display().to_string();
        let written = video.write(n, &frames).map_err(AgentError::InvalidInput)?;
        let merged = if written == rendered { "" } else { "; runs of identical frames are one longer frame" };
        println!("wrote {path} ({written} frames: {rendered} rendered, one every 2nd env step{merged})");
    }
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Train(a) => train(*a),
        Command::Eval(a) => eval(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}
