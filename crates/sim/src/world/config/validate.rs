//! Every value of a scenario checked, with the key and value of the first problem found: the
//! ranges docs/defaults.md states, the finite and positive numbers the model needs, and the
//! limits that keep a config from asking for more than a machine has (`limits`).

use super::{
    limits, DistanceShaping, ExitRule, FieldConfig, ObservationEncoding, ScenarioConfig, ShapingTarget,
    SideConfig, StrategyChoice, MAX_EVADER_SLOTS,
};
use crate::error::ConfigError;

impl ScenarioConfig {
    /// Checks every value; the first problem found is returned with its key and value.
    pub fn validate(&self) -> Result<(), ConfigError> {
        positive("field.width", self.field.width)?;
        at_most("field.width", self.field.width, limits::MAX_FIELD_SIDE)?;
        positive("field.height", self.field.height)?;
        at_most("field.height", self.field.height, limits::MAX_FIELD_SIDE)?;
        positive("episode.dt", self.episode.dt)?;
        at_most("episode.dt", self.episode.dt, limits::MAX_DT)?;
        if self.episode.max_steps == 0 {
            return Err(ConfigError::invalid("episode.max_steps", 0, "must be at least 1"));
        }
        if self.observation.evader_slots > MAX_EVADER_SLOTS {
            return Err(ConfigError::invalid(
                "observation.evader_slots",
                self.observation.evader_slots,
                &format!("must be 0 (every evader) or 1 to {}", MAX_EVADER_SLOTS),
            ));
        }
        non_negative("observation.length_scale", self.observation.length_scale)?;
        at_most(
            "observation.length_scale",
            self.observation.length_scale,
            limits::MAX_DISTANCE,
        )?;
        if self.observation.length_scale > 0.0 && self.observation.encoding == ObservationEncoding::Paper {
            return Err(ConfigError::invalid(
                "observation.length_scale",
                self.observation.length_scale,
                "works with observation.encoding = \"egocentric\" only (the paper layout divides positions by the field's sides)",
            ));
        }
        if self.episode.exit_rule == ExitRule::Swarm && self.learned_evaders() {
            return Err(ConfigError::invalid(
                "episode.exit_rule",
                "\"swarm\"".to_string(),
                "is for scripted evaders: with evaders.policy = \"learned\" the two-sided game has its own exit rule (an evader's exit is its capture by the wall)",
            ));
        }
        at_most(
            "episode.max_steps",
            self.episode.max_steps as f64,
            limits::MAX_STEPS as f64,
        )?;
        for (name, side) in [("pursuers", &self.pursuers), ("evaders", &self.evaders)] {
            validate_side(name, side, &self.field)?;
        }
        if let Some(policy) = self.pursuers.policy {
            return Err(ConfigError::invalid(
                "pursuers.policy",
                format!("{policy:?}").to_lowercase(),
                "only [evaders] takes a policy: the pursuers are always the environment's agents",
            ));
        }
        let d = &self.duel;
        for (key, value) in [
            ("duel.survive_reward", d.survive_reward),
            ("duel.capture_penalty", d.capture_penalty),
            ("duel.exit_penalty", d.exit_penalty),
            ("duel.distance_weight", d.distance_weight),
        ] {
            finite(key, value)?;
            at_most(key, value, limits::MAX_WEIGHT)?;
        }
        non_negative("duel.wall_margin", d.wall_margin)?;
        at_most("duel.wall_margin", d.wall_margin, limits::MAX_DISTANCE)?;
        if self.pursuers.count < self.evaders.count {
            return Err(ConfigError::invalid(
                "pursuers.count",
                self.pursuers.count,
                &format!(
                    "must be at least evaders.count = {} (every evader needs a pursuer)",
                    self.evaders.count
                ),
            ));
        }
        positive("sensing.capture_radius", self.sensing.capture_radius)?;
        non_negative("sensing.detection_radius", self.sensing.detection_radius)?;
        non_negative("sensing.comm_range", self.sensing.comm_range)?;
        non_negative("sensing.team_radius", self.sensing.team_radius)?;
        for (key, value) in [
            ("sensing.capture_radius", self.sensing.capture_radius),
            ("sensing.detection_radius", self.sensing.detection_radius),
            ("sensing.comm_range", self.sensing.comm_range),
            ("sensing.team_radius", self.sensing.team_radius),
        ] {
            at_most(key, value, limits::MAX_DISTANCE)?;
        }

        let strategy = &self.evader_strategy;
        for (i, w) in strategy.mix_weights.iter().enumerate() {
            non_negative(&format!("evader_strategy.mix_weights[{i}]"), *w)?;
            at_most(
                &format!("evader_strategy.mix_weights[{i}]"),
                *w,
                limits::MAX_WEIGHT,
            )?;
        }
        if strategy.kind == StrategyChoice::Mix && strategy.mix_weights.iter().sum::<f64>() <= 0.0 {
            return Err(ConfigError::invalid(
                "evader_strategy.mix_weights",
                format!("{:?}", strategy.mix_weights),
                "must have a positive sum when kind = \"mix\"",
            ));
        }
        positive("evader_strategy.curve_k", strategy.curve_k)?;
        at_most("evader_strategy.curve_k", strategy.curve_k, limits::MAX_DISTANCE)?;
        finite("evader_strategy.curve_m", strategy.curve_m)?;
        at_most("evader_strategy.curve_m", strategy.curve_m, limits::MAX_DISTANCE)?;

        let r = &self.reward;
        finite("reward.distance_weight", r.distance_weight)?;
        finite("reward.alignment_weight", r.alignment_weight)?;
        finite("reward.capture_bonus", r.capture_bonus)?;
        finite("reward.exit_penalty", r.exit_penalty)?;
        finite("reward.evader_exit_penalty", r.evader_exit_penalty)?;
        finite("reward.team_bonus", r.team_bonus)?;
        finite("reward.danger_penalty", r.danger_penalty)?;
        for (key, value) in [
            ("reward.distance_weight", r.distance_weight),
            ("reward.alignment_weight", r.alignment_weight),
            ("reward.capture_bonus", r.capture_bonus),
            ("reward.exit_penalty", r.exit_penalty),
            ("reward.evader_exit_penalty", r.evader_exit_penalty),
            ("reward.team_bonus", r.team_bonus),
            ("reward.danger_penalty", r.danger_penalty),
        ] {
            at_most(key, value, limits::MAX_WEIGHT)?;
        }
        positive("reward.shaping_discount", r.shaping_discount)?;
        if r.shaping_discount > 1.0 {
            return Err(ConfigError::invalid(
                "reward.shaping_discount",
                show(r.shaping_discount),
                "must be at most 1 (a discount)",
            ));
        }
        if r.shaping_target == ShapingTarget::ExitAware && r.distance_shaping == DistanceShaping::Potential {
            return Err(ConfigError::invalid(
                "reward.shaping_target",
                "\"exit-aware\"".to_string(),
                "works with reward.distance_shaping = \"difference\" only (its target changes within a step)",
            ));
        }
        non_negative("reward.danger_distance", r.danger_distance)?;
        at_most("reward.danger_distance", r.danger_distance, limits::MAX_DISTANCE)?;
        non_negative("reward.safe_distance", r.safe_distance)?;
        at_most("reward.safe_distance", r.safe_distance, limits::MAX_DISTANCE)?;
        if r.safe_distance < r.danger_distance {
            return Err(ConfigError::invalid(
                "reward.safe_distance",
                r.safe_distance,
                &format!("must be at least reward.danger_distance = {}", r.danger_distance),
            ));
        }
        Ok(())
    }
}

