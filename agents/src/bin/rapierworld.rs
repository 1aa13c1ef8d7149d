//! `rapierworld`: train SAC or HASAC on a RapierWorld task, evaluate a checkpoint.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

use rapierworld_agents::checkpoint::load_policy;
use rapierworld_agents::train::{evaluate, TrainSpec, EVAL_SEED};
use rapierworld_agents::{AgentError, SacConfig};
use rapierworld_env::{Env, EnvConfig, Module, Task};

#[derive(Parser)]
#[command(name = "rapierworld", version, about = "Train and evaluate SAC / HASAC agents on RapierWorld's Meta-World tasks (Rust, rapier physics)")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Train an agent; writes metrics.csv, summary.json, config.json and checkpoints into --out.
    Train(TrainArgs),
    /// Evaluate a checkpoint (any agent or policy file) with deterministic actions.
    Eval(EvalArgs),
}

#[derive(Parser)]
struct TrainArgs {
    /// "sac" (stable-baselines3's SAC) or "hasac" (modules, hyper-actors and elite replay; docs/hasac.md).
    #[arg(long)]
    agent: String,
    /// drawer-open, drawer-close, window-open or window-close; for hasac also "all" (the paper's sequence
    /// window-open, window-close, drawer-open, drawer-close, with transfer between tasks).
    #[arg(long)]
    task: String,
    /// SAC only: train one module ("reach" or "pull-lever") as its own environment.
    #[arg(long)]
    module: Option<String>,
    /// Env-step budget (for hasac per task, module steps included).
    #[arg(long)]
    steps: u64,
    /// Seed of networks, exploration, replay sampling and training episodes.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Output directory.
    #[arg(long)]
    out: PathBuf,
    /// Hyperparameters: "sb3" (stable-baselines3's SAC defaults, the default) or "paper" (HASAC paper Table 1).
    #[arg(long)]
    preset: Option<String>,
    /// Continue the run in --out from its last checkpoint (SAC: the step count and networks; HASAC: from
    /// the last finished phase).
    #[arg(long)]
    resume: bool,
    /// Env steps between evaluations.
    #[arg(long, default_value_t = 5000)]
    eval_every: u64,
    /// Deterministic episodes per evaluation (fixed start seeds, the same for every agent).
    #[arg(long, default_value_t = 10)]
    eval_episodes: usize,
    /// Env steps between checkpoints.
    #[arg(long, default_value_t = 10_000)]
    checkpoint_every: u64,
    /// Override: units per hidden layer (64 or 256).
    #[arg(long)]
    hidden: Option<usize>,
    /// Override: hidden layers (2 or 3; 3 only with 256 units).
    #[arg(long)]
    layers: Option<usize>,
    /// Override: env steps of random actions before learning.
    #[arg(long)]
    learning_starts: Option<u64>,
    /// Override: minibatch size.
    #[arg(long)]
    batch_size: Option<usize>,
    /// Override: learning rate.
    #[arg(long)]
    learning_rate: Option<f64>,
    /// Success rate at which "time to threshold" is measured.
    #[arg(long, default_value_t = 0.9)]
    success_threshold: f64,
    /// SAC only: replay with HASAC's elite buffer (default elite settings; the "SAC + elite" ablation).
    #[arg(long)]
    elite: bool,
    /// HASAC only: a JSON file with a complete HASAC config (`python -c "from rapierworld import agents;
    /// print(agents.hasac_config())"` prints the defaults): module fractions, transfer options, hyper-actors.
    #[arg(long)]
    hasac_config: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

#[derive(Parser)]
struct EvalArgs {
    /// A .safetensors checkpoint written by `train` (agent, task actor or hyper-actor).
    #[arg(long)]
    checkpoint: PathBuf,
    /// Episodes (deterministic actions, start seeds 1000000 + k as in training evaluations).
    #[arg(long, default_value_t = 10)]
    episodes: usize,
    /// Task to evaluate on (default: the checkpoint's task).
    #[arg(long)]
    task: Option<String>,
    /// Module to evaluate on (default: the checkpoint's module; "none" for the whole task).
    #[arg(long)]
    module: Option<String>,
    /// Write a GIF of the first episode.
    #[arg(long)]
    video: Option<PathBuf>,
    /// Video frame size in pixels.
    #[arg(long, default_value_t = 240)]
    video_size: usize,
}

fn train(a: TrainArgs) -> Result<(), AgentError> {
    let mut spec = TrainSpec::new(&a.agent, &a.task, a.steps, a.seed, &a.out);
    spec.module = a.module;
    spec.preset = a.preset;
    spec.resume = a.resume;
    spec.eval_every = a.eval_every;
    spec.eval_episodes = a.eval_episodes;
    spec.checkpoint_every = a.checkpoint_every;
    spec.progress = !a.quiet;
    spec.success_threshold = a.success_threshold;
    let mut cfg: SacConfig = spec.sac_config()?;
    if let Some(h) = a.hidden {
        cfg.hidden = h;
    }
    if let Some(l) = a.layers {
        cfg.layers = l;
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
    spec.sac = Some(cfg);
    if a.elite {
        spec.elite = Some(rapierworld_agents::EliteConfig::default());
    }
    if let Some(path) = &a.hasac_config {
        let text = std::fs::read_to_string(path).map_err(|e| AgentError::io(path, e))?;
        let hc: rapierworld_agents::HasacConfig =
            serde_json::from_str(&text).map_err(|e| AgentError::Config(format!("{}: not a HASAC config: {e}", path.display())))?;
        spec.hasac = Some(hc);
    }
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

fn eval(a: EvalArgs) -> Result<(), AgentError> {
    let (mut policy, header) = load_policy(&a.checkpoint, 0)?;
    let task: Task = a.task.as_deref().unwrap_or(&header.task).parse()?;
    let module = match a.module.as_deref() {
        Some("none") => None,
        Some(m) => Some(m.parse::<Module>()?),
        None => header.module.as_deref().map(str::parse::<Module>).transpose()?,
    };
    let mut env = EnvConfig::for_task(task).module(module).build()?;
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
    if let Some(path) = a.video {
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
        write_gif(&path, n, &frames).map_err(|e| AgentError::io(&path, e))?;
        println!("wrote {} ({} frames)", path.display(), frames.len());
    }
    Ok(())
}

fn write_gif(path: &std::path::Path, n: usize, frames: &[rapierworld_env::Image]) -> std::io::Result<()> {
    let file = std::fs::File::create(path)?;
    let mut enc = gif::Encoder::new(file, n as u16, n as u16, &[]).map_err(std::io::Error::other)?;
    enc.set_repeat(gif::Repeat::Infinite).map_err(std::io::Error::other)?;
    for f in frames {
        let mut frame = gif::Frame::from_rgb_speed(n as u16, n as u16, &f.rgb, 10);
        frame.delay = 3; // 1/100 s units: ~40 frames/s, real time at every 2nd env step
        enc.write_frame(&frame).map_err(std::io::Error::other)?;
    }
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Train(a) => train(a),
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
