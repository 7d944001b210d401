//! Gaussian draws for exploration noise, target smoothing and PSO mutation.
//!
//! Box-Muller on the run's ChaCha8 stream. It is kept rather than `rand_distr`'s Ziggurat
//! because every measured result in docs/results.md was produced with exactly this stream
//! of draws: switching would leave each run still reproducible from its seed, but every
//! documented number would change.

use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// A standard normal draw.
pub fn standard_normal(rng: &mut ChaCha8Rng) -> f64 {
    let u1: f64 = rng.random_range(f64::MIN_POSITIVE..1.0);
    let u2: f64 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}
