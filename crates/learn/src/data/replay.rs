//! The replay buffer: a preallocated ring of flat f32 rows with seeded uniform sampling.
//!
//! A row holds one joint transition: the global state (all pursuers' observations), every
//! pursuer's action, every pursuer's (possibly n-step, `nstep.rs`) return, the next global
//! state, the `terminated` and `truncated` flags kept apart (docs/model.md §1: bootstrap through
//! truncation, not termination) and the bootstrap factor d = gamma^k (0 after a termination)
//! that the critic target multiplies Q' by.

use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// Sizes of one transition.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TransitionLayout {
    /// Length of the global state (n x obs_dim).
    pub state: usize,
    /// Length of the joint action (n x 2).
    pub action: usize,
    /// Number of agents (rewards per transition).
    pub agents: usize,
}

impl TransitionLayout {
    /// Floats per row: state, action, rewards, next state, terminated, truncated, discount.
    pub fn row_len(&self) -> usize {
        2 * self.state + self.action + self.agents + 3
    }
}

/// A batch of transitions as contiguous row-major blocks.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Batch {
    /// Rows in the batch.
    pub size: usize,
    /// size x state.
    pub state: Vec<f32>,
    /// size x action.
    pub action: Vec<f32>,
    /// size x agents.
    pub reward: Vec<f32>,
    /// size x state.
    pub next_state: Vec<f32>,
    /// size: 1.0 where the episode terminated at this transition.
    pub terminated: Vec<f32>,
    /// size: 1.0 where the episode was truncated at this transition.
    pub truncated: Vec<f32>,
    /// size: the bootstrap factor gamma^k (0 after a termination).
    pub discount: Vec<f32>,
}

/// A fixed-capacity ring of transitions.
#[derive(Debug, Clone)]
pub struct ReplayBuffer {
    layout: TransitionLayout,
    capacity: usize,
    data: Vec<f32>,
    len: usize,
    next: usize,
}

impl ReplayBuffer {
    /// A buffer for `capacity` transitions, all memory allocated now.
    pub fn new(layout: TransitionLayout, capacity: usize) -> Self {
        assert!(capacity >= 1, "replay capacity must be at least 1");
        ReplayBuffer {
            layout,
            capacity,
            data: vec![0.0; capacity * layout.row_len()],
            len: 0,
            next: 0,
        }
    }

    /// Transitions stored (at most the capacity).
    pub fn len(&self) -> usize {
        self.len
    }

    /// True before the first push.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The capacity.
    pub fn capacity(&self) -> usize {
        self.capacity
    }

    /// The row layout.
    pub fn layout(&self) -> TransitionLayout {
        self.layout
    }

    /// Stores one transition, overwriting the oldest once full; `discount` is the factor of
    /// Q' in its critic target (gamma^k for a k-step return, 0 after a termination).
    #[allow(clippy::too_many_arguments)]
    pub fn push(
        &mut self,
        state: &[f32],
        action: &[f32],
        reward: &[f32],
        next_state: &[f32],
        terminated: bool,
        truncated: bool,
        discount: f32,
    ) {
        let l = self.layout;
        assert_eq!(state.len(), l.state, "state length");
        assert_eq!(action.len(), l.action, "action length");
        assert_eq!(reward.len(), l.agents, "reward length");
        assert_eq!(next_state.len(), l.state, "next state length");
        let row_len = l.row_len();
        let row = &mut self.data[self.next * row_len..(self.next + 1) * row_len];
        let (s, rest) = row.split_at_mut(l.state);
        let (a, rest) = rest.split_at_mut(l.action);
        let (r, rest) = rest.split_at_mut(l.agents);
        let (s2, flags) = rest.split_at_mut(l.state);
        s.copy_from_slice(state);
        a.copy_from_slice(action);
        r.copy_from_slice(reward);
        s2.copy_from_slice(next_state);
        flags[0] = terminated as u8 as f32;
        flags[1] = truncated as u8 as f32;
        flags[2] = discount;
        self.next = (self.next + 1) % self.capacity;
        self.len = (self.len + 1).min(self.capacity);
    }

