//! Training curves as data: a run folder's per-episode log (smoothed) and periodic
//! evaluations, and several runs of one algorithm combined into a mean with a spread band,
//! against rounds, env steps or wall-clock time.

use crate::error::{input, Result};
use pursuit_runs::logging::{read_jsonl, read_rows, EpisodeRow, EvalRow};
use pursuit_runs::RunConfig;
use std::path::{Path, PathBuf};

/// One run folder's log and what names it.
#[derive(Debug, Clone)]
pub struct RunLog {
    /// The folder.
    pub dir: PathBuf,
    /// `maddpg`, `m3ddpg` or `pso-m3ddpg` (from the checkpoint, else "run").
    pub algorithm: String,
    /// The run's seed (from the checkpoint, when there is one).
    pub seed: Option<u64>,
    /// "4v2" and the like.
    pub preset: String,
    /// Evaders, for capture rates.
    pub evaders: usize,
    /// Every logged episode.
    pub rows: Vec<EpisodeRow>,
    /// Every periodic evaluation (`evals.jsonl`; empty when the run has none).
    pub evals: Vec<EvalRow>,
}

impl RunLog {
    /// Reads `dir/config.toml`, `dir/episodes.jsonl` and, when present, the checkpoint's
    /// metadata; a missing or malformed file is an error naming it.
    pub fn read(dir: &Path) -> Result<Self> {
        let config_path = dir.join("config.toml");
        let text = std::fs::read_to_string(&config_path).map_err(|e| input(&config_path, e))?;
        let config = RunConfig::from_toml_str(&text).map_err(|e| input(&config_path, e))?;
        let log_path = dir.join("episodes.jsonl");
        let rows = read_rows(&log_path).map_err(|e| input(&log_path, e))?;
        if rows.is_empty() {
            return Err(input(&log_path, "no episodes logged"));
        }
        let meta_path = dir.join("checkpoint").join("meta.json");
        let meta: Option<serde_json::Value> = std::fs::read_to_string(&meta_path)
            .ok()
            .and_then(|t| serde_json::from_str(&t).ok());
        let algorithm = meta
            .as_ref()
            .and_then(|m| m["algorithm"].as_str().map(str::to_string))
            .unwrap_or_else(|| "run".to_string());
        let seed = meta.as_ref().and_then(|m| m["seed"].as_u64());
        let evals_path = dir.join("evals.jsonl");
        let evals = match evals_path.exists() {
            true => read_jsonl(&evals_path).map_err(|e| input(&evals_path, e))?,
            false => Vec::new(),
        };
        Ok(RunLog {
            dir: dir.to_path_buf(),
            algorithm,
            seed,
            preset: format!("{}v{}", config.scenario.n_pursuers(), config.scenario.n_evaders()),
            evaders: config.scenario.n_evaders(),
            rows,
            evals,
        })
    }
}

/// A quantity logged per episode.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Metric {
    /// Mean individual pursuer return (Fig. 16).
    MeanReward,
    /// Global return, the pursuers' sum (Fig. 16).
    GlobalReward,
    /// Mean of pursuer 0's actor weights (Fig. 15).
    WeightMean,
    /// Variance of pursuer 0's actor weights (Fig. 15).
    WeightVar,
    /// Fraction of evaders captured.
    CaptureRate,
    /// Fraction of evaders captured by the deterministic actors on the periodic evaluation's
    /// fixed episodes (`evals.jsonl`).
    EvalCapture,
}

impl Metric {
    /// Every metric, in figure order.
    pub const ALL: [Metric; 6] = [
        Metric::MeanReward,
        Metric::GlobalReward,
        Metric::WeightMean,
        Metric::WeightVar,
        Metric::CaptureRate,
        Metric::EvalCapture,
    ];

    /// File-name stem.
    pub fn slug(self) -> &'static str {
        match self {
            Metric::MeanReward => "mean_reward",
            Metric::GlobalReward => "global_reward",
            Metric::WeightMean => "weight_mean",
            Metric::WeightVar => "weight_var",
            Metric::CaptureRate => "capture_rate",
            Metric::EvalCapture => "eval_capture_rate",
        }
    }

    /// Axis label with unit.
    pub fn label(self) -> &'static str {
        match self {
            Metric::MeanReward => "mean individual reward per episode",
            Metric::GlobalReward => "global reward per episode",
            Metric::WeightMean => "actor weight mean (pursuer 0)",
            Metric::WeightVar => "actor weight variance (pursuer 0)",
            Metric::CaptureRate => "capture rate (fraction of evaders)",
            Metric::EvalCapture => "capture rate, periodic evaluation (no exploration)",
        }
    }

    /// Whether the curve is smoothed (the weights move slowly and are drawn raw).
    pub fn smoothed(self) -> bool {
        !matches!(self, Metric::WeightMean | Metric::WeightVar | Metric::EvalCapture)
    }

    /// Whether the values are capture rates (the figures that take reference lines).
    pub fn is_capture(self) -> bool {
        matches!(self, Metric::CaptureRate | Metric::EvalCapture)
    }

    /// The value of one row.
    pub fn of(self, row: &EpisodeRow, evaders: usize) -> f64 {
        match self {
            Metric::MeanReward => row.mean_reward,
            Metric::GlobalReward => row.global_reward,
            Metric::WeightMean => row.weight_mean,
            Metric::WeightVar => row.weight_var,
            Metric::CaptureRate => row.captures as f64 / evaders.max(1) as f64,
            // Not a per-episode quantity: `run_points` reads it from the evaluations.
            Metric::EvalCapture => f64::NAN,
        }
    }
}

