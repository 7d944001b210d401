//! MAPPO end to end on tiny budgets: it learns the paper's 4-vs-2 game well past random, the
//! checkpoint flies exactly like the learner, runs resume and reproduce from their seed, and
//! what MAPPO does not do is refused by name.

use pursuit_learn::learners::MappoLearner;
use pursuit_learn::run::checkpoint::{self, Which};
use pursuit_learn::{ActorPolicy, Training};
use pursuit_runs::config::Algorithm;
use pursuit_runs::run_config::RunConfig;
use pursuit_sim::{evaluate, EvalPlan, Policy, PursuitEnv, RandomPolicy, StrategyChoice};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::path::Path;
use std::sync::atomic::AtomicBool;

fn preset(name: &str) -> RunConfig {
    let path = format!("{}/../../configs/{name}", env!("CARGO_MANIFEST_DIR"));
    RunConfig::from_toml_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// paper-4v2 with a small rollout, for the tests that do not measure learning.
fn small() -> RunConfig {
    let mut run = preset("paper-4v2.toml");
    run.mappo.envs = 8;
    run.mappo.rollout_steps = 16;
    run.train.eval_every = 100;
    run.train.eval_episodes = 10;
    run.train.checkpoint_every = 100;
    run
}

fn train(run: RunConfig, dir: &Path, episodes: u64) -> Training {
    let mut t = Training::new(run, Algorithm::Mappo, 7, dir).unwrap();
    t.run(episodes, &AtomicBool::new(false), &mut |_| {}).unwrap();
    t
}

/// episodes.jsonl without its wall-clock column.
fn rows_without_time(dir: &Path) -> Vec<serde_json::Value> {
    std::fs::read_to_string(dir.join("episodes.jsonl"))
        .unwrap()
        .lines()
        .map(|l| {
            let mut v: serde_json::Value = serde_json::from_str(l).unwrap();
            v.as_object_mut().unwrap().remove("wall_s");
            v
        })
        .collect()
}

#[test]
fn mappo_learns_the_paper_game_in_3000_episodes() {
    let dir = tempfile::tempdir().unwrap();
    let run = preset("paper-4v2.toml");
    train(run.clone(), dir.path(), 3000);
    let (mut learned, _, meta) = ActorPolicy::from_run(dir.path(), "learner", Which::Last).unwrap();
    assert_eq!(meta.algorithm, "mappo");
    let plan = || EvalPlan::new(200, 4242);
    let mix = StrategyChoice::Mix;
    let trained = evaluate(&run.scenario, mix, &mut learned, plan(), &mut ()).unwrap();
    let mut random = RandomPolicy::new(ChaCha8Rng::seed_from_u64(0));
    let floor = evaluate(&run.scenario, mix, &mut random, plan(), &mut ()).unwrap();
    assert!(floor.capture_rate < 0.15, "random should catch little: {floor:?}");
    // Measured 0.36 (the interceptor: 0.385); an actor that had not learned flies at the
    // random floor.
    assert!(
        trained.capture_rate > 0.28,
        "MAPPO after 3000 episodes: {trained:?}"
    );
}

#[test]
fn the_checkpoint_flies_exactly_like_the_learners_mean_actor() {
    let dir = tempfile::tempdir().unwrap();
    let run = small();
    let trainer = train(run.clone(), dir.path(), 150);
    let (mut loaded, loaded_run, meta) = ActorPolicy::from_run(dir.path(), "learner", Which::Last).unwrap();
    assert_eq!(loaded_run, run);
    assert_eq!(
        meta.updates,
        trainer.learner::<MappoLearner>().unwrap().learner().updates()
    );
    let mut own = ActorPolicy::new(
        vec![trainer
            .learner::<MappoLearner>()
            .unwrap()
            .learner()
            .actor_network()
            .unwrap()],
        4,
        run.scenario.observation_dim(),
    );
    let mut env = PursuitEnv::new(run.scenario.clone()).unwrap();
    for seed in 0..10 {
        let obs = env.reset(seed).concat();
        let (mut a, mut b) = (vec![0.0; 8], vec![0.0; 8]);
        loaded.act(&env.view(), &obs, &mut a);
        own.act(&env.view(), &obs, &mut b);
        assert_eq!(a, b);
        assert!(a.iter().any(|&x| x != 0.0));
    }
}

#[test]
fn the_same_seed_gives_the_same_run_and_a_resumed_run_continues_it() {
    let (a, b) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    train(small(), a.path(), 250);
    train(small(), b.path(), 250);
    assert_eq!(rows_without_time(a.path()), rows_without_time(b.path()));
    let actor = |d: &Path| {
        let (t, _, _) = checkpoint::load_which(d, Which::Last).unwrap();
        t["learner.net0.actor.l0.weight"]
            .flatten_all()
            .unwrap()
            .to_vec1::<f32>()
            .unwrap()
    };
    assert_eq!(actor(a.path()), actor(b.path()));

    // Stop at 120 (a checkpoint at the end), resume to 250: the logs hold every episode once,
    // in order, and the learner keeps its optimiser's and updates' counts.
    let c = tempfile::tempdir().unwrap();
    let first = train(small(), c.path(), 120);
    let updates = first.learner::<MappoLearner>().unwrap().learner().updates();
    let steps = first
        .learner::<MappoLearner>()
        .unwrap()
        .learner()
        .optimisers()
        .0
        .t;
    drop(first);
    let mut resumed = Training::resume(c.path()).unwrap();
    assert!(
        resumed.learner::<MappoLearner>().is_some(),
        "a MAPPO folder resumes as MAPPO"
    );
    assert_eq!(resumed.episodes_done(), 120);
    assert_eq!(
        resumed.learner::<MappoLearner>().unwrap().learner().updates(),
        updates
    );
    assert_eq!(
        resumed
            .learner::<MappoLearner>()
            .unwrap()
            .learner()
            .optimisers()
            .0
            .t,
        steps
    );
    resumed.run(250, &AtomicBool::new(false), &mut |_| {}).unwrap();
    let episodes: Vec<u64> = rows_without_time(c.path())
        .iter()
        .map(|r| r["episode"].as_u64().unwrap())
        .collect();
    assert_eq!(episodes, (0..250).collect::<Vec<_>>());
    let evals = std::fs::read_to_string(c.path().join("evals.jsonl")).unwrap();
    assert!(evals.lines().count() >= 2 && evals.contains("\"wall_s\""));
    // One row per update, each once, in order, the value warm-up's without a policy loss.
    let updates: Vec<serde_json::Value> = std::fs::read_to_string(c.path().join("updates.jsonl"))
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let numbers: Vec<u64> = updates.iter().map(|u| u["update"].as_u64().unwrap()).collect();
    assert_eq!(
        numbers,
        (0..resumed.learner::<MappoLearner>().unwrap().learner().updates()).collect::<Vec<_>>()
    );
    assert!(updates
        .iter()
        .all(|u| u["policy_loss"].is_f64() && u["approx_kl"].as_f64().unwrap() >= 0.0));
}

#[test]
fn what_mappo_does_not_do_is_refused_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let err = Training::new(preset("duel-4v2.toml"), Algorithm::Mappo, 1, dir.path())
        .err()
        .unwrap()
        .to_string();
    assert!(err.contains("mappo") && err.contains("two-sided"), "{err}");
    assert!(
        !dir.path().join("config.toml").exists(),
        "nothing written for a refused run"
    );

    train(small(), dir.path(), 20);
    // An off-policy learner cannot be read from a MAPPO checkpoint (value-check, exploit): no
    // critics.
    let (tensors, meta, path) = pursuit_learn::run::checkpoint::load(dir.path()).unwrap();
    let err = pursuit_learn::learners::learner_from_checkpoint(&tensors, &meta, &path)
        .err()
        .unwrap()
        .to_string();
    assert!(err.contains("MAPPO"), "{err}");

    let bad = "[mappo]\nenvs = 2\nrollout_steps = 2\nminibatches = 5\n";
    let err = RunConfig::from_toml_str(bad).unwrap_err().to_string();
    assert!(err.contains("mappo.minibatches") && err.contains('5'), "{err}");
    let err = RunConfig::from_toml_str("[mappo]\nclip = -0.1\n")
        .unwrap_err()
        .to_string();
    assert!(err.contains("mappo.clip") && err.contains("-0.1"), "{err}");
}

