//! The reward assembly of a step (docs/model.md §6, eqs. 31-39, and the potential shaping of
//! eq. M9): each pursuer's terms from the step's events and `reward.rs`'s term functions,
//! recorded whole in `RewardTerms`, and in the two-sided game the evaders' (`duel.rs`).

use super::{distance, min_of, AgentId, Outcome, PursuitEnv};
use crate::config::{CaptureCredit, DistanceShaping, ExitPenaltyScope};
use crate::duel::{evader_reward, nearest_pursuer, EvaderStepEvents};
use crate::reward::{alignment_term, danger_term, distance_term, RewardTerms};

impl PursuitEnv {
    /// The potential-based r_d's gamma_s Phi(s') = -gamma_s beta dis' for every pursuer whose
    /// evader (after any re-allocation) is in the game. Phi(s') is 0 after a termination, so a
    /// success or failure adds nothing; a truncation is not one (the learner bootstraps there).
    pub(super) fn add_next_potential(&mut self) {
        if matches!(self.outcome, Outcome::Success | Outcome::Failure) {
            return;
        }
        let cfg = &self.config.reward;
        for (i, p) in self.pursuers.iter().enumerate() {
            let j = self.allocation.target[i];
            if self.evader_active[j] {
                let e = &self.evaders[j];
                let dis = distance(p, e);
                self.terms[i].distance -= cfg.shaping_discount * cfg.distance_weight * dis;
            }
        }
    }

    /// eqs. 31-39 for every pursuer; evader activity is still the pre-capture one here.
    pub(super) fn compute_rewards(&mut self, capture2: f64) {
        let cfg = &self.config.reward;
        let n = self.n();
        for i in 0..n {
            let target = self.allocation.target[i];
            let chased = self.shaping_target[i];
            let p = self.pursuers[i];
            let mut terms = RewardTerms::default();
            if self.evader_active[chased] {
                // Shaping terms only while the pursuer's evader is in the game (docs/model.md §8).
                let e = self.evaders[chased];
                let dis_next = distance(&p, &e);
                terms.distance = match cfg.distance_shaping {
                    DistanceShaping::Difference => distance_term(cfg, self.distance_before[i], dis_next),
                    // -Phi(s); gamma_s Phi(s') is added once the outcome and the allocation
                    // after this step are known (`add_next_potential`).
                    DistanceShaping::Potential => cfg.distance_weight * self.distance_before[i],
                };
                terms.alignment = alignment_term(cfg, self.pursuer_direction[i], &p, &e);
            }
            if self.evader_active[target] && self.captured_now.contains(&target) {
                let credited = match cfg.capture_credit {
                    CaptureCredit::Captor => {
                        let e = self.evaders[target];
                        let dis_next = distance(&p, &e);
                        dis_next * dis_next <= capture2
                    }
                    CaptureCredit::SubTeam => true,
                    CaptureCredit::Team => false,
                };
                if credited {
                    terms.capture = cfg.capture_bonus;
                }
            }
            if cfg.capture_credit == CaptureCredit::Team {
                terms.capture = cfg.capture_bonus * self.captured_now.len() as f64;
            }
            match cfg.exit_penalty_scope {
                ExitPenaltyScope::Own => {
                    if self.out_now.contains(&AgentId::Pursuer(i)) {
                        terms.boundary -= cfg.exit_penalty;
                    }
                    if self.out_now.contains(&AgentId::Evader(target)) {
                        terms.boundary -= cfg.evader_exit_penalty;
                    }
                }
                ExitPenaltyScope::Team => {
                    for who in &self.out_now {
                        terms.boundary -= match who {
                            AgentId::Pursuer(_) => cfg.exit_penalty,
                            AgentId::Evader(_) => cfg.evader_exit_penalty,
                        };
                    }
                }
            }
            let row = &self.pursuer_distance2[i * n..(i + 1) * n];
            let nearest2 = if n < 16 {
                (0..n)
                    .filter(|&k| k != i)
                    .map(|k| row[k])
                    .fold(f64::INFINITY, f64::min)
            } else {
                // Large teams: four running minima instead of one chain of dependent mins.
                min_of(&row[..i]).min(min_of(&row[i + 1..]))
            };
            terms.danger = danger_term(cfg, nearest2.sqrt());
            self.terms[i] = terms;
        }

        // r_team (docs/model.md §8): once per sub-team of two or more, at the first step when all its
        // members are within the team radius of their still-active evader.
        let team2 = self.config.sensing.team_radius.powi(2);
        for j in 0..self.m() {
            if self.team_formed[j] || !self.evader_active[j] {
                continue;
            }
            let e = self.evaders[j];
            let mut members = 0;
            let mut all_close = true;
            for i in self.allocation.pursuers_of(j) {
                members += 1;
                let p = &self.pursuers[i];
                all_close &= (p.x - e.x).powi(2) + (p.y - e.y).powi(2) <= team2;
            }
            if members >= 2 && all_close {
                self.team_formed[j] = true;
                for i in 0..n {
                    if self.allocation.target[i] == j {
                        self.terms[i].team = cfg.team_bonus;
                    }
                }
            }
        }

        // A collision is a pair of pursuers coming within the danger distance.
        let danger2 = cfg.danger_distance.powi(2);
        self.collisions_now = 0;
        let mut pair = 0;
        for a in 0..n {
            for b in a + 1..n {
                let close = self.pursuer_distance2[a * n + b] <= danger2;
                if close && !self.close_pairs[pair] {
                    self.collisions_now += 1;
                }
                self.close_pairs[pair] = close;
                pair += 1;
            }
        }
    }

    /// docs/model.md §9 for every evader; activity is still the pre-step one here.
    pub(super) fn compute_evader_rewards(&mut self) {
        for j in 0..self.m() {
            let events = EvaderStepEvents {
                was_active: self.evader_active[j],
                captured: self.captured_now.contains(&j),
                exited: self.exited_now.contains(&j),
                nearest_before: self.nearest_before[j],
                nearest_after: nearest_pursuer(&self.evaders[j], &self.pursuers),
            };
            self.evader_terms[j] = evader_reward(&self.config.duel, &events);
        }
    }
}
