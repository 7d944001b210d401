//! `pursuit league`: population training for the two-sided game (docs/design.md, "The
//! league"; PSRO, Lanctot et al. 2017). A self-play run makes the first member of each side;
//! then each iteration trains, for each side, a best response to the other side's current
//! meta-strategy (a mixture over its population, `Training::best_response`, warm-started from
//! that side's newest member), plays every new pairing to extend the empirical payoff matrix
//! (the share of evaders caught, `crossplay::duel`), and solves the meta-game
//! (`algorithms/meta_game.rs`). Each iteration logs the matrix, both meta-strategies, the
//! value and the exploitability estimate: what each side's new best response gained over the
//! previous value, summed. Every stage is written before the next starts (`league.json`, the
//! members' own checkpoints), so a killed league resumes where it stopped.
//!
//! The start's noise schedule is the config's, stretched over its own rounds
//! (`train.noise_decay_episodes` x rounds / `train.episodes`); a best response continues its
//! side's newest member, without a random warm-up and at the schedule's final noise.

use crate::algorithms::meta_game;
use crate::error::{LearnError, Result};
use crate::parts::crossplay::folder_duel;
use crate::run::checkpoint;
use crate::training::Training;
use pursuit_runs::atomic_file::write_atomically;
use pursuit_runs::config::Algorithm;
use pursuit_runs::folder_kind::{claim, folder_kind, FolderKind};
pub use pursuit_runs::league_file::{LeagueRequest, LeagueRow, LeagueState};
use pursuit_runs::run_config::RunConfig;
use pursuit_sim::{derive_seed, Side};
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::time::Instant;

/// Updates in which a best response's critics alone learn, on its own fresh replay buffer,
/// before its actor moves.
const RESPONSE_CRITIC_UPDATES: u64 = 1000;

/// The meta-game solver's tolerance on the exploitability gap of the matrix game.
const SOLVER_TOLERANCE: f64 = 1e-4;
/// The solver's iteration cap.
const SOLVER_ITERATIONS: usize = 200_000;

/// How a league call ended.
pub enum LeagueEnd {
    /// Every asked iteration is finished.
    Finished(LeagueState),
    /// Stopped by the stop flag; the same call resumes it.
    Interrupted,
}

/// Refuses what a league cannot train: a one-sided config, a learner other than MADDPG or
/// M3DDPG, zero rounds.
fn check_request(run: &RunConfig, request: &LeagueRequest) -> Result<Algorithm> {
    if !run.scenario.learned_evaders() {
        return Err(LearnError::config(
            "evaders.policy",
            "scripted",
            "a league plays the two-sided game: set evaders.policy = \"learned\"",
        ));
    }
    let algorithm = Algorithm::parse(&request.algorithm)
        .filter(|a| matches!(a, Algorithm::Maddpg | Algorithm::M3ddpg))
        .ok_or_else(|| {
            LearnError::config(
                "--algo",
                &request.algorithm,
                "a league's members train with maddpg or m3ddpg",
            )
        })?;
    for (key, value) in [
        ("--episodes", request.episodes),
        ("--init-episodes", request.init_episodes),
        ("--payoff-episodes", request.payoff_episodes),
    ] {
        if value == 0 {
            return Err(LearnError::config(key, 0, "must be at least 1"));
        }
    }
    Ok(algorithm)
}

/// `run` made the self-play start's config: `rounds` training rounds, the noise schedule
/// stretched over them.
fn start_config(run: &RunConfig, rounds: u64) -> RunConfig {
    let mut member = run.clone();
    let decay = run.train.noise_decay_episodes as f64 * rounds as f64 / run.train.episodes.max(1) as f64;
    member.train.noise_decay_episodes = (decay.round() as u64).max(1);
    member.train.episodes = rounds;
    member
}

/// `run` made a best response's config: it continues its side's newest member, so no
/// warm-up of random actions and the exploration noise at the schedule's final level from
/// the first round (a fresh schedule's wide noise and random warm-up undid what the member
/// had learned in the short responses measured first, docs/experiments.md).
fn response_config(run: &RunConfig, rounds: u64) -> RunConfig {
    let mut member = start_config(run, rounds);
    member.train.warmup_steps = 0;
    member.train.noise_std_start = member.train.noise_std_end;
    member.train.actor_warmup_updates = RESPONSE_CRITIC_UPDATES;
    member
}

/// Trains (or resumes, or skips when done) the member in `dir` to `rounds`, starting it with
/// `start` when it has no checkpoint. `Ok(false)`: stopped by `stop`.
fn train_member(
    dir: &Path,
    rounds: u64,
    stop: &AtomicBool,
    start: impl FnOnce() -> Result<Training>,
) -> Result<bool> {
    let mut training = if checkpoint::load(dir).is_ok() {
        Training::resume(dir)?
    } else {
        if dir.exists() {
            // Killed before its first checkpoint: nothing of it is kept.
            std::fs::remove_dir_all(dir).map_err(|e| LearnError::io(dir, e))?;
        }
        start()?
    };
    if training.episodes_done() >= rounds {
        return Ok(true);
    }
    Ok(!training.run(rounds, stop, &mut |_| {})?.interrupted)
}

/// The caught rate of `pursuers` against `evaders` (member folders) on the payoff episodes.
fn cell(pursuers: &Path, evaders: &Path, request: &LeagueRequest) -> Result<f64> {
    Ok(folder_duel(pursuers, evaders, request.payoff_episodes, request.payoff_seed)?.caught_rate)
}

