//! The files the battlefield reads and writes besides its config: episodes as JSON Lines
//! trajectories, and `--set KEY=VALUE` overrides of a scenario.

pub mod overrides;
pub mod trajectory;
