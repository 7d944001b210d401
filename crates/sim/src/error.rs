//! Typed errors of the simulator: bad configuration and bad actions.

use std::fmt;

/// A scenario configuration that cannot be used.
#[derive(Debug, Clone, PartialEq)]
pub enum ConfigError {
    /// The TOML text did not parse, or named a key the scenario does not know.
    Parse(String),
    /// A key holds a value outside what the model allows.
    Invalid {
        /// Dotted key, e.g. `episode.dt`.
        key: String,
        /// The offending value as written.
        value: String,
        /// What the value must satisfy.
        reason: String,
    },
}

impl ConfigError {
    pub(crate) fn invalid(key: &str, value: impl fmt::Display, reason: &str) -> Self {
        ConfigError::Invalid {
            key: key.to_string(),
            value: value.to_string(),
            reason: reason.to_string(),
        }
    }
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ConfigError::Parse(msg) => write!(f, "invalid scenario config: {msg}"),
            ConfigError::Invalid { key, value, reason } => {
                write!(f, "invalid scenario config: `{key}` = {value}: {reason}")
            }
        }
    }
}

impl std::error::Error for ConfigError {}

/// An action or call the environment refuses.
#[derive(Debug, Clone, PartialEq)]
pub enum SimError {
    /// The action slice has the wrong length.
    ActionLength {
        /// Expected number of floats (2 per pursuer, times the batch size for a `VecEnv`).
        expected: usize,
        /// Number given.
        got: usize,
    },
    /// An action component is NaN or infinite.
    NonFiniteAction {
        /// Environment index within a batch (0 for a single environment).
        env: usize,
        /// Pursuer id, e.g. `p1`.
        agent: String,
        /// `a_v` or `a_alpha`.
        component: &'static str,
        /// The value given.
        value: f32,
    },
    /// `step` was called on an episode that has already ended; call `reset` first.
    EpisodeOver,
    /// A step of a learned-evader scenario without `set_evader_actions` before it.
    EvaderActionsMissing,
    /// Evader actions given to a scenario whose evaders fly scripted manoeuvres.
    EvadersNotLearned,
    /// An output buffer, or a list of states given by hand, has the wrong length.
    Length {
        /// What was given: `obs`, `rewards`, `pursuer states`, ...
        what: &'static str,
        /// Expected number of items.
        expected: usize,
        /// Number given.
        got: usize,
    },
    /// A hand-placed state has a non-finite number or lies outside its side's speed range.
    InvalidState {
        /// The UAV, e.g. `p0` or `e1`.
        agent: String,
        /// What is wrong with it.
        reason: String,
    },
}

impl fmt::Display for SimError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SimError::ActionLength { expected, got } => {
                write!(f, "action has {got} numbers, expected {expected} (2 per UAV)")
            }
            SimError::NonFiniteAction {
                env,
                agent,
                component,
                value,
            } => {
                let side = if agent.starts_with('e') { "evader" } else { "pursuer" };
                write!(
                    f,
                    "action {component} of {side} {agent} in env {env} is {value}; actions must be finite"
                )
            }
            SimError::EpisodeOver => write!(f, "step called after the episode ended; call reset"),
            SimError::EvaderActionsMissing => write!(
                f,
                "the evaders are learned (evaders.policy = \"learned\"): give their actions with set_evader_actions before each step"
            ),
            SimError::EvadersNotLearned => write!(
                f,
                "evader actions given, but the evaders fly scripted manoeuvres; set evaders.policy = \"learned\" to control them"
            ),
            SimError::Length { what, expected, got } => {
                write!(f, "{what} has {got} items, expected {expected}")
            }
            SimError::InvalidState { agent, reason } => write!(f, "state of {agent}: {reason}"),
        }
    }
}

impl std::error::Error for SimError {}
