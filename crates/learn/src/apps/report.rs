//! `pursuit report`'s page assembled: the training figures of every run, the evaluation table
//! (every run and the baselines asked for against each evader strategy, `run_report.rs`), the
//! configs, animated replays, and for the two-sided game a cross-play table, a league's payoff
//! and exploitability, and replays of the two teams against each other. The page itself is
//! `pursuit_viz::report`'s. Anything unreadable is listed in the report, not fatal.

use crate::apps::run_report::{evaluate_runs, split_episodes};
use crate::error::{LearnError, Result};
use crate::parts::crossplay::EvaderTeam;
use crate::parts::evaluate::{eval_against_evaders, Pursuers};
use crate::Member;
use pursuit_runs::atomic_file::AtomicFile;
use pursuit_runs::crossplay_file::CrossplayMatrix;
use pursuit_runs::folder_kind::{folder_kind, FolderKind};
use pursuit_runs::league_file::{LeagueRow, LeagueState};
use pursuit_sim::Baseline;
use pursuit_viz::report::{render_html, EvalRow, Report};
use pursuit_viz::series::RunLog;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

/// What a report shows.
pub struct ReportRequest<'a> {
    /// The run folders.
    pub runs: &'a [PathBuf],
    /// Evaluation episodes per row.
    pub episodes: u64,
    /// Evaluation seed.
    pub seed: u64,
    /// The line under the title.
    pub subtitle: &'a str,
    /// A cross-play table to show.
    pub crossplay: Option<CrossplayMatrix>,
    /// A league folder to show.
    pub league: Option<&'a Path>,
    /// The baselines evaluated beside the runs.
    pub baselines: &'a [Baseline],
}

/// The report of `request` written to `out` (whole or not at all), its figures also as files
/// in `figures/`; stops between evaluations when `stop` is raised.
pub fn write_report(
    request: &ReportRequest<'_>,
    out: &Path,
    figures: &Path,
    stop: &AtomicBool,
) -> Result<()> {
    let report = build(request, figures, stop)?;
    let mut file = AtomicFile::create(out)?;
    file.writer()
        .write_all(render_html(&report).as_bytes())
        .map_err(|e| LearnError::io(out, e))?;
    Ok(file.commit()?)
}

/// The report's contents, its figures written into `figures/`.
pub fn build(request: &ReportRequest<'_>, figures: &Path, stop: &AtomicBool) -> Result<Report> {
    for dir in request.runs {
        if folder_kind(dir)? == FolderKind::League {
            return Err(LearnError::Request(format!(
                "{} is a league folder: give it as --league (its members are runs: {}/init, ...)",
                dir.display(),
                dir.display()
            )));
        }
    }
    let mut report = Report {
        title: "pursuit: training report".to_string(),
        subtitle: request.subtitle.to_string(),
        crossplay: request.crossplay.clone(),
        ..Report::default()
    };
    let mut logs = Vec::new();
    for dir in request.runs {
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
    if !logs.is_empty() {
        let files = pursuit_viz::curves::plot_runs(&logs, figures, &[])?;
        for file in files.iter().filter(|f| f.extension().is_some_and(|e| e == "svg")) {
            let svg = std::fs::read_to_string(file).map_err(|e| LearnError::io(file, e))?;
            let caption = file
                .file_stem()
                .map_or(String::new(), |s| s.to_string_lossy().replace('_', " "));
            report.figures.push((caption, svg));
        }
    }
    let evaluation = evaluate_runs(
        request.runs,
        request.baselines,
        request.episodes,
        request.seed,
        stop,
    )?;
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
        std::fs::create_dir_all(figures).map_err(|e| LearnError::io(figures, e))?;
        for (strategy, text) in &evaluation.pools {
            let path = figures.join(format!("replay-{}.jsonl", strategy.name()));
            pursuit_runs::atomic_file::write_atomically(&path, text.as_bytes())?;
        }
    }
    report.replays = evaluation.replays;
    report.eval_note = format!(
        "Each row: {} episodes per strategy, evaluation seed {} (episode k is derive_seed({}, k), the same \
         for every policy); each run flies its best checkpoint (its best periodic evaluation), or its \
         last when it has none.",
        request.episodes, request.seed, request.seed
    );
    // The two-sided game's own replays: the league's meta-strategies against each other, or
    // else the first two-sided run's own pairing.
    let two_sided = request
        .league
        .map(Path::to_path_buf)
        .or_else(|| request.runs.iter().find(|dir| is_two_sided(dir)).cloned());
    if let Some(source) = two_sided {
        std::fs::create_dir_all(figures).map_err(|e| LearnError::io(figures, e))?;
        match two_sided_replays(&source, figures, request.seed) {
            Ok(replays) => report.replays.extend(replays),
            Err(e) => report
                .missing
                .push(format!("two-sided replays of {}: {e}", source.display())),
        }
    }
    if let Some(dir) = request.league {
        let state = LeagueState::read(dir)?;
        let rows = LeagueRow::read_all(dir).unwrap_or_default();
        report.league = Some((state, rows));
    }
    Ok(report)
}

/// Whether the run in `dir` trained both teams (its `config.toml` says so).
fn is_two_sided(dir: &Path) -> bool {
    std::fs::read_to_string(dir.join("config.toml"))
        .ok()
        .and_then(|t| pursuit_runs::RunConfig::from_toml_str(&t).ok())
        .is_some_and(|r| r.scenario.learned_evaders())
}

/// Two episodes of `source`'s pursuers against its own learned evaders (a run's, or a
/// league's meta-strategies), written to `DIR/replay-two-sided.jsonl` and returned one
/// episode per replay.
fn two_sided_replays(source: &Path, figures: &Path, seed: u64) -> Result<Vec<(String, String)>> {
    let path = figures.join("replay-two-sided.jsonl");
    let pursuers = Pursuers::Run {
        dir: source.to_path_buf(),
        member: Member::Learner,
        which: None,
        other: None,
    };
    eval_against_evaders(pursuers, EvaderTeam::Run(source), 2, seed, Some(&path))?;
    let text = std::fs::read_to_string(&path).map_err(|e| LearnError::io(&path, e))?;
    Ok(split_episodes(&text)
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
