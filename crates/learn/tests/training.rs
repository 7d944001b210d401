//! Training end to end on tiny budgets: M3DDPG learns an easy chase, checkpoints round-trip
//! to identical actions, runs resume, and bad checkpoints are refused with a clear message.

use pursuit_learn::run::checkpoint::{self, Which};
use pursuit_learn::{ActorPolicy, Training};
use pursuit_runs::config::Algorithm;
use pursuit_runs::run_config::RunConfig;
use pursuit_sim::{
    derive_seed, evaluate, EvalPlan, EvalStats, Policy, PursuitEnv, RandomPolicy, StrategyChoice,
};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::path::Path;
use std::sync::atomic::AtomicBool;

fn smoke_config() -> RunConfig {
    let text =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/smoke-1v1.toml")).unwrap();
    RunConfig::from_toml_str(&text).unwrap()
}

fn straight(run: &RunConfig, policy: &mut dyn Policy, episodes: u64) -> EvalStats {
    let plan = EvalPlan::new(episodes, 99);
    evaluate(&run.scenario, StrategyChoice::Straight, policy, plan, &mut ()).unwrap()
}

fn train(run: RunConfig, algorithm: Algorithm, dir: &Path, episodes: u64) -> Training {
    let mut trainer = Training::new(run, algorithm, 3, dir).unwrap();
    trainer
        .run(episodes, &AtomicBool::new(false), &mut |_| {})
        .unwrap();
    trainer
}

#[test]
fn m3ddpg_learns_an_easy_chase() {
    let dir = tempfile::tempdir().unwrap();
    let run = smoke_config();
    train(run.clone(), Algorithm::M3ddpg, dir.path(), run.train.episodes);
    let (mut learned, _, meta) = ActorPolicy::from_run(dir.path(), "learner", Which::Last).unwrap();
    assert_eq!(meta.episode, 300);
    let trained = straight(&run, &mut learned, 100);
    let random = straight(&run, &mut RandomPolicy::new(ChaCha8Rng::seed_from_u64(0)), 100);
    assert!(
        random.capture_rate < 0.35,
        "the task should not be easy by chance: {random:?}"
    );
    assert!(
        trained.capture_rate >= 0.6,
        "M3DDPG after 300 episodes: {trained:?}"
    );
}

#[test]
fn checkpoint_round_trip_gives_identical_actions() {
    let dir = tempfile::tempdir().unwrap();
    let mut run = smoke_config();
    run.train.warmup_steps = 100;
    let trainer = train(run.clone(), Algorithm::M3ddpg, dir.path(), 20);
    let (mut loaded, loaded_run, _) = ActorPolicy::from_run(dir.path(), "learner", Which::Last).unwrap();
    assert_eq!(loaded_run, run);
    let mut env = PursuitEnv::new(run.scenario.clone()).unwrap();
    for seed in 0..20 {
        let obs = env.reset(seed).concat();
        let mut expected = vec![0.0; 2];
        trainer.m3ddpg().unwrap().act(&obs, 1, &mut expected).unwrap();
        let mut got = vec![0.0; 2];
        loaded.act(&env.view(), &obs, &mut got);
        assert_eq!(expected, got);
    }
    // Two joint rows claimed for one row's observations: an error naming the buffer, no panic.
    let obs = env.reset(0).concat();
    let err = trainer
        .m3ddpg()
        .unwrap()
        .act(&obs, 2, &mut [0.0; 4])
        .unwrap_err()
        .to_string();
    assert_eq!(err, "observations (rows x n x obs_dim) has 32 items, expected 64");
}

#[test]
fn resume_continues_the_logs_and_the_episode_count() {
    let dir = tempfile::tempdir().unwrap();
    let mut run = smoke_config();
    run.train.warmup_steps = 100;
    run.train.checkpoint_every = 10;
    train(run, Algorithm::Maddpg, dir.path(), 25);
    let (_, meta, _) = checkpoint::load(dir.path()).unwrap();
    assert_eq!((meta.episode, meta.algorithm.as_str()), (25, "maddpg"));
    let mut resumed = Training::resume(dir.path()).unwrap();
    assert_eq!(resumed.episodes_done(), 25);
    let summary = resumed.run(40, &AtomicBool::new(false), &mut |_| {}).unwrap();
    assert_eq!(summary.episodes, 40);
    let rows = pursuit_runs::logging::read_rows(&dir.path().join("episodes.jsonl")).unwrap();
    let episodes: Vec<u64> = rows.iter().map(|r| r.episode).collect();
    assert_eq!(episodes, (0..40).collect::<Vec<_>>());
    assert!(rows.windows(2).all(|w| w[1].env_steps >= w[0].env_steps));
    let csv = std::fs::read_to_string(dir.path().join("episodes.csv")).unwrap();
    assert_eq!(csv.lines().count(), 41);
    assert!(csv.starts_with(
        "episode,env_steps,mean_reward,global_reward,captures,outcome,weight_mean,weight_var,critic_loss,actor_loss,q_mean,wall_s"
    ));
    // A fresh run into an existing run folder is refused.
    let err = Training::new(smoke_config(), Algorithm::Maddpg, 0, dir.path())
        .err()
        .unwrap()
        .to_string();
    assert!(err.contains("already holds a run"), "{err}");
}

