//! A run's checkpoints on disk: `checkpoint/` holds the networks and optimiser states
//! (`networks.safetensors`) and `meta.json` (format version, algorithm, progress, config,
//! random state). A new checkpoint is written into `checkpoint.partial/` and swapped in by
//! renames, so that a kill at any moment leaves the last good checkpoint readable
//! (`checkpoint/`, or `checkpoint.old/` mid-swap); the newest `train.checkpoint_keep` are
//! kept (`checkpoint.history/`), and the best periodic evaluation in `checkpoint/best/`.
//!
//! This is the layout and the metadata; what goes into `networks.safetensors` is the
//! learners' (`pursuit-learn`, which writes and reads the tensors through `save` and
//! [`find`]); `actor_file.rs` reads a run's actors from it without them.

use crate::atomic_file::write_atomically;
use crate::error::{Result, RunError};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The file of a checkpoint folder that holds its tensors.
pub const NETWORKS: &str = "networks.safetensors";
/// The file of a checkpoint folder that holds its [`CheckpointMeta`].
pub const META: &str = "meta.json";

/// The checkpoint format's version.
pub const FORMAT_VERSION: u32 = 2;

/// A ChaCha8 generator's position, enough to continue its stream exactly.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct RngState {
    /// The 32-byte seed, hex.
    pub seed: String,
    /// The stream number.
    pub stream: u64,
    /// The word position, decimal (a u128).
    pub word_pos: String,
}

impl RngState {
    /// The state of `rng`.
    pub fn of(rng: &ChaCha8Rng) -> Self {
        RngState {
            seed: rng.get_seed().iter().map(|b| format!("{b:02x}")).collect(),
            stream: rng.get_stream(),
            word_pos: rng.get_word_pos().to_string(),
        }
    }

    /// A generator at this state.
    pub fn restore(&self) -> Option<ChaCha8Rng> {
        use rand_chacha::rand_core::SeedableRng;
        if self.seed.len() != 64 {
            return None;
        }
        let mut seed = [0u8; 32];
        for (k, byte) in seed.iter_mut().enumerate() {
            *byte = u8::from_str_radix(&self.seed[2 * k..2 * k + 2], 16).ok()?;
        }
        let mut rng = ChaCha8Rng::from_seed(seed);
        rng.set_stream(self.stream);
        rng.set_word_pos(self.word_pos.parse().ok()?);
        Some(rng)
    }
}

/// `meta.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CheckpointMeta {
    /// [`FORMAT_VERSION`] of the writer.
    pub format_version: u32,
    /// The algorithm, as named on the command line (`maddpg`, `m3ddpg`, `pso-m3ddpg`).
    pub algorithm: String,
    /// Episodes finished.
    pub episode: u64,
    /// Env steps collected.
    pub env_steps: u64,
    /// Wall seconds spent so far.
    pub wall_s: f64,
    /// The run's seed.
    pub seed: u64,
    /// The resolved config file (scenario and training sections), TOML.
    pub config: String,
    /// Agents.
    pub agents: usize,
    /// Network sets: 1 when the agents share networks, else one per agent.
    pub nets: usize,
    /// Learner updates taken (they decide which update moves the actors).
    pub updates: u64,
    /// Actor layer widths.
    pub actor_widths: Vec<usize>,
    /// Critic layer widths.
    pub critic_widths: Vec<usize>,
    /// Adam step counts: per network set (actor, critic; a twin critic has the critic's).
    pub adam_steps: Vec<(u64, u64)>,
    /// Random state of the trainer.
    pub rng: RngState,
    /// The best periodic evaluation so far: (capture rate, mean global return).
    #[serde(default)]
    pub best_eval: Option<[f64; 2]>,
    /// Anything the algorithm keeps besides the learner (the PSO swarm's scalars).
    #[serde(default)]
    pub extra: serde_json::Value,
}

fn dir_of(run: &Path, suffix: &str) -> PathBuf {
    run.join(format!("checkpoint{suffix}"))
}

