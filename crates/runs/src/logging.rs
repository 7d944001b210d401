//! The run folder's logs: `episodes.jsonl` and `episodes.csv` (one row per episode),
//! `generations.jsonl` and `evals.jsonl`. They survive a kill at any moment:
//!
//! * rows are only ever appended, each flushed as it is written;
//! * a resumed run keeps the rows up to its checkpoint and cuts the file after them with one
//!   `set_len` (the kept rows are never rewritten), dropping the rows flown after the
//!   checkpoint and a torn last line, if the kill left one;
//! * readers ignore a torn last line (no newline, not parseable) and name the file and line of
//!   any other bad line;
//! * NaN and infinities are written as the strings `"NaN"`, `"inf"`, `"-inf"` and read back.

use crate::error::{Result, RunError};
use pursuit_sim::Outcome;
use serde::{Deserialize, Serialize};
use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Serde for f64 fields that may hold NaN or an infinity, which JSON cannot spell: they are
/// written as strings and read back from strings (or from the `null` older logs wrote).
pub mod number {
    use serde::{de, Deserialize, Deserializer, Serializer};

    /// Writes a finite value as a number, NaN and infinities as `"NaN"`, `"inf"`, `"-inf"`.
    pub fn serialize<S: Serializer>(value: &f64, s: S) -> Result<S::Ok, S::Error> {
        if value.is_finite() {
            s.serialize_f64(*value)
        } else if value.is_nan() {
            s.serialize_str("NaN")
        } else if *value > 0.0 {
            s.serialize_str("inf")
        } else {
            s.serialize_str("-inf")
        }
    }

    #[derive(Deserialize)]
    #[serde(untagged)]
    enum Written {
        Number(f64),
        Text(String),
        Null(()),
    }

    fn read<E: de::Error>(w: Written) -> Result<f64, E> {
        match w {
            Written::Number(x) => Ok(x),
            Written::Null(()) => Ok(f64::NAN),
            Written::Text(t) => match t.as_str() {
                "NaN" => Ok(f64::NAN),
                "inf" => Ok(f64::INFINITY),
                "-inf" => Ok(f64::NEG_INFINITY),
                other => Err(E::custom(format!("`{other}` is not a number"))),
            },
        }
    }

    /// Reads what `serialize` wrote.
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        read(Written::deserialize(d)?)
    }

    /// The same for `Option<f64>`: `null` is `None`.
    pub mod option {
        use super::*;

        /// Writes `None` as `null`, a value as `number::serialize` does.
        pub fn serialize<S: Serializer>(value: &Option<f64>, s: S) -> Result<S::Ok, S::Error> {
            match value {
                None => s.serialize_none(),
                Some(x) => super::serialize(x, s),
            }
        }

        /// Reads what `serialize` wrote.
        pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<f64>, D::Error> {
            match Option::<Written>::deserialize(d)? {
                None | Some(Written::Null(())) => Ok(None),
                Some(w) => read(w).map(Some),
            }
        }
    }
}

/// A log file that is only appended to, flushed row by row.
struct AppendFile {
    file: File,
    path: PathBuf,
}

impl AppendFile {
    /// A new, empty file (an existing one is replaced: a fresh run).
    fn create(path: PathBuf) -> Result<Self> {
        let file = File::create(&path).map_err(|e| RunError::io(&path, e))?;
        Ok(AppendFile { file, path })
    }

    /// Opens `path` for a resumed run: keeps its leading complete lines while `keep` accepts
    /// them (blank lines are kept and passed over), cuts the file after the last one kept, and
    /// appends from there. Returns the kept lines (without newlines). A missing file is empty.
    fn resume(
        path: PathBuf,
        mut keep: impl FnMut(usize, &str) -> Result<bool>,
    ) -> Result<(Self, Vec<String>)> {
        let bytes = match std::fs::read(&path) {
            Ok(b) => b,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Vec::new(),
            Err(e) => return Err(RunError::io(&path, e)),
        };
        let (mut kept_end, mut kept) = (0usize, Vec::new());
        let mut start = 0usize;
        // Only newline-terminated lines count: a torn last line is dropped with the rest.
        while let Some(offset) = bytes[start..].iter().position(|&b| b == b'\n') {
            let end = start + offset;
            let line = String::from_utf8_lossy(&bytes[start..end]).into_owned();
            if !line.trim().is_empty() {
                if !keep(kept.len(), &line)? {
                    break;
                }
                kept.push(line);
            }
            start = end + 1;
            kept_end = start;
        }
        let file = OpenOptions::new()
            .create(true)
            .append(true)
            .open(&path)
            .map_err(|e| RunError::io(&path, e))?;
        file.set_len(kept_end as u64)
            .map_err(|e| RunError::io(&path, e))?;
        Ok((AppendFile { file, path }, kept))
    }

