//! What flies in the world besides a learner: the evaders' scripted manoeuvres (eqs. 9-19),
//! the steering they and the baselines share, the interception targets, and the baselines
//! (random, the interceptor, the planner, the belief planner, the search, the flee evader).

pub mod baselines;
pub(crate) mod evader;
pub(crate) mod steering;
pub mod targets;
