//! A league folder's state (`pursuit league`, docs/design.md "The league"): `league.json`, the
//! population of each side (member run folders, relative to the league folder), the empirical
//! payoff matrix between them, the meta-game's solution, and the request the league was
//! started with; `league.jsonl`, one [`LeagueRow`] per finished iteration; `league-request.json`, the
//! request, written first. Written whole after
//! every stage, so a killed league resumes from its last finished stage.

use crate::atomic_file::write_atomically;
use crate::error::{Result, RunError};
use crate::logging::read_jsonl;
use std::path::Path;

/// The state file's name in a league folder.
pub const STATE_FILE: &str = "league.json";
/// The iteration log's name in a league folder.
pub const LOG_FILE: &str = "league.jsonl";
/// The request's name in a league folder.
pub const REQUEST_FILE: &str = "league-request.json";

/// What a league was asked to do; a resume must ask the same (more iterations excepted).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LeagueRequest {
    /// The algorithm of every member's training (`maddpg` or `m3ddpg`).
    pub algorithm: String,
    /// The league's seed: every member's run seed derives from it.
    pub seed: u64,
    /// Rounds of the self-play run that makes the first member of each side.
    pub init_episodes: u64,
    /// Training rounds of each best response.
    pub episodes: u64,
    /// Episodes per payoff cell.
    pub payoff_episodes: u64,
    /// Seed of the payoff cells (the same episodes in every cell).
    pub payoff_seed: u64,
}

/// A league's state after its last finished stage.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LeagueState {
    /// The request.
    pub request: LeagueRequest,
    /// Iterations finished (0: only the self-play start, once `payoff` has its cell).
    pub iterations: u64,
    /// The pursuers' population: member run folders, relative to the league folder.
    pub pursuers: Vec<String>,
    /// The evaders' population.
    pub evaders: Vec<String>,
    /// payoff[i][j]: the share of evaders caught when pursuer member i meets evader member j.
    pub payoff: Vec<Vec<f64>>,
    /// The pursuers' meta-strategy (a probability per member).
    pub pursuer_strategy: Vec<f64>,
    /// The evaders' meta-strategy.
    pub evader_strategy: Vec<f64>,
    /// The meta-game's value (caught rate under both meta-strategies).
    pub value: f64,
}

/// One finished iteration (`league.jsonl`).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LeagueRow {
    /// The iteration (1, 2, ...; 0 is the self-play start).
    pub iteration: u64,
    /// Members per side after it.
    pub members: usize,
    /// The payoff matrix after it.
    pub payoff: Vec<Vec<f64>>,
    /// Both meta-strategies after it.
    pub pursuer_strategy: Vec<f64>,
    /// The evaders' meta-strategy after it.
    pub evader_strategy: Vec<f64>,
    /// The meta-game's value after it.
    pub value: f64,
    /// The solver's exploitability gap of those meta-strategies in the matrix game.
    pub solver_gap: f64,
    /// The new pursuer against the previous evader meta-strategy.
    pub pursuer_response: f64,
    /// The previous pursuer meta-strategy against the new evader.
    pub evader_response: f64,
    /// pursuer_response - previous value: what the pursuers' best response gained.
    pub pursuer_gain: f64,
    /// previous value - evader_response: what the evaders' best response gained.
    pub evader_gain: f64,
    /// The sum of both gains: the exploitability estimate of the previous meta-strategies.
    pub exploitability: f64,
    /// Wall seconds of the iteration.
    pub wall_s: f64,
}

impl LeagueState {
    /// Reads `DIR/league.json`.
    pub fn read(dir: &Path) -> Result<Self> {
        let path = dir.join(STATE_FILE);
        let text = std::fs::read_to_string(&path).map_err(|e| RunError::io(&path, e))?;
        let state: LeagueState = serde_json::from_str(&text).map_err(|e| RunError::Folder {
            path: path.clone(),
            reason: format!("not a league state: {e}"),
        })?;
        state
            .check()
            .map_err(|reason| RunError::Folder { path, reason })?;
        Ok(state)
    }

    /// Writes `DIR/league.json` whole.
    pub fn write(&self, dir: &Path) -> Result<()> {
        let text = serde_json::to_string_pretty(self).expect("a league state serialises") + "\n";
        write_atomically(&dir.join(STATE_FILE), text.as_bytes())
    }

    /// Whether `dir` holds a league (its state file).
    pub fn is_league(dir: &Path) -> bool {
        dir.join(STATE_FILE).is_file()
    }

