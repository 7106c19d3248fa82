//! The noise source of `mppi`: xoshiro256++ seeded through SplitMix64, and standard
//! normal deviates by Marsaglia and Tsang's ziggurat.
//!
//! [`Rng`] draws one `f64` deviate at a time; [`NormalBatch`], the generator of the
//! rollouts, fills a buffer with `f32` deviates from two interleaved xoshiro256++
//! streams, two deviates per 64-bit output (10 bits of layer and a 22-bit signed
//! uniform each), the ziggurat's rectangle test on integers, the rare wedges and the
//! tail (≈ 0.4 % of the draws with 1,024 layers) finished by an [`Rng`] of its own.
//!
//! Integer arithmetic and the pure-Rust `libm` only, so that a seed gives the same
//! numbers on every machine.
//!
//! # References
//! D. Blackman, S. Vigna, "Scrambled linear pseudorandom number generators", ACM
//! Transactions on Mathematical Software 47(4), 2021 (xoshiro256++; SplitMix64 for the
//! seeding, as the authors recommend). G. Marsaglia, W. W. Tsang, "The ziggurat method
//! for generating random variables", Journal of Statistical Software 5(8), 2000 (the
//! method; their tables have 128 or 256 layers, `r = 3.6541528853610088`,
//! `v = 4.92867323399e-3` for 256). Here 1,024 layers: `r` and `v` solve the same
//! closing condition (the recursion `x_{i+1} = f⁻¹(v/x_i + f(x_i))` from `x_1 = r`
//! reaches `f = 1` at the last layer, with `v = r f(r) + ∫_r^∞ f`), computed by
//! bisection in `f64` (it reproduces the 256-layer constants to the last digit); the
//! test `ziggurat_is_standard_normal` checks the closing to 10⁻⁹. Four times the layers
//! send a quarter as many draws to the slow wedges and tail (0.4 % instead of 1.5 %).

use libm::{exp, log, sqrt};