/// The league's config in `out`, or the refusal of a folder made with another. A folder that
/// holds nothing yet (or only what a kill left of a start) gets the config and the request.
fn open_folder(out: &Path, run: &RunConfig, request: &LeagueRequest) -> Result<Option<LeagueState>> {
    claim(out, FolderKind::League)?;
    let config_path = out.join("config.toml");
    if folder_kind(out)? == FolderKind::Unstarted {
        std::fs::create_dir_all(out).map_err(|e| LearnError::io(out, e))?;
        write_atomically(&config_path, run.to_toml_string().as_bytes())?;
        request.write(out)?;
        return Ok(None);
    }
    let text = std::fs::read_to_string(&config_path).map_err(|e| LearnError::io(&config_path, e))?;
    if RunConfig::from_toml_str(&text)? != *run {
        return Err(LearnError::Request(format!(
            "the league in {} was started with another config (its config.toml differs from this one); give another --out",
            out.display()
        )));
    }
    let recorded = LeagueRequest::read(out)?;
    if recorded != *request {
        return Err(LearnError::Request(format!(
            "the league in {} was started with {}; this asks for {} (only --iterations may change): give another --out",
            out.display(),
            recorded.describe(),
            request.describe()
        )));
    }
    if LeagueState::is_league(out) {
        return Ok(Some(LeagueState::read(out)?));
    }
    Ok(None)
}

/// Grows the league in `out` (created, or resumed) to `iterations` iterations after its
/// self-play start, calling `on_row` after each finished iteration.
pub fn league(
    run: &RunConfig,
    out: &Path,
    request: &LeagueRequest,
    iterations: u64,
    stop: &AtomicBool,
    on_row: &mut dyn FnMut(&LeagueRow),
) -> Result<LeagueEnd> {
    let algorithm = check_request(run, request)?;
    let mut state = match open_folder(out, run, request)? {
        Some(state) => state,
        None => {
            let init = out.join("init");
            let config = start_config(run, request.init_episodes);
            let seed = derive_seed(request.seed, 0);
            if !train_member(&init, request.init_episodes, stop, || {
                Training::new(config, algorithm, seed, &init)
            })? {
                return Ok(LeagueEnd::Interrupted);
            }
            let value = cell(&init, &init, request)?;
            let state = LeagueState {
                request: request.clone(),
                iterations: 0,
                pursuers: vec!["init".into()],
                evaders: vec!["init".into()],
                payoff: vec![vec![value]],
                pursuer_strategy: vec![1.0],
                evader_strategy: vec![1.0],
                value,
            };
            state.write(out)?;
            state
        }
    };
    while state.iterations < iterations {
        let started = Instant::now();
        let k = state.iterations + 1;
        let folders = |names: &[String]| names.iter().map(|n| out.join(n)).collect::<Vec<PathBuf>>();
        let (pursuers, evaders) = (folders(&state.pursuers), folders(&state.evaders));
        let config = response_config(run, request.episodes);
        let new_pursuer = out.join(format!("pursuers-{k}"));
        let new_evader = out.join(format!("evaders-{k}"));
        for (dir, side, members, weights, warm, stream) in [
            (
                &new_pursuer,
                Side::Evaders,
                &evaders,
                &state.evader_strategy,
                &pursuers,
                2 * k,
            ),
            (
                &new_evader,
                Side::Pursuers,
                &pursuers,
                &state.pursuer_strategy,
                &evaders,
                2 * k + 1,
            ),
        ] {
            let warm = warm.last().map(PathBuf::as_path);
            let done = train_member(dir, request.episodes, stop, || {
                Training::best_response(
                    config.clone(),
                    algorithm,
                    derive_seed(request.seed, stream),
                    dir,
                    (side, members, weights),
                    warm,
                )
            })?;
            if !done {
                return Ok(LeagueEnd::Interrupted);
            }
        }
        // The new row (against every evader, the new one included), then the new column.
        let mut payoff = state.payoff.clone();
        let mut row = Vec::with_capacity(evaders.len() + 1);
        for e in evaders.iter().chain([&new_evader]) {
            row.push(cell(&new_pursuer, e, request)?);
        }
        for (i, p) in pursuers.iter().enumerate() {
            payoff[i].push(cell(p, &new_evader, request)?);
        }
        payoff.push(row);
        let rows = payoff.len();
        let pursuer_response: f64 = (0..rows - 1)
            .map(|j| state.evader_strategy[j] * payoff[rows - 1][j])
            .sum();
        let evader_response: f64 = (0..rows - 1)
            .map(|i| state.pursuer_strategy[i] * payoff[i][rows - 1])
            .sum();
        let solved =
            meta_game::solve(&payoff, SOLVER_TOLERANCE, SOLVER_ITERATIONS).map_err(LearnError::Request)?;
        let (pursuer_gain, evader_gain) = (pursuer_response - state.value, state.value - evader_response);
        state.pursuers.push(format!("pursuers-{k}"));
        state.evaders.push(format!("evaders-{k}"));
        state.payoff = payoff;
        state.pursuer_strategy = solved.rows;
        state.evader_strategy = solved.columns;
        state.value = solved.value;
        state.iterations = k;
        let line = LeagueRow {
            iteration: k,
            members: rows,
            payoff: state.payoff.clone(),
            pursuer_strategy: state.pursuer_strategy.clone(),
            evader_strategy: state.evader_strategy.clone(),
            value: state.value,
            solver_gap: solved.gap,
            pursuer_response,
            evader_response,
            pursuer_gain,
            evader_gain,
            exploitability: pursuer_gain + evader_gain,
            wall_s: started.elapsed().as_secs_f64(),
        };
        LeagueRow::append(out, &line)?;
        state.write(out)?;
        on_row(&line);
    }
    Ok(LeagueEnd::Finished(state))
}
