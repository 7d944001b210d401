//! Tests of MAPPO's arithmetic (`mappo.rs`): GAE against the recursion by hand, the recorded
//! log-probabilities, the clipped surrogate by hand and against finite differences, the value
//! step, and the value function's inputs.

use super::*;
use rand::SeedableRng;

const N: usize = 2;
const OBS: usize = 3;
const ENVS: usize = 2;

fn learner(entropy: f64, value_input: ValueInput) -> Mappo {
    learner_with(entropy, value_input, 0.0)
}

/// `learner` with an anchor of weight `anchor` on the actor it was built with (whose
/// weights `learner_with` then redraws, so that actor and anchor differ).
fn learner_with(entropy: f64, value_input: ValueInput, anchor: f64) -> Mappo {
    let train = TrainConfig {
        hidden: vec![5],
        max_grad_norm: 0.0,
        reward_scale: 1.0,
        gamma: 0.9,
        ..TrainConfig::default()
    };
    let cfg = MappoConfig {
        entropy,
        value_input,
        gae_lambda: 0.8,
        log_std_init: -0.3,
        anchor,
        ..MappoConfig::default()
    };
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let mut m = Mappo::new(&train, &cfg, N, OBS, None, &mut rng).unwrap();
    // Weights of a usable size everywhere (the fresh output layer is scaled down).
    for w in m.actor.iter_mut().take(m.actor_shape.parameter_count()) {
        *w = rng.random_range(-0.8..0.8);
    }
    m
}

/// A rollout of `steps` steps from the learner's own draws, with random rewards.
fn rollout(m: &mut Mappo, steps: usize, rng: &mut ChaCha8Rng) -> Rollout {
    let mut r = Rollout::default();
    let mut actions = Vec::new();
    for t in 0..steps {
        let obs: Vec<f32> = (0..ENVS * N * OBS).map(|_| rng.random_range(-1.0..1.0)).collect();
        m.act(&obs, &mut r, &mut actions, rng);
        let rewards: Vec<f32> = (0..ENVS * N).map(|_| rng.random_range(-1.0..1.0)).collect();
        let truncated = [t == 1, false];
        let terminated = [false, t == 2];
        let final_obs = vec![0.5; ENVS * N * OBS];
        m.observe(&mut r, &rewards, &terminated, &truncated, &final_obs);
    }
    m.finish(&mut r, &[0.25; ENVS * N * OBS]);
    r
}

#[test]
fn gae_matches_the_recursion_by_hand_with_truncation_and_termination() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut m = learner(0.0, ValueInput::Global);
    let r = rollout(&mut m, 4, &mut rng);
    let (gamma, lambda) = (0.9f64, 0.8f64);
    let last = m.values_of(&[0.25; ENVS * N * OBS]);
    let final_values = m.values_of(&[0.5; ENVS * N * OBS]);
    let cols = ENVS * N;
    for c in 0..cols {
        let b = c / N;
        // Env 0 hits the step limit after step 1 (bootstrap from the final observation's
        // value); env 1 terminates after step 2 (no bootstrap); both go on afterwards.
        let mut expected = [0.0f64; 4];
        let mut next_adv = 0.0;
        for t in (0..4).rev() {
            let v = r.values[t * cols + c] as f64;
            let reward = r.rewards[t * cols + c] as f64;
            let (next_v, cut) = match (b, t) {
                (0, 1) => (final_values[c] as f64, true),
                (1, 2) => (0.0, true),
                (_, 3) => (last[c] as f64, false),
                _ => (r.values[(t + 1) * cols + c] as f64, false),
            };
            let delta = reward + gamma * next_v - v;
            next_adv = delta + if cut { 0.0 } else { gamma * lambda * next_adv };
            expected[t] = next_adv;
        }
        for (t, &want) in expected.iter().enumerate() {
            let got = r.advantages[t * cols + c] as f64;
            assert!(
                (got - want).abs() < 1e-5,
                "advantage t={t} c={c}: {got} vs {want}"
            );
            let ret = r.returns[t * cols + c] as f64;
            assert!((ret - want - r.values[t * cols + c] as f64).abs() < 1e-5);
        }
    }
}

#[test]
fn the_recorded_log_probability_is_the_actors_so_the_first_ratio_is_one() {
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let mut m = learner(0.0, ValueInput::Own);
    let r = rollout(&mut m, 3, &mut rng);
    let adv = vec![1.0; r.log_probs.len()];
    let rows: Vec<usize> = (0..r.log_probs.len()).collect();
    let (loss, _, kl, clipped) = m.actor_gradient(&r, &adv, &rows);
    assert!(
        (loss + 1.0).abs() < 1e-5,
        "surrogate at ratio 1 is -mean(A) = -1, got {loss}"
    );
    assert!(kl.abs() < 1e-6 && clipped == 0.0, "kl {kl}, clipped {clipped}");
    // The log-density of a draw by hand: a draw equal to the mean has
    // -sum(log std) - ln(2 pi), the Gaussian's peak.
    let log_std = m.log_std().to_vec();
    let peak: f64 = log_std.iter().map(|&s| -(s as f64) - HALF_LN_TAU).sum();
    assert!(r.log_probs.iter().all(|&lp| (lp as f64) <= peak + 1e-6));
}

