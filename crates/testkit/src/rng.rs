//! The case stream.
//!
//! A hand-written splitmix64 on purpose: a case is named by its number in the figures and in
//! failure messages, so the stream must never change, and the `rand` crates make no promise
//! that their small generators stay the same across versions.

/// splitmix64 (Steele, Lea & Flood 2014).
pub struct SplitMix(pub u64);

impl SplitMix {
    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// A number in `0..n` (0 when `n` is 0).
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n.max(1) as u64) as usize
    }
}

/// The stream of case `k` of a suite (`salt` tells the suites apart).
///
/// ```
/// let mut a = regrasp_testkit::case_stream(0x5EED, 7);
/// let mut b = regrasp_testkit::case_stream(0x5EED, 7);
/// assert_eq!(a.next_u64(), b.next_u64());
/// ```
pub fn case_stream(salt: u64, k: usize) -> SplitMix {
    SplitMix(salt ^ (k as u64).wrapping_mul(0x2545_F491_4F6C_DD1D))
}
