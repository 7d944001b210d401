//! The M3DDPG update against its definition: the MAAL step has norm alpha and lowers Q to
//! first order, critic targets bootstrap through truncation but not termination, an update
//! lowers the critic loss, and MADDPG is the alpha = 0 case.

use candle_core::{Device, Tensor};
use pursuit_learn::algorithms::m3ddpg::M3ddpg;
use pursuit_learn::algorithms::m3ddpg::{critic_target, maal_actions, maal_perturbation, ACTION_DIM};
use pursuit_learn::data::replay::{ReplayBuffer, TransitionLayout};
use pursuit_learn::nets::network::{matrix, Mlp, OutputActivation};
use pursuit_runs::config::CriticInput;
use pursuit_runs::config::{Algorithm, TrainConfig};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const N: usize = 3;
const OBS: usize = 4;

fn critic(seed: u64) -> Mlp {
    // Hidden layers only, no tiny output layer: the test critic must have real curvature
    // and gradients of size 1.
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let net = Mlp::new(
        &[N * OBS + N * ACTION_DIM, 32, 1],
        OutputActivation::Linear,
        &mut rng,
        &Device::Cpu,
    )
    .unwrap();
    let scaled: Vec<f32> = net.flatten().unwrap().iter().map(|w| w * 300.0).collect();
    net.unflatten(&scaled).unwrap();
    net
}

fn random_matrix(rng: &mut ChaCha8Rng, rows: usize, cols: usize) -> Tensor {
    let data: Vec<f32> = (0..rows * cols).map(|_| rng.random_range(-1.0..1.0)).collect();
    matrix(&data, rows, cols, &Device::Cpu).unwrap()
}

fn q(net: &Mlp, state: &Tensor, actions: &Tensor) -> Vec<f32> {
    net.forward(&Tensor::cat(&[state, actions], 1).unwrap(), false)
        .unwrap()
        .flatten_all()
        .unwrap()
        .to_vec1()
        .unwrap()
}

#[test]
fn maal_step_has_norm_alpha_per_agent_and_skips_self() {
    let g = [3.0, 4.0, 0.0, -2.0, 1e-20, 0.0];
    let eps = maal_perturbation(&g, &[0.1, 0.5, 0.3]);
    assert!((eps[0] + 0.06).abs() < 1e-7 && (eps[1] + 0.08).abs() < 1e-7);
    assert!((eps[2]).abs() < 1e-7 && (eps[3] - 0.5).abs() < 1e-7);
    assert_eq!(
        &eps[4..],
        &[0.0, 0.0],
        "a vanishing gradient gives no step, not NaN"
    );
    let eps = maal_perturbation(&g, &[0.0, 0.5, 0.3]);
    assert_eq!(
        &eps[..2],
        &[0.0, 0.0],
        "alpha 0 (the agent itself) is not perturbed"
    );
}

#[test]
fn maal_actions_lower_q_to_first_order() {
    let net = critic(1);
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let rows = 64;
    let state = random_matrix(&mut rng, rows, N * OBS);
    let actions = random_matrix(&mut rng, rows, N * ACTION_DIM);
    let alpha = [0.0f32, 1e-3, 1e-3];
    let perturbed = maal_actions(&net, &state, &actions, &alpha).unwrap();
    let (a, p) = (
        actions.to_vec2::<f32>().unwrap(),
        perturbed.to_vec2::<f32>().unwrap(),
    );
    for r in 0..rows {
        assert_eq!(&a[r][..2], &p[r][..2], "own block untouched");
        for j in 1..N {
            let d: f32 = (0..2)
                .map(|k| (p[r][2 * j + k] - a[r][2 * j + k]).powi(2))
                .sum::<f32>()
                .sqrt();
            assert!((d - 1e-3).abs() < 1e-5, "row {r} agent {j}: step norm {d}");
        }
    }
    let (before, after) = (q(&net, &state, &actions), q(&net, &state, &perturbed));
    let lowered = before.iter().zip(&after).filter(|(b, a)| a < b).count();
    assert!(
        lowered >= rows * 9 / 10,
        "Q lowered in only {lowered} of {rows} rows"
    );
    // First order: each row's drop matches sum_j alpha |g_j| over the perturbed agents.
    let var = candle_core::Var::from_tensor(&actions).unwrap();
    let qs = net
        .forward(&Tensor::cat(&[&state, var.as_tensor()], 1).unwrap(), false)
        .unwrap();
    let g = qs
        .sum_all()
        .unwrap()
        .backward()
        .unwrap()
        .get(var.as_tensor())
        .unwrap()
        .to_vec2::<f32>()
        .unwrap();
    for r in 0..rows {
        let predicted: f32 = (1..N)
            .map(|j| 1e-3 * (g[r][2 * j].powi(2) + g[r][2 * j + 1].powi(2)).sqrt())
            .sum();
        let drop = before[r] - after[r];
        assert!(
            (drop - predicted).abs() <= 0.05 * predicted + 1e-6,
            "row {r}: drop {drop}, first order {predicted}"
        );
    }
}

