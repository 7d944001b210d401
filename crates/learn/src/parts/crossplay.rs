//! Cross-play in the two-sided game (docs/model.md §9): any pursuer side (a run's trained
//! pursuers, a league's meta-strategy, or a baseline such as the scripted interceptor)
//! against any evader side (a run's trained evaders, a league's, or the scripted flee
//! evader), all under the two-sided rules, as one `pursuit_sim::JointPolicy` for
//! `pursuit_sim::evaluate_duel`: one pairing ([`duel`], with the checks that both sides fit
//! the scenario's team sizes, and optionally its trajectories), and the matrix of every
//! pairing of a set of runs and leagues ([`crossplay_matrix`]).

use crate::error::{LearnError, Result};
use crate::run::checkpoint::{self, Which};
use crate::run::mixture::{league_team, read_config};
use crate::run::policy::ActorPolicy;
use pursuit_runs::crossplay_file::{mean_interval, CrossplayGroup, CrossplayMatrix};
use pursuit_runs::identity::RunIdentity;
use pursuit_runs::league_file::LeagueState;
use pursuit_runs::run_config::RunConfig;
use pursuit_sim::trajectory::TrajectoryWriter;
use pursuit_sim::{
    derive_seed, Baseline, DuelStats, EvaderBaseline, EvalPlan, FleeEvaders, JointPolicy, Policy,
    ScenarioConfig, Side, SidePolicy, StateView,
};
use std::path::{Path, PathBuf};

/// A learned team: one run's actors, or a league's mixture of them.
pub enum TeamActors {
    /// A run's trained actors.
    Run(ActorPolicy),
    /// A league's meta-strategy (a member drawn per episode).
    League(Box<crate::run::mixture::Mixture>),
}

impl TeamActors {
    fn act(&mut self, view: &StateView<'_>, rows: &[f32], actions: &mut [f32]) {
        match self {
            TeamActors::Run(p) => Policy::act(p, view, rows, actions),
            TeamActors::League(m) => Policy::act(m.as_mut(), view, rows, actions),
        }
    }

    fn obs_dim(&self) -> usize {
        match self {
            TeamActors::Run(p) => p.obs_dim(),
            TeamActors::League(m) => m.obs_dim(),
        }
    }

    fn agents(&self) -> usize {
        match self {
            TeamActors::Run(p) => p.agents(),
            TeamActors::League(m) => m.agents(),
        }
    }
}

/// Index of a league's draws among the seeds derived from an evaluation's seed, apart from
/// the episode seeds 0, 1, 2, ... (one stream per side).
const MIXTURE_STREAM: u64 = u64::MAX - 16;

/// Side `side` of the run or league in `dir` as a learned team, with its config. A league
/// draws its members from `seed`'s stream.
pub fn learned_team(
    dir: &Path,
    side: Side,
    which: Option<Which>,
    seed: u64,
) -> Result<(TeamActors, RunConfig)> {
    if LeagueState::is_league(dir) {
        let (mixture, config) =
            league_team(dir, side, derive_seed(seed, MIXTURE_STREAM - side.index() as u64))?;
        check_two_sided(&config, dir)?;
        return Ok((TeamActors::League(Box::new(mixture)), config));
    }
    let which = which.unwrap_or_else(|| checkpoint::default_which(dir));
    let (team, run, _) = ActorPolicy::team_from_run(dir, side.index(), which)?;
    Ok((TeamActors::Run(team), run))
}

/// Refuses a league or run of the one-sided game where a two-sided one is needed.
fn check_two_sided(config: &RunConfig, dir: &Path) -> Result<()> {
    if !config.scenario.learned_evaders() {
        return Err(LearnError::Mismatch(format!(
            "{} plays the one-sided game (its evaders fly scripted manoeuvres); a league and a cross-play need evaders.policy = \"learned\"",
            dir.display()
        )));
    }
    Ok(())
}

/// Who flies the pursuers in a cross-play pairing.
pub enum PursuerSide {
    /// A learned team (it reads the joint layout's rows).
    Learned(TeamActors),
    /// A baseline (it reads the pursuers' own observations, without the padding).
    Baseline(Box<dyn Policy>),
}

/// Who flies the evaders in a cross-play pairing.
pub enum EvaderSide {
    /// A learned team.
    Learned(TeamActors),
    /// The scripted two-sided evaders.
    Flee(FleeEvaders),
}

