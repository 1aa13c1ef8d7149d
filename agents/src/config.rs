//! Hyperparameters. [`SacConfig::default`] is stable-baselines3's SAC default (the baseline is
//! apples to apples); [`SacConfig::paper`] is the HASAC paper's Table 1 where it applies to SAC.

use std::fmt;

use serde::{Deserialize, Serialize};

use crate::error::AgentError;
use crate::nn::{bf16, Precision};
use crate::replay::EliteThreshold;

/// Which algorithm trains (or wrote a checkpoint).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum Algorithm {
    /// stable-baselines3's SAC.
    Sac,
    /// Hyper-Actor SAC: modules, hyper-actors and elite replay (docs/design/hasac.md).
    Hasac,
}

impl Algorithm {
    pub fn name(self) -> &'static str {
        match self {
            Algorithm::Sac => "sac",
            Algorithm::Hasac => "hasac",
        }
    }
}

impl fmt::Display for Algorithm {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Widest hidden layer accepted (a guard against typos such as 25600; PyTorch has no limit).
pub const MAX_WIDTH: usize = 8192;

/// SAC hyperparameters (names as in stable-baselines3).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SacConfig {
    /// Widths of the hidden ReLU layers of actor and critics, as stable-baselines3's `net_arch`
    /// (e.g. `[256, 256]`, `[400, 300]`).
    pub net_arch: Vec<usize>,
    /// Adam learning rate of actor, critics and entropy coefficient.
    pub learning_rate: f64,
    pub gamma: f64,
    /// Polyak coefficient of the target critics: θ' ← τ θ + (1 − τ) θ'.
    pub tau: f64,
    pub batch_size: usize,
    pub buffer_size: usize,
    /// Env steps of uniform random actions before learning starts.
    pub learning_starts: u64,
    /// Env steps between updates, and gradient steps per update.
    pub train_freq: u64,
    pub gradient_steps: usize,
    /// Initial entropy coefficient α (learned when `auto_entropy`).
    pub ent_coef_init: f64,
    pub auto_entropy: bool,
    /// A floor under the learned α (not in stable-baselines3, None there): the automatic coefficient is clamped to
    /// at least this value after each of its updates (docs/design/rewards.md: on the reach module α otherwise falls
    /// to 0.004 and the policy collapses). Written only when set.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ent_coef_min: Option<f64>,
    /// Gradient steps during which the learned α is held at `ent_coef_init` before it is tuned (not in
    /// stable-baselines3, None there): with `learning_starts` 1 000 and one gradient step per env step, 24 000 holds
    /// α until env step 25 000 (docs/design/rewards.md: the reach runs need α near 0.05 while they first find the
    /// target). Written only when set.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ent_coef_hold: Option<u64>,
    /// Target entropy; None = −|A| (−4 on RapierWorld's tasks).
    pub target_entropy: Option<f64>,
    pub target_update_interval: usize,
    /// Step the two critics' updates on two threads (results are identical either way).
    pub parallel_critics: bool,
    /// The matrix products of the training passes: fp32 (the default, and the only precision a study
    /// runs in until bf16's learning parity is shown), or bf16 operands with fp32 sums on AMX
    /// (docs/reference/agents.md, "bf16"). Written only when bf16, so fp32 configs read as before.
    #[serde(default, skip_serializing_if = "Precision::is_fp32")]
    pub precision: Precision,
}

impl Default for SacConfig {
    /// stable-baselines3 2.x `SAC` defaults: net_arch [256, 256], lr 3e-4, buffer 1e6, learning_starts 100,
    /// batch 256, τ 0.005, γ 0.99, train_freq 1, gradient_steps 1, ent_coef "auto" (init 1.0),
    /// target_entropy "auto" (−|A|), target_update_interval 1.
    fn default() -> Self {
        Self {
            net_arch: vec![256, 256],
            learning_rate: 3e-4,
            gamma: 0.99,
            tau: 0.005,
            batch_size: 256,
            buffer_size: 1_000_000,
            learning_starts: 100,
            train_freq: 1,
            gradient_steps: 1,
            ent_coef_init: 1.0,
            auto_entropy: true,
            ent_coef_min: None,
            ent_coef_hold: None,
            target_entropy: None,
            target_update_interval: 1,
            parallel_critics: true,
            precision: Precision::Fp32,
        }
    }
}

