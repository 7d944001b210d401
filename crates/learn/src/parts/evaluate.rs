//! `pursuit eval`: a policy (a baseline, or a run's trained pursuers) against one evader
//! strategy or several, through the toolkit's one evaluation (`pursuit_sim::evaluate`),
//! optionally writing the episodes as trajectories and the lines as an evaluation file
//! (`RUN/eval.jsonl`); and the same pursuers against a run's trained evaders in the
//! two-sided game ([`eval_against_evaders`], one cross-play pairing).

use crate::error::{LearnError, Result};
use crate::parts::crossplay::{duel, duel_recorded, DuelLine, EvaderTeam, PursuerTeam};
use crate::run::checkpoint::Which;
use crate::run::run_policy::{Member, RunPolicy};
use pursuit_runs::atomic_file::AtomicFile;
use pursuit_runs::eval_file::write_eval_file;
use pursuit_runs::run_config::RunConfig;
use pursuit_sim::trajectory::TrajectoryWriter;
use pursuit_sim::{evaluate, Baseline, EvalPlan, EvalStats, Policy, ScenarioConfig, StrategyChoice, Watch};
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

/// Who flies the pursuers.
pub enum Pursuers {
    /// A baseline on a preset.
    Baseline {
        /// The preset (its scenario, and its `train.gamma` for the discounted return).
        run: RunConfig,
        /// The policy.
        baseline: Baseline,
    },
    /// A run's trained actors, on the run's own scenario or on another.
    Run {
        /// The run folder.
        dir: PathBuf,
        /// Whose actors.
        member: Member,
        /// Which checkpoint (`None`: the best when there is one).
        which: Option<Which>,
        /// Another preset with the run's team sizes, and the name errors give it.
        other: Option<(RunConfig, String)>,
    },
}

/// What an evaluation plays and writes besides its lines.
pub struct EvalRequest<'a> {
    /// The strategies, one line each.
    pub strategies: &'a [StrategyChoice],
    /// Episodes per strategy.
    pub episodes: u64,
    /// The evaluation's seed (the same episodes for every policy).
    pub seed: u64,
    /// Discount of `mean_discounted_return` (default: the preset's or the run's `train.gamma`).
    pub gamma: Option<f64>,
    /// A trajectory file (one strategy only).
    pub trajectories: Option<&'a Path>,
    /// A file that gets every line, replaced whole.
    pub out: Option<&'a Path>,
    /// Keep each line's per-episode captures (`EvalStats::episode_captures`), which the
    /// results tables' episode-resampling intervals read; else the lines are summaries.
    pub per_episode: bool,
}

/// The statistics per strategy, in order; stops at `stop` between episodes.
pub fn eval(pursuers: Pursuers, request: &EvalRequest<'_>, stop: &AtomicBool) -> Result<Vec<EvalStats>> {
    if request.episodes == 0 {
        return Err(LearnError::Request("--episodes must be at least 1, got 0".into()));
    }
    if request.trajectories.is_some() && request.strategies.len() > 1 {
        return Err(LearnError::Request(
            "--trajectories takes one strategy; it cannot be combined with --strategy all".into(),
        ));
    }
    // A baseline starts afresh for every strategy, so that several strategies give the lines
    // of one evaluation per strategy (the random policy's stream starts at the same point).
    let (mut scenario, gamma, baseline, mut trained) = match pursuers {
        Pursuers::Baseline { run, baseline } => (run.scenario, run.train.gamma, Some(baseline), None),
        Pursuers::Run {
            dir,
            member,
            which,
            other,
        } => {
            let mut trained = RunPolicy::load(&dir, member, which)?;
            let scenario = trained.scenario(other.as_ref().map(|(r, name)| (&r.scenario, name.as_str())))?;
            // Flown on another config, a run's returns are discounted as that config's baselines
            // are (its train.gamma), so that the two can be compared.
            let gamma = other
                .as_ref()
                .map_or(trained.run.train.gamma, |(r, _)| r.train.gamma);
            (scenario, gamma, None, Some(trained.policy))
        }
    };
    // A two-sided scenario's pursuers against the scripted manoeuvres: the one-sided game.
    scenario.evaders.policy = None;
    let plan = EvalPlan::new(request.episodes, request.seed).with_gamma(request.gamma.unwrap_or(gamma));
    let mut rows = Vec::with_capacity(request.strategies.len());
    for &strategy in request.strategies {
        let mut fresh: Box<dyn Policy>;
        let policy: &mut dyn Policy = match (&mut trained, baseline) {
            (Some(actors), _) => actors,
            (None, Some(baseline)) => {
                fresh = baseline.policy(request.seed);
                fresh.as_mut()
            }
            (None, None) => unreachable!("a baseline or a run"),
        };
        let row = evaluate_into(&scenario, strategy, policy, plan, request.trajectories, stop)?;
        rows.push(if request.per_episode { row } else { row.summary() });
    }
    if let Some(out) = request.out {
        write_eval_file(out, &rows)?;
    }
    Ok(rows)
}

