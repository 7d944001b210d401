//! PSO-M3DDPG's swarm against its definition: the PSO step by hand, elites untouched, the
//! learner's copy-in, exact flatten round trips, and the same swarm for the same seed with
//! one or two threads and across a resume.

use pursuit_learn::algorithms::swarm::{actors_from, learner_theta, pso_step, Member, PsoDraws, Swarm};
use pursuit_learn::learners::PsoM3ddpg;
use pursuit_learn::Training;
use pursuit_runs::config::Algorithm;
use pursuit_runs::config::PsoConfig;
use pursuit_runs::run_config::RunConfig;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::sync::atomic::AtomicBool;

fn member(position: Vec<f32>, velocity: Vec<f32>, best: Vec<f32>) -> Member {
    Member {
        position,
        velocity,
        best_position: best,
        best_fitness: 0.0,
        best_generation: 0,
        fitness: 0.0,
    }
}

#[test]
fn pso_step_matches_a_hand_computed_update() {
    let cfg = PsoConfig {
        inertia: 0.5,
        cognitive: 1.0,
        social: 2.0,
        velocity_clamp: 1.0,
        mutation_std: 0.1,
        ..PsoConfig::default()
    };
    let mut m = member(vec![1.0, -1.0], vec![0.2, 0.4], vec![2.0, -1.0]);
    let gbest = [0.0, 1.0];
    let draws = PsoDraws {
        r1: &[0.5, 0.25],
        r2: &[0.1, 0.9],
        noise: &[1.0, -2.0],
    };
    // scale 2: clamp 2, mutation 0.2.
    pso_step(&mut m, &gbest, &cfg, 2.0, &draws);
    // v0 = 0.5*0.2 + 1*0.5*(2-1) + 2*0.1*(0-1) = 0.1 + 0.5 - 0.2 = 0.4; x0 = 1 + 0.4 + 0.2*1 = 1.6
    // v1 = 0.5*0.4 + 1*0.25*0 + 2*0.9*(1+1) = 0.2 + 3.6 = 3.8 -> clamped to 2; x1 = -1 + 2 - 0.4 = 0.6
    assert!(
        (m.velocity[0] - 0.4).abs() < 1e-6 && (m.velocity[1] - 2.0).abs() < 1e-6,
        "{:?}",
        m.velocity
    );
    assert!(
        (m.position[0] - 1.6).abs() < 1e-6 && (m.position[1] - 0.6).abs() < 1e-6,
        "{:?}",
        m.position
    );
}

fn swarm_of(fitness: &[f64]) -> Swarm {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut swarm = Swarm::new(fitness.len(), &[3, 4, 2], 2, &mut rng).unwrap();
    swarm.record_fitness(fitness, 0, 10);
    swarm
}

#[test]
fn a_lucky_personal_best_expires_and_takes_the_global_best_with_it() {
    let mut swarm = swarm_of(&[5.0, 100.0, 3.0]);
    assert_eq!((swarm.best_member, swarm.best_fitness), (1, 100.0));
    let lucky = swarm.members[1].best_position.clone();
    // Member 1 moves and scores worse; its old best stands for max_age - 1 generations.
    swarm.members[1].position[0] += 1.0;
    for generation in 1..10 {
        swarm.record_fitness(&[5.0, 1.0, 3.0], generation, 10);
        assert_eq!(swarm.best_fitness, 100.0, "generation {generation}");
        assert_eq!(swarm.members[1].best_position, lucky);
    }
    // At age 10 it is forgotten: the member's current position and fitness replace it.
    swarm.record_fitness(&[5.0, 1.0, 3.0], 10, 10);
    assert_eq!(swarm.members[1].best_fitness, 1.0);
    assert_eq!(swarm.members[1].best_position, swarm.members[1].position);
    assert_eq!((swarm.best_member, swarm.best_fitness), (0, 5.0));
    assert_eq!(swarm.best_position, swarm.members[0].best_position);
}

#[test]
fn members_fly_common_seeds() {
    let run = pso_config();
    let widths = {
        let trainer_dir = tempfile::tempdir().unwrap();
        let t = Training::new(run.clone(), Algorithm::PsoM3ddpg, 3, trainer_dir.path()).unwrap();
        t.m3ddpg().unwrap().actor_of(0).widths()
    };
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let swarm = Swarm::new(2, &widths, 1, &mut rng).unwrap();
    let members = vec![
        swarm.members[0].clone(),
        swarm.members[0].clone(),
        swarm.members[1].clone(),
    ];
    let flown = pursuit_learn::algorithms::swarm::fly_members(&run.scenario, &members, &widths, 1, &[11, 12])
        .unwrap();
    assert_eq!(flown.len(), 3);
    assert!(flown.iter().all(|episodes| episodes.len() == 2));
    for (a, b) in flown[0].iter().zip(&flown[1]) {
        assert_eq!(a.returns, b.returns, "same member, same seed");
        assert_eq!(a.states, b.states);
    }
    assert_ne!(
        flown[0][0].states[..],
        flown[0][1].states[..],
        "the two seeds differ"
    );
}

#[test]
fn elites_stay_and_the_others_move() {
    let mut swarm = swarm_of(&[5.0, -1.0, 9.0, 0.0, 3.0]);
    let before = swarm.clone();
    let cfg = PsoConfig {
        elite_fraction: 0.4,
        ..PsoConfig::default()
    };
    let (elites, velocity_norm) = swarm.advance(&cfg, &mut ChaCha8Rng::seed_from_u64(2));
    assert_eq!(elites, vec![2, 0]);
    assert_eq!(swarm.best_member, 2);
    for k in 0..5 {
        let moved = swarm.members[k].position != before.members[k].position;
        assert_eq!(moved, !elites.contains(&k), "member {k}");
    }
    assert!(velocity_norm > 0.0);
}