fn validate_side(name: &str, side: &SideConfig, field: &FieldConfig) -> Result<(), ConfigError> {
    if side.count == 0 {
        return Err(ConfigError::invalid(
            &format!("{name}.count"),
            0,
            "must be at least 1",
        ));
    }
    at_most(
        &format!("{name}.count"),
        side.count as f64,
        limits::MAX_UAVS_PER_SIDE as f64,
    )?;
    range(&format!("{name}.speed_range"), side.speed_range)?;
    at_most(
        &format!("{name}.speed_range[1]"),
        side.speed_range[1],
        limits::MAX_SPEED,
    )?;
    for (key, bounds) in [
        ("a_v_range", side.a_v_range),
        ("a_alpha_range", side.a_alpha_range),
    ] {
        for (k, value) in bounds.iter().enumerate() {
            at_most(&format!("{name}.{key}[{k}]"), *value, limits::MAX_ACCELERATION)?;
        }
    }
    non_negative(&format!("{name}.speed_range[0]"), side.speed_range[0])?;
    if side.speed_range[1] <= 0.0 {
        return Err(ConfigError::invalid(
            &format!("{name}.speed_range[1]"),
            side.speed_range[1],
            "top speed must be positive",
        ));
    }
    range(&format!("{name}.a_v_range"), side.a_v_range)?;
    range(&format!("{name}.a_alpha_range"), side.a_alpha_range)?;
    let key = format!("{name}.spawn_margin");
    non_negative(&key, side.spawn_margin)?;
    if 2.0 * side.spawn_margin >= field.width.min(field.height) {
        return Err(ConfigError::invalid(
            &key,
            side.spawn_margin,
            "leaves no room to spawn: twice the margin must be below the field's smaller side",
        ));
    }
    let key = format!("{name}.heading_spread_deg");
    non_negative(&key, side.heading_spread_deg)?;
    if side.heading_spread_deg > 180.0 {
        return Err(ConfigError::invalid(
            &key,
            side.heading_spread_deg,
            "must be at most 180",
        ));
    }
    Ok(())
}

/// A value as an error message shows it: scientific notation when very large or very small,
/// so that `1e300` is not printed as 301 digits.
fn show(value: f64) -> String {
    let magnitude = value.abs();
    if value.is_finite() && value != 0.0 && !(1e-6..1e15).contains(&magnitude) {
        format!("{value:e}")
    } else {
        value.to_string()
    }
}

fn finite(key: &str, value: f64) -> Result<(), ConfigError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(ConfigError::invalid(key, show(value), "must be a finite number"))
    }
}

/// `value`'s magnitude is at most `limit` (a NaN fails too).
fn at_most(key: &str, value: f64, limit: f64) -> Result<(), ConfigError> {
    if value.abs() <= limit {
        Ok(())
    } else {
        Err(ConfigError::invalid(
            key,
            show(value),
            &format!(
                "must be at most {} in magnitude (the documented limit)",
                show(limit)
            ),
        ))
    }
}

fn positive(key: &str, value: f64) -> Result<(), ConfigError> {
    finite(key, value)?;
    if value > 0.0 {
        Ok(())
    } else {
        Err(ConfigError::invalid(key, show(value), "must be positive"))
    }
}

fn non_negative(key: &str, value: f64) -> Result<(), ConfigError> {
    finite(key, value)?;
    if value >= 0.0 {
        Ok(())
    } else {
        Err(ConfigError::invalid(key, show(value), "must not be negative"))
    }
}

fn range(key: &str, value: [f64; 2]) -> Result<(), ConfigError> {
    finite(&format!("{key}[0]"), value[0])?;
    finite(&format!("{key}[1]"), value[1])?;
    if value[0] <= value[1] {
        Ok(())
    } else {
        Err(ConfigError::invalid(
            key,
            format!("[{}, {}]", value[0], value[1]),
            "lower bound must not exceed upper bound",
        ))
    }
}