/// The x axis of a curve.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Axis {
    /// Training rounds (episodes).
    Rounds,
    /// Env steps collected.
    EnvSteps,
    /// Wall-clock seconds of training (over resumes).
    WallTime,
}

impl Axis {
    /// File-name suffix.
    pub fn slug(self) -> &'static str {
        match self {
            Axis::Rounds => "rounds",
            Axis::EnvSteps => "env_steps",
            Axis::WallTime => "wall_s",
        }
    }

    /// Axis label with unit.
    pub fn label(self) -> &'static str {
        match self {
            Axis::Rounds => "training round (episode)",
            Axis::EnvSteps => "environment steps",
            Axis::WallTime => "wall-clock seconds of training",
        }
    }
}

/// Trailing moving average over `window` points.
pub fn moving_average(values: &[f64], window: usize) -> Vec<f64> {
    let window = window.max(1);
    let mut out = Vec::with_capacity(values.len());
    let mut sum = 0.0;
    for (k, &v) in values.iter().enumerate() {
        sum += v;
        if k >= window {
            sum -= values[k - window];
        }
        out.push(sum / (k + 1).min(window) as f64);
    }
    out
}

/// One run's points (x, raw value, smoothed value).
pub fn run_points(run: &RunLog, metric: Metric, axis: Axis, window: usize) -> Vec<(f64, f64, f64)> {
    if metric == Metric::EvalCapture {
        return eval_points(run, axis);
    }
    let raw: Vec<f64> = run.rows.iter().map(|r| metric.of(r, run.evaders)).collect();
    let smooth = if metric.smoothed() {
        moving_average(&raw, window)
    } else {
        raw.clone()
    };
    run.rows
        .iter()
        .zip(raw.iter().zip(&smooth))
        .map(|(r, (&v, &s))| {
            let x = match axis {
                Axis::Rounds => r.episode as f64,
                Axis::EnvSteps => r.env_steps as f64,
                Axis::WallTime => r.wall_s,
            };
            (x, v, s)
        })
        .collect()
}

/// One run's periodic evaluations (x, capture rate, capture rate). A row from before
/// evaluations logged their wall time takes the time of the episode it followed.
fn eval_points(run: &RunLog, axis: Axis) -> Vec<(f64, f64, f64)> {
    run.evals
        .iter()
        .map(|e| {
            let x = match axis {
                Axis::Rounds => e.episode as f64,
                Axis::EnvSteps => e.env_steps as f64,
                Axis::WallTime => e.wall_s.unwrap_or_else(|| {
                    let k = run.rows.partition_point(|r| r.episode < e.episode);
                    run.rows[k.saturating_sub(1).min(run.rows.len() - 1)].wall_s
                }),
            };
            (x, e.capture_rate, e.capture_rate)
        })
        .collect()
}

/// Several runs' smoothed curves on a common grid of `points` x values over the range all
/// runs cover: (x, mean, min, max). A run's value at x is its last point at or before x.
pub fn combine(curves: &[Vec<(f64, f64, f64)>], points: usize) -> Vec<(f64, f64, f64, f64)> {
    let lo = curves
        .iter()
        .filter_map(|c| c.first().map(|p| p.0))
        .fold(f64::NEG_INFINITY, f64::max);
    let hi = curves
        .iter()
        .filter_map(|c| c.last().map(|p| p.0))
        .fold(f64::INFINITY, f64::min);
    if curves.is_empty() || lo.is_nan() || hi.is_nan() || lo > hi {
        return Vec::new();
    }
    let points = points.max(2);
    (0..points)
        .map(|k| {
            let x = lo + (hi - lo) * k as f64 / (points - 1) as f64;
            let values: Vec<f64> = curves
                .iter()
                .map(|c| {
                    let idx = c.partition_point(|p| p.0 <= x).saturating_sub(1);
                    c[idx].2
                })
                .collect();
            let mean = values.iter().sum::<f64>() / values.len() as f64;
            let min = values.iter().cloned().fold(f64::INFINITY, f64::min);
            let max = values.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
            (x, mean, min, max)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn moving_average_by_hand() {
        assert_eq!(moving_average(&[1.0, 3.0, 5.0, 7.0], 2), vec![1.0, 2.0, 4.0, 6.0]);
    }

    #[test]
    fn combine_takes_mean_and_spread_on_the_shared_range() {
        let a = vec![(0.0, 0.0, 1.0), (10.0, 0.0, 3.0)];
        let b = vec![(0.0, 0.0, 3.0), (5.0, 0.0, 5.0), (20.0, 0.0, 7.0)];
        let c = combine(&[a, b], 3);
        assert_eq!(
            c,
            vec![(0.0, 2.0, 1.0, 3.0), (5.0, 3.0, 1.0, 5.0), (10.0, 4.0, 3.0, 5.0)]
        );
    }
}