    /// Forces the file's contents to disk.
    fn sync(&self) -> Result<()> {
        self.file.sync_all().map_err(|e| RunError::io(&self.path, e))
    }

    /// Appends one line and flushes it to the operating system.
    fn line(&mut self, text: &str) -> Result<()> {
        let mut buffer = String::with_capacity(text.len() + 1);
        buffer.push_str(text);
        buffer.push('\n');
        // One write per line: a kill tears at most this line.
        self.file
            .write_all(buffer.as_bytes())
            .and_then(|()| self.file.flush())
            .map_err(|e| RunError::io(&self.path, e))
    }
}

/// Parses one kept JSONL line, naming the file and line number when it does not parse.
fn parse_line<T: serde::de::DeserializeOwned>(path: &Path, number: usize, line: &str) -> Result<T> {
    serde_json::from_str(line).map_err(|e| {
        RunError::io(
            path,
            std::io::Error::new(std::io::ErrorKind::InvalidData, format!("line {number}: {e}")),
        )
    })
}

/// One episode of training.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EpisodeRow {
    /// Episode index, from 0.
    pub episode: u64,
    /// Env steps collected so far (all environments, this episode included).
    pub env_steps: u64,
    /// Mean over pursuers of their individual episode return (Fig. 16).
    #[serde(with = "number")]
    pub mean_reward: f64,
    /// Sum over pursuers of their episode returns, the global reward (Fig. 16).
    #[serde(with = "number")]
    pub global_reward: f64,
    /// Evaders captured in the episode.
    pub captures: u32,
    /// `success`, `failure` or `truncated`.
    pub outcome: Outcome,
    /// Mean over all weights and biases of pursuer 0's actor (Fig. 15).
    #[serde(with = "number")]
    pub weight_mean: f64,
    /// Variance over all weights and biases of pursuer 0's actor (Fig. 15).
    #[serde(with = "number")]
    pub weight_var: f64,
    /// Mean critic loss of the updates since the previous row (null before the first update).
    #[serde(default, with = "number::option")]
    pub critic_loss: Option<f64>,
    /// Mean actor loss of the updates since the previous row.
    #[serde(default, with = "number::option")]
    pub actor_loss: Option<f64>,
    /// Mean critic estimate Q(x, a) over the minibatches since the previous row (in scaled
    /// reward units), to hold against measured returns.
    #[serde(default, with = "number::option")]
    pub q_mean: Option<f64>,
    /// Seconds since the run started (accumulated over resumes).
    #[serde(with = "number")]
    pub wall_s: f64,
    /// Which policy flew the episode: `learner` or, in PSO runs, `member-K`.
    pub source: String,
    /// The two-sided game only: mean over evaders of their episode return (`mean_reward`
    /// and `global_reward` are then the pursuers').
    #[serde(default, skip_serializing_if = "Option::is_none", with = "number::option")]
    pub evader_mean_reward: Option<f64>,
    /// The two-sided game only: evaders the wall caught in the episode (`captures` counts
    /// the pursuers' captures).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub exits: Option<u32>,
}

const CSV_HEADER: &str =
    "episode,env_steps,mean_reward,global_reward,captures,outcome,weight_mean,weight_var,critic_loss,actor_loss,q_mean,wall_s,source";
/// The two-sided game's extra columns, after `CSV_HEADER`'s.
const CSV_TWO_SIDED: &str = ",evader_mean_reward,exits";

