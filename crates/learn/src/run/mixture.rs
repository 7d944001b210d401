//! A mixed team: one side of the two-sided game flown by a probability mixture over trained
//! actors (a league's meta-strategy, docs/design.md "The league"). Each episode draws one
//! member from the mixture and that member flies the whole episode: a mixed strategy of the
//! meta-game, played as such. [`league_team`] reads one side of a league folder.

use crate::error::{LearnError, Result};
use crate::run::checkpoint::Which;
use crate::run::policy::ActorPolicy;
use pursuit_runs::league_file::LeagueState;
use pursuit_runs::run_config::RunConfig;
use pursuit_sim::{Policy, Side, StateView};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::path::{Path, PathBuf};

/// Trained actors of one side and the probability of each.
pub struct Mixture {
    members: Vec<ActorPolicy>,
    weights: Vec<f64>,
    rng: ChaCha8Rng,
    current: usize,
}

impl Mixture {
    /// `members` with probabilities `weights` (non-negative, summing to 1), drawing with
    /// `seed`'s stream.
    pub fn new(members: Vec<ActorPolicy>, weights: Vec<f64>, seed: u64) -> Self {
        assert_eq!(members.len(), weights.len(), "a probability per member");
        assert!(!members.is_empty(), "a mixture has a member");
        let mut mixture = Mixture {
            members,
            weights,
            rng: ChaCha8Rng::seed_from_u64(seed),
            current: 0,
        };
        mixture.current = mixture.draw();
        mixture
    }

    /// A member index drawn from the mixture.
    pub fn draw(&mut self) -> usize {
        let u: f64 = self.rng.random();
        let mut total = 0.0;
        for (k, w) in self.weights.iter().enumerate() {
            total += w;
            if u < total {
                return k;
            }
        }
        // Rounding left u above the last partial sum: the last member with any weight.
        self.weights.iter().rposition(|&w| w > 0.0).unwrap_or(0)
    }

    /// Starts a new episode: draws the member that flies it.
    pub fn redraw(&mut self) {
        self.current = self.draw();
    }

    /// The member flying now.
    pub fn current(&self) -> usize {
        self.current
    }

    /// The members.
    pub fn members(&self) -> &[ActorPolicy] {
        &self.members
    }

    /// The probabilities.
    pub fn weights(&self) -> &[f64] {
        &self.weights
    }

    /// Member `k`'s deterministic actions for its side's `rows` (agents x obs_dim).
    pub fn act_member(&self, k: usize, rows: &[f32], actions: &mut [f32]) {
        self.members[k].act_rows(rows, actions);
    }

    /// Observation length of every member.
    pub fn obs_dim(&self) -> usize {
        self.members[0].obs_dim()
    }

    /// Agents every member drives.
    pub fn agents(&self) -> usize {
        self.members[0].agents()
    }
}

impl Policy for Mixture {
    fn act(&mut self, state: &StateView<'_>, obs: &[f32], actions: &mut [f32]) {
        if state.t() == 0 {
            self.redraw();
        }
        self.members[self.current].act(state, obs, actions);
    }
}

/// The member folders of one side of the league in `dir` (absolute), with its meta-strategy.
pub fn league_members(dir: &Path, side: Side) -> Result<(Vec<PathBuf>, Vec<f64>, LeagueState)> {
    let state = LeagueState::read(dir)?;
    let (names, weights) = match side {
        Side::Pursuers => (&state.pursuers, state.pursuer_strategy.clone()),
        Side::Evaders => (&state.evaders, state.evader_strategy.clone()),
    };
    if names.is_empty() {
        return Err(LearnError::Request(format!(
            "the league in {} has no {side} yet (its first stage has not finished)",
            dir.display()
        )));
    }
    Ok((names.iter().map(|n| dir.join(n)).collect(), weights, state))
}

/// One side of the league in `dir` as a mixed team (its last meta-strategy), with the
/// league's config; draws with `seed`'s stream.
pub fn league_team(dir: &Path, side: Side, seed: u64) -> Result<(Mixture, RunConfig)> {
    let (folders, weights, _) = league_members(dir, side)?;
    let config = read_config(dir)?;
    let mut members = Vec::with_capacity(folders.len());
    for folder in &folders {
        let (team, _, _) = ActorPolicy::team_from_run(folder, side.index(), Which::Last)?;
        members.push(team);
    }
    Ok((Mixture::new(members, weights, seed), config))
}

/// The league's config (`DIR/config.toml`).
pub fn read_config(dir: &Path) -> Result<RunConfig> {
    let path = dir.join("config.toml");
    let text = std::fs::read_to_string(&path).map_err(|e| LearnError::io(&path, e))?;
    Ok(RunConfig::from_toml_str(&text)?)
}
