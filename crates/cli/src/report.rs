//! `pursuit report`: one self-contained HTML file with the training figures, the evaluation
//! table (every run and the scripted and random baselines against each evader strategy), the
//! configs and animated replays. Anything unreadable is listed in the report, not fatal.

use crate::{baseline::baseline_policy, eval::evaluate, output_file::AtomicFile};
use anyhow::{Context, Result};
use pursuit_learn::ActorPolicy;
use pursuit_sim::{EvalStats, ScenarioConfig, StrategyChoice};
use pursuit_viz::report::{render_html, EvalRow, Report};
use pursuit_viz::series::RunLog;
use std::io::Write;
use std::path::{Path, PathBuf};

const STRATEGIES: [StrategyChoice; 4] = [
    StrategyChoice::Straight,
    StrategyChoice::Curve,
    StrategyChoice::Intelligent,
    StrategyChoice::Mix,
];

fn row(policy: &str, stats: &EvalStats) -> EvalRow {
    EvalRow {
        policy: policy.to_string(),
        strategy: stats.strategy.clone(),
        success_rate: stats.success_rate,
        capture_rate: stats.capture_rate,
        failure_rate: stats.failure_rate,
        mean_steps_to_success: stats.mean_steps_to_success,
    }
}

/// Builds the report of `runs` into `out` (figures also as files in `OUT-figures/`).
pub fn run(runs: &[PathBuf], out: &Path, episodes: u64, seed: u64, subtitle: &str) -> Result<()> {
    let mut report = Report {
        title: "pursuit: training report".to_string(),
        subtitle: subtitle.to_string(),
        ..Report::default()
    };
    let mut logs = Vec::new();
    let mut trained: Vec<(String, ActorPolicy, ScenarioConfig)> = Vec::new();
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
        match ActorPolicy::from_run_best_or_last(dir) {
            Ok((policy, config, meta, _)) => {
                let folder = dir
                    .file_name()
                    .map_or_else(|| dir.display().to_string(), |f| f.to_string_lossy().into_owned());
                let name = format!("{} (seed {}, run {folder})", meta.algorithm, meta.seed);
                trained.push((name, policy, config.scenario));
            }
            Err(e) => report
                .missing
                .push(format!("evaluation of {}: {e}", dir.display())),
        }
    }
    let figure_dir = out.with_extension("figures");
    if !logs.is_empty() {
        let files = pursuit_viz::curves::plot_runs(&logs, &figure_dir)?;
        for file in files.iter().filter(|f| f.extension().is_some_and(|e| e == "svg")) {
            let svg =
                std::fs::read_to_string(file).with_context(|| format!("cannot read {}", file.display()))?;
            let caption = file
                .file_stem()
                .map_or(String::new(), |s| s.to_string_lossy().replace('_', " "));
            report.figures.push((caption, svg));
        }
    }
    for (name, policy, scenario) in trained.iter_mut() {
        for strategy in STRATEGIES {
            let stats = evaluate(scenario.clone(), policy, strategy, episodes, seed, None)?;
            report.eval.push(row(name, &stats));
        }
    }
    let baseline_scenario = trained.first().map(|t| t.2.clone());
    if let Some(scenario) = &baseline_scenario {
        for name in ["scripted", "random"] {
            let mut policy = baseline_policy(name, seed)?;
            for strategy in STRATEGIES {
                let stats = evaluate(scenario.clone(), policy.as_mut(), strategy, episodes, seed, None)?;
                report.eval.push(row(name, &stats));
            }
        }
    }
    if let Some((name, policy, scenario)) = trained.first_mut() {
        std::fs::create_dir_all(&figure_dir)?;
        for strategy in STRATEGIES {
            let path = figure_dir.join(format!("replay-{}.jsonl", strategy.name()));
            evaluate(scenario.clone(), policy, strategy, 1, seed, Some(&path))?;
            let text = std::fs::read_to_string(&path)?;
            report
                .replays
                .push((format!("{name} vs {} evaders", strategy.name()), text));
        }
    }
    let mut file = AtomicFile::create(out)?;
    file.writer().write_all(render_html(&report).as_bytes())?;
    file.commit()?;
    println!("{}", out.display());
    Ok(())
}