/// Writes a checkpoint of the run in `run`, replacing the previous one only once the new one
/// is complete: `write_networks` writes the tensors to the path it is given, then `meta`
/// goes beside them. The best checkpoint (`checkpoint/best/`) moves into the new folder
/// before the swap. The previous checkpoint moves to `checkpoint.history/episode-N/`, where
/// the newest `keep - 1` are kept. Files and the folders they are renamed in are synced, so
/// the swap survives a crash.
pub fn save<E: From<RunError>>(
    run: &Path,
    meta: &CheckpointMeta,
    keep: u64,
    write_networks: impl FnOnce(&Path) -> std::result::Result<(), E>,
) -> std::result::Result<(), E> {
    let (current, partial, old) = (dir_of(run, ""), dir_of(run, ".partial"), dir_of(run, ".old"));
    // A kill between the two renames below can leave the best inside the partial folder.
    if partial.join(BEST).exists() && current.exists() && !current.join(BEST).exists() {
        rename(&partial.join(BEST), &current.join(BEST))?;
    }
    write_folder(&partial, meta, write_networks)?;
    if current.join(BEST).exists() {
        rename(&current.join(BEST), &partial.join(BEST))?;
    }
    if old.exists() {
        retire(run, &old, keep)?;
    }
    if current.exists() {
        rename(&current, &old)?;
    }
    rename(&partial, &current)?;
    sync_dir(run)?;
    if old.exists() {
        retire(run, &old, keep)?;
    }
    Ok(())
}

/// The folder of older checkpoints.
pub const HISTORY: &str = "checkpoint.history";

/// Moves the replaced checkpoint `old` into the history (or deletes it when none is kept)
/// and prunes the history to its newest `keep - 1` folders.
fn retire(run: &Path, old: &Path, keep: u64) -> Result<()> {
    let history = run.join(HISTORY);
    let episode = std::fs::read_to_string(old.join("meta.json"))
        .ok()
        .and_then(|t| serde_json::from_str::<CheckpointMeta>(&t).ok())
        .map(|m| m.episode);
    match episode {
        Some(episode) if keep > 1 => {
            std::fs::create_dir_all(&history).map_err(|e| RunError::io(&history, e))?;
            let target = history.join(format!("episode-{episode:09}"));
            if target.exists() {
                std::fs::remove_dir_all(&target).map_err(|e| RunError::io(&target, e))?;
            }
            rename(old, &target)?;
            sync_dir(&history)?;
        }
        _ => std::fs::remove_dir_all(old).map_err(|e| RunError::io(old, e))?,
    }
    if history.exists() {
        let mut kept: Vec<PathBuf> = std::fs::read_dir(&history)
            .map_err(|e| RunError::io(&history, e))?
            .filter_map(|entry| entry.ok().map(|e| e.path()))
            .filter(|p| {
                p.file_name()
                    .is_some_and(|n| n.to_string_lossy().starts_with("episode-"))
            })
            .collect();
        kept.sort();
        let excess = kept.len().saturating_sub(keep.saturating_sub(1) as usize);
        for dir in &kept[..excess] {
            std::fs::remove_dir_all(dir).map_err(|e| RunError::io(dir, e))?;
        }
    }
    Ok(())
}

/// Syncs a folder, so that the renames inside it are on disk.
fn sync_dir(dir: &Path) -> Result<()> {
    std::fs::File::open(dir)
        .and_then(|d| d.sync_all())
        .map_err(|e| RunError::io(dir, e))
}

/// The best checkpoint's folder name inside `checkpoint/`.
pub const BEST: &str = "best";

/// Writes the best periodic evaluation so far as `checkpoint/best/`, through
/// `checkpoint/best.partial/` (the tensors by `write_networks`, as in [`save`]).
pub fn save_best<E: From<RunError>>(
    run: &Path,
    meta: &CheckpointMeta,
    write_networks: impl FnOnce(&Path) -> std::result::Result<(), E>,
) -> std::result::Result<(), E> {
    let current = dir_of(run, "");
    std::fs::create_dir_all(&current).map_err(|e| RunError::io(&current, e))?;
    let (best, partial) = (current.join(BEST), current.join("best.partial"));
    write_folder(&partial, meta, write_networks)?;
    if best.exists() {
        std::fs::remove_dir_all(&best).map_err(|e| RunError::io(&best, e))?;
    }
    rename(&partial, &best)?;
    Ok(sync_dir(&current)?)
}