#[test]
fn the_actor_gradient_matches_finite_differences_of_its_objective() {
    actor_gradient_matches_finite_differences(0.0);
}

#[test]
fn the_anchor_s_gradient_matches_finite_differences_of_its_objective() {
    actor_gradient_matches_finite_differences(0.7);
}

/// The surrogate plus the anchor (weight `anchor`) minus the entropy bonus, differentiated
/// numerically over every third parameter and the log standard deviations.
fn actor_gradient_matches_finite_differences(anchor_weight: f64) {
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let mut m = learner_with(0.05, ValueInput::Global, anchor_weight);
    let r = rollout(&mut m, 3, &mut rng);
    // Move the actor away from the rollout's so that some ratios are clipped.
    for w in m.actor.iter_mut() {
        *w += rng.random_range(-0.15..0.15);
    }
    let adv: Vec<f32> = (0..r.log_probs.len())
        .map(|_| rng.random_range(-2.0..2.0))
        .collect();
    let rows: Vec<usize> = (0..r.log_probs.len()).collect();
    let objective = |m: &mut Mappo| {
        let (loss, anchor, _, _) = m.actor_gradient(&r, &adv, &rows);
        loss + anchor - 0.05 * m.log_std().iter().map(|&s| s as f64).sum::<f64>()
    };
    let (_, anchor, _, clipped) = m.actor_gradient(&r, &adv, &rows);
    assert_eq!(anchor > 0.01, anchor_weight > 0.0, "anchor term {anchor}");
    assert!(
        clipped > 0.0 && clipped < 1.0,
        "some ratios clipped, some not: {clipped}"
    );
    let grads = m.grads.clone();
    let h = 1e-3f32;
    let mut checked = 0;
    for k in (0..m.actor.len())
        .step_by(3)
        .chain(m.actor.len() - 2..m.actor.len())
    {
        let keep = m.actor[k];
        m.actor[k] = keep + h;
        let up = objective(&mut m);
        m.actor[k] = keep - h;
        let down = objective(&mut m);
        m.actor[k] = keep;
        let numeric = (up - down) / (2.0 * h as f64);
        let g = grads[k] as f64;
        assert!(
            (numeric - g).abs() < 2e-3 + 0.02 * g.abs(),
            "parameter {k}: analytic {g}, numeric {numeric}"
        );
        checked += 1;
    }
    assert!(checked > 10);
}

#[test]
fn the_clipped_surrogate_by_hand_on_both_sides_of_the_range() {
    // Ratios 1.5 and 0.5 (set through the recorded log-probabilities, since the first
    // ratio is 1), each with an advantage of +1 and -1, clip 0.2. By hand, the row's loss
    // is -min(r A, clamp(r, 0.8, 1.2) A), and the clamped term has no gradient:
    //   r = 1.5, A = +1: -min(1.5, 1.2) = -1.2, clipped, zero gradient;
    //   r = 1.5, A = -1: -min(-1.5, -1.2) = 1.5, unclipped, gradient -A r dlogp;
    //   r = 0.5, A = +1: -min(0.5, 0.8) = -0.5, unclipped;
    //   r = 0.5, A = -1: -min(-0.5, -0.8) = 0.8, clipped, zero gradient.
    let mut rng = ChaCha8Rng::seed_from_u64(6);
    let mut m = learner(0.0, ValueInput::Own);
    m.cfg.clip = 0.2;
    let mut r = rollout(&mut m, 2, &mut rng);
    let cases = [
        (1.5f64, 1.0f32, -1.2, false),
        (1.5, -1.0, 1.5, true),
        (0.5, 1.0, -0.5, true),
        (0.5, -1.0, 0.8, false),
    ];
    let mut adv = vec![0.0f32; r.log_probs.len()];
    for (row, &(ratio, a, _, _)) in cases.iter().enumerate() {
        r.log_probs[row] -= ratio.ln() as f32;
        adv[row] = a;
    }
    let p = m.actor_shape.parameter_count();
    for (row, &(ratio, _, want, moves)) in cases.iter().enumerate() {
        let (loss, _, _, clipped) = m.actor_gradient(&r, &adv, &[row]);
        assert!(
            (loss - want).abs() < 1e-5,
            "ratio {ratio}, row {row}: loss {loss}, by hand {want}"
        );
        assert_eq!(clipped, 1.0, "|{ratio} - 1| > 0.2 counts as clipped");
        let norm: f64 = m.grads[..p + ACTION_DIM]
            .iter()
            .map(|&g| (g as f64).powi(2))
            .sum();
        assert_eq!(norm > 0.0, moves, "row {row}: gradient norm {norm}");
    }
    // Inside the range nothing is clipped: ratio 1.1 with A = +1 gives -1.1.
    r.log_probs[0] += 1.5f64.ln() as f32 - 1.1f64.ln() as f32;
    let (loss, _, _, clipped) = m.actor_gradient(&r, &adv, &[0]);
    assert!(
        (loss + 1.1).abs() < 1e-5 && clipped == 0.0,
        "loss {loss}, clipped {clipped}"
    );
}

