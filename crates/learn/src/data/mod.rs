//! What the off-policy learners learn from: the replay buffer of joint transitions, the
//! n-step returns that fill it, and the Gaussian draws of exploration and mutation.

pub(crate) mod noise;
pub(crate) mod nstep;
pub mod replay;
