//! Cross-play in the two-sided game (docs/model.md §9): any pursuer side (a run's trained
//! pursuers, or a baseline such as the scripted interceptor) against any run's trained
//! evaders, as one `pursuit_sim::JointPolicy` for `pursuit_sim::evaluate_duel`: one pairing
//! ([`duel`], with the checks that both sides fit the scenario's team sizes), and the matrix
//! of every pairing of a set of runs ([`crossplay_matrix`]).

use crate::error::{LearnError, Result};
use crate::run::checkpoint::{self, Which};
use crate::run::policy::ActorPolicy;
use crate::run::run_policy::{Member, RunPolicy};
use pursuit_runs::crossplay_file::{mean_interval, CrossplayGroup, CrossplayMatrix};
use pursuit_runs::identity::RunIdentity;
use pursuit_runs::run_config::RunConfig;
use pursuit_sim::{
    evaluate, Baseline, DuelStats, EvalPlan, JointPolicy, Policy, ScenarioConfig, SidePolicy, StateView,
    StrategyChoice, Watch,
};
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

/// Who flies the pursuers in a cross-play pairing.
pub enum PursuerSide {
    /// A run's trained pursuers (they read the joint layout's rows).
    Learned(ActorPolicy),
    /// A baseline (it reads the pursuers' own observations, without the padding).
    Baseline(Box<dyn Policy>),
}

/// A pursuer side and a trained evader side moving one two-sided episode.
pub struct CrossPlay {
    pursuers: PursuerSide,
    evaders: ActorPolicy,
    /// Pursuers n.
    n: usize,
    /// Joint-layout row width.
    width: usize,
    /// The pursuers' own observation length (unpadded).
    pursuer_obs_dim: usize,
    /// Reused: the baseline's unpadded observations.
    own: Vec<f32>,
}

impl CrossPlay {
    /// `pursuers` against `evaders` in a scenario of n pursuers whose joint rows are
    /// `width` wide and whose pursuer observations are `pursuer_obs_dim` long.
    pub fn new(
        pursuers: PursuerSide,
        evaders: ActorPolicy,
        n: usize,
        width: usize,
        pursuer_obs_dim: usize,
    ) -> Self {
        CrossPlay {
            pursuers,
            evaders,
            n,
            width,
            pursuer_obs_dim,
            own: Vec::with_capacity(n * pursuer_obs_dim),
        }
    }
}

impl JointPolicy for CrossPlay {
    fn act(&mut self, view: &StateView<'_>, obs: &[f32], actions: &mut [f32]) {
        let (n, width) = (self.n, self.width);
        let (pursuer_rows, evader_rows) = obs.split_at(n * width);
        let (pursuer_actions, evader_actions) = actions.split_at_mut(2 * n);
        match &mut self.pursuers {
            PursuerSide::Learned(actors) => Policy::act(actors, view, pursuer_rows, pursuer_actions),
            PursuerSide::Baseline(policy) => {
                self.own.clear();
                for row in pursuer_rows.chunks_exact(width) {
                    self.own.extend_from_slice(&row[..self.pursuer_obs_dim]);
                }
                policy.act(view, &self.own, pursuer_actions);
            }
        }
        Policy::act(&mut self.evaders, view, evader_rows, evader_actions);
    }
}

/// Who flies the pursuers of a pairing.
pub enum PursuerTeam<'a> {
    /// A baseline on a scenario (made two-sided for a pairing with learned evaders).
    Baseline {
        /// The scenario.
        scenario: ScenarioConfig,
        /// The policy.
        baseline: Baseline,
    },
    /// A run's trained pursuers, on the run's own scenario or on `scenario`.
    Run {
        /// The run folder.
        dir: &'a Path,
        /// Which checkpoint (`None`: the best when there is one).
        which: Option<Which>,
        /// Another scenario with the run's team sizes.
        scenario: Option<ScenarioConfig>,
    },
}

/// One pairing's result: who played whom, and the two-sided game's statistics.
#[derive(Debug, serde::Serialize)]
pub struct DuelLine {
    /// The pursuer side: a run folder or a baseline's name.
    pub pursuers: String,
    /// The evaders' run folder.
    pub evaders: String,
    /// The statistics.
    #[serde(flatten)]
    pub stats: DuelStats,
}

