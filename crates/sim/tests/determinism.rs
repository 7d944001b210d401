//! Same seed, same trajectory, bit for bit: single environments, the batched `VecEnv` under
//! any thread count, auto-reset, and properties of spawning and motion over random inputs.

use proptest::prelude::*;
use pursuit_sim::{derive_seed, EvaderStrategy, Outcome, PursuitEnv, ScenarioConfig, StepPool, VecEnv};
use pursuit_sim::{Policy, RandomPolicy};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Every float of an episode's observations and rewards, as bits.
fn episode_bits(cfg: &ScenarioConfig, seed: u64, policy_seed: u64) -> Vec<u32> {
    let mut env = PursuitEnv::new(cfg.clone()).unwrap();
    let mut policy = RandomPolicy::new(ChaCha8Rng::seed_from_u64(policy_seed));
    let n = env.n();
    let mut obs = vec![0.0; n * env.observation_dim()];
    let mut rewards = vec![0.0; n];
    let mut actions = vec![0.0; 2 * n];
    env.reset_into(seed, &mut obs).unwrap();
    let mut bits: Vec<u32> = obs.iter().map(|x| x.to_bits()).collect();
    loop {
        policy.act(&env.view(), &obs, &mut actions);
        let outcome = env.step_into(&actions, &mut obs, &mut rewards).unwrap();
        bits.extend(obs.iter().chain(&rewards).map(|x| x.to_bits()));
        if outcome.is_done() {
            return bits;
        }
    }
}

#[test]
fn same_seed_same_episode_bit_for_bit() {
    let cfg = ScenarioConfig::paper(4, 2);
    for seed in [0, 1, 42] {
        assert_eq!(episode_bits(&cfg, seed, 9), episode_bits(&cfg, seed, 9));
    }
    assert_ne!(episode_bits(&cfg, 1, 9), episode_bits(&cfg, 2, 9));
}

/// How a test steps its VecEnv.
#[derive(Clone, Copy)]
enum Stepping {
    /// `step` on a rayon pool of this many threads.
    Rayon(usize),
    /// `step_on_this_thread`.
    ThisThread,
    /// `step_on` a `StepPool` of this many threads.
    Pool(usize),
}

/// Steps a VecEnv with seeded random actions and collects every buffer it fills.
fn vec_env_bits(cfg: &ScenarioConfig, batch: usize, steps: usize, how: Stepping) -> Vec<u32> {
    let threads = match how {
        Stepping::Rayon(t) | Stepping::Pool(t) => t,
        Stepping::ThisThread => 1,
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    let step_pool = StepPool::new(threads).unwrap();
    pool.install(|| {
        let mut venv = VecEnv::new(cfg, batch, 11).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let mut actions = vec![0.0f32; batch * venv.n() * 2];
        let mut bits: Vec<u32> = venv.observations().iter().map(|x| x.to_bits()).collect();
        for _ in 0..steps {
            for a in actions.iter_mut() {
                *a = rand::Rng::random_range(&mut rng, -1.0..=1.0);
            }
            match how {
                Stepping::Rayon(_) => venv.step(&actions).unwrap(),
                Stepping::ThisThread => venv.step_on_this_thread(&actions).unwrap(),
                Stepping::Pool(_) => venv.step_on(&actions, &step_pool).unwrap(),
            }
            bits.extend(
                venv.observations()
                    .iter()
                    .chain(venv.rewards())
                    .map(|x| x.to_bits()),
            );
            let per_obs = venv.n() * venv.observation_dim();
            for (b, ended) in venv.terminated().iter().zip(venv.truncated()).enumerate() {
                if *ended.0 || *ended.1 {
                    let last = &venv.final_observations()[b * per_obs..(b + 1) * per_obs];
                    bits.extend(last.iter().map(|x| x.to_bits()));
                }
            }
            bits.extend(venv.captures().iter().chain(venv.collisions()).copied());
            bits.extend(
                venv.terminated()
                    .iter()
                    .chain(venv.truncated())
                    .map(|&b| b as u32),
            );
        }
        bits
    })
}

#[test]
fn vec_env_is_identical_with_one_or_two_threads_or_no_pool() {
    let cfg = ScenarioConfig::paper(4, 2);
    let one = vec_env_bits(&cfg, 96, 150, Stepping::Rayon(1));
    assert_eq!(one, vec_env_bits(&cfg, 96, 150, Stepping::Rayon(2)));
    assert_eq!(one, vec_env_bits(&cfg, 96, 150, Stepping::ThisThread));
    // A step pool cuts the batch into one share per thread, uneven ones included (96 / 5),
    // and more threads than environments leaves some shares empty.
    for threads in [1, 2, 5] {
        assert_eq!(
            one,
            vec_env_bits(&cfg, 96, 150, Stepping::Pool(threads)),
            "{threads} threads"
        );
    }
    let small = vec_env_bits(&cfg, 3, 60, Stepping::ThisThread);
    assert_eq!(small, vec_env_bits(&cfg, 3, 60, Stepping::Pool(4)));
}

/// FNV-1a over the words: a short fingerprint of a long trajectory.
fn digest(bits: &[u32]) -> u64 {
    bits.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &w| {
        w.to_le_bytes()
            .iter()
            .fold(h, |h, &b| (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3))
    })
}

