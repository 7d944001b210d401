//! PSO-M3DDPG's swarm against its definition: the PSO step by hand, elites untouched, the
//! learner's copy-in, exact flatten round trips, and the same swarm for the same seed with
//! one or two threads and across a resume.

use pursuit_learn::config::PsoConfig;
use pursuit_learn::pso_m3ddpg::{actors_from, learner_theta, pso_step, Member, PsoDraws, Swarm};
use pursuit_learn::{Algorithm, RunConfig, Trainer};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::sync::atomic::AtomicBool;

fn member(position: Vec<f32>, velocity: Vec<f32>, best: Vec<f32>) -> Member {
    Member {
        position,
        velocity,
        best_position: best,
        best_fitness: 0.0,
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
    swarm.record_fitness(fitness);
    swarm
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
        let mut trainer = Trainer::new(pso_config(), Algorithm::PsoM3ddpg, 7, dir.path()).unwrap();
        trainer
            .run(episodes, &AtomicBool::new(false), &mut |_| {})
            .unwrap();
        (
            trainer.swarm().unwrap().clone(),
            learner_theta(trainer.learner()).unwrap(),
        )
    })
}

#[test]
fn same_seed_same_swarm_with_one_or_two_threads() {
    // Two generations of four members.
    let (one, learner_one) = swarm_after(1, 8);
    let (two, learner_two) = swarm_after(2, 8);
    assert_eq!(one, two);
    assert_eq!(learner_one, learner_two);
    // The learner's actors joined the swarm at the end of the last generation.
    assert!(one.members.iter().any(|m| m.position == learner_one));
}

#[test]
fn generations_log_and_resume_continue_the_swarm_exactly() {
    let dir = tempfile::tempdir().unwrap();
    let mut trainer = Trainer::new(pso_config(), Algorithm::PsoM3ddpg, 7, dir.path()).unwrap();
    trainer.run(8, &AtomicBool::new(false), &mut |_| {}).unwrap();
    let swarm = trainer.swarm().unwrap().clone();
    drop(trainer);
    let resumed = Trainer::resume(dir.path()).unwrap();
    assert_eq!(resumed.swarm().unwrap(), &swarm);
    assert_eq!(resumed.episodes_done(), 8);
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
        "global_best_member",
        "velocity_norm",
    ] {
        assert!(row.get(key).is_some(), "generation row lacks {key}");
    }
    let episodes = std::fs::read_to_string(dir.path().join("episodes.jsonl")).unwrap();
    assert!(episodes.lines().all(|l| l.contains("\"source\":\"member-")));
    // The swarm's best is loadable as a policy.
    let (best, _, meta) = pursuit_learn::ActorPolicy::from_run(dir.path(), "swarm.best").unwrap();
    assert_eq!((best.agents(), meta.algorithm.as_str()), (1, "pso-m3ddpg"));
}