/// `pursuers` against the trained evaders of the run in `evaders_dir` in the two-sided game,
/// on the baseline's scenario or the pursuers' run's (or `scenario`), made two-sided. Both
/// sides must fit the scenario's team sizes.
pub fn duel(pursuers: PursuerTeam<'_>, evaders_dir: &Path, episodes: u64, seed: u64) -> Result<DuelLine> {
    let (evader_team, evader_run, _) =
        ActorPolicy::team_from_run(evaders_dir, 1, checkpoint::default_which(evaders_dir))?;
    let (side, mut scenario, name) = match pursuers {
        PursuerTeam::Baseline { scenario, baseline } => (
            PursuerSide::Baseline(baseline.policy(seed)),
            scenario,
            baseline.name().to_string(),
        ),
        PursuerTeam::Run { dir, which, scenario } => {
            let which = which.unwrap_or_else(|| checkpoint::default_which(dir));
            let (team, run, _) = ActorPolicy::team_from_run(dir, 0, which)?;
            (
                PursuerSide::Learned(team),
                scenario.unwrap_or(run.scenario),
                dir.display().to_string(),
            )
        }
    };
    scenario.evaders.policy = Some(SidePolicy::Learned);
    let width = scenario.joint_observation_dim();
    let own = &evader_run.scenario;
    if (scenario.n_pursuers(), scenario.n_evaders()) != (own.n_pursuers(), own.n_evaders())
        || evader_team.obs_dim() != width
    {
        return Err(LearnError::Mismatch(format!(
            "the evaders of {} were trained with {} pursuers and {} evaders; this scenario has {} and {}",
            evaders_dir.display(),
            own.n_pursuers(),
            own.n_evaders(),
            scenario.n_pursuers(),
            scenario.n_evaders()
        )));
    }
    if let PursuerSide::Learned(team) = &side {
        if team.obs_dim() != width || team.agents() != scenario.n_pursuers() {
            return Err(LearnError::Mismatch(format!(
                "the pursuers' actors do not fit this scenario's team sizes ({} pursuers)",
                scenario.n_pursuers()
            )));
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

/// The cross-play matrix of `runs` (two-sided run folders of one scenario's team sizes).
/// Rows: each run's trained pursuers, then the scripted interceptor and the random policy.
/// Columns: each run's trained evaders, then the scripted manoeuvres (`mix`, the one-sided
/// game). A cell is the share of evaders caught (captured or by the wall; against `mix`,
/// captured). Runs are grouped by algorithm into the table's second part: means and 95 %
/// intervals over the cells of each pair of groups. `stop` ends the one-sided evaluations
/// between episodes (Ctrl-C).
pub fn crossplay_matrix(
    runs: &[PathBuf],
    episodes: u64,
    seed: u64,
    stop: &AtomicBool,
) -> Result<CrossplayMatrix> {
    let Some(first) = runs.first() else {
        return Err(LearnError::Request("give at least one --run".into()));
    };
    let mut groups_of_runs = Vec::new();
    for dir in runs {
        // Each run must have trained evaders; say so before the first long evaluation.
        ActorPolicy::team_from_run(dir, 1, Which::Last)?;
        groups_of_runs.push(RunIdentity::read(dir)?.algorithm);
    }
    let name = |dir: &PathBuf| dir.display().to_string();
    let mut pursuers: Vec<String> = runs.iter().map(name).collect();
    pursuers.extend(["scripted".to_string(), "random".to_string()]);
    let mut evaders: Vec<String> = runs.iter().map(name).collect();
    evaders.push("mix".to_string());
    let config_path = first.join("config.toml");
    let text = std::fs::read_to_string(&config_path).map_err(|e| LearnError::io(&config_path, e))?;
    let config = RunConfig::from_toml_str(&text)?;
    let baseline_of = |row: usize| match row - runs.len() {
        0 => Baseline::Scripted,
        _ => Baseline::Random,
    };
    let mut caught = Vec::new();
    for row in 0..pursuers.len() {
        let team = || match row < runs.len() {
            true => PursuerTeam::Run {
                dir: &runs[row],
                which: None,
                scenario: None,
            },
            false => PursuerTeam::Baseline {
                scenario: config.scenario.clone(),
                baseline: baseline_of(row),
            },
        };
        let mut cells = Vec::with_capacity(evaders.len());
        for dir in runs {
            cells.push(duel(team(), dir, episodes, seed)?.stats.caught_rate);
        }
        cells.push(mix_capture_rate(team(), &config, episodes, seed, stop)?);
        caught.push(cells);
    }
    // A run's group is its algorithm; a baseline row or column is a group of its own.
    let group_of = |k: usize, names: &[String]| match groups_of_runs.get(k) {
        Some(algorithm) => algorithm.clone(),
        None => names[k].clone(),
    };
    let row_groups: Vec<String> = (0..pursuers.len()).map(|r| group_of(r, &pursuers)).collect();
    let column_groups: Vec<String> = (0..evaders.len()).map(|c| group_of(c, &evaders)).collect();
    // Each pair of groups with its cells, in the order the matrix first meets it.
    let mut cells_of: Vec<((&String, &String), Vec<f64>)> = Vec::new();
    for (r, p) in row_groups.iter().enumerate() {
        for (c, e) in column_groups.iter().enumerate() {
            match cells_of.iter_mut().find(|(key, _)| *key == (p, e)) {
                Some((_, values)) => values.push(caught[r][c]),
                None => cells_of.push(((p, e), vec![caught[r][c]])),
            }
        }
    }
    let groups = cells_of
        .into_iter()
        .map(|((p, e), values)| {
            let (mean, interval) = mean_interval(&values);
            CrossplayGroup {
                pursuers: p.clone(),
                evaders: e.clone(),
                cells: values.len(),
                mean,
                interval,
            }
        })
        .collect();
    Ok(CrossplayMatrix {
        episodes,
        seed,
        pursuers,
        evaders,
        caught,
        groups,
    })
}

/// The pursuer side's capture rate against the scripted manoeuvres (`mix`) in the one-sided
/// game, as `pursuit eval` measures it.
fn mix_capture_rate(
    team: PursuerTeam<'_>,
    config: &RunConfig,
    episodes: u64,
    seed: u64,
    stop: &AtomicBool,
) -> Result<f64> {
    let (mut scenario, gamma, mut policy): (ScenarioConfig, f64, Box<dyn Policy>) = match team {
        PursuerTeam::Baseline { scenario, baseline } => (scenario, config.train.gamma, baseline.policy(seed)),
        PursuerTeam::Run { dir, which, .. } => {
            let mut trained = RunPolicy::load(dir, Member::Learner, which)?;
            (
                trained.scenario(None)?,
                trained.run.train.gamma,
                Box::new(trained.policy),
            )
        }
    };
    scenario.evaders.policy = None;
    let plan = EvalPlan::new(episodes, seed).with_gamma(gamma);
    let mut watch = Watch::<std::io::Sink> {
        stop: Some(stop),
        writer: None,
    };
    let stats = evaluate(&scenario, StrategyChoice::Mix, &mut policy, plan, &mut watch)?;
    Ok(stats.capture_rate)
}