/// Trajectories recorded before the env's speed work (issue 11): observations, rewards,
/// final observations, captures, collisions and episode ends of seeded random play, for the
/// default encoding, the paper's, a short communication range (empty neighbour slots) and a
/// large team (re-allocations after captures). A faster env must reproduce them bit for bit.
#[test]
fn trajectories_match_the_recorded_digests() {
    let mut paper_layout = ScenarioConfig::paper(4, 2);
    paper_layout.observation.encoding = pursuit_sim::ObservationEncoding::Paper;
    let mut short_range = ScenarioConfig::paper(8, 4);
    short_range.sensing.comm_range = 60.0;
    let cases = [
        (
            "4v2 egocentric",
            ScenarioConfig::paper(4, 2),
            64,
            300,
            5_512_905_028_285_709_115u64,
        ),
        (
            "4v2 paper layout",
            paper_layout,
            64,
            300,
            5_211_847_054_190_616_916,
        ),
        (
            "8v4 comm range 60 m",
            short_range,
            32,
            300,
            8_015_217_072_949_574_195,
        ),
        (
            "64v32",
            ScenarioConfig::paper(64, 32),
            4,
            200,
            12_749_549_812_012_571_247,
        ),
    ];
    let got: Vec<(&str, u64)> = cases
        .iter()
        .map(|(name, cfg, batch, steps, _)| {
            (
                *name,
                digest(&vec_env_bits(cfg, *batch, *steps, Stepping::ThisThread)),
            )
        })
        .collect();
    let want: Vec<(&str, u64)> = cases.iter().map(|c| (c.0, c.4)).collect();
    assert_eq!(got, want);
}

#[test]
fn vec_env_slots_match_single_environments_and_auto_reset() {
    let mut cfg = ScenarioConfig::paper(2, 2);
    cfg.episode.max_steps = 40;
    let batch = 3;
    let mut venv = VecEnv::new(&cfg, batch, 77).unwrap();
    let mut singles: Vec<PursuitEnv> = (0..batch)
        .map(|_| PursuitEnv::new(cfg.clone()).unwrap())
        .collect();
    // Slot b's episode seeds are the stream derived from (77, b); read its first seed off
    // the environment it reset.
    for (b, single) in singles.iter_mut().enumerate() {
        single.reset(venv.env(b).seed());
    }
    let per_obs = venv.n() * venv.observation_dim();
    let actions = vec![0.3f32; batch * 4];
    let mut finished = 0;
    for _ in 0..100 {
        venv.step(&actions).unwrap();
        for (b, single) in singles.iter_mut().enumerate() {
            let step = single.step(&[[0.3, 0.3], [0.3, 0.3]]).unwrap();
            let flat: Vec<f32> = step.observations.concat();
            assert_eq!(&venv.rewards()[b * 2..b * 2 + 2], &step.rewards[..]);
            assert_eq!(venv.terminated()[b], step.terminated);
            assert_eq!(venv.truncated()[b], step.truncated);
            if step.info.outcome.is_done() {
                finished += 1;
                assert_eq!(
                    &venv.final_observations()[b * per_obs..(b + 1) * per_obs],
                    &flat[..]
                );
                // The slot has already begun its next episode with a fresh seed.
                let obs = single.reset(venv.env(b).seed());
                assert_eq!(
                    &venv.observations()[b * per_obs..(b + 1) * per_obs],
                    &obs.concat()[..]
                );
                assert_eq!(venv.env(b).t(), 0);
            } else {
                assert_eq!(&venv.observations()[b * per_obs..(b + 1) * per_obs], &flat[..]);
            }
        }
    }
    assert!(
        finished >= batch,
        "every slot should finish at least one episode, {finished} did"
    );
    assert_ne!(derive_seed(77, 0), derive_seed(77, 1));
}

