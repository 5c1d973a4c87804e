//! The seeded random-number stream used by every stochastic part of packice.
//!
//! ChaCha8 (the `chacha20` crate's RNG, RustCrypto's, which `rand` 0.10 itself builds on;
//! it replaced the unmaintained `rand_chacha`, with the same stream to the bit) is portable
//! and value-stable across platforms and crate versions, so a seed written in a scene
//! reproduces the same field everywhere; `the_stream_is_pinned` below holds it to that. The
//! helpers below map its 64-bit words to the few distributions packice needs, with the
//! mapping fixed here rather than left to a library whose algorithms may change between
//! versions.

use chacha20::ChaCha8Rng;
use chacha20::rand_core::{Rng, SeedableRng};

use crate::math::Real;

/// A seeded, reproducible random stream.
pub struct SeededRng(ChaCha8Rng);

impl SeededRng {
    /// A stream from a seed (the scene's `seed`, or `--seed`).
    pub fn new(seed: u64) -> Self {
        SeededRng(ChaCha8Rng::seed_from_u64(seed))
    }

    /// Uniform in [0, 1), with 53 random bits.
    pub fn uniform(&mut self) -> Real {
        (self.0.next_u64() >> 11) as Real * (1.0 / (1u64 << 53) as Real)
    }

    /// Uniform integer in [0, n) by the multiply-shift map (bias below n / 2^64). `n` must be > 0.
    pub fn below(&mut self, n: usize) -> usize {
        debug_assert!(n > 0);
        ((self.0.next_u64() as u128 * n as u128) >> 64) as usize
    }

    /// Shuffles a slice in place (Fisher-Yates).
    pub fn shuffle<T>(&mut self, items: &mut [T]) {
        for i in (1..items.len()).rev() {
            let j = self.below(i + 1);
            items.swap(i, j);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uniform_is_in_unit_interval_and_has_the_right_mean() {
        let mut rng = SeededRng::new(7);
        let n = 200_000;
        let mut sum = 0.0;
        for _ in 0..n {
            let u = rng.uniform();
            assert!((0.0..1.0).contains(&u));
            sum += u;
        }
        // Standard error of the mean of U(0,1) is 1/sqrt(12 n) = 6.5e-4; allow 5 sigma.
        assert!((sum / n as Real - 0.5).abs() < 3.3e-3);
    }

    #[test]
    fn same_seed_same_stream() {
        let mut a = SeededRng::new(42);
        let mut b = SeededRng::new(42);
        for _ in 0..100 {
            assert_eq!(a.uniform().to_bits(), b.uniform().to_bits());
        }
    }

    /// The stream itself, pinned: these words are what ChaCha8 seeded by `seed_from_u64`
    /// (rand_core's PCG32 expansion of the seed into the 32-byte key, stream 0, counter from
    /// 0) gives today, so that a change of RNG crate, rand_core version or seeding is seen
    /// here and not as a silently different field. Only change these deliberately, with the
    /// reason in the commit: every scene's seed then names a different field.
    #[test]
    fn the_stream_is_pinned() {
        let words = |seed: u64, n: usize| {
            let mut r = SeededRng::new(seed);
            (0..n).map(|_| r.0.next_u64()).collect::<Vec<u64>>()
        };
        assert_eq!(
            words(0, 4),
            [
                0xb585f767a79a3b6c,
                0x7746a55fbad8c037,
                0xb2fb0d3281e2a6e6,
                0x0f6760a48f9b887c
            ]
        );
        assert_eq!(
            words(42, 4),
            [
                0xae90bfb5395d5ba1,
                0xf3453fc625799188,
                0x6d71b708c5b6538c,
                0xa09ab2f958166752
            ]
        );
        // Word 1000 lies many 64-byte blocks on: the block counter is pinned too.
        assert_eq!(words(7, 1000)[999], 0x96501feac65b8528);

        // The maps to packice's distributions on top of it.
        let mut r = SeededRng::new(9);
        let u: Vec<Real> = (0..3).map(|_| r.uniform()).collect();
        assert_eq!(
            u,
            [0.1141227519848782, 0.7820086364988242, 0.3442288918808414]
        );
        let b: Vec<usize> = (0..5).map(|_| r.below(1000)).collect();
        assert_eq!(b, [173, 585, 310, 581, 245]);
        let mut v: Vec<u32> = (0..10).collect();
        r.shuffle(&mut v);
        assert_eq!(v, [6, 2, 0, 7, 5, 8, 1, 4, 3, 9]);
    }
}