#[test]
fn the_anchor_is_the_starting_actor_and_survives_a_resume() {
    // mappo.anchor = 1 over 3 actor updates on a one-round interceptor clone: the anchor is
    // the actor the run started from, the term is logged (positive while its weight is, 0
    // after), and a resumed run pulls toward the same, checkpointed, anchor.
    let mut run = small();
    run.train.actor_init = pursuit_runs::config::ActorInit::CloneInterceptor;
    run.train.clone_rounds = 1;
    run.train.clone_episodes_per_round = 4;
    run.mappo.anchor = 1.0;
    run.mappo.anchor_updates = 3;
    let dir = tempfile::tempdir().unwrap();
    let first = train(run, dir.path(), 120);
    let weights = |net: pursuit_learn::nets::network::Mlp| net.flatten().unwrap();
    let mappo = first.learner::<MappoLearner>().unwrap().learner();
    let anchor = weights(mappo.anchor_network().unwrap().expect("an anchor"));
    assert_ne!(
        anchor,
        weights(mappo.actor_network().unwrap()),
        "the actor has moved"
    );
    drop(first);
    let resumed = Training::resume(dir.path()).unwrap();
    let again = resumed.learner::<MappoLearner>().unwrap().learner();
    assert_eq!(weights(again.anchor_network().unwrap().unwrap()), anchor);
    let losses: Vec<f64> = std::fs::read_to_string(dir.path().join("updates.jsonl"))
        .unwrap()
        .lines()
        .map(|l| {
            serde_json::from_str::<serde_json::Value>(l).unwrap()["anchor_loss"]
                .as_f64()
                .unwrap()
        })
        .collect();
    assert!(losses.len() > 4, "{losses:?}");
    // Weights 1, 2/3 and 1/3 in the first three actor updates (the first starts at the
    // anchor and leaves it within its minibatches), 0 from the fourth on.
    assert!(losses[1] > 0.0 && losses[2] > 0.0, "{losses:?}");
    assert!(losses[3..].iter().all(|&l| l == 0.0), "{losses:?}");
}
