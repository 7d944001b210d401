//! The interface between the M3DDPG algorithm (`m3ddpg.rs`) and the arithmetic that carries
//! it out: [`SetUpdate`], one network set's update in the four steps the algorithm names,
//! implemented by candle's graph (`candle_update.rs`, also on CUDA) and by the hand-written
//! CPU path (`native_update.rs`). Beside it, what both implementations share: the networks
//! of a set ([`NetSet`]), what an update reads ([`UpdateInputs`]), the minibatch's row layout
//! (each agent's rows, the joint blocks rotated so that the agent comes first) and the MAAL
//! perturbation of eq. 27.

use crate::data::replay::Batch;
use crate::error::Result;
use crate::nets::adam::Adam;
use crate::nets::network::Mlp;
use pursuit_runs::config::CriticInput;

/// Norms below this count as a zero gradient: the MAAL step is then 0, not NaN.
const MIN_GRADIENT_NORM: f32 = 1e-12;

/// Floats per agent action, the battlefield's own constant.
pub use pursuit_sim::ACTION_DIM;

/// The order in which agent i's critic sees the agents' blocks of a joint observation or
/// action: always itself first, so that one critic can serve identical agents.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum AgentOrder {
    /// One team: i, i+1, .., i-1 (the one-sided game).
    Cyclic,
    /// Two teams (the two-sided game): per agent, its own team from itself on (cyclic within
    /// the team), then the other team in index order. So a shared critic finds its team-mates
    /// and its opponents in the same slots whichever agent it serves.
    Teams(Vec<Vec<usize>>),
}

impl AgentOrder {
    /// The order for agents on `sides` (equal numbers: team-mates).
    pub fn for_sides(sides: &[usize]) -> Self {
        if sides.iter().all(|&s| s == sides[0]) {
            return AgentOrder::Cyclic;
        }
        let orders = (0..sides.len())
            .map(|i| {
                let team: Vec<usize> = (0..sides.len()).filter(|&j| sides[j] == sides[i]).collect();
                let at = team
                    .iter()
                    .position(|&j| j == i)
                    .expect("an agent is on its own team");
                let mut order: Vec<usize> = team[at..].iter().chain(&team[..at]).copied().collect();
                order.extend((0..sides.len()).filter(|&j| sides[j] != sides[i]));
                order
            })
            .collect();
        AgentOrder::Teams(orders)
    }

    /// The agent in slot k of agent i's view, with n agents.
    pub fn agent_at(&self, i: usize, k: usize, n: usize) -> usize {
        match self {
            AgentOrder::Cyclic => (i + k) % n,
            AgentOrder::Teams(orders) => orders[i][k],
        }
    }
}

/// One network set's update, step by step (`m3ddpg.rs` states the equations). The steps come
/// in this order within an update: [`SetUpdate::target_actions`] for every set first, then per
/// set [`SetUpdate::critics`], [`SetUpdate::actor`] (on updates that move the actor) and
/// [`SetUpdate::targets`].
pub(crate) trait SetUpdate: Send {
    /// a'_j = mu'_j(o'_j) of this set's agents (eq. 23), written into their blocks of
    /// `next_actions` (rows x n x 2).
    fn target_actions(
        &mut self,
        set: &NetSet,
        next_state: &[f32],
        rows: usize,
        n: usize,
        next_actions: &mut [f32],
    ) -> Result<()>;