impl SacConfig {
    /// The HASAC paper's Table 1 where it applies to SAC: Adam, 3 hidden layers of 256 ReLU units,
    /// learning rate 1e-3 (actor and critic), γ = 0.98, buffer 1e6. Kept from SAC: batch 256 (Table 1's
    /// 1e4 belongs to its HER-style epoch/cycle schedule, 40 batches per cycle, not to one update per
    /// env step), τ, automatic entropy. Not applicable to SAC and left out (DDPG/HER settings):
    /// random-action probability 0.3, Gaussian noise 0.2, action L2 1.0, observation and normalised
    /// clipping. See docs/reference/agents.md.
    pub fn paper() -> Self {
        Self { net_arch: vec![256; 3], learning_rate: 1e-3, gamma: 0.98, ..Self::default() }
    }

    /// stable-baselines3's `ent_coef` as text: `auto` (learned from the default initial value), `auto_<init>`
    /// (learned from init) or a fixed positive number; returns (learned, initial or fixed value). The CLI's
    /// `--ent-coef` and Python's `SAC(ent_coef=...)` read it with this.
    pub fn parse_ent_coef(s: &str) -> Result<(bool, f64), String> {
        let (auto, value) = match s.strip_prefix("auto") {
            Some("") => return Ok((true, Self::default().ent_coef_init)),
            Some(rest) => {
                (true, rest.strip_prefix('_').ok_or(format!("'{s}': expected auto, auto_<init> or a positive number"))?)
            }
            None => (false, s),
        };
        match value.parse::<f64>() {
            Ok(v) if v > 0.0 && v.is_finite() => Ok((auto, v)),
            _ => Err(format!("'{s}': expected auto, auto_<init> or a positive number")),
        }
    }

    /// A named preset: "sb3" (the default) or "paper".
    pub fn preset(name: &str) -> Result<Self, AgentError> {
        match name {
            "sb3" | "default" => Ok(Self::default()),
            "paper" => Ok(Self::paper()),
            other => Err(AgentError::Config(format!("unknown preset '{other}': expected 'sb3' or 'paper'"))),
        }
    }

    /// Every option by name, the ones config files write only when they depart from stable-baselines3's
    /// (`ent_coef_min`, `ent_coef_hold`, `precision`) too: what a caller that lists the options reads (Python's
    /// `agents.sac_config`). Kept next to the struct, so that a new optional field is added here with it.
    pub fn to_json_every_field(&self) -> serde_json::Value {
        let mut v = serde_json::to_value(self).expect("a SacConfig serialises");
        v["ent_coef_min"] = serde_json::json!(self.ent_coef_min);
        v["ent_coef_hold"] = serde_json::json!(self.ent_coef_hold);
        v["precision"] = serde_json::to_value(self.precision).expect("a Precision serialises");
        v
    }

    /// The target entropy for actions of `act_dim` components: the configured one, or −|A|.
    pub fn target_entropy(&self, act_dim: usize) -> f64 {
        self.target_entropy.unwrap_or(-(act_dim as f64))
    }