impl EpisodeRow {
    fn csv_line(&self) -> String {
        let opt = |v: Option<f64>| v.map_or(String::new(), |x| x.to_string());
        let two_sided = match (self.evader_mean_reward, self.exits) {
            (Some(r), exits) => format!(",{r},{}", exits.unwrap_or(0)),
            (None, _) => String::new(),
        };
        format!(
            "{},{},{},{},{},{},{},{},{},{},{},{},{}{two_sided}",
            self.episode,
            self.env_steps,
            self.mean_reward,
            self.global_reward,
            self.captures,
            self.outcome.name(),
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

fn header(two_sided: bool) -> String {
    if two_sided {
        format!("{CSV_HEADER}{CSV_TWO_SIDED}")
    } else {
        CSV_HEADER.to_string()
    }
}

/// Appends rows to both episode logs of a run folder.
pub struct EpisodeLog {
    jsonl: AppendFile,
    csv: AppendFile,
}

impl EpisodeLog {
    /// Starts fresh logs in `dir`.
    pub fn create(dir: &Path) -> Result<Self> {
        Self::create_for(dir, false)
    }

    /// Starts fresh logs in `dir`, with the two-sided game's columns when `two_sided`.
    pub fn create_for(dir: &Path, two_sided: bool) -> Result<Self> {
        let jsonl = AppendFile::create(dir.join("episodes.jsonl"))?;
        let mut csv = AppendFile::create(dir.join("episodes.csv"))?;
        csv.line(&header(two_sided))?;
        Ok(EpisodeLog { jsonl, csv })
    }

    /// Reopens the logs of `dir` for a run resumed from the checkpoint after `episodes`
    /// episodes: the rows of those episodes stay, the later ones (flown again) and a torn last
    /// line are cut off. A CSV row the kill prevented is written again from its JSONL row.
    pub fn resume(dir: &Path, episodes: u64) -> Result<Self> {
        let path = dir.join("episodes.jsonl");
        let mut rows: Vec<EpisodeRow> = Vec::new();
        let (jsonl, _) = AppendFile::resume(path.clone(), |k, line| {
            let row: EpisodeRow = parse_line(&path, k + 1, line)?;
            let keep = row.episode < episodes;
            if keep {
                rows.push(row);
            }
            Ok(keep)
        })?;
        let (mut csv, kept) = AppendFile::resume(dir.join("episodes.csv"), |k, _| Ok(k <= rows.len()))?;
        if kept.is_empty() {
            csv.line(&header(rows.iter().any(|r| r.evader_mean_reward.is_some())))?;
        }
        for row in rows.iter().skip(kept.len().saturating_sub(1)) {
            csv.line(&row.csv_line())?;
        }
        Ok(EpisodeLog { jsonl, csv })
    }

    /// Forces both files to disk (at each checkpoint).
    pub fn sync(&self) -> Result<()> {
        self.jsonl.sync()?;
        self.csv.sync()
    }

    /// Writes one row to both files and flushes them.
    pub fn append(&mut self, row: &EpisodeRow) -> Result<()> {
        self.jsonl
            .line(&serde_json::to_string(row).expect("rows serialise"))?;
        self.csv.line(&row.csv_line())
    }
}

/// Reads `episodes.jsonl`; a malformed line is an error naming the file and line.
pub fn read_rows(path: &Path) -> Result<Vec<EpisodeRow>> {
    read_jsonl(path)
}

/// Reads a JSON Lines file of `T`, skipping blank lines and a torn last line (one a kill cut
/// short: no newline, not parseable); any other malformed line is an error naming the file
/// and the line number.
pub fn read_jsonl<T: serde::de::DeserializeOwned>(path: &Path) -> Result<Vec<T>> {
    Ok(read_jsonl_numbered(path)?
        .into_iter()
        .map(|(_, row)| row)
        .collect())
}

/// `read_jsonl` with each row's line number (from 1), for readers whose own checks name lines.
pub fn read_jsonl_numbered<T: serde::de::DeserializeOwned>(path: &Path) -> Result<Vec<(usize, T)>> {
    let text = std::fs::read_to_string(path).map_err(|e| RunError::io(path, e))?;
    let torn_tail = !text.is_empty() && !text.ends_with('\n');
    let lines: Vec<&str> = text.lines().collect();
    let mut rows = Vec::new();
    for (k, line) in lines.iter().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        match parse_line(path, k + 1, line) {
            Ok(row) => rows.push((k + 1, row)),
            Err(_) if torn_tail && k + 1 == lines.len() => break,
            Err(e) => return Err(e),
        }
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
    #[serde(with = "number")]
    pub fitness_best: f64,
    /// Mean fitness of this generation's members.
    #[serde(with = "number")]
    pub fitness_mean: f64,
    /// Worst fitness of this generation's members.
    #[serde(with = "number")]
    pub fitness_worst: f64,
    /// Mean global return of the learner's own noisy episodes in this generation (docs/model.md §7,
    /// step 5); null when it flew none.
    #[serde(default, with = "number::option")]
    pub learner_return: Option<f64>,
    /// The member that held the learner's copy during this generation (null in the first).
    #[serde(default)]
    pub learner_member: Option<usize>,
    /// Whether that member ended the generation among the elites.
    #[serde(default)]
    pub learner_elite: Option<bool>,
    /// Fraction of generations so far in which the copied-in learner ended among the elites.
    #[serde(default, with = "number::option")]
    pub learner_elite_rate: Option<f64>,
    /// The member whose (unexpired) personal best is the swarm's best.
    pub global_best_member: usize,
    /// The swarm's best fitness among unexpired personal bests.
    #[serde(default, with = "number::option")]
    pub global_best_fitness: Option<f64>,
    /// Mean PSO velocity norm over the members after the step.
    #[serde(with = "number")]
    pub velocity_norm: f64,
    /// The elites of this generation, best first.
    pub elites: Vec<usize>,
    /// The member replaced by the learner's actors.
    pub replaced_member: usize,
}

/// Appends rows to `generations.jsonl`.
pub struct GenerationLog {
    file: AppendFile,
}

impl GenerationLog {
    /// Starts a fresh `generations.jsonl` in `dir`.
    pub fn create(dir: &Path) -> Result<Self> {
        Ok(GenerationLog {
            file: AppendFile::create(dir.join("generations.jsonl"))?,
        })
    }

    /// Reopens it for a resumed run, keeping the first `generations` rows.
    pub fn resume(dir: &Path, generations: u64) -> Result<Self> {
        let path = dir.join("generations.jsonl");
        let (file, _) = AppendFile::resume(path.clone(), |k, line| {
            let row: GenerationRow = parse_line(&path, k + 1, line)?;
            Ok(row.generation < generations)
        })?;
        Ok(GenerationLog { file })
    }

    /// Forces the file to disk (at each checkpoint).
    pub fn sync(&self) -> Result<()> {
        self.file.sync()
    }

    /// Writes one row and flushes.
    pub fn append(&mut self, row: &GenerationRow) -> Result<()> {
        self.file
            .line(&serde_json::to_string(row).expect("rows serialise"))
    }
}

/// One MAPPO update (`updates.jsonl`): what the PPO step on one rollout measured.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct UpdateRow {
    /// Updates before this one (0 for the first).
    pub update: u64,
    /// Training episodes finished by then.
    pub episode: u64,
    /// Env steps collected by then.
    pub env_steps: u64,
    /// The clipped surrogate loss (null while only the value function learns).
    #[serde(default, with = "number::option")]
    pub policy_loss: Option<f64>,
    /// The anchor term, weight included (null when it is off or the actor did not move).
    #[serde(default, with = "number::option")]
    pub anchor_loss: Option<f64>,
    /// Half the squared error of the value function.
    #[serde(with = "number")]
    pub value_loss: f64,
    /// Mean value prediction over the rollout.
    #[serde(with = "number")]
    pub value_mean: f64,
    /// Mean of (ratio - 1) - ln ratio, an estimate of the update's KL divergence.
    #[serde(with = "number")]
    pub approx_kl: f64,
    /// Fraction of samples whose ratio left the clip range.
    #[serde(with = "number")]
    pub clip_fraction: f64,
    /// The policy's entropy per agent (nats).
    #[serde(with = "number")]
    pub entropy: f64,
    /// Wall seconds of training by then (over resumes).
    #[serde(with = "number")]
    pub wall_s: f64,
}

/// Appends rows to `updates.jsonl`.
pub struct UpdateLog {
    file: AppendFile,
}

impl UpdateLog {
    /// Starts a fresh `updates.jsonl` in `dir`.
    pub fn create(dir: &Path) -> Result<Self> {
        Ok(UpdateLog {
            file: AppendFile::create(dir.join("updates.jsonl"))?,
        })
    }

    /// Reopens it for a run resumed after `updates` updates, keeping their rows.
    pub fn resume(dir: &Path, updates: u64) -> Result<Self> {
        let path = dir.join("updates.jsonl");
        let (file, _) = AppendFile::resume(path.clone(), |k, line| {
            let row: UpdateRow = parse_line(&path, k + 1, line)?;
            Ok(row.update < updates)
        })?;
        Ok(UpdateLog { file })
    }

    /// Forces the file to disk (at each checkpoint).
    pub fn sync(&self) -> Result<()> {
        self.file.sync()
    }

    /// Writes one row and flushes.
    pub fn append(&mut self, row: &UpdateRow) -> Result<()> {
        self.file
            .line(&serde_json::to_string(row).expect("rows serialise"))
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
    #[serde(with = "number")]
    pub capture_rate: f64,
    /// Fraction of episodes with every evader captured.
    #[serde(with = "number")]
    pub success_rate: f64,
    /// Mean global return.
    #[serde(with = "number")]
    pub mean_return: f64,
    /// Whether this evaluation became `checkpoint/best`.
    pub best: bool,
    /// Wall seconds of training by then (over resumes; absent in runs made before it was
    /// logged).
    #[serde(default, skip_serializing_if = "Option::is_none", with = "number::option")]
    pub wall_s: Option<f64>,
}

/// Appends rows to `evals.jsonl`.
pub struct EvalLog {
    file: AppendFile,
}

impl EvalLog {
    /// Starts a fresh `evals.jsonl` in `dir`.
    pub fn create(dir: &Path) -> Result<Self> {
        Ok(EvalLog {
            file: AppendFile::create(dir.join("evals.jsonl"))?,
        })
    }

    /// Reopens it for a resumed run, keeping the rows made up to `episodes` episodes.
    pub fn resume(dir: &Path, episodes: u64) -> Result<Self> {
        let path = dir.join("evals.jsonl");
        let (file, _) = AppendFile::resume(path.clone(), |k, line| {
            let row: EvalRow = parse_line(&path, k + 1, line)?;
            Ok(row.episode <= episodes)
        })?;
        Ok(EvalLog { file })
    }

    /// Forces the file to disk (at each checkpoint).
    pub fn sync(&self) -> Result<()> {
        self.file.sync()
    }

    /// Writes one row and flushes.
    pub fn append(&mut self, row: &EvalRow) -> Result<()> {
        self.file
            .line(&serde_json::to_string(row).expect("rows serialise"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(episode: u64, critic_loss: Option<f64>, mean_reward: f64) -> EpisodeRow {
        EpisodeRow {
            episode,
            env_steps: 10 * (episode + 1),
            mean_reward,
            global_reward: 4.0 * mean_reward,
            captures: 1,
            outcome: Outcome::Failure,
            weight_mean: 0.0,
            weight_var: 1.0,
            critic_loss,
            actor_loss: None,
            q_mean: Some(f64::NEG_INFINITY),
            wall_s: 0.5,
            source: "learner".into(),
            evader_mean_reward: None,
            exits: None,
        }
    }

    #[test]
    fn non_finite_numbers_round_trip_through_a_log() {
        let dir = tempfile::tempdir().unwrap();
        let mut log = EpisodeLog::create(dir.path()).unwrap();
        let rows = [row(0, Some(f64::NAN), f64::INFINITY), row(1, None, -2.5)];
        for r in &rows {
            log.append(r).unwrap();
        }
        let text = std::fs::read_to_string(dir.path().join("episodes.jsonl")).unwrap();
        assert!(
            text.contains(r#""critic_loss":"NaN""#) && text.contains(r#""mean_reward":"inf""#),
            "{text}"
        );
        assert!(text.contains(r#""q_mean":"-inf""#), "{text}");
        let back = read_rows(&dir.path().join("episodes.jsonl")).unwrap();
        assert!(back[0].critic_loss.unwrap().is_nan());
        assert_eq!(back[0].mean_reward, f64::INFINITY);
        assert_eq!(back[1], rows[1]);
        // Older logs wrote NaN as null.
        let old = text.replace(r#""mean_reward":"inf""#, r#""mean_reward":null"#);
        let row0: EpisodeRow = serde_json::from_str(old.lines().next().unwrap()).unwrap();
        assert!(row0.mean_reward.is_nan());
    }

    #[test]
    fn resume_cuts_rows_after_the_checkpoint_and_a_torn_line_and_keeps_the_rest() {
        let dir = tempfile::tempdir().unwrap();
        let mut log = EpisodeLog::create(dir.path()).unwrap();
        for k in 0..5 {
            log.append(&row(k, Some(k as f64), 1.0)).unwrap();
        }
        drop(log);
        let jsonl = dir.path().join("episodes.jsonl");
        let csv = dir.path().join("episodes.csv");
        // A kill mid-write: half a row at the end of the JSONL; the CSV lost its last row.
        let mut f = OpenOptions::new().append(true).open(&jsonl).unwrap();
        f.write_all(br#"{"episode":5,"env_st"#).unwrap();
        let csv_text = std::fs::read_to_string(&csv).unwrap();
        let short: Vec<&str> = csv_text.lines().take(1 + 4).collect();
        std::fs::write(&csv, short.join("\n") + "\n").unwrap();
        // Readers skip the torn line.
        assert_eq!(read_rows(&jsonl).unwrap().len(), 5);

        // Resuming from the checkpoint after 5 episodes keeps rows 0-4, drops the torn line.
        let mut log = EpisodeLog::resume(dir.path(), 5).unwrap();
        log.append(&row(5, None, 2.0)).unwrap();
        let episodes: Vec<u64> = read_rows(&jsonl).unwrap().iter().map(|r| r.episode).collect();
        assert_eq!(episodes, vec![0, 1, 2, 3, 4, 5]);
        let csv_rows: Vec<String> = std::fs::read_to_string(&csv)
            .unwrap()
            .lines()
            .map(String::from)
            .collect();
        assert_eq!(csv_rows[0], CSV_HEADER);
        let csv_episodes: Vec<&str> = csv_rows[1..]
            .iter()
            .map(|l| l.split(',').next().unwrap())
            .collect();
        assert_eq!(csv_episodes, vec!["0", "1", "2", "3", "4", "5"]);
        drop(log);

        // Resuming from an earlier checkpoint (episode 3) cuts rows 3-5 in both files.
        let log = EpisodeLog::resume(dir.path(), 3).unwrap();
        drop(log);
        assert_eq!(read_rows(&jsonl).unwrap().len(), 3);
        assert_eq!(std::fs::read_to_string(&csv).unwrap().lines().count(), 1 + 3);
    }

    #[test]
    fn a_bad_line_in_the_middle_is_an_error_naming_file_and_line() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("episodes.jsonl");
        let good = serde_json::to_string(&row(0, None, 1.0)).unwrap();
        std::fs::write(&path, format!("{good}\n{{not json}}\n{good}\n")).unwrap();
        let msg = read_rows(&path).unwrap_err().to_string();
        assert!(msg.contains("episodes.jsonl") && msg.contains("line 2"), "{msg}");
        let msg = EpisodeLog::resume(dir.path(), 9).err().unwrap().to_string();
        assert!(msg.contains("line 2"), "{msg}");
        // The refused resume left the file as it was.
        assert_eq!(std::fs::read_to_string(&path).unwrap().lines().count(), 3);
    }
}
