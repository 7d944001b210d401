//! What is built on trained runs and the learners: evaluation, behaviour cloning of a scripted teacher,
//! the critic check, the update benchmark, cross-play, exploit scoring and the league in the two-sided
//! game, the paper's reproduction, and the report's evaluations.

pub mod behaviour_clone;
pub mod bench;
pub mod clone_diagnostic;
pub mod crossplay;
pub mod evaluate;
pub mod exploit;
pub mod league;
pub mod reproduce;
pub mod run_report;
pub mod value_check;