    /// The shapes agree: a payoff row per pursuer member, a cell per evader member, a
    /// probability per member of each side summing to 1, every number finite.
    fn check(&self) -> std::result::Result<(), String> {
        let (rows, columns) = (self.pursuers.len(), self.evaders.len());
        if self.payoff.len() != rows || self.payoff.iter().any(|r| r.len() != columns) {
            return Err(format!(
                "its payoff matrix is not {rows} x {columns} (one row per pursuer member, one column per evader member)"
            ));
        }
        for (i, row) in self.payoff.iter().enumerate() {
            if let Some(j) = row.iter().position(|v| !v.is_finite()) {
                return Err(format!("payoff[{i}][{j}] is {}", row[j]));
            }
        }
        for (name, strategy, members) in [
            ("pursuer_strategy", &self.pursuer_strategy, rows),
            ("evader_strategy", &self.evader_strategy, columns),
        ] {
            let sum: f64 = strategy.iter().sum();
            if strategy.len() != members
                || strategy.iter().any(|p| !p.is_finite() || *p < 0.0)
                || (members > 0 && (sum - 1.0).abs() > 1e-6)
            {
                return Err(format!(
                    "{name} {strategy:?} is not a probability over its {members} members"
                ));
            }
        }
        Ok(())
    }
}

impl LeagueRow {
    /// Appends `row` to `DIR/league.jsonl`, dropping a row of the same or a later iteration
    /// that a killed call wrote before its state (so the log holds each iteration once). The
    /// log is rewritten whole.
    pub fn append(dir: &Path, row: &LeagueRow) -> Result<()> {
        let path = dir.join(LOG_FILE);
        let mut rows: Vec<LeagueRow> = if path.exists() {
            read_jsonl(&path)?
        } else {
            Vec::new()
        };
        rows.retain(|r| r.iteration < row.iteration);
        rows.push(row.clone());
        let mut text = String::new();
        for r in &rows {
            text.push_str(&serde_json::to_string(r).expect("a row serialises"));
            text.push('\n');
        }
        write_atomically(&path, text.as_bytes())
    }

    /// The iteration log of the league in `dir`.
    pub fn read_all(dir: &Path) -> Result<Vec<LeagueRow>> {
        read_jsonl(&dir.join(LOG_FILE))
    }
}

impl LeagueRequest {
    /// Writes `DIR/league-request.json`, whole or not at all.
    pub fn write(&self, dir: &Path) -> Result<()> {
        let text = serde_json::to_string(self).expect("a request serialises") + "\n";
        write_atomically(&dir.join(REQUEST_FILE), text.as_bytes())
    }

    /// Reads `DIR/league-request.json`.
    pub fn read(dir: &Path) -> Result<Self> {
        let path = dir.join(REQUEST_FILE);
        let text = std::fs::read_to_string(&path).map_err(|e| RunError::io(&path, e))?;
        serde_json::from_str(&text).map_err(|e| RunError::Folder {
            path,
            reason: format!("not a league request: {e}"),
        })
    }

    /// The request as the command line spells it.
    pub fn describe(&self) -> String {
        format!(
            "--algo {} --seed {} --init-episodes {} --episodes {} --payoff-episodes {} --payoff-seed {}",
            self.algorithm,
            self.seed,
            self.init_episodes,
            self.episodes,
            self.payoff_episodes,
            self.payoff_seed
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state() -> LeagueState {
        LeagueState {
            request: LeagueRequest {
                algorithm: "maddpg".into(),
                seed: 1,
                init_episodes: 10,
                episodes: 5,
                payoff_episodes: 3,
                payoff_seed: 7,
            },
            iterations: 1,
            pursuers: vec!["init".into(), "pursuers-1".into()],
            evaders: vec!["init".into(), "evaders-1".into()],
            payoff: vec![vec![0.5, 0.25], vec![0.75, 0.5]],
            pursuer_strategy: vec![0.0, 1.0],
            evader_strategy: vec![0.0, 1.0],
            value: 0.5,
        }
    }

    #[test]
    fn a_state_round_trips_and_a_bad_one_is_named() {
        let dir = std::env::temp_dir().join(format!("league-file-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let s = state();
        s.write(&dir).unwrap();
        assert!(LeagueState::is_league(&dir));
        assert_eq!(LeagueState::read(&dir).unwrap(), s);
        let mut bad = state();
        bad.payoff[1][0] = f64::NAN;
        // serde_json writes NaN as null, which does not read back as a number: named either way.
        let text = serde_json::to_string(&bad).unwrap();
        std::fs::write(dir.join(STATE_FILE), text).unwrap();
        let err = LeagueState::read(&dir).unwrap_err().to_string();
        assert!(err.contains("league.json"), "{err}");
        let mut ragged = state();
        ragged.payoff[0].pop();
        std::fs::write(dir.join(STATE_FILE), serde_json::to_string(&ragged).unwrap()).unwrap();
        let err = LeagueState::read(&dir).unwrap_err().to_string();
        assert!(err.contains("not 2 x 2"), "{err}");
        let mut unnormalised = state();
        unnormalised.evader_strategy = vec![0.5, 0.6];
        std::fs::write(
            dir.join(STATE_FILE),
            serde_json::to_string(&unnormalised).unwrap(),
        )
        .unwrap();
        let err = LeagueState::read(&dir).unwrap_err().to_string();
        assert!(err.contains("evader_strategy"), "{err}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
