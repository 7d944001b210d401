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

/// Builds the report of `runs` into `out` (figures also as files in `OUT.figures/`).
pub fn run(
    runs: &[PathBuf],
    out: &Path,
    episodes: u64,
    seed: u64,
    subtitle: &str,
    crossplay: Option<pursuit_viz::report::CrossplayMatrix>,
    baselines: &[pursuit_sim::Baseline],
) -> Result<()> {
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
    let mut file = AtomicFile::create(out)?;
    file.writer().write_all(render_html(&report).as_bytes())?;
    file.commit()?;
    println!("{}", out.display());
    Ok(())
}
