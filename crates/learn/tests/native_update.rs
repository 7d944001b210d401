//! The native update (`native_update.rs`) against candle's graph (`candle_update.rs`): from the same
//! networks, on the same minibatches and noise draws, both paths must leave every network
//! (actors, critics, twins, targets) and every loss equal to float rounding, for each
//! learner shape the options give.

use pursuit_learn::algorithms::m3ddpg::{M3ddpg, UpdateStats};
use pursuit_learn::apps::bench::fill_with_random_play;
use pursuit_learn::data::replay::{Batch, ReplayBuffer};
use pursuit_learn::learners::transition_layout;
use pursuit_runs::config::Algorithm;
use pursuit_runs::config::{CriticInput, UpdateBackend};
use pursuit_runs::run_config::RunConfig;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn preset() -> RunConfig {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../configs/paper-4v2.toml"
    ))
    .unwrap();
    RunConfig::from_toml_str(&text).unwrap()
}

/// Every parameter of every network of the learner, network by network.
fn networks(learner: &M3ddpg) -> Vec<Vec<f32>> {
    learner
        .nets()
        .iter()
        .flat_map(|s| {
            let mut nets = vec![&s.actor, &s.critic, &s.target_actor, &s.target_critic];
            nets.extend(s.critic2.iter().chain(s.target_critic2.iter()));
            nets.into_iter().map(|m| m.flatten().unwrap())
        })
        .collect()
}

/// Relative L2 distance of two parameter vectors.
fn relative_distance(a: &[f32], b: &[f32]) -> f64 {
    let diff: f64 = a
        .iter()
        .zip(b)
        .map(|(x, y)| (*x as f64 - *y as f64).powi(2))
        .sum();
    let norm: f64 = a.iter().map(|x| (*x as f64).powi(2)).sum();
    (diff / norm.max(1e-30)).sqrt()
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-4 * a.abs().max(b.abs()).max(1e-3)
}

fn compare(name: &str, algorithm: Algorithm, edit: impl Fn(&mut RunConfig)) {
    compare_on(name, algorithm, &|n| vec![0; n], edit);
}

/// `compare` with the agents on `sides(n)` (two teams: the two-sided game's critic order).
fn compare_on(
    name: &str,
    algorithm: Algorithm,
    sides: &dyn Fn(usize) -> Vec<usize>,
    edit: impl Fn(&mut RunConfig),
) {
    let mut run = preset();
    edit(&mut run);
    let n = run.scenario.n_pursuers();
    let obs_dim = run.scenario.observation_dim();
    let mut buffer = ReplayBuffer::new(transition_layout(&run.scenario), 3000);
    fill_with_random_play(&mut buffer, &run.scenario, &run.train, 3000, 7).unwrap();
    let learner = |backend| {
        let mut train = run.train.clone();
        train.update_backend = backend;
        M3ddpg::new(
            algorithm,
            &sides(n),
            obs_dim,
            &train,
            &mut ChaCha8Rng::seed_from_u64(5),
        )
        .unwrap()
    };
    let mut native = learner(UpdateBackend::Native);
    let mut reference = learner(UpdateBackend::Candle);
    assert!(native.uses_native_update() && !reference.uses_native_update());
    let (mut rng_native, mut rng_reference) = (ChaCha8Rng::seed_from_u64(9), ChaCha8Rng::seed_from_u64(9));
    let mut sample_rng = ChaCha8Rng::seed_from_u64(11);
    let mut batch = Batch::default();
    for step in 0..6 {
        buffer.sample_into(run.train.batch_size, &mut sample_rng, &mut batch);
        let a: UpdateStats = native.update(&batch, &mut rng_native).unwrap();
        let b: UpdateStats = reference.update(&batch, &mut rng_reference).unwrap();
        assert!(
            close(a.critic_loss, b.critic_loss),
            "{name} update {step}: critic loss {a:?} vs {b:?}"
        );
        assert!(
            close(a.q_mean, b.q_mean),
            "{name} update {step}: q_mean {a:?} vs {b:?}"
        );
        assert_eq!(
            a.actor_loss.is_some(),
            b.actor_loss.is_some(),
            "{name} update {step}"
        );
        if let (Some(x), Some(y)) = (a.actor_loss, b.actor_loss) {
            assert!(close(x, y), "{name} update {step}: actor loss {x} vs {y}");
        }
        for (k, (x, y)) in networks(&native).iter().zip(networks(&reference)).enumerate() {
            let d = relative_distance(x, &y);
            assert!(d < 1e-5, "{name} update {step}: network {k} differs by {d:e}");
        }
    }
    assert_eq!(native.updates(), 6);
}

#[test]
fn default_learner_matches_candle() {
    compare("default", Algorithm::M3ddpg, |_| {});
}

#[test]
fn two_teams_match_candle() {
    // Agents 0-1 against 2-3: one shared set per team, each critic seeing its team first and
    // the opponents after, MAAL on both blocks with their own step sizes.
    let teams = |n: usize| (0..n).map(|i| usize::from(i >= n / 2)).collect();
    compare_on("two teams", Algorithm::M3ddpg, &teams, |r| {
        r.train.maal_alpha_opponent = 0.3
    });
    compare_on("two teams, global critic", Algorithm::M3ddpg, &teams, |r| {
        r.train.critic_input = CriticInput::Global
    });
}

#[test]
fn global_critic_and_separate_networks_match_candle() {
    compare("global", Algorithm::M3ddpg, |r| {
        r.train.critic_input = CriticInput::Global
    });
    compare("separate", Algorithm::M3ddpg, |r| r.train.share_networks = false);
}

#[test]
fn single_critic_maddpg_and_odd_batches_match_candle() {
    compare(
        "one critic, every update moves the actor",
        Algorithm::M3ddpg,
        |r| {
            r.train.twin_critic = false;
            r.train.policy_delay = 1;
            r.train.target_noise_std = 0.0;
        },
    );
    compare("maddpg", Algorithm::Maddpg, |_| {});
    // A batch that is not a whole number of chunks, and other widths.
    compare("batch 100, 3 layers", Algorithm::M3ddpg, |r| {
        r.train.batch_size = 100;
        r.train.hidden = vec![32, 48, 16];
    });
    compare("an actor wider than the critics", Algorithm::M3ddpg, |r| {
        r.train.actor_hidden = vec![96, 80];
    });
}

#[test]
fn single_pursuer_matches_candle() {
    compare("1v1", Algorithm::M3ddpg, |r| {
        r.scenario.pursuers.count = 1;
        r.scenario.evaders.count = 1;
    });
}

#[test]
fn smoothness_penalty_matches_candle() {
    // A weight large enough that the term moves the actor as much as Q does.
    compare("smoothness 1.0", Algorithm::M3ddpg, |r| {
        r.train.action_smoothness = 1.0;
        r.train.policy_delay = 1;
    });
    compare(
        "smoothness, separate networks, odd batch",
        Algorithm::M3ddpg,
        |r| {
            r.train.action_smoothness = 0.3;
            r.train.share_networks = false;
            r.train.batch_size = 100;
        },
    );
}
