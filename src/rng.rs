//! Named random streams derived from one seed.
//!
//! Every component that draws random numbers (the world's context and start
//! posture, each expert's exploration noise, the selector's choices, the
//! evaluation harness) owns its own stream, derived from the run's seed and a
//! stable name. A component's draws therefore do not depend on how many draws
//! another made, which keeps a run reproducible when its parts live in
//! different processes.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// The generator every stream uses: portable and reproducible across platforms.
pub type Rng = ChaCha8Rng;

/// The stream called `name` of the run seeded with `seed`.
pub fn stream(seed: u64, name: &str) -> Rng {
    // FNV-1a over the name, mixed with the seed by SplitMix64.
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in name.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    let mut z = seed ^ h;
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^= z >> 31;
    ChaCha8Rng::seed_from_u64(z)
}

/// Where a stream stands, for checkpoints: its key, its stream number and
/// how many words it has used. Restoring gives the same draws from there on.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct RngState {
    seed: [u8; 32],
    stream: u64,
    word_pos: u128,
}

impl RngState {
    pub fn of(rng: &Rng) -> Self {
        RngState {
            seed: rng.get_seed(),
            stream: rng.get_stream(),
            word_pos: rng.get_word_pos(),
        }
    }

    pub fn rng(&self) -> Rng {
        let mut rng = ChaCha8Rng::from_seed(self.seed);
        rng.set_stream(self.stream);
        rng.set_word_pos(self.word_pos);
        rng
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::Rng as _;

    #[test]
    fn a_saved_stream_draws_on_as_the_original() {
        let mut a = stream(7, "expert/a");
        for _ in 0..13 {
            let _: u32 = a.random();
        }
        let mut b = RngState::of(&a).rng();
        let x: Vec<u64> = (0..5).map(|_| a.random()).collect();
        let y: Vec<u64> = (0..5).map(|_| b.random()).collect();
        assert_eq!(x, y);
    }

    #[test]
    fn streams_are_stable_and_distinct() {
        let a: u64 = stream(1, "world").random();
        let b: u64 = stream(1, "world").random();
        let c: u64 = stream(1, "selector").random();
        let d: u64 = stream(2, "world").random();
        assert_eq!(a, b);
        assert_ne!(a, c);
        assert_ne!(a, d);
    }
}
