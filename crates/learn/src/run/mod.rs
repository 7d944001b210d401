//! The run every learner shares: the loop and the run folder's state (`training.rs`), the
//! interface a learner implements (`learner.rs`), the folder's life cycle (`folder.rs`), the
//! periodic evaluation (`evaluation.rs`), the checkpoint file format (`checkpoint.rs`), and a
//! run's trained actors as a policy (`policy.rs`, `run_policy.rs`).

pub mod checkpoint;
pub mod evaluation;
pub mod folder;
pub(crate) mod learner;
pub mod policy;
pub mod run_policy;
pub mod training;
