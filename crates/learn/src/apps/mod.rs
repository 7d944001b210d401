//! The applications: what drives [`crate::Training`] and the trained runs to answer a
//! question: the critic check, the update benchmark, the clone diagnostic, exploit scoring and
//! the league in the two-sided game, the paper's reproduction, and the report (its evaluations
//! and its page).
//! Nothing in `learners/` or `parts/` uses them.

pub mod bench;
pub mod clone_diagnostic;
pub mod exploit;
pub mod league;
pub mod report;
pub mod reproduce;
pub mod run_report;
pub mod value_check;