/// A pursuer side and an evader side moving one two-sided episode.
pub struct CrossPlay {
    pursuers: PursuerSide,
    evaders: EvaderSide,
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
        evaders: EvaderSide,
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
            PursuerSide::Learned(team) => team.act(view, pursuer_rows, pursuer_actions),
            PursuerSide::Baseline(policy) => {
                self.own.clear();
                for row in pursuer_rows.chunks_exact(width) {
                    self.own.extend_from_slice(&row[..self.pursuer_obs_dim]);
                }
                policy.act(view, &self.own, pursuer_actions);
            }
        }
        match &mut self.evaders {
            EvaderSide::Learned(team) => team.act(view, evader_rows, evader_actions),
            EvaderSide::Flee(flee) => flee.act(view, evader_actions),
        }
    }
}

/// Who flies the pursuers of a pairing.
pub enum PursuerTeam<'a> {
    /// A baseline on a scenario (made two-sided).
    Baseline {
        /// The scenario.
        scenario: ScenarioConfig,
        /// The policy.
        baseline: Baseline,
    },
    /// A run's trained pursuers or a league's, on its own scenario or on `scenario`.
    Run {
        /// The run or league folder.
        dir: &'a Path,
        /// Which checkpoint of a run (`None`: the best when there is one).
        which: Option<Which>,
        /// Another scenario with the run's team sizes.
        scenario: Option<ScenarioConfig>,
    },
}

/// Who flies the evaders of a pairing.
#[derive(Debug, Clone, Copy)]
pub enum EvaderTeam<'a> {
    /// A two-sided run's trained evaders, or a league's.
    Run(&'a Path),
    /// A scripted two-sided evader.
    Baseline(EvaderBaseline),
}

impl EvaderTeam<'_> {
    /// The name a table gives it: the folder, or the baseline's name.
    pub fn name(&self) -> String {
        match self {
            EvaderTeam::Run(dir) => dir.display().to_string(),
            EvaderTeam::Baseline(b) => b.name().to_string(),
        }
    }

    /// A folder or a scripted evader's name (`flee`), as `--evaders` takes it.
    pub fn parse(given: &Path) -> EvaderTeam<'_> {
        match given.to_str().and_then(EvaderBaseline::parse) {
            Some(b) if !given.exists() => EvaderTeam::Baseline(b),
            _ => EvaderTeam::Run(given),
        }
    }
}

/// One pairing's result: who played whom, and the two-sided game's statistics.
#[derive(Debug, serde::Serialize)]
pub struct DuelLine {
    /// The pursuer side: a run or league folder or a baseline's name.
    pub pursuers: String,
    /// The evader side: a run or league folder or a scripted evader's name.
    pub evaders: String,
    /// The statistics.
    #[serde(flatten)]
    pub stats: DuelStats,
}

/// `pursuers` against `evaders` in the two-sided game, on the baseline's scenario or the
/// pursuers' run's (or `scenario`), made two-sided. Both sides must fit the scenario's team
/// sizes.
pub fn duel(
    pursuers: PursuerTeam<'_>,
    evaders: EvaderTeam<'_>,
    episodes: u64,
    seed: u64,
) -> Result<DuelLine> {
    duel_recorded::<std::io::Sink>(pursuers, evaders, episodes, seed, None)
}

/// [`duel`], writing the episodes to `trajectories` when given (learned evaders labelled
/// `learned`, scripted ones by their name).
pub fn duel_recorded<W: std::io::Write>(
    pursuers: PursuerTeam<'_>,
    evaders: EvaderTeam<'_>,
    episodes: u64,
    seed: u64,
    trajectories: Option<TrajectoryWriter<W>>,
) -> Result<DuelLine> {
    let (side, mut scenario, name) = match pursuers {
        PursuerTeam::Baseline { scenario, baseline } => (
            PursuerSide::Baseline(baseline.policy(seed)),
            scenario,
            baseline.name().to_string(),
        ),
        PursuerTeam::Run { dir, which, scenario } => {
            let (team, run) = learned_team(dir, Side::Pursuers, which, seed)?;
            (
                PursuerSide::Learned(team),
                scenario.unwrap_or(run.scenario),
                dir.display().to_string(),
            )
        }
    };
    scenario.evaders.policy = Some(SidePolicy::Learned);
    let width = scenario.joint_observation_dim();
    let (evader_side, label) = match evaders {
        EvaderTeam::Baseline(EvaderBaseline::Flee) => (EvaderSide::Flee(FleeEvaders), "flee"),
        EvaderTeam::Run(dir) => {
            let (team, run) = learned_team(dir, Side::Evaders, None, seed)?;
            let own = &run.scenario;
            if (scenario.n_pursuers(), scenario.n_evaders()) != (own.n_pursuers(), own.n_evaders())
                || team.obs_dim() != width
            {
                return Err(LearnError::Mismatch(format!(
                    "the evaders of {} were trained with {} pursuers and {} evaders; this scenario has {} and {}",
                    dir.display(),
                    own.n_pursuers(),
                    own.n_evaders(),
                    scenario.n_pursuers(),
                    scenario.n_evaders()
                )));
            }
            (EvaderSide::Learned(team), "learned")
        }
    };
    if let PursuerSide::Learned(team) = &side {
        if team.obs_dim() != width || team.agents() != scenario.n_pursuers() {
            return Err(LearnError::Mismatch(format!(
                "the pursuers' actors do not fit this scenario's team sizes ({} pursuers)",
                scenario.n_pursuers()
            )));
        }
    }
    let (n, od) = (scenario.n_pursuers(), scenario.observation_dim());
    let mut play = CrossPlay::new(side, evader_side, n, width, od);
    let plan = EvalPlan::new(episodes, seed);
    let stats = match trajectories {
        Some(writer) => {
            let mut writer = writer.with_evader_label(label);
            let stats = pursuit_sim::evaluate_duel_recorded(&scenario, &mut play, plan, Some(&mut writer))?;
            writer
                .finish()
                .map_err(|e| LearnError::Request(format!("cannot write the trajectories: {e}")))?;
            stats
        }
        None => pursuit_sim::evaluate_duel(&scenario, &mut play, plan)?,
    };
    Ok(DuelLine {
        pursuers: name,
        evaders: evaders.name(),
        stats,
    })
}

