//! What `pursuit report` evaluates, gathered from run folders: every run's trained pursuers
//! and the scripted and random baselines against each evader strategy, through the toolkit's
//! one evaluation, and the first run's replays (a success and a typical failure per
//! strategy). `pursuit-viz` draws the page; the binary only glues the two.

use crate::error::{LearnError, Result};
use crate::run::run_policy::{Member, RunPolicy};
use pursuit_sim::trajectory::{Record, TrajectoryWriter};
use pursuit_sim::{evaluate, Baseline, EvalPlan, EvalStats, Outcome, ScenarioConfig, StrategyChoice, Watch};
use std::path::PathBuf;
use std::sync::atomic::AtomicBool;

/// Episodes flown per strategy to pick the replays from.
pub const REPLAY_POOL: u64 = 40;

/// One row of the report's evaluation table.
#[derive(Debug, Clone)]
pub struct ReportRow {
    /// What rows are aggregated by: the algorithm, or the baseline's name.
    pub group: String,
    /// The run (`m3ddpg (seed 1, run DIR)`) or the baseline.
    pub policy: String,
    /// Its statistics against one strategy.
    pub stats: EvalStats,
}

/// Everything the report evaluates.
#[derive(Debug, Clone, Default)]
pub struct ReportEvaluation {
    /// Every run's rows, then the baselines' on the first run's scenario.
    pub rows: Vec<ReportRow>,
    /// The first run's replay pool per strategy, as trajectory JSON Lines.
    pub pools: Vec<(StrategyChoice, String)>,
    /// (caption, one episode's JSON Lines) of each replay picked from the pools.
    pub replays: Vec<(String, String)>,
    /// Runs that could not be evaluated, each a sentence naming the folder.
    pub missing: Vec<String>,
}

/// Evaluates the runs in `dirs` (best checkpoint when there is one) and `baselines`,
/// `episodes` episodes per strategy from `seed`; stops with an error between episodes once
/// `stop` is raised. A run that cannot be loaded is listed in `missing`, not fatal.
pub fn evaluate_runs(
    dirs: &[PathBuf],
    baselines: &[Baseline],
    episodes: u64,
    seed: u64,
    stop: &AtomicBool,
) -> Result<ReportEvaluation> {
    let mut report = ReportEvaluation::default();
    let mut trained: Vec<(String, String, RunPolicy)> = Vec::new();
    for dir in dirs {
        match RunPolicy::load(dir, Member::Learner, None) {
            Ok(run) => {
                let folder = dir
                    .file_name()
                    .map_or_else(|| dir.display().to_string(), |f| f.to_string_lossy().into_owned());
                let name = format!("{} (seed {}, run {folder})", run.meta.algorithm, run.meta.seed);
                trained.push((run.meta.algorithm.clone(), name, run));
            }
            Err(e) => report
                .missing
                .push(format!("evaluation of {}: {e}", dir.display())),
        }
    }
    for (group, name, run) in trained.iter_mut() {
        let plan = EvalPlan::new(episodes, seed).with_gamma(run.run.train.gamma);
        for strategy in StrategyChoice::ALL {
            let stats = evaluate_stopping(&run.run.scenario, strategy, &mut run.policy, plan, stop, None)?;
            report.rows.push(ReportRow {
                group: group.clone(),
                policy: name.clone(),
                stats,
            });
        }
    }
    let Some((_, name, first)) = trained.first_mut() else {
        return Ok(report);
    };
    let plan = EvalPlan::new(episodes, seed).with_gamma(first.run.train.gamma);
    let scenario = first.run.scenario.clone();
    for &baseline in baselines {
        // One policy across the four strategies: a random baseline's stream runs on.
        let mut policy = baseline.policy(seed);
        for strategy in StrategyChoice::ALL {
            let stats = evaluate_stopping(&scenario, strategy, policy.as_mut(), plan, stop, None)?;
            report.rows.push(ReportRow {
                group: baseline.name().to_string(),
                policy: baseline.name().to_string(),
                stats,
            });
        }
    }
    let plan = EvalPlan::new(REPLAY_POOL, seed).with_gamma(first.run.train.gamma);
    for strategy in StrategyChoice::ALL {
        let mut text = Vec::new();
        evaluate_stopping(
            &scenario,
            strategy,
            &mut first.policy,
            plan,
            stop,
            Some(&mut text),
        )?;
        let text = String::from_utf8(text).expect("trajectories are UTF-8 JSON");
        for (what, episode) in informative_episodes(&text) {
            let caption = format!("{name} vs {} evaders: {what}", strategy.name());
            report.replays.push((caption, episode));
        }
        report.pools.push((strategy, text));
    }
    Ok(report)
}

/// `evaluate`, stopping between episodes once `stop` is raised, writing the episodes into
/// `trajectories` when given.
fn evaluate_stopping(
    scenario: &ScenarioConfig,
    strategy: StrategyChoice,
    policy: &mut dyn pursuit_sim::Policy,
    plan: EvalPlan,
    stop: &AtomicBool,
    trajectories: Option<&mut Vec<u8>>,
) -> Result<EvalStats> {
    let mut watch = Watch {
        stop: Some(stop),
        writer: trajectories.map(TrajectoryWriter::new),
    };
    // A two-sided run's pursuers are reported against the scripted manoeuvres (the one-sided
    // game); cross-play against trained evaders is `pursuit crossplay`'s.
    let mut one_sided = scenario.clone();
    one_sided.evaders.policy = None;
    let stats = evaluate(&one_sided, strategy, policy, plan, &mut watch)?;
    if let Some(w) = watch.writer {
        w.finish().map_err(|e| LearnError::Episode(e.to_string()))?;
    }
    Ok(stats)
}

/// The episodes of a trajectory file, each as (outcome, its step lines, its own JSON Lines
/// text), in file order; lines after the last `end` are left out.
pub fn split_episodes(text: &str) -> Vec<(Outcome, usize, String)> {
    let mut episodes = Vec::new();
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
    episodes
}

/// From a trajectory file of several episodes, the first success and a typical failure (the
/// failure whose length is the median of the failures' lengths), each as its own JSON Lines
/// text with a label; an episode kind that did not occur is left out.
pub fn informative_episodes(text: &str) -> Vec<(String, String)> {
    let episodes = split_episodes(text);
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
