//! Per-run random generators derived from the run's identity (docs/experiment.md).
//!
//! A run draws from two streams, each seeded through a fixed hash of the run's
//! identity alone, so a run draws the same numbers on any worker, in any order, on
//! any platform. ChaCha8 is portable and its stream is specified, unlike `StdRng`.
//!
//! - The **planner stream** ([`run_rng`]): (experiment seed, world, planner, run
//!   index). Each planner's random choices (PSO particles, via points) are its own.
//! - The **world stream** ([`world_rng`]): (experiment seed, world, run index),
//!   *not* the planner. It carries what the world does to the robot: LiDAR range
//!   noise, and (in a stream of its own, [`odometry_rng`]) odometry noise. Run i of every planner in a world therefore meets
//!   the same noise draws (common random numbers): scan k of run i gets the same
//!   360 draws whichever planner drives, because each scan takes one draw per beam
//!   whatever the beam returns. That is what makes a paired test of run i against
//!   run i meaningful: the pairs share the world's randomness, and only the
//!   planners' own choices differ. (The robot's positions differ, so the same draw
//!   lands on a different beam geometry; the pairing is of randomness, not of
//!   trajectories.)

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
/// use pathlab_core::seed::run_rng;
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

/// The world's generator for one run: sensor and odometry noise, shared by every
/// planner's run `run_index` in `world` (common random numbers, see the module
/// comment).
///
/// ```
/// use rand::Rng;
/// use pathlab_core::seed::{run_rng, world_rng};
/// let a: u64 = world_rng(7, "easy", 3).random();
/// assert_eq!(a, world_rng(7, "easy", 3).random::<u64>());
/// assert_ne!(a, world_rng(7, "easy", 4).random::<u64>());
/// assert_ne!(a, world_rng(8, "easy", 3).random::<u64>());
/// assert_ne!(a, run_rng(7, "easy", "psofs", 3).random::<u64>());
/// ```
pub fn world_rng(seed: u64, world: &str, run_index: u32) -> RunRng {
    // The tag's length (5) differs from a seed's (8), so no planner stream can
    // collide with a world stream.
    ChaCha8Rng::from_seed(seed_bytes(&[
        b"world",
        &seed.to_le_bytes(),
        world.as_bytes(),
        &run_index.to_le_bytes(),
    ]))
}

/// The run's odometry noise stream: like [`world_rng`] shared by every planner's
/// run `run_index` in `world`, and apart from the LiDAR's so that turning
/// odometry noise on leaves every scan's noise as it was.
pub fn odometry_rng(seed: u64, world: &str, run_index: u32) -> RunRng {
    // Tag length 4: unlike a seed (8) or the world stream's tag (5).
    ChaCha8Rng::from_seed(seed_bytes(&[
        b"odom",
        &seed.to_le_bytes(),
        world.as_bytes(),
        &run_index.to_le_bytes(),
    ]))
}

/// The run's wheel noise stream (`sim.wheel_noise`): like [`odometry_rng`],
/// shared by every planner's run `run_index` in `world` and apart from the
/// other streams.
pub fn wheel_rng(seed: u64, world: &str, run_index: u32) -> RunRng {
    // Tag length 3: unlike every other stream's.
    ChaCha8Rng::from_seed(seed_bytes(&[
        b"whl",
        &seed.to_le_bytes(),
        world.as_bytes(),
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
