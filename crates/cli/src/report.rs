//! `pursuit report`: one self-contained HTML file with the training figures, the evaluation
//! table (every run and the scripted and random baselines against each evader strategy), the
//! configs and animated replays. Anything unreadable is listed in the report, not fatal.

use crate::{eval::evaluate_into, output_file::AtomicFile};
use anyhow::{Context, Result};
use pursuit_learn::{ActorPolicy, Member, RunPolicy};
use pursuit_sim::trajectory::Record;
use pursuit_sim::{Baseline, EvalPlan, EvalStats, Outcome, ScenarioConfig, StrategyChoice};
use pursuit_viz::report::{render_html, EvalRow, Report};
use pursuit_viz::series::RunLog;
use std::io::Write;
use std::path::{Path, PathBuf};

fn row(group: &str, policy: &str, stats: &EvalStats) -> EvalRow {
    EvalRow {
        group: group.to_string(),
        policy: policy.to_string(),
        strategy: stats.strategy.name().to_string(),
        success_rate: stats.success_rate,
        capture_rate: stats.capture_rate,
        failure_rate: stats.failure_rate,
        mean_steps_to_success: stats.mean_steps_to_success,
    }
}

/// Episodes flown per strategy to pick the replays from.
const REPLAY_POOL: u64 = 40;

/// From a trajectory file of several episodes, the first success and a typical failure (the
/// failure whose length is the median of the failures' lengths), each as its own JSON Lines
/// text with a label; an episode kind that did not occur is left out.
pub fn informative_episodes(text: &str) -> Vec<(String, String)> {
    let mut episodes: Vec<(Outcome, usize, String)> = Vec::new();
    let mut current = String::new();
    let mut steps = 0usize;
    for line in text.lines() {
        current.push_str(line);
        current.push('\n');
        // The trajectory format's own types; a line they do not read is kept as text.
        match serde_json::from_str::<Record>(line) {
            Ok(Record::Step(_)) => steps += 1,
            Ok(Record::End(end)) => {
                episodes.push((end.outcome, steps, std::mem::take(&mut current)));
                steps = 0;
            }
            _ => {}
        }
    }
    let mut picked = Vec::new();
    if let Some(ep) = episodes.iter().find(|e| e.0 == Outcome::Success) {
        picked.push((format!("a success ({} steps)", ep.1 - 1), ep.2.clone()));
    }
    let mut failures: Vec<&(Outcome, usize, String)> =
        episodes.iter().filter(|e| e.0 == Outcome::Failure).collect();
    failures.sort_by_key(|e| e.1);
    if let Some(ep) = failures.get(failures.len() / 2) {
        picked.push((format!("a typical failure ({} steps)", ep.1 - 1), ep.2.clone()));
    }
    picked
}

/// Builds the report of `runs` into `out` (figures also as files in `OUT-figures/`).
pub fn run(runs: &[PathBuf], out: &Path, episodes: u64, seed: u64, subtitle: &str) -> Result<()> {
    let mut report = Report {
        title: "pursuit: training report".to_string(),
        subtitle: subtitle.to_string(),
        ..Report::default()
    };
    let mut logs = Vec::new();
    let mut trained: Vec<(String, String, ActorPolicy, ScenarioConfig, f64)> = Vec::new();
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
        match RunPolicy::load(dir, Member::Learner, None) {
            Ok(RunPolicy {
                policy, run, meta, ..
            }) => {
                let folder = dir
                    .file_name()
                    .map_or_else(|| dir.display().to_string(), |f| f.to_string_lossy().into_owned());
                let name = format!("{} (seed {}, run {folder})", meta.algorithm, meta.seed);
                trained.push((
                    meta.algorithm.clone(),
                    name,
                    policy,
                    run.scenario,
                    run.train.gamma,
                ));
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
    for (group, name, policy, scenario, gamma) in trained.iter_mut() {
        let plan = EvalPlan::new(episodes, seed).with_gamma(*gamma);
        for strategy in StrategyChoice::ALL {
            let stats = evaluate_into(scenario, strategy, policy, plan, None)?;
            report.eval.push(row(group, name, &stats));
        }
    }
    if let Some((_, _, _, scenario, gamma)) = trained.first() {
        let plan = EvalPlan::new(episodes, seed).with_gamma(*gamma);
        for baseline in [Baseline::Scripted, Baseline::Random] {
            let mut policy = baseline.policy(seed);
            for strategy in StrategyChoice::ALL {
                let stats = evaluate_into(scenario, strategy, policy.as_mut(), plan, None)?;
                report.eval.push(row(baseline.name(), baseline.name(), &stats));
            }
        }
    }
    if let Some((_, name, policy, scenario, gamma)) = trained.first_mut() {
        std::fs::create_dir_all(&figure_dir)?;
        let plan = EvalPlan::new(REPLAY_POOL, seed).with_gamma(*gamma);
        for strategy in StrategyChoice::ALL {
            let path = figure_dir.join(format!("replay-{}.jsonl", strategy.name()));
            evaluate_into(scenario, strategy, policy, plan, Some(&path))?;
            let text = std::fs::read_to_string(&path)?;
            for (what, episode) in informative_episodes(&text) {
                report
                    .replays
                    .push((format!("{name} vs {} evaders: {what}", strategy.name()), episode));
            }
        }
    }
    let mut file = AtomicFile::create(out)?;
    file.writer().write_all(render_html(&report).as_bytes())?;
    file.commit()?;
    println!("{}", out.display());
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::informative_episodes;

    fn episode(outcome: &str, steps: usize) -> String {
        let mut s = String::from("{\"kind\":\"header\"}\n");
        for t in 0..=steps {
            s.push_str(&format!("{{\"kind\":\"step\",\"t\":{t},\"agents\":[]}}\n"));
        }
        s.push_str(&format!(
            "{{\"kind\":\"end\",\"episode\":0,\"outcome\":\"{outcome}\",\"steps\":{steps}}}\n"
        ));
        s
    }

    #[test]
    fn replays_are_the_first_success_and_the_median_failure() {
        let text = [
            episode("failure", 3),
            episode("failure", 40),
            episode("success", 25),
            episode("failure", 12),
            episode("success", 9),
        ]
        .concat();
        let picked = informative_episodes(&text);
        assert_eq!(picked.len(), 2);
        assert_eq!(picked[0].0, "a success (25 steps)");
        assert_eq!(picked[0].1, episode("success", 25));
        assert_eq!(picked[1].0, "a typical failure (12 steps)");
        assert_eq!(picked[1].1, episode("failure", 12));
        assert!(informative_episodes(&episode("truncated", 5)).is_empty());
    }
}