/// One step of SplitMix64 (Steele, Lea, Flood 2014): advances `x` and returns the mix.
#[inline]
fn splitmix64(x: &mut u64) -> u64 {
    *x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *x;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Number of ziggurat layers.
const LAYERS: usize = 1024;
/// Start of the tail, `r`.
const R: f64 = 4.038_849_846_109_504;
/// Area of each layer, `v`.
const V: f64 = 1.226_324_646_353_089_3e-3;

/// xoshiro256++ with a ziggurat for normal deviates.
#[derive(Clone, Debug)]
pub struct Rng {
    s: [u64; 4],
    /// Layer edges `x_0 = v/f(r) > x_1 = r > … > x_1024 = 0`.
    x: [f64; LAYERS + 1],
    /// `f(x_i) = exp(−x_i²/2)`.
    f: [f64; LAYERS + 1],
}

impl Rng {
    /// A generator whose state is four SplitMix64 outputs of `seed`.
    pub fn new(seed: u64) -> Self {
        let mut x = [0.0; LAYERS + 1];
        let mut f = [0.0; LAYERS + 1];
        let fr = exp(-0.5 * R * R);
        x[0] = V / fr;
        x[1] = R;
        for i in 1..LAYERS - 1 {
            let y = V / x[i] + exp(-0.5 * x[i] * x[i]);
            x[i + 1] = sqrt(-2.0 * log(y));
        }
        x[LAYERS] = 0.0;
        for i in 0..=LAYERS {
            f[i] = exp(-0.5 * x[i] * x[i]);
        }
        let mut rng = Rng { s: [0; 4], x, f };
        rng.seed(seed);
        rng
    }

    /// Restarts the stream from `seed` (no allocation).
    pub fn seed(&mut self, seed: u64) {
        let mut z = seed;
        for v in &mut self.s {
            *v = splitmix64(&mut z);
        }
        if self.s == [0; 4] {
            self.s[0] = 1;
        }
    }

    /// The next 64 random bits (xoshiro256++).
    #[inline]
    pub fn next_u64(&mut self) -> u64 {
        let s = &mut self.s;
        let result = s[0].wrapping_add(s[3]).rotate_left(23).wrapping_add(s[0]);
        let t = s[1] << 17;
        s[2] ^= s[0];
        s[3] ^= s[1];
        s[1] ^= s[2];
        s[0] ^= s[3];
        s[2] ^= t;
        s[3] = s[3].rotate_left(45);
        result
    }

    /// Uniform on `(0, 1]` with 53 bits.
    #[inline]
    fn open_unit(&mut self) -> f64 {
        ((self.next_u64() >> 11) + 1) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// A standard normal deviate.
    ///
    /// The ziggurat's rectangle (about 99 % of the draws) inline; the wedges and the
    /// tail out of line (`Rng::normal_rest`), the same stream either way.
    #[inline(always)]
    pub fn normal(&mut self) -> f64 {
        let b = self.next_u64();
        let i = (b & LAYER_MASK) as usize;
        // Uniform on [−1, 1) from the top 53 bits.
        let u = (b >> 11) as f64 * (2.0 / (1u64 << 53) as f64) - 1.0;
        let z = u * self.x[i];
        if z.abs() < self.x[i + 1] {
            return z;
        }
        self.normal_rest(i, u, z)
    }

    /// The rest of [`Rng::normal`] once the candidate `z = u x_i` of layer `i` fell
    /// outside the layer's rectangle: the tail or the wedge test, then new draws.
    #[cold]
    #[inline(never)]
    pub(crate) fn normal_rest(&mut self, mut i: usize, mut u: f64, mut z: f64) -> f64 {
        loop {
            if i == 0 {
                // The tail beyond r (Marsaglia 1964).
                loop {
                    let a = -log(self.open_unit()) / R;
                    let c = -log(self.open_unit());
                    if 2.0 * c > a * a {
                        return if u < 0.0 { -(R + a) } else { R + a };
                    }
                }
            }
            // The wedge between the layer's rectangle and the curve.
            let y = self.f[i] + self.open_unit() * (self.f[i + 1] - self.f[i]);
            if self.below_curve(i, z.abs(), y) {
                return z;
            }
            let b = self.next_u64();
            i = (b & LAYER_MASK) as usize;
            u = (b >> 11) as f64 * (2.0 / (1u64 << 53) as f64) - 1.0;
            z = u * self.x[i];
            if z.abs() < self.x[i + 1] {
                return z;
            }
        }
    }
}

/// Number of interleaved xoshiro256++ streams of [`NormalBatch`].
const STREAMS: usize = 2;
/// Scale of the uniform of a 32-bit word of [`NormalBatch`]: `2^21`.
const UNIT: f64 = (1u64 << 21) as f64;
/// The layer of a draw: its low 10 bits.
const LAYER_MASK: u64 = (LAYERS - 1) as u64;
/// Bits of a 32-bit word of [`NormalBatch`] that pick the layer.
const LAYER_BITS: u32 = LAYERS.trailing_zeros();

/// Standard normal `f32` deviates in batches (the noise of `mppi`'s rollouts).
///
/// Each 32-bit half `h` of an output of two interleaved xoshiro256++ streams is one
/// ziggurat candidate: layer `i = h mod 1024`, signed uniform `j = h >> 10` (arithmetic,
/// `j ∈ [−2²¹, 2²¹)`), `z = j x_i / 2²¹`. It is accepted when `|j| < ⌈2²¹ x_{i+1}/x_i⌉`
/// (the exact rectangle test `|z| < x_{i+1}` for an integer `j`), and otherwise the
/// wedge or the tail of Marsaglia and Tsang's algorithm decides with the uniforms of
/// an [`Rng`] of its own, which then draws a fresh deviate if the candidate is
/// rejected (the ziggurat's restart). The distribution is the ziggurat's to the
/// 21 bits and the sign of the uniform (the deviates of the rectangles lie on a
/// lattice of pitch `x_i / 2²¹ ≤ 2.1·10⁻⁶`, i.e. ≤ 4.1·10⁻⁷ m/s of `mppi`'s speed noise
/// of σ = 0.2 m/s) and to `f32` rounding.
#[derive(Clone, Debug)]
pub struct NormalBatch {
    /// The streams' states, word-major (`s[word][stream]`).
    s: [[u64; STREAMS]; 4],
    /// The wedges and tail.
    aux: Rng,
    /// `⌈2²¹ x_{i+1}/x_i⌉`.
    k: [u32; LAYERS],
    /// `x_i / 2²¹`.
    w: [f32; LAYERS],
}

impl NormalBatch {
    /// A generator seeded from `seed` ([`NormalBatch::seed`]).
    pub fn new(seed: u64) -> Self {
        let aux = Rng::new(seed);
        let mut k = [0u32; LAYERS];
        let mut w = [0.0f32; LAYERS];
        for i in 0..LAYERS {
            k[i] = libm::ceil(UNIT * aux.x[i + 1] / aux.x[i]) as u32;
            w[i] = (aux.x[i] / UNIT) as f32;
        }
        let mut g = NormalBatch {
            s: [[0; STREAMS]; 4],
            aux,
            k,
            w,
        };
        g.seed(seed);
        g
    }

    /// Restarts from `seed`: the streams' states are the first 8 SplitMix64 outputs
    /// of `seed`, the wedges' [`Rng`] is seeded with the 9th (no allocation).
    pub fn seed(&mut self, seed: u64) {
        let mut z = seed;
        for word in 0..4 {
            for l in 0..STREAMS {
                self.s[word][l] = splitmix64(&mut z);
            }
        }
        for l in 0..STREAMS {
            if (0..4).all(|word| self.s[word][l] == 0) {
                self.s[0][l] = 1;
            }
        }
        self.aux.seed(splitmix64(&mut z));
    }

    /// Fills `out` with standard normal deviates, in order: the words of one output
    /// of the two streams (stream 0's low half, its high half, stream 1's, …), then
    /// the next output's; a final partial group discards the words it does not use.
    #[inline(never)]
    pub fn fill(&mut self, out: &mut [f32]) {
        let mut groups = out.chunks_exact_mut(2 * STREAMS);
        let mut s = self.s;
        for g in &mut groups {
            let r = next(&mut s);
            for l in 0..STREAMS {
                g[2 * l] = deviate(&self.k, &self.w, &mut self.aux, r[l] as u32);
                g[2 * l + 1] = deviate(&self.k, &self.w, &mut self.aux, (r[l] >> 32) as u32);
            }
        }
        let tail = groups.into_remainder();
        if !tail.is_empty() {
            let r = next(&mut s);
            for (n, z) in tail.iter_mut().enumerate() {
                let word = r[n / 2] >> (32 * (n % 2));
                *z = deviate(&self.k, &self.w, &mut self.aux, word as u32);
            }
        }
        self.s = s;
    }
}

/// One output of each of the streams `s` (xoshiro256++, side by side).
#[inline(always)]
fn next(s: &mut [[u64; STREAMS]; 4]) -> [u64; STREAMS] {
    let mut out = [0u64; STREAMS];
    for l in 0..STREAMS {
        out[l] = s[0][l]
            .wrapping_add(s[3][l])
            .rotate_left(23)
            .wrapping_add(s[0][l]);
        let t = s[1][l] << 17;
        s[2][l] ^= s[0][l];
        s[3][l] ^= s[1][l];
        s[1][l] ^= s[2][l];
        s[0][l] ^= s[3][l];
        s[2][l] ^= t;
        s[3][l] = s[3][l].rotate_left(45);
    }
    out
}

/// The deviate of the 32-bit word `h` of [`NormalBatch`] with its tables `k`, `w`
/// (see the type's documentation), the wedges and the tail decided by `aux`.
#[inline(always)]
fn deviate(k: &[u32; LAYERS], w: &[f32; LAYERS], aux: &mut Rng, h: u32) -> f32 {
    let i = (h as u64 & LAYER_MASK) as usize;
    let j = (h as i32) >> LAYER_BITS;
    if j.unsigned_abs() < k[i] {
        return j as f32 * w[i];
    }
    rest(aux, i, j)
}

/// The wedge or the tail of the candidate `(i, j)` (out of line: ≈ 0.4 % of the
/// words).
#[cold]
#[inline(never)]
fn rest(aux: &mut Rng, i: usize, j: i32) -> f32 {
    let u = j as f64 / UNIT;
    let z = u * aux.x[i];
    aux.normal_rest(i, u, z) as f32
}

impl Rng {
    /// `y < f(a) = exp(−a²/2)` for `a` in layer `i`'s wedge, `x_{i+1} ≤ a ≤ x_i`: first
    /// by the squeeze of `f` between its chord over the layer and its tangent at an
    /// edge (`f` is convex for `a ≥ 1`: below the chord, above the tangent at `x_i`;
    /// concave for `a ≤ 1`: above the chord, below the tangent at `x_{i+1}`), which
    /// decides most wedge points without `exp`; otherwise, and in the layer across
    /// `a = 1`, by `exp`. The same decision as `exp` alone but where `y` is within
    /// rounding of a bound that `f` touches (the layer's edges).
    #[inline]
    fn below_curve(&self, i: usize, a: f64, y: f64) -> bool {
        let (x0, x1, f0, f1) = (self.x[i], self.x[i + 1], self.f[i], self.f[i + 1]);
        let chord = f1 + (f0 - f1) * ((a - x1) / (x0 - x1));
        if x1 >= 1.0 {
            if y >= chord {
                return false;
            }
            if y < f0 * (1.0 + x0 * (x0 - a)) {
                return true;
            }
        } else if x0 <= 1.0 {
            if y < chord {
                return true;
            }
            if y >= f1 * (1.0 - x1 * (a - x1)) {
                return false;
            }
        }
        y < exp(-0.5 * a * a)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A tail threshold of the tests (the 256-layer ziggurat's `r`):
    /// `P(|Z| > TAIL) = 2.58·10⁻⁴`.
    const TAIL: f64 = 3.654_152_885_361_009;

    /// The first output of xoshiro256++ from the state (1, 2, 3, 4) is
    /// `(1 + 4) rotl 23 + 1` = 41943041.
    #[test]
    fn xoshiro_first_output() {
        let mut r = Rng::new(0);
        r.s = [1, 2, 3, 4];
        assert_eq!(r.next_u64(), 41_943_041);
    }

    /// The ziggurat's top layer closes at 0 and its deviates have the moments and the
    /// tail mass of N(0, 1).
    #[test]
    fn ziggurat_is_standard_normal() {
        let r = Rng::new(1);
        // The recursion's last edge before x_1024 = 0: its layer reaches f = 1.
        let top = V / r.x[LAYERS - 1] + r.f[LAYERS - 1];
        assert!((top - 1.0).abs() < 1e-9, "{top}");
        let mut r = Rng::new(7);
        let n = 1_000_000;
        let (mut m1, mut m2, mut m4, mut tail) = (0.0, 0.0, 0.0, 0usize);
        for _ in 0..n {
            let z = r.normal();
            m1 += z;
            m2 += z * z;
            m4 += z * z * z * z;
            if z.abs() > TAIL {
                tail += 1;
            }
        }
        let nf = n as f64;
        assert!((m1 / nf).abs() < 5e-3, "mean {}", m1 / nf);
        assert!((m2 / nf - 1.0).abs() < 5e-3, "variance {}", m2 / nf);
        assert!((m4 / nf - 3.0).abs() < 3e-2, "fourth moment {}", m4 / nf);
        // P(|Z| > r) = 2.58e-4: 258 expected, sd 16.
        assert!((tail as f64 - 258.0).abs() < 80.0, "tail {tail}");
    }

    /// The squeeze decides as `exp` does on every layer's wedge (a grid of points).
    #[test]
    fn wedge_squeeze_agrees_with_exp() {
        let r = Rng::new(0);
        let mut decided = 0usize;
        for i in 1..LAYERS {
            let (x0, x1, f0, f1) = (r.x[i], r.x[i + 1], r.f[i], r.f[i + 1]);
            for p in 1..50 {
                let a = x1 + (x0 - x1) * p as f64 / 50.0;
                for q in 1..50 {
                    let y = f0 + (f1 - f0) * q as f64 / 50.0;
                    let want = y < exp(-0.5 * a * a);
                    assert_eq!(r.below_curve(i, a, y), want, "layer {i}, a {a}, y {y}");
                    decided += 1;
                }
            }
        }
        assert!(decided > 100_000);
    }

    /// The batched deviates have the moments, the tail mass and the central mass of
    /// N(0, 1), the wedges' and tail's share of the words is the ziggurat's, and the
    /// same seed gives the same deviates.
    #[test]
    fn batched_ziggurat_is_standard_normal() {
        let mut g = NormalBatch::new(7);
        let n = 1_000_000;
        let mut buf = vec![0.0f32; n];
        g.fill(&mut buf);
        let (mut m1, mut m2, mut m4, mut tail, mut centre) = (0.0, 0.0, 0.0, 0usize, 0usize);
        for &z in &buf {
            let z = z as f64;
            m1 += z;
            m2 += z * z;
            m4 += z * z * z * z;
            if z.abs() > TAIL {
                tail += 1;
            }
            if z.abs() < 0.5 {
                centre += 1;
            }
        }
        let nf = n as f64;
        assert!((m1 / nf).abs() < 5e-3, "mean {}", m1 / nf);
        assert!((m2 / nf - 1.0).abs() < 5e-3, "variance {}", m2 / nf);
        assert!((m4 / nf - 3.0).abs() < 3e-2, "fourth moment {}", m4 / nf);
        assert!((tail as f64 - 258.0).abs() < 80.0, "tail {tail}");
        // P(|Z| < 0.5) = 0.382925: sd 486 over 10⁶.
        assert!(
            (centre as f64 - 382_925.0).abs() < 2_500.0,
            "centre {centre}"
        );
        // Every rectangle test is exact: k_i / 2²¹ brackets x_{i+1}/x_i.
        for i in 0..LAYERS {
            let r = g.aux.x[i + 1] / g.aux.x[i] * UNIT;
            assert!(g.k[i] as f64 >= r && (g.k[i] as f64) < r + 1.0, "layer {i}");
        }
        // The share of the words that leave the rectangles for the wedges or the tail
        // (the mean over the equally likely layers of 1 − k_i / 2²¹): 0.4 % with 1,024
        // layers (1.5 % with 256).
        let slow = (0..LAYERS).map(|i| 1.0 - g.k[i] as f64 / UNIT).sum::<f64>() / LAYERS as f64;
        assert!(slow > 0.003 && slow < 0.005, "slow share {slow}");
        let mut h = NormalBatch::new(7);
        let mut again = vec![0.0f32; 1003];
        h.fill(&mut again);
        assert!(again
            .iter()
            .zip(&buf)
            .all(|(a, b)| a.to_bits() == b.to_bits()));
        h.seed(8);
        h.fill(&mut again);
        assert!(again.iter().zip(&buf).any(|(a, b)| a != b));
    }
}
