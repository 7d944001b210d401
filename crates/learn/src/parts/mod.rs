//! Parts that the learners and the applications are built from: behaviour cloning of a
//! scripted teacher (a learner's start), teams of trained actors flown against each other (the
//! two-sided game's cross-play, which the best-response learner trains against), and
//! evaluation of runs and baselines.

pub mod behaviour_clone;
pub mod crossplay;
pub mod evaluate;