/// `pursuit_sim::evaluate`, stopping at `stop` between episodes and, with `trajectories`,
/// writing every episode there (atomically: an interrupted evaluation leaves no file).
pub fn evaluate_into(
    scenario: &ScenarioConfig,
    strategy: StrategyChoice,
    policy: &mut dyn Policy,
    plan: EvalPlan,
    trajectories: Option<&Path>,
    stop: &AtomicBool,
) -> Result<EvalStats> {
    let mut output = trajectories.map(AtomicFile::create).transpose()?;
    let mut watch = Watch {
        stop: Some(stop),
        writer: output.as_mut().map(|o| TrajectoryWriter::new(o.writer())),
    };
    let stats = evaluate(scenario, strategy, policy, plan, &mut watch)?;
    if let Some(w) = watch.writer {
        w.finish()
            .map_err(|e| LearnError::io(trajectories.expect("a writer has a file"), e))?;
    }
    if let Some(o) = output {
        o.commit()?;
    }
    Ok(stats)
}

/// The pursuers against an evader side (a two-sided run's or a league's trained evaders, or
/// the scripted flee evader) in the two-sided game (one cross-play pairing): on the baseline's
/// preset (made two-sided), the pursuers' run's or league's own scenario, or the other preset
/// given with the run. With `trajectories`, the episodes are written there (whole or not at
/// all).
pub fn eval_against_evaders(
    pursuers: Pursuers,
    evaders: EvaderTeam<'_>,
    episodes: u64,
    seed: u64,
    trajectories: Option<&Path>,
) -> Result<DuelLine> {
    if episodes == 0 {
        return Err(LearnError::Request("--episodes must be at least 1, got 0".into()));
    }
    let team = match &pursuers {
        Pursuers::Baseline { run, baseline } => PursuerTeam::Baseline {
            scenario: run.scenario.clone(),
            baseline: *baseline,
        },
        Pursuers::Run {
            dir, which, other, ..
        } => PursuerTeam::Run {
            dir,
            which: *which,
            scenario: other.as_ref().map(|(r, _)| r.scenario.clone()),
        },
    };
    let Some(path) = trajectories else {
        return duel(team, evaders, episodes, seed);
    };
    let mut file = AtomicFile::create(path)?;
    let line = duel_recorded(
        team,
        evaders,
        episodes,
        seed,
        Some(TrajectoryWriter::new(file.writer())),
    )?;
    file.commit()?;
    Ok(line)
}

#[cfg(test)]
mod tests {
    use super::*;
    use pursuit_runs::eval_file::read_eval_file;

    fn request<'a>(
        strategies: &'a [StrategyChoice],
        out: Option<&'a Path>,
        traj: Option<&'a Path>,
    ) -> EvalRequest<'a> {
        EvalRequest {
            strategies,
            episodes: 3,
            seed: 5,
            gamma: None,
            trajectories: traj,
            out,
            per_episode: false,
        }
    }

    fn interceptor() -> Pursuers {
        Pursuers::Baseline {
            run: RunConfig::from_toml_str("").unwrap(),
            baseline: Baseline::Scripted,
        }
    }

    #[test]
    fn a_baseline_gives_the_one_evaluation_per_strategy_and_writes_the_file() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("eval.jsonl");
        let stop = AtomicBool::new(false);
        let rows = eval(
            interceptor(),
            &request(&StrategyChoice::ALL, Some(&out), None),
            &stop,
        )
        .unwrap();
        assert_eq!(rows.len(), 4);
        let run = RunConfig::from_toml_str("").unwrap();
        for (row, strategy) in rows.iter().zip(StrategyChoice::ALL) {
            let plan = EvalPlan::new(3, 5).with_gamma(run.train.gamma);
            let direct = evaluate(
                &run.scenario,
                strategy,
                &mut pursuit_sim::ScriptedInterceptor,
                plan,
                &mut (),
            )
            .unwrap();
            assert_eq!(row.capture_rate, direct.capture_rate);
            assert_eq!(row.mean_return, direct.mean_return);
        }
        let written = read_eval_file(&out).unwrap();
        assert_eq!(written.len(), 4);
        assert_eq!(written[3].strategy, StrategyChoice::Mix);
    }

    #[test]
    fn bad_requests_are_refused_before_playing() {
        let dir = tempfile::tempdir().unwrap();
        let traj = dir.path().join("t.jsonl");
        let stop = AtomicBool::new(false);
        let err = eval(
            interceptor(),
            &request(&StrategyChoice::ALL, None, Some(&traj)),
            &stop,
        )
        .unwrap_err();
        assert!(err.to_string().contains("--trajectories"), "{err}");
        assert!(!traj.exists());
        let mut zero = request(&[StrategyChoice::Mix], None, None);
        zero.episodes = 0;
        assert!(eval(interceptor(), &zero, &stop)
            .unwrap_err()
            .to_string()
            .contains("got 0"));
    }

    #[test]
    fn trajectories_are_written_whole() {
        let dir = tempfile::tempdir().unwrap();
        let traj = dir.path().join("t.jsonl");
        let stop = AtomicBool::new(false);
        eval(
            interceptor(),
            &request(&[StrategyChoice::Curve], None, Some(&traj)),
            &stop,
        )
        .unwrap();
        let text = std::fs::read_to_string(&traj).unwrap();
        assert_eq!(
            text.lines().filter(|l| l.contains("\"kind\":\"end\"")).count(),
            3,
            "three episodes end"
        );
        assert!(!dir.path().join("t.jsonl.partial").exists());
    }
}
