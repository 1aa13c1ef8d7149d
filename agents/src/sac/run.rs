//! The SAC run: one task (or module) from scratch or resumed from its checkpoint, on the runner.

use rapierworld_env::{Module, Task};

use super::{load_sac_into, save_actor, Sac};
use crate::checkpoint::{Header, Loaded, Role};
use crate::config::{Algorithm, SacConfig};
use crate::error::AgentError;
use crate::metrics::{CurveMetrics, MetricsLog};
use crate::policy::Agent;
use crate::replay::Replay;
use crate::runner::{
    curves, env_config, evaluate, row_eval, run_phase, write_json, EvalPolicy, EvalResult, Phase, PhaseConfig, EVAL_SEED,
};
use crate::spec::{Summary, TrainSpec};

/// Trains SAC as `spec` says (`spec.agent` is SAC's).
pub fn train_sac(spec: &TrainSpec) -> Result<Summary, AgentError> {
    let cfg = spec.sac_config()?;
    if spec.task == "all" {
        return Err(AgentError::Config("SAC trains one task: pass a task name, not 'all'".into()));
    }
    let task: Task = spec.task.parse()?;
    let module = spec.module.as_deref().map(str::parse::<Module>).transpose()?;
    run(spec, cfg, task, module)
}

fn run(spec: &TrainSpec, cfg: SacConfig, task: Task, module: Option<Module>) -> Result<Summary, AgentError> {
    let out = &spec.out;
    let ck_path = out.join("checkpoint.safetensors");
    let env_cfg = env_config(task, module);
    let mut env = env_cfg.clone().build()?;
    let mut eval_env = env_cfg.build()?;
    let replay = match &spec.elite {
        Some(e) => Replay::with_elite(cfg.buffer_size, e.capacity, e.threshold, e.fraction),
        None => Replay::plain(cfg.buffer_size),
    };
    let mut agent = Sac::new(cfg.clone(), replay, spec.seed);
    let header = Header::new(Algorithm::Sac, Role::Agent, &cfg, task.name(), module.map(Module::name), spec.seed);

    let (mut log, start_step, episodes, wall_offset, mut evals) = if spec.resume {
        let ck = Loaded::read(&ck_path)?;
        if ck.header.algorithm != Algorithm::Sac
            || ck.header.task != task.name()
            || ck.header.module.as_deref() != module.map(Module::name)
        {
            return Err(AgentError::checkpoint(
                &ck_path,
                format!(
                    "was written by a {} run on {}; this run is sac on {} (resume the same task and module, \
                     or start afresh with --overwrite)",
                    ck.header.algorithm,
                    on_what(&ck.header.task, ck.header.module.as_deref()),
                    on_what(task.name(), module.map(Module::name))
                ),
            ));
        }
        if ck.header.config != cfg {
            return Err(AgentError::checkpoint(
                &ck_path,
                "its config differs from this run's (same preset and options needed to resume)",
            ));
        }
        load_sac_into(&ck, &mut agent)?;
        let (log, rows) = MetricsLog::resume(&out.join("metrics.csv"), ck.header.run_step)?;
        let wall = rows.last().map_or(0.0, |r| r.wall_s);
        let evals: Vec<(u64, EvalResult)> = rows.iter().map(row_eval).collect();
        (log, ck.header.run_step, ck.header.episodes, wall, evals)
    } else {
        (MetricsLog::create(&out.join("metrics.csv"))?, 0, 0, 0.0, vec![])
    };
    if start_step >= spec.steps {
        return Err(AgentError::Config(format!("the checkpoint is at step {start_step}, nothing left of {} steps", spec.steps)));
    }
    write_json(&out.join("config.json"), &serde_json::json!({ "spec": spec, "sac": cfg }))?;

    let phase = PhaseConfig {
        steps: spec.steps - start_step,
        step_offset: start_step,
        eval_every: spec.eval_every,
        eval_episodes: spec.eval_episodes,
        eval_at_start: start_step == 0,
        checkpoint_every: spec.checkpoint_every,
        checkpoint: Some(ck_path),
        agent: Algorithm::Sac,
        task,
        phase: Phase::of(module),
        seed: spec.seed.wrapping_add(start_step),
        progress: spec.progress,
        wall_offset,
    };
    let n_eval = spec.eval_episodes;
    let mut eval = |a: &mut dyn Agent| Ok(vec![(EvalPolicy::Agent, evaluate(&mut eval_env, a, n_eval, EVAL_SEED)?)]);
    let report = run_phase(&mut env, &mut agent, &phase, &mut log, &header, episodes, &mut eval)?;
    let policy_header = header.clone().at(spec.steps, agent.num_timesteps, agent.learner.updates);
    save_actor(&agent.learner.actor, &out.join("policy.safetensors"), &policy_header)?;
    evals.extend(report.evals.iter().cloned());
    let (succ, ret) = curves(&evals);
    let summary = Summary {
        agent: Algorithm::Sac,
        task: task.name().into(),
        module: module.map(|m| m.name().into()),
        seed: spec.seed,
        env_steps: spec.steps,
        wall_s: wall_offset + report.wall_s,
        train_steps_per_s: report.train_steps_per_s,
        success: CurveMetrics::of(&succ, spec.success_threshold, None),
        eval_return: CurveMetrics::of(&ret, f64::INFINITY, None),
        final_eval: report.evals.last().map(|e| e.1.clone()).unwrap_or_default(),
        phases: vec![report],
        outputs: vec![],
        config: serde_json::to_value(&cfg).map_err(|e| AgentError::Config(e.to_string()))?,
        version: env!("CARGO_PKG_VERSION").into(),
    };
    write_json(&out.join("summary.json"), &summary)?;
    Ok(summary)
}

/// "drawer-open" or "drawer-open, module reach": what a run trains, in an error message.
fn on_what(task: &str, module: Option<&str>) -> String {
    match module {
        Some(m) => format!("{task}, module {m}"),
        None => task.to_string(),
    }
}
