//! n-step returns for the replay buffer: each environment slot keeps its last n steps, and a
//! transition (s_t, a_t, R_t, s_{t+k}, d) is stored once k = n steps have followed it, or when
//! the episode ends first (then k is what is left). R_t = sum_{u<k} gamma^u r_{t+u} per
//! pursuer, rewards times `reward_scale`; d = gamma^k, or 0 when the episode terminated.
//! With n = 1 this is the one-step transition of eq. 22 (docs/model.md §7b, eq. M3).

use crate::data::replay::ReplayBuffer;
use pursuit_sim::VecEnv;
use std::collections::VecDeque;

/// One step waiting for its return to complete.
struct Pending {
    state: Vec<f32>,
    action: Vec<f32>,
    reward: Vec<f32>,
}

/// Per-slot queues of the last n steps.
pub struct NStepAccumulator {
    n_step: usize,
    gamma: f64,
    reward_scale: f32,
    slots: Vec<VecDeque<Pending>>,
    ret: Vec<f32>,
}

impl NStepAccumulator {
    /// Queues for `slots` environments; `n_step` >= 1.
    pub fn new(slots: usize, n_step: usize, gamma: f64, reward_scale: f64) -> Self {
        assert!(n_step >= 1, "n_step must be at least 1");
        NStepAccumulator {
            n_step,
            gamma,
            reward_scale: reward_scale as f32,
            slots: (0..slots).map(|_| VecDeque::with_capacity(n_step)).collect(),
            ret: Vec::new(),
        }
    }

    /// Adds one step of `slot` and stores every transition it completes into `buffer`.
    #[allow(clippy::too_many_arguments)]
    pub fn push(
        &mut self,
        buffer: &mut ReplayBuffer,
        slot: usize,
        state: &[f32],
        action: &[f32],
        reward: &[f32],
        next_state: &[f32],
        terminated: bool,
        truncated: bool,
    ) {
        let scale = self.reward_scale;
        let queue = &mut self.slots[slot];
        queue.push_back(Pending {
            state: state.to_vec(),
            action: action.to_vec(),
            reward: reward.iter().map(|r| r * scale).collect(),
        });
        let done = terminated || truncated;
        if done {
            while !queue.is_empty() {
                let k = queue.len();
                let discount = if terminated {
                    0.0
                } else {
                    self.gamma.powi(k as i32) as f32
                };
                emit(
                    buffer,
                    queue,
                    &mut self.ret,
                    self.gamma,
                    next_state,
                    terminated,
                    truncated,
                    discount,
                );
                queue.pop_front();
            }
        } else if queue.len() == self.n_step {
            let discount = self.gamma.powi(self.n_step as i32) as f32;
            emit(
                buffer,
                queue,
                &mut self.ret,
                self.gamma,
                next_state,
                false,
                false,
                discount,
            );
            queue.pop_front();
        }
    }

    /// Adds the step every slot of `vec_env` just took: `state` and `actions` are the whole
    /// batch's observations before the step and its actions; the next state is a slot's
    /// final observation when its episode ended (the `VecEnv` has already reset it).
    pub fn push_vec_env(
        &mut self,
        buffer: &mut ReplayBuffer,
        vec_env: &VecEnv,
        state: &[f32],
        actions: &[f32],
    ) {
        let n = vec_env.n();
        let per_obs = n * vec_env.observation_dim();
        let per_action = actions.len() / vec_env.batch();
        for b in 0..vec_env.batch() {
            let (terminated, truncated) = (vec_env.terminated()[b], vec_env.truncated()[b]);
            let next = if terminated || truncated {
                vec_env.final_observations()
            } else {
                vec_env.observations()
            };
            self.push(
                buffer,
                b,
                &state[b * per_obs..(b + 1) * per_obs],
                &actions[b * per_action..(b + 1) * per_action],
                &vec_env.rewards()[b * n..(b + 1) * n],
                &next[b * per_obs..(b + 1) * per_obs],
                terminated,
                truncated,
            );
        }
    }
}

