//! Snapshots: a `PursuitEnv` or `VecEnv` rebuilt from its snapshot steps exactly like the
//! original, bit for bit, through the episode's end and the next ones; text that is not a
//! snapshot, or one whose parts do not fit together, is refused with the reason.

use pursuit_sim::{PursuitEnv, ScenarioConfig, StrategyChoice, VecEnv};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn bits(x: &[f32]) -> Vec<u32> {
    x.iter().map(|v| v.to_bits()).collect()
}

#[test]
fn an_env_from_its_snapshot_steps_like_the_original() {
    let mut cfg = ScenarioConfig::paper(4, 2);
    cfg.evader_strategy.kind = StrategyChoice::Mix;
    let mut env = PursuitEnv::new(cfg).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let n = env.n();
    let (mut obs_a, mut obs_b) = (
        vec![0.0; n * env.observation_dim()],
        vec![0.0; n * env.observation_dim()],
    );
    let (mut r_a, mut r_b) = (vec![0.0; n], vec![0.0; n]);
    env.reset(9);
    let mut actions = vec![0.0f32; 2 * n];
    for _ in 0..5 {
        actions.iter_mut().for_each(|a| *a = rng.random_range(-1.0..=1.0));
        env.step_into(&actions, &mut obs_a, &mut r_a).unwrap();
    }
    let mut copy = PursuitEnv::from_snapshot(&env.snapshot()).unwrap();
    assert_eq!(copy.snapshot(), env.snapshot());
    let mut steps = 0;
    for episode in 0..3 {
        loop {
            actions.iter_mut().for_each(|a| *a = rng.random_range(-1.0..=1.0));
            let a = env.step_into(&actions, &mut obs_a, &mut r_a).unwrap();
            let b = copy.step_into(&actions, &mut obs_b, &mut r_b).unwrap();
            steps += 1;
            assert_eq!(
                (a, bits(&obs_a), bits(&r_a)),
                (b, bits(&obs_b), bits(&r_b)),
                "step {steps}"
            );
            assert_eq!(env.step_info(), copy.step_info());
            if a.is_done() {
                break;
            }
        }
        env.reset(100 + episode);
        copy.reset(100 + episode);
    }
    assert!(steps > 20);
}

#[test]
fn a_batch_from_its_snapshot_steps_like_the_original_through_its_resets() {
    let cfg = ScenarioConfig::paper(4, 2);
    let mut envs = VecEnv::new(&cfg, 6, 3).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    let mut actions = vec![0.0f32; 6 * 4 * 2];
    for _ in 0..37 {
        actions.iter_mut().for_each(|a| *a = rng.random_range(-1.0..=1.0));
        envs.step(&actions).unwrap();
    }
    let mut copy = VecEnv::from_snapshot(&envs.snapshot()).unwrap();
    let mut resets = 0;
    for t in 0..400 {
        actions.iter_mut().for_each(|a| *a = rng.random_range(-1.0..=1.0));
        envs.step(&actions).unwrap();
        copy.step(&actions).unwrap();
        assert_eq!(bits(envs.observations()), bits(copy.observations()), "step {t}");
        assert_eq!(bits(envs.final_observations()), bits(copy.final_observations()));
        assert_eq!(bits(envs.rewards()), bits(copy.rewards()));
        assert_eq!(
            (envs.terminated(), envs.truncated()),
            (copy.terminated(), copy.truncated())
        );
        resets += envs.terminated().iter().filter(|&&d| d).count();
    }
    assert!(
        resets > 10,
        "the copies went through {resets} resets, each from the slot's own seed stream"
    );
}

#[test]
fn text_that_is_not_a_fitting_snapshot_is_refused_with_the_reason() {
    let env = PursuitEnv::new(ScenarioConfig::paper(2, 2)).unwrap();
    let err = PursuitEnv::from_snapshot("{not json").unwrap_err().to_string();
    assert!(err.contains("environment snapshot"), "{err}");
    // A snapshot whose evader list lost an evader.
    let mut value: serde_json::Value = serde_json::from_str(&env.snapshot()).unwrap();
    value["evaders"].as_array_mut().unwrap().pop();
    let err = PursuitEnv::from_snapshot(&value.to_string())
        .unwrap_err()
        .to_string();
    assert!(err.contains("buffer lengths"), "{err}");
    // An allocation naming an evader that does not exist.
    let mut value: serde_json::Value = serde_json::from_str(&env.snapshot()).unwrap();
    value["allocation"]["target"][0] = 7.into();
    let err = PursuitEnv::from_snapshot(&value.to_string())
        .unwrap_err()
        .to_string();
    assert!(err.contains("evader index 7"), "{err}");
    // A config that does not validate is refused by its own message.
    let mut value: serde_json::Value = serde_json::from_str(&env.snapshot()).unwrap();
    value["config"]["episode"]["dt"] = (-1.0).into();
    let err = PursuitEnv::from_snapshot(&value.to_string())
        .unwrap_err()
        .to_string();
    assert!(err.contains("episode.dt"), "{err}");
    let batch = VecEnv::new(&ScenarioConfig::paper(2, 2), 2, 0).unwrap();
    let mut value: serde_json::Value = serde_json::from_str(&batch.snapshot()).unwrap();
    value["rewards"].as_array_mut().unwrap().pop();
    let Err(err) = VecEnv::from_snapshot(&value.to_string()) else {
        panic!("a batch with a short reward buffer was taken");
    };
    let err = err.to_string();
    assert!(
        err.contains("batch snapshot") && err.contains("do not fit"),
        "{err}"
    );
}

/// Next-step autoreset: the ended episode's last observation comes out at its end, and the
/// step after it, whatever its action, starts the next episode (the observation that
/// same-step autoreset gives at the end), with zero rewards and no termination.
#[test]
fn next_step_autoreset_starts_the_next_episode_one_step_later() {
    use pursuit_sim::Autoreset;
    let cfg = ScenarioConfig::paper(4, 2);
    let mut same = VecEnv::new(&cfg, 1, 4).unwrap();
    let mut next = VecEnv::new(&cfg, 1, 4)
        .unwrap()
        .with_autoreset(Autoreset::NextStep);
    assert_eq!(next.autoreset(), Autoreset::NextStep);
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let mut episodes = 0;
    for _ in 0..600 {
        let a: Vec<f32> = (0..8).map(|_| rng.random_range(-1.0..=1.0)).collect();
        same.step(&a).unwrap();
        next.step(&a).unwrap();
        assert_eq!(bits(same.rewards()), bits(next.rewards()));
        if same.terminated()[0] || same.truncated()[0] {
            episodes += 1;
            assert_eq!(
                (next.terminated()[0], next.truncated()[0]),
                (same.terminated()[0], same.truncated()[0])
            );
            assert_eq!(
                bits(next.observations()),
                bits(same.final_observations()),
                "the last observation"
            );
            // The restart step ignores its action, even a NaN one.
            next.step(&[f32::NAN; 8]).unwrap();
            assert_eq!(
                bits(next.observations()),
                bits(same.observations()),
                "the next episode's first"
            );
            assert!(next.rewards().iter().all(|&r| r == 0.0));
            assert!(!next.terminated()[0] && !next.truncated()[0]);
        } else {
            assert_eq!(bits(same.observations()), bits(next.observations()));
        }
    }
    assert!(episodes >= 5, "{episodes} episodes compared");
    // A snapshot keeps the mode.
    assert_eq!(
        VecEnv::from_snapshot(&next.snapshot()).unwrap().autoreset(),
        Autoreset::NextStep
    );
}
