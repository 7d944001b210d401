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

/// Serde for a ChaCha8 stream as its seed, stream and word position: enough to continue it
/// exactly where it was (environment snapshots).
pub(crate) mod rng_state {
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    #[derive(Serialize, Deserialize)]
    struct State {
        seed: [u8; 32],
        stream: u64,
        /// The word position, a u128, as text (JSON numbers stop at 64 bits for many readers).
        word_pos: String,
    }

    pub fn serialize<S: Serializer>(rng: &ChaCha8Rng, s: S) -> Result<S::Ok, S::Error> {
        State {
            seed: rng.get_seed(),
            stream: rng.get_stream(),
            word_pos: rng.get_word_pos().to_string(),
        }
        .serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<ChaCha8Rng, D::Error> {
        let state = State::deserialize(d)?;
        let word_pos: u128 = state.word_pos.parse().map_err(|_| {
            serde::de::Error::custom(format!("word_pos `{}` is not a number", state.word_pos))
        })?;
        let mut rng = ChaCha8Rng::from_seed(state.seed);
        rng.set_stream(state.stream);
        rng.set_word_pos(word_pos);
        Ok(rng)
    }
}