    pub fn validate(&self) -> Result<(), AgentError> {
        let err = |m: String| Err(AgentError::Config(m));
        if self.net_arch.is_empty() || self.net_arch.iter().any(|w| !(1..=MAX_WIDTH).contains(w)) {
            return err(format!(
                "net_arch must list one or more hidden-layer widths in 1..={MAX_WIDTH}, got {:?}",
                self.net_arch
            ));
        }
        if !(self.learning_rate > 0.0 && self.learning_rate.is_finite()) {
            return err(format!("learning_rate must be positive, got {}", self.learning_rate));
        }
        if !(0.0..=1.0).contains(&self.gamma) || !(0.0..=1.0).contains(&self.tau) {
            return err(format!("gamma and tau must be in [0, 1], got {} and {}", self.gamma, self.tau));
        }
        if self.batch_size == 0 || self.buffer_size == 0 || self.train_freq == 0 || self.gradient_steps == 0 {
            return err("batch_size, buffer_size, train_freq and gradient_steps must be positive".into());
        }
        if self.target_update_interval == 0 {
            return err("target_update_interval must be positive".into());
        }
        if !(self.ent_coef_init > 0.0 && self.ent_coef_init.is_finite()) {
            return err(format!("ent_coef_init must be positive, got {}", self.ent_coef_init));
        }
        if let Some(m) = self.ent_coef_min {
            if !(m > 0.0 && m.is_finite() && self.auto_entropy) {
                return err(format!("ent_coef_min must be positive and needs a learned α (auto_entropy), got {m}"));
            }
        }
        if self.ent_coef_hold.is_some() && !self.auto_entropy {
            return err("ent_coef_hold needs a learned α (auto_entropy): a fixed α is held throughout anyway".into());
        }
        if self.precision == Precision::Bf16 {
            if let Err(why) = bf16::kernel() {
                return err(format!("precision bf16 is not available here: {why}; use precision fp32"));
            }
        }
        Ok(())
    }
}

/// HASAC's elite replay buffer D_e.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EliteConfig {
    pub capacity: usize,
    pub threshold: EliteThreshold,
    /// Fraction of every batch drawn from D_e (when it is not empty).
    pub fraction: f64,
}

impl Default for EliteConfig {
    /// ζ = the 0.9-quantile of the last 10 000 rewards, 25% of each batch elite, D_e of 1e5.
    fn default() -> Self {
        Self { capacity: 100_000, threshold: EliteThreshold::Quantile { q: 0.9, window: 10_000 }, fraction: 0.25 }
    }
}

/// What a learner keeps at a phase boundary when it starts from transferred weights (docs/design/hasac.md,
/// "Transfer at phase boundaries"). Each option is switchable for ablation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TransferConfig {
    /// No random warm-up for a learner that starts from transferred weights: its first
    /// `learning_starts` env steps are collected with the transferred policy (stochastic samples),
    /// not with uniform random actions. Learning still starts once the buffer holds `learning_starts`.
    pub skip_random_warmup: bool,
    /// Carry the entropy coefficient log α and its Adam state over from the source learner.
    pub carry_entropy: bool,
    /// Carry the Adam moments (and step counts) of every transferred network whose shape matches:
    /// actor and critics between modules; into the task stage, the actor's from the hyper-actor ρ^{M_i}
    /// it starts from (or, without hyper-actors, from the last module's actor).
    pub carry_optimiser: bool,
    /// When a phase starts with fresh critics under a transferred actor (the task stage): its first N
    /// gradient steps update the critics (and their targets) alone; actor, α and hyper-actor stay frozen.
    /// They replace, not add to, the first N ordinary gradient steps (env steps are unchanged).
    pub critic_warmup_steps: u64,
}

impl Default for TransferConfig {
    /// The defaults chosen with the pilot of docs/design/hasac.md ("Pilot"): keep the transferred policy's
    /// data, α and optimiser state; no critic warm-up (1000 critic-only steps cost about 300 of the
    /// task stage's mean return there).
    fn default() -> Self {
        Self { skip_random_warmup: true, carry_entropy: true, carry_optimiser: true, critic_warmup_steps: 0 }
    }
}

impl TransferConfig {
    /// Every option off: the behaviour before these options existed (each learner restarts random
    /// warm-up, α = ent_coef_init, fresh Adam states, no critic warm-up).
    pub fn none() -> Self {
        Self { skip_random_warmup: false, carry_entropy: false, carry_optimiser: false, critic_warmup_steps: 0 }
    }
}

