//! An environment's exact copy as text (`snapshot`, `from_snapshot`: every field, the random
//! stream's position included, so a copy steps as the original does) and states set by hand
//! for tests and planners (`set_states`).

use super::{check_length, Outcome, PursuitEnv};
use crate::allocation::allocate;
use crate::config::EvaderStrategy;
use crate::dynamics::UavState;
use crate::error::{ConfigError, SimError};
use crate::evader::EvaderPlan;
use crate::observation::heading_directions;

impl PursuitEnv {
    /// The whole environment as JSON text: its config, the episode so far and the random
    /// stream where it stands. [`PursuitEnv::from_snapshot`] makes an environment of it that
    /// steps exactly like this one (Python's pickle and copy use it).
    pub fn snapshot(&self) -> String {
        serde_json::to_string(self).expect("an environment's state serialises")
    }

    /// The environment of a [`PursuitEnv::snapshot`]; text that is not one, or whose config
    /// or buffers do not fit together, is refused with the reason.
    pub fn from_snapshot(text: &str) -> Result<Self, ConfigError> {
        let env: PursuitEnv = serde_json::from_str(text)
            .map_err(|e| ConfigError::Parse(format!("environment snapshot: {e}")))?;
        env.checked()
    }

    /// `self` if its config validates and its buffers, evader indices and limits fit it:
    /// what a deserialised environment must satisfy before it steps.
    pub(crate) fn checked(self) -> Result<Self, ConfigError> {
        let mut env = self;
        let bad = |why: String| ConfigError::Parse(format!("environment snapshot: {why}"));
        env.config.validate()?;
        // Every buffer must have the length a fresh environment of the config gives it, and
        // every evader index must name an evader.
        let fresh = PursuitEnv::new_validated(env.config.clone());
        let lengths = |e: &PursuitEnv| {
            [
                e.pursuers.len(),
                e.evaders.len(),
                e.evader_active.len(),
                e.plans.len(),
                e.allocation.target.len(),
                e.allocation.team.len(),
                e.allocation.advantage.len(),
                e.team_formed.len(),
                e.pursuer_active.len(),
                e.applied.len(),
                e.pursuer_direction.len(),
                e.directions.len(),
                e.evader_requests.len(),
                e.distance_before.len(),
                e.shaping_target.len(),
                e.terms.len(),
                e.evader_actions.len(),
                e.evader_terms.len(),
                e.nearest_before.len(),
            ]
        };
        if lengths(&env) != lengths(&fresh) {
            return Err(bad(format!(
                "buffer lengths {:?} do not fit the config's {:?}",
                lengths(&env),
                lengths(&fresh)
            )));
        }
        let m = env.m();
        let indices = env
            .allocation
            .target
            .iter()
            .chain(&env.shaping_target)
            .chain(&env.captured_now)
            .chain(&env.exited_now);
        if let Some(j) = indices.copied().find(|&j| j >= m) {
            return Err(bad(format!("evader index {j} with {m} evaders")));
        }
        let n = env.n();
        if let Some(&(a, b)) = env.close_pairs.iter().find(|&&(a, b)| a >= b || b as usize >= n) {
            return Err(bad(format!("close pair ({a}, {b}) with {n} pursuers")));
        }
        if env.indexed != fresh.indexed {
            return Err(bad("a spatial-index setting that is not the config's".into()));
        }
        // What the snapshot leaves out, from the positions; the close pairs it keeps are the
        // ones the next step compares with.
        env.pursuer_distance2 = fresh.pursuer_distance2.clone();
        env.neighbours = fresh.neighbours.clone();
        env.nearest_other2 = fresh.nearest_other2.clone();
        let close = env.close_pairs.clone();
        env.update_neighbourhood();
        env.rebuild_evader_grid();
        env.close_pairs = close;
        if env.pursuer_limits != fresh.pursuer_limits
            || env.evader_limits != fresh.evader_limits
            || env.scale != fresh.scale
        {
            return Err(bad(
                "limits or observation scales that are not the config's".into()
            ));
        }
        Ok(env)
    }

    /// Places the UAVs by hand (tests and what-if studies); the allocation is recomputed.
    /// States must be finite with speeds in their side's range.
    pub fn set_states(
        &mut self,
        pursuers: &[UavState],
        evaders: &[UavState],
        strategies: &[EvaderStrategy],
    ) -> Result<(), SimError> {
        check_length("pursuer states", self.n(), pursuers.len())?;
        check_length("evader states", self.m(), evaders.len())?;
        check_length("evader strategies", self.m(), strategies.len())?;
        let sides = [
            (pursuers, &self.pursuer_limits, 'p'),
            (evaders, &self.evader_limits, 'e'),
        ];
        for (states, limits, letter) in sides {
            for (k, u) in states.iter().enumerate() {
                let bad = |reason: String| SimError::InvalidState {
                    agent: format!("{letter}{k}"),
                    reason,
                };
                if ![u.x, u.y, u.v, u.heading].iter().all(|x| x.is_finite()) {
                    return Err(bad(format!("{u:?} has a non-finite number")));
                }
                // Within ten field limits: far enough to place a UAV outside on purpose,
                // near enough that the allocation's costs stay finite.
                let reach = 10.0 * crate::config::limits::MAX_FIELD_SIDE;
                if u.x.abs() > reach || u.y.abs() > reach || u.heading.abs() > 1e6 {
                    return Err(bad(format!(
                        "{u:?} is beyond {reach} m from the origin or turned beyond 1e6 rad"
                    )));
                }
                if u.v < limits.speed[0] || u.v > limits.speed[1] {
                    return Err(bad(format!(
                        "speed {} outside [{}, {}]",
                        u.v, limits.speed[0], limits.speed[1]
                    )));
                }
            }
        }
        self.pursuers.copy_from_slice(pursuers);
        self.evaders.copy_from_slice(evaders);
        for (plan, (e, &s)) in self.plans.iter_mut().zip(evaders.iter().zip(strategies)) {
            *plan = EvaderPlan::new(s, e);
        }
        let p: Vec<_> = pursuers.iter().map(|p| ([p.x, p.y], p.v)).collect();
        let e: Vec<_> = evaders.iter().map(|e| ([e.x, e.y], e.v)).collect();
        self.allocation = allocate(self.config.allocation.rule, &p, &e);
        heading_directions(&self.pursuers, &self.evaders, &mut self.directions);
        self.evader_active.fill(true);
        self.pursuer_active.fill(true);
        self.escaped = 0;
        self.update_neighbourhood();
        self.rebuild_evader_grid();
        self.close_pairs.clear();
        self.team_formed.fill(false);
        self.t = 0;
        self.outcome = Outcome::Running;
        Ok(())
    }
}
