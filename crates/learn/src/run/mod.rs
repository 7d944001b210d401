//! The run every learner shares: the run folder's state (`core.rs`), the interface a learner
//! implements (`learner.rs`), the folder's life cycle (`folder.rs`), the
//! periodic evaluation (`evaluation.rs`), the checkpoint file format (`checkpoint.rs`), and a
//! run's trained actors as a policy (`policy.rs`, `run_policy.rs`) and a mixture of them (`mixture.rs`). The loop that drives a
//! learner is `training.rs`, above this folder and `learners/`.

pub mod checkpoint;
pub mod core;
pub mod evaluation;
pub mod folder;
pub(crate) mod learner;
pub mod mixture;
pub mod policy;
pub mod run_policy;