/// HASAC's curriculum (docs/design/hasac.md).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HasacConfig {
    pub sac: SacConfig,
    pub elite: EliteConfig,
    /// Task order (default: the paper's window-open, window-close, drawer-open, drawer-close).
    pub tasks: Vec<String>,
    /// Fractions of each task's env-step budget spent on the "reach" and "pull-lever" modules; the rest
    /// goes to the full task. Module steps count against the budget.
    /// `steps × fraction` must be a multiple of `eval_every`, so that every run's evaluations fall on
    /// one grid.
    pub reach_fraction: f64,
    pub pull_fraction: f64,
    /// What survives a phase boundary.
    #[serde(default)]
    pub transfer: TransferConfig,
    /// The hyper-actors ρ^{M_i} and ρ^T. Off: the curriculum ablation (modules, transfer and elite
    /// replay, no hyper-actors; the task stage starts from the last module's actor).
    #[serde(default = "yes")]
    pub hyper_actors: bool,
}

fn yes() -> bool {
    true
}

impl Default for HasacConfig {
    fn default() -> Self {
        Self {
            sac: SacConfig::default(),
            elite: EliteConfig::default(),
            tasks: ["window-open", "window-close", "drawer-open", "drawer-close"].map(String::from).to_vec(),
            reach_fraction: 0.25,
            pull_fraction: 0.25,
            transfer: TransferConfig::default(),
            hyper_actors: true,
        }
    }
}

impl HasacConfig {
    pub fn validate(&self) -> Result<(), AgentError> {
        self.sac.validate()?;
        if self.tasks.is_empty() {
            return Err(AgentError::Config("HASAC needs at least one task".into()));
        }
        for t in &self.tasks {
            t.parse::<rapierworld_env::Task>()?;
        }
        let (r, p) = (self.reach_fraction, self.pull_fraction);
        if !(r > 0.0 && p > 0.0 && r + p < 1.0) {
            return Err(AgentError::Config(format!(
                "module fractions must be positive and leave steps for the task: reach {r} + pull {p} < 1"
            )));
        }
        if !(0.0..=1.0).contains(&self.elite.fraction) || self.elite.capacity == 0 {
            return Err(AgentError::Config("elite fraction must be in [0, 1] and capacity positive".into()));
        }
        if let EliteThreshold::Quantile { q, window } = self.elite.threshold {
            if !(0.0..=1.0).contains(&q) || window == 0 {
                return Err(AgentError::Config("elite quantile must be in [0, 1] with a positive window".into()));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_option_is_listed_even_the_ones_written_only_when_set() {
        // every field named (no `..Default::default()`), each optional one set: a new field fails to compile here
        // until it is added, and a new optional one then fails the key comparison until to_json_every_field lists it
        let all_set = SacConfig {
            net_arch: vec![64, 64],
            learning_rate: 3e-4,
            gamma: 0.99,
            tau: 0.005,
            batch_size: 256,
            buffer_size: 1000,
            learning_starts: 100,
            train_freq: 1,
            gradient_steps: 1,
            ent_coef_init: 1.0,
            auto_entropy: true,
            ent_coef_min: Some(0.01),
            ent_coef_hold: Some(10),
            target_entropy: Some(-2.0),
            target_update_interval: 1,
            parallel_critics: true,
            precision: Precision::Bf16,
        };
        let keys = |v: &serde_json::Value| v.as_object().unwrap().keys().cloned().collect::<Vec<_>>();
        let listed = SacConfig::default().to_json_every_field();
        assert_eq!(keys(&listed), keys(&serde_json::to_value(&all_set).unwrap()));
        assert_eq!(serde_json::from_value::<SacConfig>(listed).unwrap(), SacConfig::default(), "it reads back as it was");
    }
}
