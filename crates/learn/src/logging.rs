//! Per-episode training logs: `episodes.jsonl` and `episodes.csv`, one row per episode, each
//! row flushed as it is written so that a killed run keeps everything up to its last episode.

use crate::error::{LearnError, Result};
use serde::{Deserialize, Serialize};
use std::fs::File;
use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};

/// One episode of training.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EpisodeRow {
    /// Episode index, from 0.
    pub episode: u64,
    /// Env steps collected so far (all environments, this episode included).
    pub env_steps: u64,
    /// Mean over pursuers of their individual episode return (Fig. 16).
    pub mean_reward: f64,
    /// Sum over pursuers of their episode returns, the global reward (Fig. 16).
    pub global_reward: f64,
    /// Evaders captured in the episode.
    pub captures: u32,
    /// `success`, `failure` or `truncated`.
    pub outcome: String,
    /// Mean over all weights and biases of pursuer 0's actor (Fig. 15).
    pub weight_mean: f64,
    /// Variance over all weights and biases of pursuer 0's actor (Fig. 15).
    pub weight_var: f64,
    /// Mean critic loss of the updates since the previous row (null before the first update).
    pub critic_loss: Option<f64>,
    /// Mean actor loss of the updates since the previous row.
    pub actor_loss: Option<f64>,
    /// Mean critic estimate Q(x, a) over the minibatches since the previous row (in scaled
    /// reward units), to hold against measured returns.
    #[serde(default)]
    pub q_mean: Option<f64>,
    /// Seconds since the run started (accumulated over resumes).
    pub wall_s: f64,
    /// Which policy flew the episode: `learner` or, in PSO runs, `member-K`.
    pub source: String,
}

const CSV_HEADER: &str =
    "episode,env_steps,mean_reward,global_reward,captures,outcome,weight_mean,weight_var,critic_loss,actor_loss,q_mean,wall_s,source";

impl EpisodeRow {
    fn csv_line(&self) -> String {
        let opt = |v: Option<f64>| v.map_or(String::new(), |x| x.to_string());
        format!(
            "{},{},{},{},{},{},{},{},{},{},{},{},{}",
            self.episode,
            self.env_steps,
            self.mean_reward,
            self.global_reward,
            self.captures,
            self.outcome,
            self.weight_mean,
            self.weight_var,
            opt(self.critic_loss),
            opt(self.actor_loss),
            opt(self.q_mean),
            self.wall_s,
            self.source
        )
    }
}

/// Appends rows to both log files of a run folder.
pub struct EpisodeLog {
    jsonl: File,
    csv: File,
    jsonl_path: PathBuf,
}

impl EpisodeLog {
    /// Starts fresh logs in `dir`.
    pub fn create(dir: &Path) -> Result<Self> {
        let jsonl_path = dir.join("episodes.jsonl");
        let csv_path = dir.join("episodes.csv");
        let jsonl = File::create(&jsonl_path).map_err(|e| LearnError::io(&jsonl_path, e))?;
        let mut csv = File::create(&csv_path).map_err(|e| LearnError::io(&csv_path, e))?;
        writeln!(csv, "{CSV_HEADER}").map_err(|e| LearnError::io(&csv_path, e))?;
        Ok(EpisodeLog {
            jsonl,
            csv,
            jsonl_path,
        })
    }

    /// Reopens the logs of `dir` for a resumed run, keeping only the rows of the first
    /// `episodes` episodes (later ones are flown again after the checkpoint).
    pub fn resume(dir: &Path, episodes: u64) -> Result<Self> {
        let kept: Vec<EpisodeRow> = read_rows(&dir.join("episodes.jsonl"))?
            .into_iter()
            .filter(|r| r.episode < episodes)
            .collect();
        let mut log = EpisodeLog::create(dir)?;
        for row in &kept {
            log.append(row)?;
        }
        Ok(log)
    }

    /// Writes one row to both files and flushes them.
    pub fn append(&mut self, row: &EpisodeRow) -> Result<()> {
        let line = serde_json::to_string(row).expect("rows serialise");
        writeln!(self.jsonl, "{line}").map_err(|e| LearnError::io(&self.jsonl_path, e))?;
        writeln!(self.csv, "{}", row.csv_line()).map_err(|e| LearnError::io(&self.jsonl_path, e))?;
        self.jsonl
            .flush()
            .map_err(|e| LearnError::io(&self.jsonl_path, e))?;
        self.csv.flush().map_err(|e| LearnError::io(&self.jsonl_path, e))
    }
}

/// Reads `episodes.jsonl`; a malformed line is an error naming the file and line.
pub fn read_rows(path: &Path) -> Result<Vec<EpisodeRow>> {
    read_jsonl(path)
}

/// Reads a JSON Lines file of `T`, skipping blank lines; a malformed line is an error naming
/// the file and the line number.
pub fn read_jsonl<T: serde::de::DeserializeOwned>(path: &Path) -> Result<Vec<T>> {
    let file = File::open(path).map_err(|e| LearnError::io(path, e))?;
    let mut rows = Vec::new();
    for (k, line) in BufReader::new(file).lines().enumerate() {
        let line = line.map_err(|e| LearnError::io(path, e))?;
        if line.trim().is_empty() {
            continue;
        }
        let row = serde_json::from_str(&line).map_err(|e| {
            LearnError::io(
                path,
                std::io::Error::new(std::io::ErrorKind::InvalidData, format!("line {}: {e}", k + 1)),
            )
        })?;
        rows.push(row);
    }
    Ok(rows)
}

