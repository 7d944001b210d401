//! `pursuit eval`: a policy (a baseline, or a run's trained pursuers) against one evader
//! strategy or all four, through the toolkit's one evaluation (`pursuit_sim::evaluate`); one
//! JSON line per strategy, optionally also into a file (`RUN/eval.jsonl`). With `--evaders
//! RUN`, the pursuers play that run's trained evaders in the two-sided game instead
//! (`pursuit_sim::evaluate_duel`, cross-play).

use crate::{output_file::AtomicFile, scenario_file};
use anyhow::{bail, Context, Result};
use pursuit_learn::run::checkpoint::Which;
use pursuit_learn::tools::crossplay::{duel, DuelLine, PursuerTeam};
use pursuit_learn::{Member, RunPolicy};
use pursuit_runs::eval_file::write_eval_file;
use pursuit_sim::trajectory::TrajectoryWriter;
use pursuit_sim::{evaluate, Baseline, EvalPlan, EvalStats, Policy, ScenarioConfig, StrategyChoice, Watch};
use std::path::Path;

/// Who flies the pursuers.
pub enum Pursuers<'a> {
    /// A baseline on a config file with `--set` overrides.
    Baseline {
        /// The config file.
        config: &'a Path,
        /// `--set KEY=VALUE` overrides.
        overrides: &'a [String],
        /// The policy.
        baseline: Baseline,
    },
    /// A run's trained actors, on the run's own scenario or on `config`.
    Run {
        /// The run folder.
        dir: &'a Path,
        /// Whose actors.
        member: Member,
        /// Which checkpoint (`None`: the best when there is one).
        which: Option<Which>,
        /// Another scenario with the run's team sizes.
        config: Option<&'a Path>,
    },
}

/// What `eval` plays and writes besides its lines.
pub struct EvalRequest<'a> {
    /// The strategies, one line each.
    pub strategies: &'a [StrategyChoice],
    /// Episodes per strategy.
    pub episodes: u64,
    /// The evaluation's seed (the same episodes for every policy).
    pub seed: u64,
    /// Discount of `mean_discounted_return` (default: the config's `train.gamma`).
    pub gamma: Option<f64>,
    /// A trajectory file (one strategy only).
    pub trajectories: Option<&'a Path>,
    /// A file that gets every line, replaced whole.
    pub out: Option<&'a Path>,
}

/// Runs `pursuit eval`: the statistics per strategy, in order.
pub fn run(pursuers: Pursuers<'_>, request: &EvalRequest<'_>) -> Result<Vec<EvalStats>> {
    if request.trajectories.is_some() && request.strategies.len() > 1 {
        bail!("--trajectories takes one strategy; it cannot be combined with --strategy all");
    }
    // A baseline starts afresh for every strategy, so that `--strategy all` gives the lines
    // of one `eval` per strategy (the random policy's stream starts at the same point).
    let (scenario, gamma, baseline, mut trained) = match pursuers {
        Pursuers::Baseline {
            config,
            overrides,
            baseline,
        } => {
            let mut file = scenario_file::load_with(config, overrides)?;
            // A two-sided scenario's baseline against the scripted manoeuvres: the one-sided game.
            file.scenario.evaders.policy = None;
            (file.scenario, file.train.gamma, Some(baseline), None)
        }
        Pursuers::Run {
            dir,
            member,
            which,
            config,
        } => {
            let trained = RunPolicy::load(dir, member, which)
                .with_context(|| format!("cannot load the run in {}", dir.display()))?;
            let other = config.map(scenario_file::load).transpose()?;
            let name = config.map(|p| p.display().to_string()).unwrap_or_default();
            let mut scenario = trained.scenario(other.as_ref().map(|f| (&f.scenario, name.as_str())))?;
            // A two-sided run's pursuers against the scripted manoeuvres: the one-sided game.
            scenario.evaders.policy = None;
            (scenario, trained.run.train.gamma, None, Some(trained.policy))
        }
    };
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
        rows.push(evaluate_into(
            &scenario,
            strategy,
            policy,
            plan,
            request.trajectories,
        )?);
    }
    if let Some(out) = request.out {
        write_eval_file(out, &rows)?;
    }
    Ok(rows)
}

/// `pursuit_sim::evaluate`, stopping at Ctrl-C between episodes and, with `trajectories`,
/// writing every episode there (atomically: an interrupted evaluation leaves no file).
pub fn evaluate_into(
    scenario: &ScenarioConfig,
    strategy: StrategyChoice,
    policy: &mut dyn Policy,
    plan: EvalPlan,
    trajectories: Option<&Path>,
) -> Result<EvalStats> {
    let mut output = trajectories.map(AtomicFile::create).transpose()?;
    let stop = crate::interrupt::flag()?;
    let mut watch = Watch {
        stop: Some(&stop),
        writer: output.as_mut().map(|o| TrajectoryWriter::new(o.writer())),
    };
    let stats = evaluate(scenario, strategy, policy, plan, &mut watch)?;
    if let Some(w) = watch.writer {
        w.finish()?;
    }
    if let Some(o) = output {
        o.commit()?;
    }
    Ok(stats)
}

/// `pursuit eval --evaders RUN_B`: the pursuer side against RUN_B's trained evaders in the
/// two-sided game (`pursuit_learn::tools::crossplay::duel`), on `--config` (a baseline's;
/// made two-sided) or the pursuers' run's own scenario.
pub fn run_duel(pursuers: Pursuers<'_>, evaders_dir: &Path, episodes: u64, seed: u64) -> Result<DuelLine> {
    let team = match pursuers {
        Pursuers::Baseline {
            config,
            overrides,
            baseline,
        } => PursuerTeam::Baseline {
            scenario: scenario_file::load_with(config, overrides)?.scenario,
            baseline,
        },
        Pursuers::Run {
            dir, which, config, ..
        } => PursuerTeam::Run {
            dir,
            which,
            scenario: config.map(scenario_file::load).transpose()?.map(|f| f.scenario),
        },
    };
    duel(team, evaders_dir, episodes, seed)
        .with_context(|| format!("cannot play the evaders of {}", evaders_dir.display()))
}
