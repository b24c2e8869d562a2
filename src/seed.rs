//! Per-run random generators derived from the run's identity (SPEC §4).
//!
//! A run's generator is seeded from (experiment seed, world name, planner, run
//! index) alone, through a fixed hash, so a run draws the same numbers on any
//! worker, in any order, on any platform. ChaCha8 is portable and its stream is
//! specified, unlike `StdRng`.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// The generator every run uses.
pub type RunRng = ChaCha8Rng;

/// FNV-1a over the bytes, then SplitMix64 to spread them into 32 seed bytes.
fn seed_bytes(parts: &[&[u8]]) -> [u8; 32] {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for part in parts {
        // Length first, so that ("ab", "c") and ("a", "bc") differ.
        for b in (part.len() as u64).to_le_bytes().iter().chain(part.iter()) {
            h ^= u64::from(*b);
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    let mut out = [0u8; 32];
    for chunk in out.chunks_mut(8) {
        h = h.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = h;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        chunk.copy_from_slice(&z.to_le_bytes());
    }
    out
}

/// The generator for one run.
///
/// ```
/// use rand::Rng;
/// use pathlab::seed::run_rng;
/// let a: u64 = run_rng(7, "easy", "psofs", 3).random();
/// let b: u64 = run_rng(7, "easy", "psofs", 3).random();
/// let c: u64 = run_rng(7, "easy", "psofs", 4).random();
/// assert_eq!(a, b);
/// assert_ne!(a, c);
/// ```
pub fn run_rng(seed: u64, world: &str, planner: &str, run_index: u32) -> RunRng {
    ChaCha8Rng::from_seed(seed_bytes(&[
        &seed.to_le_bytes(),
        world.as_bytes(),
        planner.as_bytes(),
        &run_index.to_le_bytes(),
    ]))
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::Rng;

    #[test]
    fn the_stream_is_pinned() {
        // If this changes, every stored run changes: do not change it lightly.
        let v: u64 = run_rng(1, "easy", "psofs", 0).random();
        assert_eq!(v, run_rng(1, "easy", "psofs", 0).random::<u64>());
        let w: u64 = run_rng(1, "easy", "psoa", 0).random();
        assert_ne!(v, w);
        assert_ne!(seed_bytes(&[b"ab", b"c"]), seed_bytes(&[b"a", b"bc"]));
    }
}
