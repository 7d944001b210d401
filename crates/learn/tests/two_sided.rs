//! The two-sided game trained end to end on a tiny budget (docs/model.md §9): both sides'
//! networks in one checkpoint, per-side episode logs, periodic evaluations of the two learned
//! teams, resume, and the refusals (PSO-M3DDPG, cloned starts, a one-sided checkpoint).

mod common;

use pursuit_learn::run::checkpoint;
use pursuit_learn::Training;
use pursuit_runs::config::Algorithm;
use pursuit_runs::run_config::RunConfig;
use std::sync::atomic::AtomicBool;

fn duel_config() -> RunConfig {
    let mut run = common::smoke_duel();
    run.train.checkpoint_every = 10;
    run.train.eval_every = 10;
    run.train.eval_episodes = 5;
    run
}

#[test]
fn both_sides_train_log_checkpoint_and_resume() {
    let dir = tempfile::tempdir().unwrap();
    let mut trainer = Training::new(duel_config(), Algorithm::M3ddpg, 4, dir.path()).unwrap();
    trainer.run(25, &AtomicBool::new(false), &mut |_| {}).unwrap();
    // One network set per side: the two pursuers share one, the evader has its own.
    let sets: Vec<Vec<usize>> = trainer
        .m3ddpg()
        .unwrap()
        .nets()
        .iter()
        .map(|s| s.agents.clone())
        .collect();
    assert_eq!(sets, vec![vec![0, 1], vec![2]]);
    let (tensors, meta, _) = checkpoint::load(dir.path()).unwrap();
    assert_eq!((meta.episode, meta.agents, meta.nets), (25, 3, 2));
    assert!(
        tensors.keys().any(|k| k.starts_with("learner.net1.actor")),
        "the evaders' actor is saved"
    );

    let rows = pursuit_runs::logging::read_rows(&dir.path().join("episodes.jsonl")).unwrap();
    assert_eq!(rows.len(), 25);
    assert!(rows
        .iter()
        .all(|r| r.evader_mean_reward.is_some() && r.exits.is_some()));
    let csv = std::fs::read_to_string(dir.path().join("episodes.csv")).unwrap();
    assert!(
        csv.lines()
            .next()
            .unwrap()
            .ends_with(",source,evader_mean_reward,exits"),
        "{csv}"
    );
    let evals = std::fs::read_to_string(dir.path().join("evals.jsonl")).unwrap();
    assert_eq!(evals.lines().count(), 2, "{evals}");
    assert!(!checkpoint::has_best(dir.path()), "no best of both teams");

    let mut resumed = Training::resume(dir.path()).unwrap();
    assert_eq!(resumed.episodes_done(), 25);
    resumed.run(30, &AtomicBool::new(false), &mut |_| {}).unwrap();
    let rows = pursuit_runs::logging::read_rows(&dir.path().join("episodes.jsonl")).unwrap();
    assert_eq!(
        rows.iter().map(|r| r.episode).collect::<Vec<_>>(),
        (0..30).collect::<Vec<_>>()
    );
}

#[test]
fn what_the_two_sided_game_refuses() {
    let dir = tempfile::tempdir().unwrap();
    let err = Training::new(duel_config(), Algorithm::PsoM3ddpg, 0, &dir.path().join("a"))
        .err()
        .unwrap()
        .to_string();
    assert!(err.contains("pso-m3ddpg") && err.contains("two-sided"), "{err}");
    let mut cloned = duel_config();
    cloned.train.actor_init = pursuit_runs::config::ActorInit::ClonePlanner;
    let err = Training::new(cloned, Algorithm::M3ddpg, 0, &dir.path().join("b"))
        .err()
        .unwrap()
        .to_string();
    assert!(err.contains("train.actor_init"), "{err}");

    // A one-sided run's checkpoint does not resume as a two-sided one.
    let mut one_sided = duel_config();
    one_sided.scenario.evaders.policy = None;
    let run_dir = dir.path().join("c");
    let mut trainer = Training::new(one_sided, Algorithm::Maddpg, 0, &run_dir).unwrap();
    trainer.run(10, &AtomicBool::new(false), &mut |_| {}).unwrap();
    let (tensors, mut meta, path) = checkpoint::load(&run_dir).unwrap();
    meta.config = duel_config().to_toml_string();
    let err = pursuit_learn::learners::learner_from_checkpoint(&tensors, &meta, &path)
        .err()
        .unwrap()
        .to_string();
    assert!(
        err.contains("2 agents in 1 network sets") && err.contains("3 in 2"),
        "{err}"
    );
}

#[test]
fn cross_play_from_the_run_folder_plays_like_the_trainer_s_own_networks() {
    use pursuit_learn::parts::crossplay::{CrossPlay, EvaderSide, PursuerSide, TeamActors};
    use pursuit_learn::run::checkpoint::Which;
    use pursuit_learn::ActorPolicy;
    use pursuit_sim::{evaluate_duel, EvalPlan};
    let dir = tempfile::tempdir().unwrap();
    let run = duel_config();
    let mut trainer = Training::new(run.clone(), Algorithm::Maddpg, 6, dir.path()).unwrap();
    trainer.run(15, &AtomicBool::new(false), &mut |_| {}).unwrap();
    let learner = trainer.m3ddpg().unwrap();
    let plan = EvalPlan::new(20, 77);
    // Route 1: the learner's networks in memory, through the joint layout.
    let mut own =
        ActorPolicy::with_assignment(learner.actors(), learner.net_of().to_vec(), learner.obs_dim());
    let expected = evaluate_duel(&run.scenario, &mut own, plan).unwrap();
    // Route 2: each side loaded from the checkpoint on its own and paired by CrossPlay.
    let pairing = |pursuer_side: usize, evader_side: usize| {
        let (p, _, _) = ActorPolicy::team_from_run(dir.path(), pursuer_side, Which::Last).unwrap();
        let (e, _, _) = ActorPolicy::team_from_run(dir.path(), evader_side, Which::Last).unwrap();
        // The evaders' actor has the pursuers' input width (zero-padded rows), so a swapped
        // pairing would run; it must not give the same game.
        let p = if pursuer_side == 0 {
            p
        } else {
            ActorPolicy::new(p.actors_cloned(), 2, p.obs_dim())
        };
        let e = if evader_side == 1 {
            e
        } else {
            ActorPolicy::new(e.actors_cloned(), 1, e.obs_dim())
        };
        let width = run.scenario.joint_observation_dim();
        let mut play = CrossPlay::new(
            PursuerSide::Learned(TeamActors::Run(p)),
            EvaderSide::Learned(TeamActors::Run(e)),
            2,
            width,
            run.scenario.observation_dim(),
        );
        evaluate_duel(&run.scenario, &mut play, plan).unwrap()
    };
    assert_eq!(pairing(0, 1), expected);
    assert_ne!(pairing(1, 0), expected, "a swapped pairing plays another game");
}