#[test]
fn critic_target_bootstraps_through_truncation_not_termination() {
    let net = critic(3);
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let next_state = random_matrix(&mut rng, 1, N * OBS);
    let next_state = Tensor::cat(&[&next_state, &next_state], 0).unwrap();
    let next_actions = random_matrix(&mut rng, 1, N * ACTION_DIM);
    let next_actions = Tensor::cat(&[&next_actions, &next_actions], 0).unwrap();
    let reward = matrix(&[1.5, 1.5], 2, 1, &Device::Cpu).unwrap();
    // Row 0 terminated (discount 0), row 1 truncated (not terminated): gamma = 0.9.
    let discount = matrix(&[0.0, 0.9], 2, 1, &Device::Cpu).unwrap();
    for alpha in [[0.0f32, 0.0, 0.0], [0.0, 0.01, 0.01]] {
        let y = critic_target(&[&net], &next_state, &next_actions, &reward, &discount, &alpha)
            .unwrap()
            .flatten_all()
            .unwrap()
            .to_vec1::<f32>()
            .unwrap();
        assert_eq!(y[0], 1.5, "no bootstrap after termination");
        let star = maal_actions(&net, &next_state, &next_actions, &alpha).unwrap();
        let q_next = q(&net, &next_state, &star)[1];
        assert!(
            (y[1] - (1.5 + 0.9 * q_next)).abs() < 1e-5,
            "bootstrap after truncation"
        );
        assert!(q_next.abs() > 1e-3, "the test needs a non-zero Q");
    }
}

#[test]
fn twin_critic_target_takes_the_smaller_estimate() {
    let (a, b) = (critic(11), critic(12));
    let mut rng = ChaCha8Rng::seed_from_u64(13);
    let next_state = random_matrix(&mut rng, 8, N * OBS);
    let next_actions = random_matrix(&mut rng, 8, N * ACTION_DIM);
    let reward = matrix(&[0.5; 8], 8, 1, &Device::Cpu).unwrap();
    let discount = matrix(&[0.98; 8], 8, 1, &Device::Cpu).unwrap();
    let none = [0.0f32; N];
    let y = critic_target(&[&a, &b], &next_state, &next_actions, &reward, &discount, &none)
        .unwrap()
        .flatten_all()
        .unwrap()
        .to_vec1::<f32>()
        .unwrap();
    let (qa, qb) = (
        q(&a, &next_state, &next_actions),
        q(&b, &next_state, &next_actions),
    );
    let mut differ = 0;
    for r in 0..8 {
        assert!((y[r] - (0.5 + 0.98 * qa[r].min(qb[r]))).abs() < 1e-5, "row {r}");
        differ += (qa[r] != qb[r]) as usize;
    }
    assert!(differ > 0, "the test needs critics that disagree");
}