    /// Fills `batch` with `size` transitions drawn uniformly with replacement.
    pub fn sample_into(&self, size: usize, rng: &mut ChaCha8Rng, batch: &mut Batch) {
        assert!(!self.is_empty(), "cannot sample an empty replay buffer");
        let l = self.layout;
        batch.size = size;
        for (v, width) in [
            (&mut batch.state, l.state),
            (&mut batch.action, l.action),
            (&mut batch.reward, l.agents),
            (&mut batch.next_state, l.state),
            (&mut batch.terminated, 1),
            (&mut batch.truncated, 1),
            (&mut batch.discount, 1),
        ] {
            v.clear();
            v.reserve(size * width);
        }
        let row_len = l.row_len();
        for _ in 0..size {
            let k = rng.random_range(0..self.len);
            let row = &self.data[k * row_len..(k + 1) * row_len];
            let (s, rest) = row.split_at(l.state);
            let (a, rest) = rest.split_at(l.action);
            let (r, rest) = rest.split_at(l.agents);
            let (s2, flags) = rest.split_at(l.state);
            batch.state.extend_from_slice(s);
            batch.action.extend_from_slice(a);
            batch.reward.extend_from_slice(r);
            batch.next_state.extend_from_slice(s2);
            batch.terminated.push(flags[0]);
            batch.truncated.push(flags[1]);
            batch.discount.push(flags[2]);
        }
    }

    /// A freshly allocated batch of `size` transitions.
    pub fn sample(&self, size: usize, rng: &mut ChaCha8Rng) -> Batch {
        let mut batch = Batch::default();
        self.sample_into(size, rng, &mut batch);
        batch
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    const LAYOUT: TransitionLayout = TransitionLayout {
        state: 3,
        action: 2,
        agents: 1,
    };

    fn push_numbered(buffer: &mut ReplayBuffer, k: usize) {
        let x = k as f32;
        buffer.push(
            &[x; 3],
            &[x; 2],
            &[x],
            &[x + 0.5; 3],
            k % 3 == 0,
            k % 3 == 1,
            x / 10.0,
        );
    }

    #[test]
    fn wraps_around_keeping_the_newest() {
        let mut buffer = ReplayBuffer::new(LAYOUT, 4);
        for k in 0..10 {
            push_numbered(&mut buffer, k);
        }
        assert_eq!(buffer.len(), 4);
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        let batch = buffer.sample(400, &mut rng);
        let mut seen: Vec<u32> = batch.reward.iter().map(|&r| r as u32).collect();
        seen.sort();
        seen.dedup();
        assert_eq!(
            seen,
            vec![6, 7, 8, 9],
            "only the newest four remain, and all are drawn"
        );
        for i in 0..batch.size {
            let k = batch.reward[i] as usize;
            assert_eq!(batch.state[3 * i], k as f32);
            assert_eq!(batch.next_state[3 * i + 2], k as f32 + 0.5);
            assert_eq!(batch.terminated[i], (k % 3 == 0) as u8 as f32);
            assert_eq!(batch.truncated[i], (k % 3 == 1) as u8 as f32);
            assert_eq!(batch.discount[i], k as f32 / 10.0);
        }
    }

    #[test]
    fn sampling_is_seeded_and_roughly_uniform() {
        let mut buffer = ReplayBuffer::new(LAYOUT, 10);
        for k in 0..10 {
            push_numbered(&mut buffer, k);
        }
        let a = buffer.sample(5000, &mut ChaCha8Rng::seed_from_u64(3));
        let b = buffer.sample(5000, &mut ChaCha8Rng::seed_from_u64(3));
        assert_eq!(a, b);
        let mut counts = [0usize; 10];
        for r in &a.reward {
            counts[*r as usize] += 1;
        }
        assert!(counts.iter().all(|&c| (400..600).contains(&c)), "{counts:?}");
    }
}
