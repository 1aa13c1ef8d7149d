//! Learning-curve metrics (Taylor & Stone 2009, the HASAC paper's list) and the metrics.csv log.
//!
//! All curve metrics take evaluation points (env step, value) of one run; the value is an
//! evaluation success rate or mean return. With x the env steps and y the value:
//! - initial performance y(x₀);
//! - **asymptotic performance**: mean of the last k points (k = 3 by default);
//! - **area under the curve**: trapezoidal ∫ y dx over the run, divided by its span (= time-averaged
//!   performance, in the value's units), and the **total reward** as the raw area;
//! - **time to threshold**: the first x with y ≥ threshold (None if never).
//!
//! These are the one implementation: the comparison (Python) reads them through the bindings
//! (`_native.curve_metrics_json`) and builds the metrics against a baseline (jumpstart, transfer
//! ratio: against the mean of SAC's seeds, docs/reference/compare.md) from them.

use std::fs::{File, OpenOptions};
use std::io::{BufRead, BufReader, BufWriter, Write};
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::error::AgentError;

/// One evaluation: env step and its value.
pub type Point = (u64, f64);

pub fn initial(points: &[Point]) -> Option<f64> {
    points.first().map(|p| p.1)
}

pub fn asymptotic(points: &[Point], k: usize) -> Option<f64> {
    if points.is_empty() || k == 0 {
        return None;
    }
    let tail = &points[points.len().saturating_sub(k)..];
    Some(tail.iter().map(|p| p.1).sum::<f64>() / tail.len() as f64)
}

/// Trapezoidal area under the curve from the first to the last point.
pub fn area(points: &[Point]) -> f64 {
    points.windows(2).map(|w| (w[1].0 - w[0].0) as f64 * (w[0].1 + w[1].1) / 2.0).sum()
}

/// Area divided by the span (the time-averaged value); the single value if only one point.
pub fn mean_over_time(points: &[Point]) -> Option<f64> {
    match points {
        [] => None,
        [p] => Some(p.1),
        _ => {
            let span = (points[points.len() - 1].0 - points[0].0) as f64;
            Some(if span > 0.0 { area(points) / span } else { points[0].1 })
        }
    }
}

pub fn time_to_threshold(points: &[Point], threshold: f64) -> Option<u64> {
    points.iter().find(|p| p.1 >= threshold).map(|p| p.0)
}

/// The metrics of one curve.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct CurveMetrics {
    pub initial: Option<f64>,
    pub asymptotic: Option<f64>,
    /// Time-averaged value over the run (area / span).
    pub auc_mean: Option<f64>,
    /// Raw trapezoidal area (value × env steps).
    pub area: f64,
}

impl CurveMetrics {
    pub fn of(points: &[Point]) -> Self {
        Self { initial: initial(points), asymptotic: asymptotic(points, 3), auc_mean: mean_over_time(points), area: area(points) }
    }
}

/// A success curve's metrics: those of any curve, and the time to a success threshold.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct SuccessMetrics {
    #[serde(flatten)]
    pub curve: CurveMetrics,
    pub threshold: f64,
    /// The first env step with success ≥ `threshold` (None if never).
    pub time_to_threshold: Option<u64>,
}

impl SuccessMetrics {
    pub fn of(points: &[Point], threshold: f64) -> Self {
        Self { curve: CurveMetrics::of(points), threshold, time_to_threshold: time_to_threshold(points, threshold) }
    }
}

/// The columns of metrics.csv (one schema for the Rust agents and the stable-baselines3 baseline).
pub const CSV_HEADER: &str =
    "step,wall_s,episodes,train_return,eval_return,eval_success_rate,eval_first_success,agent,task,phase,policy";

/// One row of metrics.csv.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// Env steps of the run so far (all phases; HASAC's module steps included).
    pub step: u64,
    pub wall_s: f64,
    /// Training episodes finished so far.
    pub episodes: u64,
    /// Mean return of the last 10 training episodes (NaN before the first).
    pub train_return: f64,
    pub eval_return: f64,
    pub eval_success_rate: f64,
    /// Mean 1-based step of the first success over the successful evaluation episodes (NaN if none).
    pub eval_first_success: f64,
    pub agent: String,
    pub task: String,
    /// What is being trained: "task", or "module:reach" / "module:pull-lever".
    pub phase: String,
    /// Which policy was evaluated: "agent", "hyper_actor_module", "task_actor".
    pub policy: String,
}

fn num(x: f64) -> String {
    if x.is_finite() {
        format!("{x}")
    } else {
        String::new()
    }
}

impl Row {
    pub fn to_csv(&self) -> String {
        format!(
            "{},{:.3},{},{},{},{},{},{},{},{},{}",
            self.step,
            self.wall_s,
            self.episodes,
            num(self.train_return),
            num(self.eval_return),
            num(self.eval_success_rate),
            num(self.eval_first_success),
            self.agent,
            self.task,
            self.phase,
            self.policy
        )
    }