    /// The critic target y = R + d min_k Q'_k(x', a'*), a'* the MAAL-perturbed target actions
    /// (eqs. 22, 27-28), and one Adam step of each critic on L_Q = mean (Q(x, a) - y)^2
    /// (eq. 22). Returns the mean L_Q of the first critic and its mean Q(x, a).
    fn critics(&mut self, set: &mut NetSet, d: &UpdateInputs<'_>) -> Result<(f64, f64)>;

    /// One Adam step of the actor on L_mu = -mean Q(x, a^i*) + l2 mean u^2
    /// (+ s mean (mu(o) - mu(o'))^2), a^i* the joint action with a_i = mu_i(o_i) and the
    /// others MAAL-perturbed along the just-updated critic (eq. 26). Returns L_mu.
    fn actor(&mut self, set: &mut NetSet, d: &UpdateInputs<'_>) -> Result<f64>;

    /// theta' <- tau theta + (1 - tau) theta' for the critics and, when it moved, the actor
    /// (eq. 24); after it the set's candle networks hold the updated parameters.
    fn targets(&mut self, set: &mut NetSet, tau: f64, actor_moved: bool) -> Result<()>;
}

/// The networks and optimisers shared by a set of agents (all pursuers, or one).
#[derive(Debug, Clone)]
pub struct NetSet {
    /// The agents these networks serve, in increasing order.
    pub agents: Vec<usize>,
    /// mu.
    pub actor: Mlp,
    /// Q (the first critic).
    pub critic: Mlp,
    /// The twin critic, when `twin_critic` is set.
    pub critic2: Option<Mlp>,
    /// mu'.
    pub target_actor: Mlp,
    /// Q'.
    pub target_critic: Mlp,
    /// The twin's target.
    pub target_critic2: Option<Mlp>,
    /// The actor's Adam.
    pub actor_opt: Adam,
    /// The critic's Adam.
    pub critic_opt: Adam,
    /// The twin critic's Adam.
    pub critic2_opt: Option<Adam>,
}

/// What every network set's update reads, whichever backend runs it.
pub(crate) struct UpdateInputs<'a> {
    /// The minibatch.
    pub batch: &'a Batch,
    /// a' for every agent of every transition (b x n x 2), target noise included.
    pub next_actions: &'a [f32],
    /// Agents n.
    pub n: usize,
    /// Observation length.
    pub obs_dim: usize,
    /// What the critic sees.
    pub critic_input: CriticInput,
    /// alpha[i][j], the MAAL steps.
    pub alpha: &'a [Vec<f32>],
    /// The order each agent's critic sees the agents in.
    pub order: &'a AgentOrder,
    /// Gradient-norm clip.
    pub max_grad_norm: Option<f64>,
    /// The actor's penalty on u^2.
    pub action_l2: f64,
    /// The actor's temporal smoothness weight on (mu(o) - mu(o'))^2.
    pub action_smoothness: f64,
    /// Soft update rate.
    pub tau: f64,
}

/// Agent-rows of a joint block (rows x n x width), row r's agents in `agents` order.
pub(crate) fn gather_own_rows(
    joint: &[f32],
    rows: usize,
    n: usize,
    width: usize,
    agents: &[usize],
) -> Vec<f32> {
    let mut out = Vec::with_capacity(rows * agents.len() * width);
    gather_own_rows_into(joint, rows, n, width, agents, &mut out);
    out
}

/// `gather_own_rows` into a reused buffer.
pub(crate) fn gather_own_rows_into(
    joint: &[f32],
    rows: usize,
    n: usize,
    width: usize,
    agents: &[usize],
    out: &mut Vec<f32>,
) {
    out.clear();
    if agents.len() == n {
        out.extend_from_slice(&joint[..rows * n * width]);
        return;
    }
    for r in 0..rows {
        for &i in agents {
            let start = (r * n + i) * width;
            out.extend_from_slice(&joint[start..start + width]);
        }
    }
}

/// The joint block (rows x n x width) in each agent's `order` for each agent in `agents`: for
/// row r and agent i, the n blocks in the order agent i's critic sees them (i first). One
/// output row per (r, agent).
pub(crate) fn gather_rotated(
    joint: &[f32],
    rows: usize,
    n: usize,
    width: usize,
    agents: &[usize],
    order: &AgentOrder,
) -> Vec<f32> {
    let mut out = Vec::with_capacity(rows * agents.len() * n * width);
    gather_rotated_into(joint, rows, n, width, agents, order, &mut out);
    out
}

/// `gather_rotated` into a reused buffer.
pub(crate) fn gather_rotated_into(
    joint: &[f32],
    rows: usize,
    n: usize,
    width: usize,
    agents: &[usize],
    order: &AgentOrder,
    out: &mut Vec<f32>,
) {
    out.clear();
    for r in 0..rows {
        let row = &joint[r * n * width..(r + 1) * n * width];
        for &i in agents {
            match order {
                AgentOrder::Cyclic => {
                    out.extend_from_slice(&row[i * width..]);
                    out.extend_from_slice(&row[..i * width]);
                }
                AgentOrder::Teams(orders) => {
                    for &j in &orders[i] {
                        out.extend_from_slice(&row[j * width..(j + 1) * width]);
                    }
                }
            }
        }
    }
}

/// The critic's state input for each agent in `agents` and each of `rows` joint
/// observations (rows x n x obs_dim): its own observation, or all of them rotated so that
/// its own comes first. Returns the rows and their width.
pub(crate) fn critic_state_rows(
    input: CriticInput,
    joint: &[f32],
    rows: usize,
    n: usize,
    obs_dim: usize,
    agents: &[usize],
    order: &AgentOrder,
) -> (Vec<f32>, usize) {
    match input {
        CriticInput::Global => (
            gather_rotated(joint, rows, n, obs_dim, agents, order),
            n * obs_dim,
        ),
        CriticInput::Own => (gather_own_rows(joint, rows, n, obs_dim, agents), obs_dim),
    }
}

/// eps_j = -alpha_j g_j / |g_j| per agent block of one sample's gradient `g` (eq. 27; 2 numbers
/// per agent); 0 where alpha_j is 0 or the gradient vanishes.
pub fn maal_perturbation(g: &[f32], alpha: &[f32]) -> Vec<f32> {
    let mut eps = Vec::with_capacity(g.len());
    maal_perturbation_into(g, alpha, &mut eps);
    eps
}

/// `maal_perturbation` into a reused buffer.
pub(crate) fn maal_perturbation_into(g: &[f32], alpha: &[f32], eps: &mut Vec<f32>) {
    eps.clear();
    eps.resize(g.len(), 0.0);
    for (j, &a) in alpha.iter().enumerate() {
        let block = &g[j * ACTION_DIM..(j + 1) * ACTION_DIM];
        let norm = block.iter().map(|x| x * x).sum::<f32>().sqrt();
        if a == 0.0 || norm < MIN_GRADIENT_NORM {
            continue;
        }
        for k in 0..ACTION_DIM {
            eps[j * ACTION_DIM + k] = -a * block[k] / norm;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotation_puts_each_agent_first() {
        // 1 row, 3 agents, width 2: blocks A B C.
        let joint = [1.0, 1.5, 2.0, 2.5, 3.0, 3.5];
        let out = gather_rotated(&joint, 1, 3, 2, &[0, 1, 2], &AgentOrder::Cyclic);
        assert_eq!(
            out,
            vec![
                1.0, 1.5, 2.0, 2.5, 3.0, 3.5, // agent 0: A B C
                2.0, 2.5, 3.0, 3.5, 1.0, 1.5, // agent 1: B C A
                3.0, 3.5, 1.0, 1.5, 2.0, 2.5, // agent 2: C A B
            ]
        );
        assert_eq!(gather_own_rows(&joint, 1, 3, 2, &[2]), vec![3.0, 3.5]);
        assert_eq!(
            gather_rotated(&joint, 1, 3, 2, &[1], &AgentOrder::Cyclic),
            vec![2.0, 2.5, 3.0, 3.5, 1.0, 1.5]
        );
    }

    #[test]
    fn two_teams_see_their_team_first_then_the_other_in_index_order() {
        // Pursuers 0, 1, 2 and evaders 3, 4.
        let order = AgentOrder::for_sides(&[0, 0, 0, 1, 1]);
        let view = |i: usize| (0..5).map(|k| order.agent_at(i, k, 5)).collect::<Vec<_>>();
        assert_eq!(view(0), [0, 1, 2, 3, 4]);
        assert_eq!(view(2), [2, 0, 1, 3, 4]);
        assert_eq!(view(3), [3, 4, 0, 1, 2]);
        assert_eq!(view(4), [4, 3, 0, 1, 2]);
        let joint: Vec<f32> = (0..5).map(|a| a as f32).collect();
        assert_eq!(
            gather_rotated(&joint, 1, 5, 1, &[4], &order),
            vec![4.0, 3.0, 0.0, 1.0, 2.0]
        );
        assert_eq!(AgentOrder::for_sides(&[0, 0, 0]), AgentOrder::Cyclic);
    }
}