#[test]
fn copy_in_replaces_the_worst_non_elite() {
    let mut swarm = swarm_of(&[5.0, -1.0, 9.0, 0.0, 3.0]);
    let theta = vec![0.5; swarm.members[0].position.len()];
    // Member 1 is the worst; with it among the elites, the next worst (3) goes.
    assert_eq!(swarm.copy_in(theta.clone(), &[2, 0]), 1);
    assert_eq!(swarm.members[1].position, theta);
    assert!(swarm.members[1].velocity.iter().all(|&v| v == 0.0));
    let mut swarm = swarm_of(&[5.0, -1.0, 9.0, 0.0, 3.0]);
    assert_eq!(swarm.copy_in(theta, &[2, 1]), 3);
}

#[test]
fn actors_flatten_and_unflatten_exactly() {
    let swarm = swarm_of(&[0.0, 0.0]);
    let theta = &swarm.members[1].position;
    let actors = actors_from(theta, &[3, 4, 2], 2).unwrap();
    let mut flat = Vec::new();
    for a in &actors {
        flat.extend(a.flatten().unwrap());
    }
    assert_eq!(&flat, theta);
}

fn pso_config() -> RunConfig {
    let text =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/smoke-1v1.toml")).unwrap();
    let mut run = RunConfig::from_toml_str(&text).unwrap();
    run.pso.population = 4;
    run.pso.learner_episodes = 2;
    run.train.warmup_steps = 50;
    run.train.batch_size = 32;
    run
}

fn swarm_after(threads: usize, episodes: u64) -> (Swarm, Vec<f32>) {
    let dir = tempfile::tempdir().unwrap();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let mut trainer = Training::new(pso_config(), Algorithm::PsoM3ddpg, 7, dir.path()).unwrap();
        trainer
            .run(episodes, &AtomicBool::new(false), &mut |_| {})
            .unwrap();
        (
            trainer.learner::<PsoM3ddpg>().unwrap().swarm().clone(),
            learner_theta(trainer.m3ddpg().unwrap()).unwrap(),
        )
    })
}

#[test]
fn same_seed_same_swarm_with_one_or_two_threads() {
    // Two generations of four members and two learner episodes.
    let (one, learner_one) = swarm_after(1, 12);
    let (two, learner_two) = swarm_after(2, 12);
    assert_eq!(one, two);
    assert_eq!(learner_one, learner_two);
    // The learner's actors joined the swarm at the end of the last generation.
    assert!(one.members.iter().any(|m| m.position == learner_one));
}

#[test]
fn generations_log_and_resume_continue_the_swarm_exactly() {
    let dir = tempfile::tempdir().unwrap();
    let mut trainer = Training::new(pso_config(), Algorithm::PsoM3ddpg, 7, dir.path()).unwrap();
    trainer.run(12, &AtomicBool::new(false), &mut |_| {}).unwrap();
    let swarm = trainer.learner::<PsoM3ddpg>().unwrap().swarm().clone();
    drop(trainer);
    let resumed = Training::resume(dir.path()).unwrap();
    let back = resumed.learner::<PsoM3ddpg>().unwrap().swarm();
    for (k, (a, b)) in back.members.iter().zip(&swarm.members).enumerate() {
        assert!(a.position == b.position, "member {k} position");
        assert!(a.velocity == b.velocity, "member {k} velocity");
        assert!(a.best_position == b.best_position, "member {k} best position");
        assert_eq!(
            (a.fitness, a.best_fitness, a.best_generation),
            (b.fitness, b.best_fitness, b.best_generation),
            "member {k}"
        );
    }
    assert_eq!(back, &swarm);
    assert_eq!(resumed.episodes_done(), 12);
    let gens = std::fs::read_to_string(dir.path().join("generations.jsonl")).unwrap();
    assert_eq!(gens.lines().count(), 2);
    let row: serde_json::Value = serde_json::from_str(gens.lines().last().unwrap()).unwrap();
    for key in [
        "generation",
        "env_steps",
        "fitness_best",
        "fitness_mean",
        "fitness_worst",
        "learner_return",
        "learner_member",
        "learner_elite",
        "learner_elite_rate",
        "global_best_member",
        "velocity_norm",
    ] {
        assert!(row.get(key).is_some(), "generation row lacks {key}");
    }
    // The second generation ranks the learner's copy made at the end of the first.
    assert!(row["learner_member"].is_u64() && row["learner_elite"].is_boolean());
    assert!(
        row["learner_return"].is_f64(),
        "the learner flew its own episodes"
    );
    // Per generation: four member episodes, then the learner's two (docs/model.md §7, step 5).
    let episodes = std::fs::read_to_string(dir.path().join("episodes.jsonl")).unwrap();
    let sources: Vec<String> = episodes
        .lines()
        .map(|l| {
            serde_json::from_str::<serde_json::Value>(l).unwrap()["source"]
                .as_str()
                .unwrap()
                .to_string()
        })
        .collect();
    assert_eq!(sources.len(), 12);
    assert_eq!(sources.iter().filter(|s| *s == "learner").count(), 4);
    assert!(sources[..4].iter().all(|s| s.starts_with("member-")));
    // The swarm's best is loadable as a policy.
    let (best, _, meta) = pursuit_learn::ActorPolicy::from_run(
        dir.path(),
        "swarm.best",
        pursuit_learn::run::checkpoint::Which::Last,
    )
    .unwrap();
    assert_eq!((best.agents(), meta.algorithm.as_str()), (1, "pso-m3ddpg"));
}