#[test]
fn vec_env_refuses_a_nan_action_before_moving_anything() {
    let cfg = ScenarioConfig::paper(2, 2);
    let mut venv = VecEnv::new(&cfg, 4, 0).unwrap();
    let before = venv.observations().to_vec();
    let mut actions = vec![0.0f32; 4 * 4];
    actions[2 * 4 + 3] = f32::NAN;
    let err = venv.step(&actions).unwrap_err();
    assert_eq!(
        err.to_string(),
        "action a_alpha of pursuer p1 in env 2 is NaN; actions must be finite"
    );
    assert_eq!(venv.observations(), before);
    assert!((0..4).all(|b| venv.env(b).t() == 0));
}

#[test]
fn mix_draws_every_strategy_about_equally() {
    let cfg = ScenarioConfig::paper(2, 2);
    let mut env = PursuitEnv::new(cfg).unwrap();
    let mut counts = [0usize; 3];
    for seed in 0..3000 {
        env.reset(seed);
        for s in env.evader_strategies() {
            counts[EvaderStrategy::ALL.iter().position(|&x| x == s).unwrap()] += 1;
        }
    }
    for c in counts {
        assert!((1800..2200).contains(&c), "counts {counts:?} of 6000 draws");
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn spawns_respect_margin_heading_spread_and_speed_ranges(seed in any::<u64>(), margin in 0.0f64..200.0, spread in 0.0f64..180.0) {
        let mut cfg = ScenarioConfig::paper(4, 2);
        cfg.evaders.spawn_margin = margin;
        cfg.evaders.heading_spread_deg = spread;
        cfg.validate().unwrap();
        let mut env = PursuitEnv::new(cfg.clone()).unwrap();
        env.reset(seed);
        for e in env.evaders() {
            prop_assert!(e.x >= margin && e.x <= 500.0 - margin && e.y >= margin && e.y <= 500.0 - margin);
            let to_centre = (250.0 - e.y).atan2(250.0 - e.x);
            let dev = pursuit_sim::dynamics::wrap_angle(e.heading - to_centre).abs();
            prop_assert!(dev <= spread.to_radians() + 1e-9, "deviation {dev} > spread {spread} deg");
            prop_assert!((2.0..=5.0).contains(&e.v));
        }
        for p in env.pursuers() {
            prop_assert!((0.0..=500.0).contains(&p.x) && (0.0..=500.0).contains(&p.y));
            prop_assert!((1.0..=2.5).contains(&p.v));
        }
    }

    #[test]
    fn any_actions_keep_speeds_in_range_and_captured_evaders_frozen(
        seed in any::<u64>(),
        actions in proptest::collection::vec(-3.0f32..3.0, 8 * 60),
    ) {
        let mut env = PursuitEnv::new(ScenarioConfig::paper(4, 2)).unwrap();
        env.reset(seed);
        let mut frozen: Vec<Option<pursuit_sim::UavState>> = vec![None; 2];
        for chunk in actions.chunks(8) {
            let a: Vec<[f32; 2]> = chunk.chunks(2).map(|c| [c[0], c[1]]).collect();
            let step = env.step(&a).unwrap();
            for p in env.pursuers() {
                prop_assert!((1.0..=2.5).contains(&p.v));
            }
            for (j, e) in env.evaders().iter().enumerate() {
                prop_assert!((2.0..=5.0).contains(&e.v));
                if let Some(f) = frozen[j] {
                    prop_assert_eq!(*e, f);
                }
                if !env.evader_active()[j] && frozen[j].is_none() {
                    frozen[j] = Some(*e);
                }
            }
            for (r, t) in step.rewards.iter().zip(&step.info.reward_terms) {
                prop_assert!((*r as f64 - t.total()).abs() < 1e-4);
            }
            if step.info.outcome != Outcome::Running {
                break;
            }
        }
    }
}