/// Stores the transition that starts at the queue's front and runs to its back.
#[allow(clippy::too_many_arguments)]
fn emit(
    buffer: &mut ReplayBuffer,
    queue: &VecDeque<Pending>,
    ret: &mut Vec<f32>,
    gamma: f64,
    next_state: &[f32],
    terminated: bool,
    truncated: bool,
    discount: f32,
) {
    let first = queue.front().expect("a queued step");
    ret.clear();
    ret.resize(first.reward.len(), 0.0);
    let mut weight = 1.0f64;
    for step in queue {
        for (acc, &r) in ret.iter_mut().zip(&step.reward) {
            *acc += (weight * r as f64) as f32;
        }
        weight *= gamma;
    }
    buffer.push(
        &first.state,
        &first.action,
        ret,
        next_state,
        terminated,
        truncated,
        discount,
    );
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::replay::TransitionLayout;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    const LAYOUT: TransitionLayout = TransitionLayout {
        state: 1,
        action: 1,
        agents: 1,
    };

    /// Every stored transition, keyed by its state, as (return, next state, discount, term).
    fn stored(buffer: &ReplayBuffer) -> Vec<(f32, f32, f32, f32, f32)> {
        let batch = buffer.sample(2000, &mut ChaCha8Rng::seed_from_u64(1));
        let mut rows: Vec<_> = (0..batch.size)
            .map(|k| {
                (
                    batch.state[k],
                    batch.reward[k],
                    batch.next_state[k],
                    batch.discount[k],
                    batch.terminated[k],
                )
            })
            .collect();
        rows.sort_by(|a, b| a.0.total_cmp(&b.0));
        rows.dedup();
        rows
    }

    #[test]
    fn three_step_returns_by_hand_through_a_termination() {
        // States 0..5, rewards 1, 2, 3, 4, 5; the episode terminates at the fifth step.
        let mut buffer = ReplayBuffer::new(LAYOUT, 16);
        let mut acc = NStepAccumulator::new(1, 3, 0.5, 2.0);
        for t in 0..5 {
            let s = t as f32;
            acc.push(
                &mut buffer,
                0,
                &[s],
                &[0.0],
                &[s + 1.0],
                &[s + 1.0],
                t == 4,
                false,
            );
        }
        assert_eq!(buffer.len(), 5);
        // Scaled rewards 2, 4, 6, 8, 10.
        let expect = [
            (0.0, 2.0 + 0.5 * 4.0 + 0.25 * 6.0, 3.0, 0.125, 0.0),
            (1.0, 4.0 + 0.5 * 6.0 + 0.25 * 8.0, 4.0, 0.125, 0.0),
            (2.0, 6.0 + 0.5 * 8.0 + 0.25 * 10.0, 5.0, 0.0, 1.0),
            (3.0, 8.0 + 0.5 * 10.0, 5.0, 0.0, 1.0),
            (4.0, 10.0, 5.0, 0.0, 1.0),
        ];
        assert_eq!(stored(&buffer), expect.to_vec());
    }

    #[test]
    fn a_truncation_bootstraps_with_the_steps_left() {
        let mut buffer = ReplayBuffer::new(LAYOUT, 16);
        let mut acc = NStepAccumulator::new(2, 3, 0.5, 1.0);
        // Slot 1 runs 2 steps and is truncated; slot 0 stays pending and stores nothing.
        acc.push(&mut buffer, 0, &[9.0], &[0.0], &[1.0], &[9.5], false, false);
        acc.push(&mut buffer, 1, &[0.0], &[0.0], &[1.0], &[1.0], false, false);
        acc.push(&mut buffer, 1, &[1.0], &[0.0], &[1.0], &[2.0], false, true);
        let expect = [(0.0, 1.5, 2.0, 0.25, 0.0), (1.0, 1.0, 2.0, 0.5, 0.0)];
        assert_eq!(stored(&buffer), expect.to_vec());
    }

    #[test]
    fn one_step_is_the_plain_transition() {
        let mut buffer = ReplayBuffer::new(LAYOUT, 4);
        let mut acc = NStepAccumulator::new(1, 1, 0.98, 1.0);
        acc.push(&mut buffer, 0, &[0.0], &[0.0], &[3.0], &[1.0], false, false);
        acc.push(&mut buffer, 0, &[1.0], &[0.0], &[4.0], &[2.0], true, false);
        let rows = stored(&buffer);
        assert_eq!(rows[0], (0.0, 3.0, 1.0, 0.98, 0.0));
        assert_eq!(rows[1], (1.0, 4.0, 2.0, 0.0, 1.0));
    }
}