#[test]
fn stop_flag_ends_the_run_with_a_checkpoint() {
    let dir = tempfile::tempdir().unwrap();
    let mut trainer = Training::new(smoke_config(), Algorithm::M3ddpg, 1, dir.path()).unwrap();
    let summary = trainer.run(1000, &AtomicBool::new(true), &mut |_| {}).unwrap();
    assert!(summary.interrupted);
    let (_, meta, _) = checkpoint::load(dir.path()).unwrap();
    assert_eq!(meta.episode, 0);
}

#[test]
fn mismatched_truncated_or_half_swapped_checkpoints() {
    let dir = tempfile::tempdir().unwrap();
    let mut run = smoke_config();
    run.train.warmup_steps = 50;
    train(run, Algorithm::M3ddpg, dir.path(), 5);
    let ckpt = dir.path().join("checkpoint");

    // A kill between the two renames of a save leaves only checkpoint.old: still readable.
    std::fs::rename(&ckpt, dir.path().join("checkpoint.old")).unwrap();
    std::fs::create_dir(dir.path().join("checkpoint.partial")).unwrap();
    assert!(ActorPolicy::from_run(dir.path(), "learner", Which::Last).is_ok());
    std::fs::rename(dir.path().join("checkpoint.old"), &ckpt).unwrap();

    // Config that asks for other network widths.
    let meta_path = ckpt.join("meta.json");
    let original = std::fs::read_to_string(&meta_path).unwrap();
    let widened = original.replace("hidden = [32, 32]", "hidden = [48, 32]");
    assert_ne!(widened, original);
    std::fs::write(&meta_path, &widened).unwrap();
    let err = Training::resume(dir.path()).err().unwrap().to_string();
    assert!(
        err.contains("has shape") && err.contains("learner.net0.actor.l0.weight"),
        "{err}"
    );
    std::fs::write(&meta_path, &original).unwrap();

    // A truncated tensor file.
    let networks = ckpt.join("networks.safetensors");
    let bytes = std::fs::read(&networks).unwrap();
    std::fs::write(&networks, &bytes[..bytes.len() / 2]).unwrap();
    let err = ActorPolicy::from_run(dir.path(), "learner", Which::Last)
        .err()
        .unwrap()
        .to_string();
    assert!(
        err.contains("truncated or corrupt") && err.contains("networks.safetensors"),
        "{err}"
    );

    // No checkpoint at all.
    let empty = tempfile::tempdir().unwrap();
    let err = ActorPolicy::from_run(empty.path(), "learner", Which::Last)
        .err()
        .unwrap()
        .to_string();
    assert!(err.contains("no checkpoint"), "{err}");
}

#[test]
fn periodic_evaluation_keeps_the_best_checkpoint() {
    let dir = tempfile::tempdir().unwrap();
    let mut run = smoke_config();
    run.train.warmup_steps = 100;
    run.train.eval_every = 10;
    run.train.eval_episodes = 8;
    run.train.checkpoint_every = 15;
    train(run.clone(), Algorithm::M3ddpg, dir.path(), 40);
    let evals: Vec<pursuit_runs::logging::EvalRow> =
        pursuit_runs::logging::read_jsonl(&dir.path().join("evals.jsonl")).unwrap();
    assert_eq!(
        evals.iter().map(|e| e.episode).collect::<Vec<_>>(),
        vec![10, 20, 30, 40]
    );
    assert!(evals[0].best, "the first evaluation is the best so far");
    // The best survives the later checkpoint swaps and holds the best row's actors: flying
    // the periodic evaluation's own episodes again gives its capture rate.
    assert!(checkpoint::has_best(dir.path()));
    let best_row = evals.iter().rfind(|e| e.best).unwrap();
    let (_, meta, _) = checkpoint::load_which(dir.path(), Which::Best).unwrap();
    assert_eq!(meta.episode, best_row.episode);
    let (mut best, _, _) = ActorPolicy::from_run(dir.path(), "learner", Which::Best).unwrap();
    let plan = EvalPlan::new(8, pursuit_learn::run::evaluation::PERIODIC_EVAL_SEED);
    let kind = run.scenario.evader_strategy.kind;
    let again = evaluate(&run.scenario, kind, &mut best, plan, &mut ()).unwrap();
    assert_eq!(again.capture_rate, best_row.capture_rate);
    // Every later evaluation marked best is no worse than the ones before it.
    let mut top = (f64::NEG_INFINITY, f64::NEG_INFINITY);
    for e in &evals {
        let better = e.capture_rate > top.0 || (e.capture_rate == top.0 && e.mean_return > top.1);
        assert_eq!(e.best, better, "episode {}", e.episode);
        if better {
            top = (e.capture_rate, e.mean_return);
        }
    }
}

