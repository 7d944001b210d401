//! Seeds derived from seeds: episode k of an evaluation, env b of a batch, a policy's own
//! stream. One function, so that every part of the toolkit derives them alike.

/// A seed for item `index` of a family seeded by `seed` (episode k of an evaluation, slot b
/// of a batch): the splitmix64 finaliser decorrelates neighbouring pairs.
pub fn derive_seed(seed: u64, index: u64) -> u64 {
    let mut z = seed ^ index.wrapping_add(1).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}