fn rename(from: &Path, to: &Path) -> Result<()> {
    std::fs::rename(from, to).map_err(|e| RunError::io(from, e))
}

/// A checkpoint folder `dir` made anew: the tensors, then `meta.json`, both synced.
fn write_folder<E: From<RunError>>(
    dir: &Path,
    meta: &CheckpointMeta,
    write_networks: impl FnOnce(&Path) -> std::result::Result<(), E>,
) -> std::result::Result<(), E> {
    if dir.exists() {
        std::fs::remove_dir_all(dir).map_err(|e| RunError::io(dir, e))?;
    }
    std::fs::create_dir_all(dir).map_err(|e| RunError::io(dir, e))?;
    let networks = dir.join(NETWORKS);
    write_networks(&networks)?;
    std::fs::File::open(&networks)
        .and_then(|h| h.sync_all())
        .map_err(|e| RunError::io(&networks, e))?;
    let text = serde_json::to_string_pretty(meta).expect("meta serialises");
    write_atomically(&dir.join(META), text.as_bytes())?;
    Ok(())
}

/// Which checkpoint of a run to read.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Which {
    /// The last one written (`checkpoint/`).
    Last,
    /// The best periodic evaluation (`checkpoint/best/`).
    Best,
}

impl Which {
    /// Both, in the order the command line lists them.
    pub const ALL: [Which; 2] = [Which::Best, Which::Last];

    /// `last` or `best`.
    pub fn name(self) -> &'static str {
        match self {
            Which::Last => "last",
            Which::Best => "best",
        }
    }
}

impl std::str::FromStr for Which {
    type Err = String;

    fn from_str(s: &str) -> std::result::Result<Self, Self::Err> {
        Which::ALL
            .into_iter()
            .find(|w| w.name() == s)
            .ok_or_else(|| format!("unknown checkpoint `{s}`: expected best or last"))
    }
}

/// Whether the run in `run` has a best checkpoint.
pub fn has_best(run: &Path) -> bool {
    find(run, Which::Best).is_some()
}

/// The checkpoint an evaluation reads when none is named: the best periodic evaluation's
/// when the run has one, else the last.
pub fn default_which(run: &Path) -> Which {
    if has_best(run) {
        Which::Best
    } else {
        Which::Last
    }
}

/// The folder holding the run's last or best checkpoint (`checkpoint.old/` stands in for
/// `checkpoint/` when a kill hit between the renames of a save).
pub fn find(run: &Path, which: Which) -> Option<PathBuf> {
    let candidates = match which {
        Which::Last => vec![dir_of(run, ""), dir_of(run, ".old")],
        Which::Best => vec![
            dir_of(run, "").join(BEST),
            dir_of(run, ".old").join(BEST),
            dir_of(run, ".partial").join(BEST),
        ],
    };
    candidates
        .into_iter()
        .find(|d| d.join(META).exists() && d.join(NETWORKS).exists())
}

/// The metadata of the run's last or best checkpoint, and its folder, without its tensors.
pub fn read_meta(run: &Path, which: Which) -> Result<(CheckpointMeta, PathBuf)> {
    let what = match which {
        Which::Last => "no checkpoint/ folder with meta.json and networks.safetensors",
        Which::Best => "no checkpoint/best/ folder (the run made no periodic evaluation; train.eval_every = 0 or too few episodes)",
    };
    let dir = find(run, which).ok_or_else(|| RunError::checkpoint(run, what))?;
    let meta_path = dir.join(META);
    let text = std::fs::read_to_string(&meta_path).map_err(|e| RunError::io(&meta_path, e))?;
    let meta: CheckpointMeta = serde_json::from_str(&text)
        .map_err(|e| RunError::checkpoint(&meta_path, format!("unreadable metadata: {e}")))?;
    if meta.format_version != FORMAT_VERSION {
        return Err(RunError::checkpoint(
            &meta_path,
            format!(
                "format version {} is not the supported {FORMAT_VERSION}",
                meta.format_version
            ),
        ));
    }
    Ok((meta, dir))
}
