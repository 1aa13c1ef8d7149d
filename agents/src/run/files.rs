//! The names of the files a run writes at the top of its output directory: one place for them, so
//! that what the executor and the plans write is what `train` recognises as a run.

/// One row per evaluation (`crate::metrics`).
pub const METRICS: &str = "metrics.csv";
/// The spec and the algorithm's config.
pub const CONFIG: &str = "config.json";
/// The run's summary (`crate::spec::Summary`).
pub const SUMMARY: &str = "summary.json";
/// The evaluations of a run's output policies (HASAC).
pub const EVALUATIONS: &str = "evaluations.json";
/// SAC: the whole agent, every `checkpoint_every` steps (what `--resume` continues).
pub const SAC_CHECKPOINT: &str = "checkpoint.safetensors";
/// SAC: the final actor, as a policy file.
pub const SAC_POLICY: &str = "policy.safetensors";
/// HASAC: the directory of its phases' files and of [`HASAC_PROGRESS`].
pub const HASAC_DIR: &str = "hasac";
/// HASAC: the phases finished so far, in [`HASAC_DIR`] (what `--resume` continues from).
pub const HASAC_PROGRESS: &str = "progress.json";

/// Where any of these is, a run is: `train` refuses such a directory unless told to resume or
/// overwrite. Other files are not the run's and are never touched.
pub const RUN_FILES: [&str; 7] = [METRICS, CONFIG, SUMMARY, SAC_CHECKPOINT, SAC_POLICY, EVALUATIONS, HASAC_DIR];
