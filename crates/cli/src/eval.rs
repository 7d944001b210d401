//! `pursuit eval`: a policy (a baseline, or a run's trained pursuers) against one evader
//! strategy or all four, through the toolkit's one evaluation (`pursuit_sim::evaluate`); one
//! JSON line per strategy, optionally also into a file (`RUN/eval.jsonl`). With `--evaders
//! RUN`, the pursuers play that run's trained evaders in the two-sided game instead
//! (`pursuit_sim::evaluate_duel`, cross-play).

use crate::{output_file::AtomicFile, scenario_file};
use anyhow::{bail, Context, Result};
use pursuit_learn::run::checkpoint::Which;
use pursuit_learn::tools::crossplay::{CrossPlay, PursuerSide};
use pursuit_learn::{ActorPolicy, Member, RunPolicy};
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

/// One cross-play line: who played whom, and the two-sided game's statistics.
#[derive(serde::Serialize)]
pub struct DuelLine {
    /// The pursuer side: a run folder or a baseline's name.
    pub pursuers: String,
    /// The evaders' run folder.
    pub evaders: String,
    /// The statistics.
    #[serde(flatten)]
    pub stats: pursuit_sim::DuelStats,
}

/// `pursuit eval --evaders RUN_B`: the pursuer side against RUN_B's trained evaders in the
/// two-sided game, on `--config` (a baseline's; made two-sided) or the pursuers' run's own
/// scenario, else RUN_B's. Both sides must fit the scenario's team sizes.
pub fn run_duel(pursuers: Pursuers<'_>, evaders_dir: &Path, episodes: u64, seed: u64) -> Result<DuelLine> {
    let (evader_team, evader_run, _) = ActorPolicy::team_from_run(
        evaders_dir,
        1,
        pursuit_learn::run::checkpoint::default_which(evaders_dir),
    )
    .with_context(|| format!("cannot load the evaders of {}", evaders_dir.display()))?;
    let (side, mut scenario, name) = match pursuers {
        Pursuers::Baseline {
            config,
            overrides,
            baseline,
        } => {
            let file = scenario_file::load_with(config, overrides)?;
            let policy = baseline.policy(seed);
            (
                PursuerSide::Baseline(policy),
                file.scenario,
                baseline.name().to_string(),
            )
        }
        Pursuers::Run {
            dir, which, config, ..
        } => {
            let which = which.unwrap_or_else(|| pursuit_learn::run::checkpoint::default_which(dir));
            let (team, run, _) = ActorPolicy::team_from_run(dir, 0, which)
                .with_context(|| format!("cannot load the pursuers of {}", dir.display()))?;
            let scenario = match config {
                Some(path) => scenario_file::load(path)?.scenario,
                None => run.scenario,
            };
            (PursuerSide::Learned(team), scenario, dir.display().to_string())
        }
    };
    scenario.evaders.policy = Some(pursuit_sim::SidePolicy::Learned);
    let width = scenario.joint_observation_dim();
    let own = &evader_run.scenario;
    if (scenario.n_pursuers(), scenario.n_evaders()) != (own.n_pursuers(), own.n_evaders())
        || evader_team.obs_dim() != width
    {
        bail!(
            "the evaders of {} were trained with {} pursuers and {} evaders; this scenario has {} and {}",
            evaders_dir.display(),
            own.n_pursuers(),
            own.n_evaders(),
            scenario.n_pursuers(),
            scenario.n_evaders()
        );
    }
    if let PursuerSide::Learned(team) = &side {
        if team.obs_dim() != width || team.agents() != scenario.n_pursuers() {
            bail!(
                "the pursuers' actors do not fit this scenario's team sizes ({} pursuers)",
                scenario.n_pursuers()
            );
        }
    }
    let (n, od) = (scenario.n_pursuers(), scenario.observation_dim());
    let mut play = CrossPlay::new(side, evader_team, n, width, od);
    let stats = pursuit_sim::evaluate_duel(&scenario, &mut play, EvalPlan::new(episodes, seed))?;
    Ok(DuelLine {
        pursuers: name,
        evaders: evaders_dir.display().to_string(),
        stats,
    })
}
