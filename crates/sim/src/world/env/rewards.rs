//! The reward assembly of a step (docs/model.md §6, eqs. 31-39, and the potential shaping of
//! eq. M9): each pursuer's terms from the step's events and `reward.rs`'s term functions,
//! recorded whole in `RewardTerms`, and in the two-sided game the evaders' (`duel/mod.rs`).

use super::{distance, AgentId, Outcome, PursuitEnv};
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
            if !self.pursuer_active[i] {
                // Out of the game (swarm rules): nothing more to earn or pay.
                self.terms[i] = RewardTerms::default();
                continue;
            }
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
            let nearest2 = self.nearest_other2[i];
            terms.danger = danger_term(cfg, nearest2.sqrt());
            self.terms[i] = terms;
        }

        // r_team (docs/model.md §8): once per sub-team of two or more, at the first step when all its
        // members are within the team radius of their still-active evader. The sub-teams are
        // read from the targets by a counting sort (active pursuers only), not n per evader.
        let team2 = self.config.sensing.team_radius.powi(2);
        let m = self.m();
        let (start, members) = (&mut self.member_start, &mut self.members);
        start.clear();
        start.resize(m + 1, 0);
        for i in (0..n).filter(|&i| self.pursuer_active[i]) {
            start[self.allocation.target[i] + 1] += 1;
        }
        for j in 0..m {
            start[j + 1] += start[j];
        }
        members.clear();
        members.resize(start[m] as usize, 0);
        // start[j] advances past each member placed, to start[j + 1]; shifted back after.
        for i in (0..n).filter(|&i| self.pursuer_active[i]) {
            let j = self.allocation.target[i];
            members[start[j] as usize] = i as u32;
            start[j] += 1;
        }
        start.copy_within(0..m, 1);
        start[0] = 0;
        for j in 0..m {
            if self.team_formed[j] || !self.evader_active[j] {
                continue;
            }
            let e = self.evaders[j];
            let team = &members[start[j] as usize..start[j + 1] as usize];
            let all_close = team.iter().all(|&i| {
                let p = &self.pursuers[i as usize];
                (p.x - e.x).powi(2) + (p.y - e.y).powi(2) <= team2
            });
            if team.len() >= 2 && all_close {
                self.team_formed[j] = true;
                for &i in team {
                    self.terms[i as usize].team = cfg.team_bonus;
                }
            }
        }

        // A collision is a pair of pursuers coming within the danger distance.
        self.collisions_now = self.new_close_pairs();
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