/// The two-sided game of the pursuers of one run or league folder against the evaders of
/// another (each its last checkpoint), on the pursuers' scenario.
pub fn folder_duel(pursuers: &Path, evaders: &Path, episodes: u64, seed: u64) -> Result<DuelStats> {
    let team = PursuerTeam::Run {
        dir: pursuers,
        which: Some(Which::Last),
        scenario: None,
    };
    Ok(duel(team, EvaderTeam::Run(evaders), episodes, seed)?.stats)
}

/// A column or row's group: a run's algorithm, `league` for a league.
fn group_of_folder(dir: &Path) -> Result<String> {
    if LeagueState::is_league(dir) {
        check_two_sided(&read_config(dir)?, dir)?;
        return Ok("league".to_string());
    }
    Ok(RunIdentity::read(dir)?.algorithm)
}

/// The cross-play matrix of `runs` (two-sided run or league folders of one scenario's team
/// sizes), every cell under the two-sided rules. Rows: each folder's pursuers, then the
/// scripted interceptor and the random policy. Columns: each folder's evaders, then the
/// scripted flee evader. A cell is the share of evaders caught (captured or by the wall).
/// Folders are grouped by algorithm (a league is `league`) into the table's second part:
/// means and 95 % intervals over the cells of each pair of groups.
pub fn crossplay_matrix(runs: &[PathBuf], episodes: u64, seed: u64) -> Result<CrossplayMatrix> {
    let Some(first) = runs.first() else {
        return Err(LearnError::Request("give at least one --run".into()));
    };
    let mut groups_of_runs = Vec::new();
    for dir in runs {
        // Each folder must have trained evaders; say so before the first long evaluation.
        learned_team(dir, Side::Evaders, Some(Which::Last), seed)?;
        groups_of_runs.push(group_of_folder(dir)?);
    }
    let name = |dir: &PathBuf| dir.display().to_string();
    let mut pursuers: Vec<String> = runs.iter().map(name).collect();
    pursuers.extend(["scripted".to_string(), "random".to_string()]);
    let mut evaders: Vec<String> = runs.iter().map(name).collect();
    evaders.push(EvaderBaseline::Flee.name().to_string());
    // A run and a league both keep their resolved config as DIR/config.toml.
    let config = read_config(first)?;
    let baseline_of = |row: usize| match row - runs.len() {
        0 => Baseline::Scripted,
        _ => Baseline::Random,
    };
    let (mut caught, mut exit_episodes) = (Vec::new(), Vec::new());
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
        let mut exits = Vec::with_capacity(evaders.len());
        let columns = runs
            .iter()
            .map(|dir| EvaderTeam::Run(dir))
            .chain([EvaderTeam::Baseline(EvaderBaseline::Flee)]);
        for column in columns {
            let stats = duel(team(), column, episodes, seed)?.stats;
            cells.push(stats.caught_rate);
            exits.push(stats.exit_episode_rate);
        }
        caught.push(cells);
        exit_episodes.push(exits);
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
                interval: (values.len() > 1).then_some(interval),
            }
        })
        .collect();
    Ok(CrossplayMatrix {
        episodes,
        seed,
        pursuers,
        evaders,
        caught,
        exit_episodes,
        groups,
    })
}