#[test]
fn the_value_step_lowers_its_error_and_matches_finite_differences() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut m = learner(0.0, ValueInput::Global);
    let r = rollout(&mut m, 3, &mut rng);
    let rows: Vec<usize> = (0..r.log_probs.len()).collect();
    let before = m.value_gradient(&r, &rows);
    let grads = m.value_grads.clone();
    let h = 1e-3f32;
    for k in (0..m.value.len()).step_by(2) {
        let keep = m.value[k];
        m.value[k] = keep + h;
        let up = m.value_gradient(&r, &rows);
        m.value[k] = keep - h;
        let down = m.value_gradient(&r, &rows);
        m.value[k] = keep;
        let numeric = (up - down) / (2.0 * h as f64);
        let g = grads[k] as f64;
        assert!(
            (numeric - g).abs() < 1e-3 + 0.02 * g.abs(),
            "parameter {k}: {g} vs {numeric}"
        );
    }
    let mut after = before;
    for _ in 0..300 {
        after = m.value_step(&r, &rows);
    }
    assert!(after < 0.7 * before, "value loss {before} -> {after}");
}

#[test]
fn value_inputs_put_the_own_observation_first_then_the_others_cyclically() {
    let obs: Vec<f32> = (0..3 * 2).map(|k| k as f32).collect();
    let mut out = vec![0.0; 3 * 3 * 2];
    value_inputs(&obs, 3, 2, ValueInput::Global, &mut out);
    assert_eq!(&out[6..12], &[2.0, 3.0, 4.0, 5.0, 0.0, 1.0]);
    let mut own = vec![0.0; 3 * 2];
    value_inputs(&obs, 3, 2, ValueInput::Own, &mut own);
    assert_eq!(own, obs);
}

#[test]
fn the_anchor_by_hand_and_its_annealing() {
    // One row, a one-layer actor whose pre-tanh outputs are set through the biases: the
    // actor's means tanh(0.5), tanh(-0.2), the anchor's tanh(0.1), tanh(0.3). With weight
    // 2, the term is 2 x 0.5 x sum (mean - anchor mean)^2, and its gradient with respect
    // to output d's bias is 2 (mean_d - anchor_d) (1 - mean_d^2).
    let train = TrainConfig {
        hidden: vec![],
        max_grad_norm: 0.0,
        ..TrainConfig::default()
    };
    let cfg = MappoConfig {
        anchor: 2.0,
        anchor_updates: 10,
        value_warmup: 4,
        ..MappoConfig::default()
    };
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let mut m = Mappo::new(&train, &cfg, 1, 1, None, &mut rng).unwrap();
    assert_eq!(m.actor_widths(), vec![1, ACTION_DIM]);
    // Parameters: weight (1 x 2), then bias (2). Input 0, so the outputs are the biases.
    m.actor[..4].copy_from_slice(&[0.0, 0.0, 0.5, -0.2]);
    m.anchor.as_mut().unwrap()[..4].copy_from_slice(&[0.0, 0.0, 0.1, 0.3]);
    let mut r = Rollout::default();
    let mut actions = Vec::new();
    m.act(&[0.0], &mut r, &mut actions, &mut rng);
    m.observe(&mut r, &[0.0], &[true], &[false], &[0.0]);
    m.finish(&mut r, &[0.0]);
    let (mean, target) = ([0.5f64.tanh(), (-0.2f64).tanh()], [0.1f64.tanh(), 0.3f64.tanh()]);
    // Before and during the value warm-up the weight is the full 2; then it falls by a
    // tenth per actor update and stays at 0 after ten.
    for (updates, weight) in [(0, 2.0), (4, 2.0), (5, 1.8), (9, 1.0), (14, 0.0), (40, 0.0)] {
        m.set_updates(updates);
        assert!(
            (m.anchor_weight() - weight).abs() < 1e-12,
            "{updates}: {}",
            m.anchor_weight()
        );
        let (_, anchor, _, _) = m.actor_gradient(&r, &[0.0], &[0]);
        let want = weight * 0.5 * ((mean[0] - target[0]).powi(2) + (mean[1] - target[1]).powi(2));
        assert!((anchor - want).abs() < 1e-6, "{updates}: {anchor} vs {want}");
        for d in 0..ACTION_DIM {
            let g = weight * (mean[d] - target[d]) * (1.0 - mean[d] * mean[d]);
            assert!(
                (m.grads[2 + d] as f64 - g).abs() < 1e-6,
                "bias {d}: {} vs {g}",
                m.grads[2 + d]
            );
        }
    }
}
