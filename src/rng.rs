//! Seeded random numbers without an extra dependency: [`Rng`]
//! (SplitMix64, with uniform and Gaussian samples), used by the simulator's
//! sensor noise, the safety campaign's scenes, the tests and the benches,
//! and [`XorShift64`], the stream that draws the sample configurations of
//! [`classify_pairs`](crate::constraints::classify_pairs).
//!
//! Both streams are fixed: a given seed gives the same numbers on every
//! platform and in every version, so a campaign seed or a pair list
//! replays exactly.

/// SplitMix64: a 64-bit generator, fast, seeded, good enough for noise
/// and test cases (not for cryptography).
///
/// ```
/// use taskstack::rng::Rng;
/// let mut rng = Rng::new(7);
/// let u = rng.uniform();
/// assert!((0.0..1.0).contains(&u));
/// ```
#[derive(Clone, Debug)]
pub struct Rng {
    state: u64,
    spare: Option<f64>,
}

impl Rng {
    /// A generator started from `seed`.
    pub fn new(seed: u64) -> Self {
        Rng {
            state: seed,
            spare: None,
        }
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[0, 1)`.
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in `[lo, hi)`.
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }

    /// A standard normal sample (mean 0, standard deviation 1), by the
    /// Box–Muller transform; the second sample of each pair is kept for the
    /// next call.
    pub fn gaussian(&mut self) -> f64 {
        if let Some(z) = self.spare.take() {
            return z;
        }
        // 1 − u lies in (0, 1], so its logarithm is finite.
        let r = (-2.0 * (1.0 - self.uniform()).ln()).sqrt();
        let phi = std::f64::consts::TAU * self.uniform();
        self.spare = Some(r * phi.sin());
        r * phi.cos()
    }
}

/// The xorshift generator (shifts 13, 7, 17) behind
/// [`classify_pairs`](crate::constraints::classify_pairs)'s sample
/// configurations. Its stream decides which body pairs of a model are
/// structural, so it stays as it is.
#[derive(Clone, Debug)]
pub struct XorShift64 {
    state: u64,
}

impl XorShift64 {
    /// A generator started from `seed` (the state is
    /// `seed · 0x9E3779B97F4A7C15 | 1`, never zero).
    pub fn new(seed: u64) -> Self {
        XorShift64 {
            state: seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1,
        }
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.state ^= self.state << 13;
        self.state ^= self.state >> 7;
        self.state ^= self.state << 17;
        self.state
    }

    /// Uniform in `[0, 1)`.
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // Recorded from the generators as they were before they moved here.
    const PINNED_SPLITMIX_42: [u64; 4] = [
        13679457532755275413,
        2949826092126892291,
        5139283748462763858,
        6349198060258255764,
    ];
    const PINNED_UNIFORM_42: u64 = 0x3fe7_bae6_44c5_fd6d;
    const PINNED_GAUSSIAN_42: u64 = 0xbfbb_0320_cf1a_001e;
    const PINNED_XORSHIFT_42: [u64; 4] = [
        15223144655518340869,
        15225508067802409835,
        10833081828263147645,
        5491527854794358093,
    ];

    /// The first values of seed 42, pinned: the campaign's scenes and the
    /// simulated noise replay only if this stream never changes.
    #[test]
    fn splitmix_stream_is_pinned() {
        let mut rng = Rng::new(42);
        let first: Vec<u64> = (0..4).map(|_| rng.next_u64()).collect();
        assert_eq!(first, PINNED_SPLITMIX_42);
        let mut rng = Rng::new(42);
        assert_eq!(rng.uniform().to_bits(), PINNED_UNIFORM_42);
        assert_eq!(rng.gaussian().to_bits(), PINNED_GAUSSIAN_42);
    }

    /// The first values of seed 42, pinned: the pair list of a model
    /// depends on this stream.
    #[test]
    fn xorshift_stream_is_pinned() {
        let mut rng = XorShift64::new(42);
        let first: Vec<u64> = (0..4).map(|_| rng.next_u64()).collect();
        assert_eq!(first, PINNED_XORSHIFT_42);
    }

    #[test]
    fn same_seed_same_stream_and_gaussian_moments() {
        let (mut a, mut b) = (Rng::new(7), Rng::new(7));
        assert!((0..100).all(|_| a.next_u64() == b.next_u64()));
        let n = 20_000;
        let xs: Vec<f64> = (0..n).map(|_| a.gaussian()).collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        assert!(mean.abs() < 0.03, "mean {mean}");
        assert!((var - 1.0).abs() < 0.04, "variance {var}");
        let u: Vec<f64> = (0..n).map(|_| a.uniform()).collect();
        assert!(u.iter().all(|&x| (0.0..1.0).contains(&x)));
        assert!((u.iter().sum::<f64>() / n as f64 - 0.5).abs() < 0.01);
    }
}