fn filled_buffer(rng: &mut ChaCha8Rng) -> ReplayBuffer {
    let layout = TransitionLayout {
        state: N * OBS,
        action: N * ACTION_DIM,
        agents: N,
    };
    let mut buffer = ReplayBuffer::new(layout, 512);
    for _ in 0..512 {
        let s: Vec<f32> = (0..N * OBS).map(|_| rng.random_range(-1.0..1.0)).collect();
        let a: Vec<f32> = (0..N * ACTION_DIM).map(|_| rng.random_range(-1.0..1.0)).collect();
        // A reward the critic can learn: it depends on the state and each agent's action.
        let r: Vec<f32> = (0..N).map(|i| s[i * OBS] - a[2 * i] * 0.5).collect();
        let s2: Vec<f32> = (0..N * OBS).map(|_| rng.random_range(-1.0..1.0)).collect();
        let terminated = rng.random_bool(0.1);
        let discount = if terminated { 0.0 } else { 0.98 };
        buffer.push(&s, &a, &r, &s2, terminated, false, discount);
    }
    buffer
}

#[test]
fn updates_lower_the_critic_loss_for_both_algorithms_and_every_layout() {
    for algorithm in [Algorithm::Maddpg, Algorithm::M3ddpg] {
        for (share, twin, input) in [
            (true, true, CriticInput::Global),
            (false, false, CriticInput::Global),
            (true, false, CriticInput::Own),
        ] {
            let mut rng = ChaCha8Rng::seed_from_u64(5);
            let buffer = filled_buffer(&mut rng);
            let cfg = TrainConfig {
                actor_lr: 1e-3,
                critic_lr: 1e-3,
                batch_size: 64,
                share_networks: share,
                twin_critic: twin,
                critic_input: input,
                ..TrainConfig::default()
            };
            let mut learner = M3ddpg::new(algorithm, &[0; N], OBS, &cfg, &mut rng).unwrap();
            assert_eq!(learner.nets().len(), if share { 1 } else { N });
            let mut losses = Vec::new();
            let mut actor_updates = 0;
            for _ in 0..300 {
                let batch = buffer.sample(64, &mut rng);
                let stats = learner.update(&batch, &mut rng).unwrap();
                losses.push(stats.critic_loss);
                actor_updates += stats.actor_loss.is_some() as usize;
            }
            assert_eq!(
                actor_updates,
                300 / cfg.policy_delay as usize,
                "delayed actor updates"
            );
            let early: f64 = losses[..20].iter().sum::<f64>() / 20.0;
            let late: f64 = losses[280..].iter().sum::<f64>() / 20.0;
            assert!(
                late < 0.6 * early,
                "{algorithm:?} share {share} twin {twin} {input:?}: critic loss {early} -> {late}"
            );
        }
    }
}

#[test]
fn a_shared_actor_acts_like_separate_copies_of_itself() {
    // One shared actor for N agents gives every agent the output of that actor on its own
    // observation, the same as N separate actors holding the same weights.
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    let cfg = TrainConfig::default();
    let shared = M3ddpg::new(Algorithm::M3ddpg, &[0; N], OBS, &cfg, &mut rng).unwrap();
    let obs: Vec<f32> = (0..4 * N * OBS).map(|_| rng.random_range(-1.0..1.0)).collect();
    let mut joint = vec![0.0; 4 * N * ACTION_DIM];
    shared.act(&obs, 4, &mut joint).unwrap();
    let actor = shared.actor_of(0);
    for r in 0..4 {
        for i in 0..N {
            let o = matrix(
                &obs[(r * N + i) * OBS..(r * N + i + 1) * OBS],
                1,
                OBS,
                &Device::Cpu,
            )
            .unwrap();
            let a = actor
                .forward(&o, false)
                .unwrap()
                .flatten_all()
                .unwrap()
                .to_vec1::<f32>()
                .unwrap();
            let got = &joint[(r * N + i) * ACTION_DIM..(r * N + i + 1) * ACTION_DIM];
            assert_eq!(got, &a[..], "row {r}, agent {i}");
        }
    }
}