    pub fn parse(line: &str) -> Option<Self> {
        let f: Vec<&str> = line.split(',').collect();
        if f.len() != 11 {
            return None;
        }
        let x = |s: &str| if s.is_empty() { Some(f64::NAN) } else { s.parse().ok() };
        Some(Self {
            step: f[0].parse().ok()?,
            wall_s: f[1].parse().ok()?,
            episodes: f[2].parse().ok()?,
            train_return: x(f[3])?,
            eval_return: x(f[4])?,
            eval_success_rate: x(f[5])?,
            eval_first_success: x(f[6])?,
            agent: f[7].into(),
            task: f[8].into(),
            phase: f[9].into(),
            policy: f[10].into(),
        })
    }
}

/// metrics.csv, appended one flushed row at a time.
pub struct MetricsLog {
    path: PathBuf,
    out: BufWriter<File>,
}

impl MetricsLog {
    /// Creates (truncating) `path` and writes the header.
    pub fn create(path: &Path) -> Result<Self, AgentError> {
        let f = File::create(path).map_err(|e| AgentError::io(path, e))?;
        let mut log = Self { path: path.to_path_buf(), out: BufWriter::new(f) };
        log.line(CSV_HEADER)?;
        Ok(log)
    }

    /// Reopens `path` for a resumed run, keeping the rows with `step <= keep_until` and dropping the
    /// rest (rows written after the checkpoint the run resumes from). Returns the kept rows.
    pub fn resume(path: &Path, keep_until: u64) -> Result<(Self, Vec<Row>), AgentError> {
        let rows = read_rows(path)?;
        let kept: Vec<Row> = rows.into_iter().filter(|r| r.step <= keep_until).collect();
        let mut log = Self::create(path)?;
        for r in &kept {
            log.line(&r.to_csv())?;
        }
        let f = OpenOptions::new().append(true).open(path).map_err(|e| AgentError::io(path, e))?;
        log.out = BufWriter::new(f);
        Ok((log, kept))
    }

    pub fn write(&mut self, row: &Row) -> Result<(), AgentError> {
        self.line(&row.to_csv())
    }

    fn line(&mut self, s: &str) -> Result<(), AgentError> {
        writeln!(self.out, "{s}").and_then(|_| self.out.flush()).map_err(|e| AgentError::io(&self.path, e))
    }
}

/// All rows of a metrics.csv (the header checked).
pub fn read_rows(path: &Path) -> Result<Vec<Row>, AgentError> {
    let f = File::open(path).map_err(|e| AgentError::io(path, e))?;
    let mut lines = BufReader::new(f).lines();
    let header = lines.next().transpose().map_err(|e| AgentError::io(path, e))?;
    if header.as_deref() != Some(CSV_HEADER) {
        return Err(AgentError::checkpoint(path, "metrics.csv header does not match the schema"));
    }
    let mut rows = vec![];
    for (i, l) in lines.enumerate() {
        let l = l.map_err(|e| AgentError::io(path, e))?;
        rows.push(Row::parse(&l).ok_or_else(|| AgentError::checkpoint(path, format!("row {} is malformed", i + 2)))?);
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn curve_metrics_by_hand() {
        let run = [(0, 0.2), (10, 0.6), (20, 1.0), (30, 1.0)];
        let base = [(0, 0.0), (10, 0.2), (20, 0.4), (30, 0.6)];
        assert_eq!(area(&run), 10.0 * (0.4 + 0.8 + 1.0));
        assert!((mean_over_time(&run).unwrap() - 22.0 / 30.0).abs() < 1e-12);
        assert_eq!(asymptotic(&run, 3), Some((0.6 + 1.0 + 1.0) / 3.0));
        assert_eq!(time_to_threshold(&run, 0.9), Some(20));
        assert_eq!(time_to_threshold(&base, 0.9), None);
        let m = SuccessMetrics::of(&run, 0.9);
        assert_eq!((m.curve.initial, m.time_to_threshold, m.curve.area), (Some(0.2), Some(20), area(&run)));
        assert_eq!(CurveMetrics::of(&[]), CurveMetrics::default());
        // a success curve's JSON: the curve's fields and the threshold's, side by side
        let json = serde_json::to_value(&m).unwrap();
        assert_eq!((json["area"].as_f64(), json["time_to_threshold"].as_u64()), (Some(22.0), Some(20)));
    }

    #[test]
    fn csv_row_round_trip_with_missing_values() {
        let r = Row {
            step: 5000,
            wall_s: 12.5,
            episodes: 10,
            train_return: f64::NAN,
            eval_return: 1234.5,
            eval_success_rate: 0.7,
            eval_first_success: f64::NAN,
            agent: "hasac".into(),
            task: "drawer-open".into(),
            phase: "module:reach".into(),
            policy: "hyper_actor_module".into(),
        };
        let line = r.to_csv();
        assert_eq!(line, "5000,12.500,10,,1234.5,0.7,,hasac,drawer-open,module:reach,hyper_actor_module");
        let back = Row::parse(&line).unwrap();
        assert!(back.train_return.is_nan() && back.eval_first_success.is_nan());
        assert_eq!((back.step, back.eval_return, back.phase.as_str()), (5000, 1234.5, "module:reach"));
    }
}
