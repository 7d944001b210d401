//! A tiny league of the two-sided game (docs/design.md, "The league"): two iterations train,
//! log and solve; a league stopped mid-way and resumed ends where an unbroken one does; its
//! payoff matrix is the cross-play cells played again; and the refusals.

mod common;

use pursuit_learn::apps::league::{league, LeagueEnd, LeagueRequest, LeagueState};
use pursuit_learn::parts::crossplay::{duel, EvaderTeam, PursuerTeam};
use pursuit_learn::run::checkpoint::Which;
use pursuit_runs::league_file::LeagueRow;
use pursuit_runs::run_config::RunConfig;
use std::sync::atomic::{AtomicBool, Ordering};

fn duel_config() -> RunConfig {
    let mut run = common::smoke_duel();
    run.train.eval_every = 4;
    run.train.eval_episodes = 4;
    run
}

fn request() -> LeagueRequest {
    LeagueRequest {
        algorithm: "m3ddpg".into(),
        seed: 3,
        init_episodes: 10,
        episodes: 6,
        payoff_episodes: 12,
        payoff_seed: 77,
    }
}

fn finished(end: LeagueEnd) -> LeagueState {
    match end {
        LeagueEnd::Finished(state) => state,
        LeagueEnd::Interrupted => panic!("the league was not to be stopped"),
    }
}

#[test]
fn two_iterations_train_log_resume_and_replay() {
    let run = duel_config();
    let go = AtomicBool::new(false);
    let whole = tempfile::tempdir().unwrap();
    let state = finished(league(&run, whole.path(), &request(), 2, &go, &mut |_| {}).unwrap());
    assert_eq!(state.iterations, 2);
    assert_eq!(state.pursuers, ["init", "pursuers-1", "pursuers-2"]);
    assert_eq!(state.payoff.len(), 3);
    for strategy in [&state.pursuer_strategy, &state.evader_strategy] {
        assert!((strategy.iter().sum::<f64>() - 1.0).abs() < 1e-9 && strategy.iter().all(|&p| p >= 0.0));
    }
    let rows = LeagueRow::read_all(whole.path()).unwrap();
    assert_eq!(rows.len(), 2);
    for (k, row) in rows.iter().enumerate() {
        assert_eq!(row.iteration, k as u64 + 1);
        assert!((row.exploitability - row.pursuer_gain - row.evader_gain).abs() < 1e-12);
        assert!(row.solver_gap <= 1e-4, "{row:?}");
    }
    assert_eq!(rows[1].payoff, state.payoff);
    // The first row's responses are the new members against the start's single members.
    assert_eq!(rows[0].pursuer_response, rows[0].payoff[1][0]);
    assert_eq!(rows[0].evader_response, rows[0].payoff[0][1]);

    // Every cell is the cross-play game of its two members, played again.
    for (i, p) in state.pursuers.iter().enumerate() {
        for (j, e) in state.evaders.iter().enumerate() {
            let team = PursuerTeam::Run {
                dir: &whole.path().join(p),
                which: Some(Which::Last),
                scenario: None,
            };
            let again = duel(team, EvaderTeam::Run(&whole.path().join(e)), 12, 77).unwrap();
            assert_eq!(again.stats.caught_rate, state.payoff[i][j], "cell {p} x {e}");
        }
    }

    // Stopped after every few episodes and resumed each time: the same league.
    let broken = tempfile::tempdir().unwrap();
    let stop = AtomicBool::new(false);
    let mut stops = 0;
    let resumed = loop {
        // The first call is stopped at once (before the start's first episode), the second
        // right after its first iteration's row (inside the second iteration's first best
        // response); the third runs to the end.
        stop.store(stops == 0, Ordering::Relaxed);
        let raise = stops == 1;
        match league(&run, broken.path(), &request(), 2, &stop, &mut |_| {
            if raise {
                stop.store(true, Ordering::Relaxed)
            }
        })
        .unwrap()
        {
            LeagueEnd::Finished(state) => break state,
            LeagueEnd::Interrupted => stops += 1,
        }
        assert!(stops < 10, "the league makes progress");
    };
    assert_eq!(stops, 2);
    assert_eq!(
        resumed.payoff, state.payoff,
        "a resumed league is the unbroken one"
    );
    assert_eq!(LeagueRow::read_all(broken.path()).unwrap().len(), 2);
}

#[test]
fn what_a_league_refuses() {
    let dir = tempfile::tempdir().unwrap();
    let go = AtomicBool::new(false);
    let mut one_sided = duel_config();
    one_sided.scenario.evaders.policy = None;
    let err = league(&one_sided, &dir.path().join("a"), &request(), 1, &go, &mut |_| {})
        .err()
        .unwrap()
        .to_string();
    assert!(err.contains("evaders.policy"), "{err}");
    assert!(!dir.path().join("a").exists());
    let mappo = LeagueRequest {
        algorithm: "mappo".into(),
        ..request()
    };
    let err = league(&duel_config(), &dir.path().join("b"), &mappo, 1, &go, &mut |_| {})
        .err()
        .unwrap()
        .to_string();
    assert!(err.contains("--algo") && err.contains("mappo"), "{err}");

    // A league folder of another config, or another request, is refused as it stands.
    let out = dir.path().join("c");
    finished(league(&duel_config(), &out, &request(), 0, &go, &mut |_| {}).unwrap());
    let before = std::fs::read_to_string(out.join("league.json")).unwrap();
    let mut other = duel_config();
    other.train.actor_lr = 0.001;
    let err = league(&other, &out, &request(), 1, &go, &mut |_| {})
        .err()
        .unwrap()
        .to_string();
    assert!(err.contains("another config"), "{err}");
    let longer = LeagueRequest {
        episodes: 7,
        ..request()
    };
    let err = league(&duel_config(), &out, &longer, 1, &go, &mut |_| {})
        .err()
        .unwrap()
        .to_string();
    assert!(err.contains("only --iterations may change"), "{err}");
    assert_eq!(std::fs::read_to_string(out.join("league.json")).unwrap(), before);
    assert!(!out.join("pursuers-1").exists());

    // A payoff matrix with NaN in a league's state is named when read.
    let mut state = LeagueState::read(&out).unwrap();
    state.payoff[0][0] = f64::NAN;
    std::fs::write(out.join("league.json"), serde_json::to_string(&state).unwrap()).unwrap();
    let err = LeagueState::read(&out).unwrap_err().to_string();
    assert!(err.contains("league.json"), "{err}");
}