/// One generation of a PSO-M3DDPG run (`generations.jsonl`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GenerationRow {
    /// Generation index, from 0.
    pub generation: u64,
    /// Training episodes (rounds) finished after this generation.
    pub episodes: u64,
    /// Env steps collected so far.
    pub env_steps: u64,
    /// Best fitness (global return) of this generation's members.
    pub fitness_best: f64,
    /// Mean fitness of this generation's members.
    pub fitness_mean: f64,
    /// Worst fitness of this generation's members.
    pub fitness_worst: f64,
    /// Mean global return of the learner's own noisy episodes in this generation (SPEC 7,
    /// step 5); null when it flew none.
    pub learner_return: Option<f64>,
    /// The member that held the learner's copy during this generation (null in the first).
    #[serde(default)]
    pub learner_member: Option<usize>,
    /// Whether that member ended the generation among the elites.
    #[serde(default)]
    pub learner_elite: Option<bool>,
    /// Fraction of generations so far in which the copied-in learner ended among the elites.
    #[serde(default)]
    pub learner_elite_rate: Option<f64>,
    /// The member whose (unexpired) personal best is the swarm's best.
    pub global_best_member: usize,
    /// The swarm's best fitness among unexpired personal bests.
    pub global_best_fitness: Option<f64>,
    /// Mean PSO velocity norm over the members after the step.
    pub velocity_norm: f64,
    /// The elites of this generation, best first.
    pub elites: Vec<usize>,
    /// The member replaced by the learner's actors.
    pub replaced_member: usize,
}

/// Appends rows to `generations.jsonl`.
pub struct GenerationLog {
    file: File,
    path: PathBuf,
}

impl GenerationLog {
    /// Starts a fresh `generations.jsonl` in `dir`.
    pub fn create(dir: &Path) -> Result<Self> {
        let path = dir.join("generations.jsonl");
        let file = File::create(&path).map_err(|e| LearnError::io(&path, e))?;
        Ok(GenerationLog { file, path })
    }

    /// Reopens it for a resumed run, keeping the first `generations` rows.
    pub fn resume(dir: &Path, generations: u64) -> Result<Self> {
        let kept: Vec<GenerationRow> = read_jsonl::<GenerationRow>(&dir.join("generations.jsonl"))?
            .into_iter()
            .filter(|r| r.generation < generations)
            .collect();
        let mut log = GenerationLog::create(dir)?;
        for row in &kept {
            log.append(row)?;
        }
        Ok(log)
    }

    /// Writes one row and flushes.
    pub fn append(&mut self, row: &GenerationRow) -> Result<()> {
        let line = serde_json::to_string(row).expect("rows serialise");
        writeln!(self.file, "{line}").map_err(|e| LearnError::io(&self.path, e))?;
        self.file.flush().map_err(|e| LearnError::io(&self.path, e))
    }
}

/// One periodic evaluation of the learner's deterministic actors (`evals.jsonl`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EvalRow {
    /// Training episodes finished when it ran.
    pub episode: u64,
    /// Env steps collected by then.
    pub env_steps: u64,
    /// Evaluation episodes flown.
    pub episodes: u64,
    /// Mean fraction of evaders captured.
    pub capture_rate: f64,
    /// Fraction of episodes with every evader captured.
    pub success_rate: f64,
    /// Mean global return.
    pub mean_return: f64,
    /// Whether this evaluation became `checkpoint/best`.
    pub best: bool,
}

/// Appends rows to `evals.jsonl`.
pub struct EvalLog {
    file: File,
    path: PathBuf,
}

impl EvalLog {
    /// Starts a fresh `evals.jsonl` in `dir`.
    pub fn create(dir: &Path) -> Result<Self> {
        let path = dir.join("evals.jsonl");
        let file = File::create(&path).map_err(|e| LearnError::io(&path, e))?;
        Ok(EvalLog { file, path })
    }

    /// Reopens it for a resumed run, keeping the rows made up to `episodes` episodes.
    pub fn resume(dir: &Path, episodes: u64) -> Result<Self> {
        let path = dir.join("evals.jsonl");
        let kept: Vec<EvalRow> = if path.exists() {
            read_jsonl::<EvalRow>(&path)?
                .into_iter()
                .filter(|r| r.episode <= episodes)
                .collect()
        } else {
            Vec::new()
        };
        let mut log = EvalLog::create(dir)?;
        for row in &kept {
            log.append(row)?;
        }
        Ok(log)
    }

    /// Writes one row and flushes.
    pub fn append(&mut self, row: &EvalRow) -> Result<()> {
        let line = serde_json::to_string(row).expect("rows serialise");
        writeln!(self.file, "{line}").map_err(|e| LearnError::io(&self.path, e))?;
        self.file.flush().map_err(|e| LearnError::io(&self.path, e))
    }
}
