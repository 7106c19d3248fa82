//! A small, self-contained pseudo-random number generator: xoshiro256** (Blackman and
//! Vigna, 2018) seeded through SplitMix64, with per-purpose streams.
//!
//! Every draw of a campaign comes from a stream keyed by `(sample seed, name)`, where the
//! sample seed is a hash of `(campaign seed, sample index)` only. A sample's values thus
//! depend on neither the thread count, nor the order samples run in, nor which other
//! fields the campaign samples. Only integer arithmetic and the pure-Rust `libm` are
//! used, so the numbers are the same on every machine.

/// The SplitMix64 finaliser (Steele, Lea and Flood, 2014): a bijective 64-bit mix.
#[inline]
pub fn mix64(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// 64-bit FNV-1a hash of a name (stream keys).
pub fn fnv1a(s: &str) -> u64 {
    s.bytes().fold(0xCBF2_9CE4_8422_2325, |h, b| {
        (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01B3)
    })
}

/// The seed of sample `index` of a campaign with seed `campaign_seed`.
pub fn sample_seed(campaign_seed: u64, index: u64) -> u64 {
    mix64(campaign_seed ^ mix64(index.wrapping_mul(0xD1B5_4A32_D192_ED03)))
}

/// The seed of the stream `name` of the sample with seed `sample_seed`.
pub fn stream_seed(sample_seed: u64, name: &str) -> u64 {
    mix64(sample_seed ^ mix64(fnv1a(name)))
}

/// xoshiro256**: 256 bits of state, period 2²⁵⁶ − 1.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Rng {
    s: [u64; 4],
}

impl Rng {
    /// A generator whose state is filled from `seed` by SplitMix64 (never all zero).
    pub fn new(seed: u64) -> Self {
        let mut x = seed;
        let mut s = [0; 4];
        for v in &mut s {
            // The SplitMix64 sequence: mix64 adds the increment itself.
            *v = mix64(x);
            x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
        }
        if s == [0; 4] {
            s[0] = 1;
        }
        Rng { s }
    }

    /// The stream `name` of a sample (see [`stream_seed`]).
    pub fn stream(sample_seed: u64, name: &str) -> Self {
        Rng::new(stream_seed(sample_seed, name))
    }

    /// The next 64 random bits.
    #[inline]
    pub fn next_u64(&mut self) -> u64 {
        let result = self.s[1].wrapping_mul(5).rotate_left(7).wrapping_mul(9);
        let t = self.s[1] << 17;
        self.s[2] ^= self.s[0];
        self.s[3] ^= self.s[1];
        self.s[1] ^= self.s[2];
        self.s[0] ^= self.s[3];
        self.s[2] ^= t;
        self.s[3] = self.s[3].rotate_left(45);
        result
    }

    /// Uniform on `[0, 1)` with 53 bits of resolution.
    #[inline]
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform on `[lo, hi)` (`lo` when `lo == hi`).
    #[inline]
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }

    /// Uniform index in `0..n` (`n > 0`), by Lemire's multiply-shift (bias < 2⁻³²
    /// for the small `n` used here).
    #[inline]
    pub fn below(&mut self, n: usize) -> usize {
        ((self.next_u64() as u128 * n as u128) >> 64) as usize
    }

    /// Standard normal deviate (Box–Muller, one of the pair).
    #[inline]
    pub fn normal(&mut self) -> f64 {
        let u1 = 1.0 - self.unit(); // (0, 1]
        let u2 = self.unit();
        libm::sqrt(-2.0 * libm::log(u1)) * libm::cos(core::f64::consts::TAU * u2)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The reference output of xoshiro256** from the state `[1, 2, 3, 4]`
    /// (from the authors' C implementation).
    #[test]
    fn xoshiro_matches_reference() {
        let mut r = Rng { s: [1, 2, 3, 4] };
        let want = [11520u64, 0, 1509978240, 1215971899390074240];
        for w in want {
            assert_eq!(r.next_u64(), w);
        }
    }

    #[test]
    fn seeds_differ_by_index_and_stream() {
        let a = sample_seed(1, 0);
        assert_ne!(a, sample_seed(1, 1));
        assert_ne!(a, sample_seed(2, 0));
        assert_ne!(stream_seed(a, "plant.m_c"), stream_seed(a, "plant.m_w"));
        assert_eq!(
            Rng::stream(a, "x").next_u64(),
            Rng::stream(a, "x").next_u64()
        );
    }

    #[test]
    fn unit_uniform_below_and_normal_have_the_right_moments() {
        let mut r = Rng::new(42);
        let n = 100_000;
        let (mut m1, mut m2) = (0.0, 0.0);
        let mut counts = [0usize; 5];
        for _ in 0..n {
            let u = r.unit();
            assert!((0.0..1.0).contains(&u));
            counts[r.below(5)] += 1;
            let z = r.normal();
            m1 += z;
            m2 += z * z;
        }
        assert!((m1 / n as f64).abs() < 0.02);
        assert!((m2 / n as f64 - 1.0).abs() < 0.02);
        for c in counts {
            assert!((c as f64 / n as f64 - 0.2).abs() < 0.01, "{counts:?}");
        }
        let v = r.uniform(2.0, 3.0);
        assert!((2.0..3.0).contains(&v));
    }
}