#[test]
fn maddpg_has_no_perturbation_and_m3ddpg_uses_side_specific_alphas() {
    let cfg = TrainConfig {
        maal_alpha_teammate: 0.02,
        maal_alpha_opponent: 0.2,
        ..TrainConfig::default()
    };
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let maddpg = M3ddpg::new(Algorithm::Maddpg, &[0, 0, 1], OBS, &cfg, &mut rng).unwrap();
    assert!(maddpg.alpha().iter().flatten().all(|&a| a == 0.0));
    let m3 = M3ddpg::new(Algorithm::M3ddpg, &[0, 0, 1], OBS, &cfg, &mut rng).unwrap();
    assert_eq!(m3.alpha()[0], vec![0.0, 0.02, 0.2]);
    assert_eq!(m3.alpha()[2], vec![0.2, 0.2, 0.0]);
}

#[test]
fn same_seed_same_learner_after_updates() {
    let run = || {
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let buffer = filled_buffer(&mut rng);
        let mut learner =
            M3ddpg::new(Algorithm::M3ddpg, &[0; N], OBS, &TrainConfig::default(), &mut rng).unwrap();
        for _ in 0..5 {
            let batch = buffer.sample(32, &mut rng);
            learner.update(&batch, &mut rng).unwrap();
        }
        learner.actor_of(1).flatten().unwrap()
    };
    assert_eq!(run(), run());
}

#[test]
fn smoothness_penalty_pulls_mu_of_next_observations_together() {
    // train.action_smoothness adds s mean (mu(o) - mu(o'))^2 to the actor's loss: with a
    // strong weight the actor's outputs on each stored (o, o') pair move together, against
    // a critic whose reward pays for a state-dependent action.
    let gap = |smoothness: f64| {
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let buffer = filled_buffer(&mut rng);
        let cfg = TrainConfig {
            actor_lr: 1e-3,
            critic_lr: 1e-3,
            batch_size: 64,
            action_smoothness: smoothness,
            ..TrainConfig::default()
        };
        let mut learner = M3ddpg::new(Algorithm::M3ddpg, &[0; N], OBS, &cfg, &mut rng).unwrap();
        for _ in 0..400 {
            let batch = buffer.sample(64, &mut rng);
            learner.update(&batch, &mut rng).unwrap();
        }
        let batch = buffer.sample(256, &mut rng);
        let (mut now, mut next) = (vec![0.0; 256 * N * ACTION_DIM], vec![0.0; 256 * N * ACTION_DIM]);
        learner.act(&batch.state, 256, &mut now).unwrap();
        learner.act(&batch.next_state, 256, &mut next).unwrap();
        now.iter()
            .zip(&next)
            .map(|(a, b)| ((a - b) as f64).powi(2))
            .sum::<f64>()
            / now.len() as f64
    };
    let (free, smooth) = (gap(0.0), gap(10.0));
    assert!(
        free > 1e-3,
        "without the penalty the actor varies: {free} (with: {smooth})"
    );
    assert!(
        smooth < 0.05 * free,
        "mean (mu(o) - mu(o'))^2: {free} without, {smooth} with"
    );
}

#[test]
fn a_warm_start_sets_actor_and_target_and_refuses_other_widths() {
    let cfg = TrainConfig::default();
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let mut learner = M3ddpg::new(Algorithm::M3ddpg, &[0, 0], 6, &cfg, &mut rng).unwrap();
    let mut widths = vec![6];
    widths.extend(cfg.actor_hidden_widths());
    widths.push(ACTION_DIM);
    let start = Mlp::new(&widths, OutputActivation::Tanh, &mut rng, &Device::Cpu).unwrap();
    learner.start_actors_from(&start).unwrap();
    let want = start.flatten().unwrap();
    for set in learner.nets() {
        assert_eq!(set.actor.flatten().unwrap(), want);
        assert_eq!(set.target_actor.flatten().unwrap(), want);
    }
    let narrow = Mlp::new(
        &[6, 8, ACTION_DIM],
        OutputActivation::Tanh,
        &mut rng,
        &Device::Cpu,
    )
    .unwrap();
    let err = learner.start_actors_from(&narrow).unwrap_err().to_string();
    assert!(err.contains("train.actor_init"), "{err}");
}

