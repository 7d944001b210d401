//! `pursuit plot` and `pursuit render`: the paper's figures from run folders and
//! trajectory files.

use anyhow::{bail, Context, Result};
use pursuit_viz::render::{read_trajectories, render_episode};
use pursuit_viz::series::RunLog;
use std::path::{Path, PathBuf};

/// Draws the training curves of `runs` into `out` and prints the files written.
pub fn plot(runs: &[PathBuf], out: &Path) -> Result<()> {
    let logs = runs
        .iter()
        .map(|dir| RunLog::read(dir).with_context(|| format!("cannot plot the run in {}", dir.display())))
        .collect::<Result<Vec<_>>>()?;
    for file in pursuit_viz::curves::plot_runs(&logs, out)? {
        println!("{}", file.display());
    }
    Ok(())
}

/// Draws episode `episode` (or every episode) of a trajectory file into `out`.
pub fn render(trajectories: &Path, episode: Option<u64>, out: &Path) -> Result<()> {
    let episodes = read_trajectories(trajectories)?;
    let chosen: Vec<_> = episodes
        .iter()
        .filter(|e| episode.is_none_or(|k| e.episode == k))
        .collect();
    if chosen.is_empty() {
        match episode {
            Some(k) => bail!(
                "{} has no episode {k} (it holds {})",
                trajectories.display(),
                episodes.len()
            ),
            None => bail!("{} holds no episode", trajectories.display()),
        }
    }
    for ep in chosen {
        for file in render_episode(ep, out)? {
            println!("{}", file.display());
        }
    }
    Ok(())
}
