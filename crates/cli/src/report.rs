//! `pursuit report`: one self-contained HTML file with the training figures, the evaluation
//! table (every run and the scripted and random baselines against each evader strategy), the
//! configs and animated replays. The evaluation is `pursuit_learn::tools::run_report`'s, the page
//! `pursuit_viz::report`'s; this file reads the folders and writes the file. Anything
//! unreadable is listed in the report, not fatal.

use anyhow::{Context, Result};
use pursuit_learn::tools::run_report::evaluate_runs;
use pursuit_runs::atomic_file::AtomicFile;
use pursuit_viz::report::{render_html, EvalRow, Report};
use pursuit_viz::series::RunLog;
use std::io::Write;
use std::path::{Path, PathBuf};

/// The two-sided game's parts of a report, when given.
#[derive(Default)]
pub struct TwoSided<'a> {
    /// A cross-play table.
    pub crossplay: Option<pursuit_viz::report::CrossplayMatrix>,
    /// A league folder.
    pub league: Option<&'a Path>,
}

/// Builds the report of `runs` into `out` (figures also as files in `OUT.figures/`).
pub fn run(
    runs: &[PathBuf],
    out: &Path,
    episodes: u64,
    seed: u64,
    subtitle: &str,
    two_sided: TwoSided<'_>,
    baselines: &[pursuit_sim::Baseline],
) -> Result<()> {
    let TwoSided { crossplay, league } = two_sided;
    let mut report = Report {
        title: "pursuit: training report".to_string(),
        subtitle: subtitle.to_string(),
        crossplay,
        ..Report::default()
    };
    let mut logs = Vec::new();
    for dir in runs {
        match std::fs::read_to_string(dir.join("config.toml")) {
            Ok(text) => report.configs.push((dir.display().to_string(), text)),
            Err(e) => report
                .missing
                .push(format!("{}: {e}", dir.join("config.toml").display())),
        }
        match RunLog::read(dir) {
            Ok(log) => logs.push(log),
            Err(e) => report
                .missing
                .push(format!("training curves of {}: {e}", dir.display())),
        }
    }
    let figure_dir = out.with_extension("figures");
    if !logs.is_empty() {
        let files = pursuit_viz::curves::plot_runs(&logs, &figure_dir, &[])?;
        for file in files.iter().filter(|f| f.extension().is_some_and(|e| e == "svg")) {
            let svg =
                std::fs::read_to_string(file).with_context(|| format!("cannot read {}", file.display()))?;
            let caption = file
                .file_stem()
                .map_or(String::new(), |s| s.to_string_lossy().replace('_', " "));
            report.figures.push((caption, svg));
        }
    }
    let stop = crate::interrupt::flag()?;
    let evaluation = evaluate_runs(runs, baselines, episodes, seed, &stop)?;
    report.missing.extend(evaluation.missing);
    report.eval = evaluation
        .rows
        .into_iter()
        .map(|r| EvalRow {
            group: r.group,
            policy: r.policy,
            strategy: r.stats.strategy.name().to_string(),
            success_rate: r.stats.success_rate,
            capture_rate: r.stats.capture_rate,
            failure_rate: r.stats.failure_rate,
            mean_steps_to_success: r.stats.mean_steps_to_success,
        })
        .collect();
    if !evaluation.pools.is_empty() {
        std::fs::create_dir_all(&figure_dir)?;
        for (strategy, text) in &evaluation.pools {
            let path = figure_dir.join(format!("replay-{}.jsonl", strategy.name()));
            std::fs::write(&path, text).with_context(|| format!("cannot write {}", path.display()))?;
        }
    }
    report.replays = evaluation.replays;
    // The two-sided game's own replays: the league's meta-strategies against each other, or
    // else the first two-sided run's own pairing.
    let two_sided = league.map(Path::to_path_buf).or_else(|| {
        runs.iter()
            .find(|dir| {
                std::fs::read_to_string(dir.join("config.toml"))
                    .ok()
                    .and_then(|t| pursuit_runs::RunConfig::from_toml_str(&t).ok())
                    .is_some_and(|r| r.scenario.learned_evaders())
            })
            .cloned()
    });
    if let Some(source) = two_sided {
        std::fs::create_dir_all(&figure_dir)?;
        match two_sided_replays(&source, &figure_dir, seed) {
            Ok(replays) => report.replays.extend(replays),
            Err(e) => report
                .missing
                .push(format!("two-sided replays of {}: {e:#}", source.display())),
        }
    }
    if let Some(dir) = league {
        let state = pursuit_runs::league_file::LeagueState::read(dir)?;
        let rows = pursuit_runs::league_file::LeagueRow::read_all(dir).unwrap_or_default();
        report.league = Some((state, rows));
    }
    let mut file = AtomicFile::create(out)?;
    file.writer().write_all(render_html(&report).as_bytes())?;
    file.commit()?;
    println!("{}", out.display());
    Ok(())
}

/// Two episodes of `source`'s pursuers against its own learned evaders (a run's, or a
/// league's meta-strategies), written to `DIR/replay-two-sided.jsonl` and returned one
/// episode per replay.
fn two_sided_replays(source: &Path, figure_dir: &Path, seed: u64) -> Result<Vec<(String, String)>> {
    use pursuit_learn::tools::crossplay::EvaderTeam;
    use pursuit_learn::tools::evaluate::{eval_against_evaders, Pursuers};
    let path = figure_dir.join("replay-two-sided.jsonl");
    let pursuers = Pursuers::Run {
        dir: source.to_path_buf(),
        member: pursuit_learn::Member::Learner,
        which: None,
        other: None,
    };
    eval_against_evaders(pursuers, EvaderTeam::Run(source), 2, seed, Some(&path))?;
    let text = std::fs::read_to_string(&path).with_context(|| format!("cannot read {}", path.display()))?;
    let episodes = pursuit_learn::tools::run_report::split_episodes(&text);
    Ok(episodes
        .into_iter()
        .enumerate()
        .map(|(k, (outcome, steps, jsonl))| {
            (
                format!(
                    "two-sided: the pursuers of {} against its learned evaders, episode {k} ({}, {} steps)",
                    source.display(),
                    outcome.name(),
                    steps.saturating_sub(1)
                ),
                jsonl,
            )
        })
        .collect())
}