#[test]
fn a_cloned_start_flies_like_the_interceptor_before_any_update() {
    let dir = tempfile::tempdir().unwrap();
    let mut run = smoke_config();
    run.train.actor_init = pursuit_runs::config::ActorInit::CloneInterceptor;
    let trainer = Training::new(run.clone(), Algorithm::M3ddpg, 3, dir.path()).unwrap();
    assert_eq!(trainer.m3ddpg().unwrap().updates(), 0);
    let obs_dim = trainer.m3ddpg().unwrap().obs_dim();
    let mut cloned = ActorPolicy::new(trainer.m3ddpg().unwrap().actors(), 1, obs_dim);
    let cloned = straight(&run, &mut cloned, 100);
    let scripted = straight(&run, &mut pursuit_sim::ScriptedInterceptor, 100);
    let random = straight(&run, &mut RandomPolicy::new(ChaCha8Rng::seed_from_u64(0)), 100);
    assert!(
        scripted.capture_rate > random.capture_rate + 0.3,
        "{scripted:?} {random:?}"
    );
    assert!(
        cloned.capture_rate >= 0.9 * scripted.capture_rate,
        "clone {cloned:?} vs interceptor {scripted:?}"
    );
}

#[test]
fn value_check_measures_the_discounted_returns_of_the_episodes_it_flies() {
    let dir = tempfile::tempdir().unwrap();
    let mut run = smoke_config();
    run.train.warmup_steps = 100;
    train(run.clone(), Algorithm::M3ddpg, dir.path(), 20);
    let check = pursuit_learn::apps::value_check::value_check(
        dir.path(),
        Which::Last,
        StrategyChoice::Straight,
        5,
        17,
    )
    .unwrap();
    // The same five episodes flown here, returns summed forward from each step.
    let (mut actors, _, _) = ActorPolicy::from_run(dir.path(), "learner", Which::Last).unwrap();
    let mut scenario = run.scenario.clone();
    scenario.evader_strategy.kind = StrategyChoice::Straight;
    let mut env = PursuitEnv::new(scenario).unwrap();
    let (gamma, scale) = (run.train.gamma, run.train.reward_scale);
    let mut returns = Vec::new();
    for k in 0..5 {
        let mut obs = env.reset(derive_seed(17, k)).concat();
        let mut rewards = Vec::new();
        while !env.outcome().is_done() {
            let mut a = vec![0.0f32; 2];
            actors.act(&env.view(), &obs, &mut a);
            let step = env.step(&[[a[0], a[1]]]).unwrap();
            rewards.push(step.rewards[0] as f64 * scale);
            obs = step.observations.concat();
        }
        for t in 0..rewards.len() {
            returns.push(
                (t..rewards.len())
                    .map(|u| gamma.powi((u - t) as i32) * rewards[u])
                    .sum::<f64>(),
            );
        }
    }
    assert_eq!(check.rows, returns.len());
    let mean = returns.iter().sum::<f64>() / returns.len() as f64;
    assert!(
        (check.mean_return - mean).abs() < 1e-6,
        "{} vs {mean}",
        check.mean_return
    );
    assert!(check.mean_q.is_finite() && (-1.0..=1.0).contains(&check.correlation));
    assert_eq!(check.by_step.iter().map(|s| s.rows).sum::<usize>(), check.rows);
}

/// The formats' actor reader (`pursuit_runs::actor_file`, what Python flies a run's team
/// with) gives the trained actor's actions on the states of an episode, to rounding.
#[test]
fn the_formats_actor_reader_flies_as_the_learner_does() {
    let dir = tempfile::tempdir().unwrap();
    let mut run = smoke_config();
    run.train.warmup_steps = 100;
    train(run.clone(), Algorithm::Maddpg, dir.path(), 8);
    let (mut policy, _, _) = ActorPolicy::from_run(dir.path(), "learner", Which::Last).unwrap();
    let reader = pursuit_runs::actor_file::ActorWeights::read(dir.path(), 0, Which::Last).unwrap();
    let mut env = PursuitEnv::new(run.scenario.clone()).unwrap();
    let width = env.observation_dim();
    let n = run.scenario.n_pursuers();
    let mut obs: Vec<f32> = env.reset(4).concat();
    let mut worst = 0.0f32;
    for _ in 0..30 {
        let mut actions = vec![0.0f32; 2 * n];
        policy.act(&env.view(), &obs, &mut actions);
        let read = reader.act(&obs, n, width).unwrap();
        for (a, b) in actions.iter().zip(&read) {
            worst = worst.max((a - b).abs());
        }
        let pairs: Vec<[f32; 2]> = actions.chunks(2).map(|c| [c[0], c[1]]).collect();
        let step = env.step(&pairs).unwrap();
        if step.info.outcome != pursuit_sim::Outcome::Running {
            break;
        }
        obs = step.observations.concat();
    }
    assert!(worst < 1e-5, "the two actors differ by {worst}");
}