#[test]
fn an_actor_warm_up_keeps_the_actor_still_while_the_critics_learn() {
    for backend in [
        pursuit_runs::config::UpdateBackend::Native,
        pursuit_runs::config::UpdateBackend::Candle,
    ] {
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let buffer = filled_buffer(&mut rng);
        let cfg = TrainConfig {
            batch_size: 32,
            policy_delay: 1,
            actor_warmup_updates: 4,
            update_backend: backend,
            ..TrainConfig::default()
        };
        let mut learner = M3ddpg::new(Algorithm::M3ddpg, &[0; N], OBS, &cfg, &mut rng).unwrap();
        let start = (
            learner.actor_of(0).flatten().unwrap(),
            learner.nets()[0].critic.flatten().unwrap(),
        );
        for k in 0..4 {
            let stats = learner.update(&buffer.sample(32, &mut rng), &mut rng).unwrap();
            assert_eq!(stats.actor_loss, None, "update {k} moved the actor");
        }
        assert_eq!(
            learner.actor_of(0).flatten().unwrap(),
            start.0,
            "{backend:?}: the actor moved"
        );
        assert_eq!(learner.nets()[0].target_actor.flatten().unwrap(), start.0);
        assert_ne!(
            learner.nets()[0].critic.flatten().unwrap(),
            start.1,
            "the critic learned"
        );
        let stats = learner.update(&buffer.sample(32, &mut rng), &mut rng).unwrap();
        assert!(stats.actor_loss.is_some());
        assert_ne!(
            learner.actor_of(0).flatten().unwrap(),
            start.0,
            "{backend:?}: the fifth update moves it"
        );
    }
}

#[test]
fn maal_moves_only_the_opponents_blocks_downhill_by_their_step() {
    // The two-sided game's learner, agents 0-1 against agent 2, MAAL on opponents only: each
    // agent's critic sees its team first, then the other team, and the perturbation of eq. 27
    // moves exactly the opponents' blocks, each by alpha, along -dQ/da.
    let cfg = TrainConfig {
        maal_alpha_teammate: 0.0,
        maal_alpha_opponent: 0.25,
        ..TrainConfig::default()
    };
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let learner = M3ddpg::new(Algorithm::M3ddpg, &[0, 0, 1], OBS, &cfg, &mut rng).unwrap();
    let sets: Vec<Vec<usize>> = learner.nets().iter().map(|s| s.agents.clone()).collect();
    assert_eq!(sets, vec![vec![0, 1], vec![2]], "one shared set per team");
    let order = pursuit_learn::algorithms::m3ddpg::AgentOrder::for_sides(&[0, 0, 1]);
    let net = critic(8);
    for (agent, opponents_slots) in [(0usize, vec![2usize]), (2, vec![1, 2])] {
        let alpha: Vec<f32> = (0..N)
            .map(|k| learner.alpha()[agent][order.agent_at(agent, k, N)])
            .collect();
        let state = random_matrix(&mut rng, 1, N * OBS);
        let actions = random_matrix(&mut rng, 1, N * ACTION_DIM);
        let perturbed = maal_actions(&net, &state, &actions, &alpha).unwrap();
        let (a, p) = (
            actions.flatten_all().unwrap().to_vec1::<f32>().unwrap(),
            perturbed.flatten_all().unwrap().to_vec1::<f32>().unwrap(),
        );
        for slot in 0..N {
            let moved: f32 = (0..ACTION_DIM)
                .map(|k| (p[slot * ACTION_DIM + k] - a[slot * ACTION_DIM + k]).powi(2))
                .sum::<f32>()
                .sqrt();
            if opponents_slots.contains(&slot) {
                assert!(
                    (moved - 0.25).abs() < 1e-5,
                    "agent {agent}: opponent slot {slot} moved {moved}"
                );
            } else {
                assert_eq!(moved, 0.0, "agent {agent}: own-team slot {slot} moved");
            }
        }
        assert!(
            q(&net, &state, &perturbed)[0] < q(&net, &state, &actions)[0],
            "agent {agent}: Q went down"
        );
    }
}
