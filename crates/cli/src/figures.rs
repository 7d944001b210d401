//! `pursuit plot` and `pursuit render`: the paper's figures from run folders and
//! trajectory files.

use anyhow::{bail, Context, Result};
use pursuit_viz::curves::Reference;
use pursuit_viz::render::{read_trajectories, render_episode};
use pursuit_viz::series::RunLog;
use std::path::{Path, PathBuf};

/// Draws the training curves of `runs` into `out`, with `references` (`LABEL=RATE`) across
/// the capture figures, and prints the files written.
pub fn plot(runs: &[PathBuf], out: &Path, references: &[String]) -> Result<()> {
    let references = references
        .iter()
        .map(|r| parse_reference(r))
        .collect::<Result<Vec<_>>>()?;
    let logs = runs
        .iter()
        .map(|dir| RunLog::read(dir).with_context(|| format!("cannot plot the run in {}", dir.display())))
        .collect::<Result<Vec<_>>>()?;
    let mut presets: Vec<&str> = logs.iter().map(|l| l.preset.as_str()).collect();
    presets.sort();
    presets.dedup();
    if presets.len() > 1 {
        eprintln!(
            "note: these runs are of {} presets ({}); their curves share the axes, and their rates \
             are of different games",
            presets.len(),
            presets.join(", ")
        );
    }
    for file in pursuit_viz::curves::plot_runs(&logs, out, &references)? {
        println!("{}", file.display());
    }
    Ok(())
}

/// `LABEL=RATE`, the rate a number in [0, 1].
fn parse_reference(text: &str) -> Result<Reference> {
    let Some((label, value)) = text.split_once('=') else {
        bail!("--reference `{text}`: expected LABEL=RATE, e.g. interceptor=0.385");
    };
    let value: f64 = value
        .trim()
        .parse()
        .ok()
        .filter(|v: &f64| (0.0..=1.0).contains(v))
        .ok_or_else(|| {
            anyhow::anyhow!("--reference `{text}`: the rate must be a number in [0, 1], got `{value}`")
        })?;
    if label.trim().is_empty() {
        bail!("--reference `{text}`: the label is empty");
    }
    Ok(Reference {
        label: label.trim().to_string(),
        value,
    })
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
