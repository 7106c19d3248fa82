//! Recordings of a closed-loop run: one [`Sample`] per recorded instant.

use std::io::Write;

/// One recorded instant (SI units, radians).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Sample {
    /// Time (s).
    pub t: f64,
    /// `q = (x_a, y_a, θ, φ_R, φ_L)` (m, m, rad, rad, rad).
    pub q: [f64; 5],
    /// Wheel rates `(φ̇_R, φ̇_L)` (rad/s).
    pub dphi: [f64; 2],
    /// Applied torques `(τ_R, τ_L)` (N m), held since the last control update.
    pub tau: [f64; 2],
    /// Cost `F(δ_t)` seen by the controller (at its output point).
    pub cost: f64,
    /// `V = ½‖s‖²` (eq. (46)).
    pub lyapunov: f64,
    /// Sliding variable `s_t`; the first `Recording::n_sliding` entries are used.
    pub s: [f64; 5],
    /// Position of the controller's output point (the look-ahead point, or the axle
    /// midpoint for full-state and for laws without an output), m.
    pub output_point: [f64; 2],
}

/// A finished run's samples.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Recording {
    /// Dimension `n` of the sliding variable (5 full-state, 2 look-ahead, 0 none).
    pub n_sliding: usize,
    /// Samples in time order.
    pub samples: Vec<Sample>,
}

impl Recording {
    /// CSV header: `t,x,y,theta,phi_r,phi_l,dphi_r,dphi_l,tau_r,tau_l,cost,lyapunov,s_1..s_n,out_x,out_y`.
    pub fn csv_header(&self) -> String {
        let mut h = String::from("t,x,y,theta,phi_r,phi_l,dphi_r,dphi_l,tau_r,tau_l,cost,lyapunov");
        for i in 1..=self.n_sliding {
            h.push_str(&format!(",s_{i}"));
        }
        h.push_str(",out_x,out_y");
        h
    }

    /// Writes the recording as CSV (a header row, then one row per sample).
    ///
    /// Numbers are written as `format!("{}", v)` writes them (the shortest decimal that
    /// reads back to the same `f64`, no exponent), through [`push_f64`].
    pub fn write_csv<W: Write>(&self, mut w: W) -> std::io::Result<()> {
        writeln!(w, "{}", self.csv_header())?;
        let mut line = Vec::with_capacity(512);
        let mut buf = ryu::Buffer::new();
        for s in &self.samples {
            line.clear();
            push_f64(&mut line, &mut buf, s.t);
            let rest = s.q.iter().chain(&s.dphi).chain(&s.tau);
            let rest = rest
                .chain([&s.cost, &s.lyapunov])
                .chain(&s.s[..self.n_sliding]);
            for v in rest.chain(&s.output_point) {
                line.push(b',');
                push_f64(&mut line, &mut buf, *v);
            }
            line.push(b'\n');
            w.write_all(&line)?;
        }
        Ok(())
    }
}

/// Appends `v` to `out` as `Display` (`{}`) formats an `f64`: the shortest round-trip
/// digits laid out without an exponent, `-0` for negative zero, `NaN`, `inf`, `-inf`.
/// The digits come from Ryū, several times faster than `core::fmt`'s Grisu/Dragon.
/// Both give the shortest digit string closest to the value, so the text is the same
/// except on an exact tie at the last digit (Ryū rounds half to even, `core::fmt` half
/// up; about 1 in 10⁴ random bit patterns), where the two texts read back to the same
/// `f64` (pinned by a test).
pub fn push_f64(out: &mut Vec<u8>, buf: &mut ryu::Buffer, v: f64) {
    if !v.is_finite() {
        out.extend_from_slice(if v.is_nan() {
            b"NaN"
        } else if v > 0.0 {
            b"inf"
        } else {
            b"-inf"
        });
        return;
    }
    // Otherwise Ryū wrote `[-]d.ddde[-]x` or `[-]de[-]x`: collect the significant
    // digits, the number of them before the point, and the exponent, in one pass.
    let r = buf.format_finite(v).as_bytes();
    // Without an exponent Ryū's layout is Display's, except that integers end in `.0`.
    if !r.contains(&b'e') {
        out.extend_from_slice(r.strip_suffix(b".0").unwrap_or(r));
        return;
    }
    let neg = r[0] == b'-';
    let mut digits = [0u8; 24];
    let (mut n, mut int_len, mut exp) = (0usize, 0i32, 0i32);
    let mut in_fraction = false;
    let mut i = neg as usize;
    while i < r.len() {
        match r[i] {
            b'.' => in_fraction = true,
            b'e' => {
                let (sign, from) = if r[i + 1] == b'-' {
                    (-1, i + 2)
                } else {
                    (1, i + 1)
                };
                exp = sign
                    * r[from..]
                        .iter()
                        .fold(0i32, |e, &d| 10 * e + (d - b'0') as i32);
                break;
            }
            d => {
                digits[n] = d;
                n += 1;
                int_len += !in_fraction as i32;
            }
        }
        i += 1;
    }
    // Position of the decimal point among the significant digits.
    let mut point = int_len + exp;
    let mut start = 0;
    while start < n && digits[start] == b'0' {
        start += 1;
        point -= 1;
    }
    while n > start && digits[n - 1] == b'0' {
        n -= 1;
    }
    if neg {
        out.push(b'-');
    }
    let d = &digits[start..n];
    if d.is_empty() {
        out.push(b'0');
    } else if point <= 0 {
        out.extend_from_slice(b"0.");
        out.resize(out.len() + (-point) as usize, b'0');
        out.extend_from_slice(d);
    } else if point as usize >= d.len() {
        out.extend_from_slice(d);
        out.resize(out.len() + point as usize - d.len(), b'0');
    } else {
        let (a, b) = d.split_at(point as usize);
        out.extend_from_slice(a);
        out.push(b'.');
        out.extend_from_slice(b);
    }
}

#[cfg(test)]
mod tests {
    use super::push_f64;

    /// Same text as `{}`, or — on an exact tie at the last digit, which Ryū rounds half
    /// to even and `core::fmt` half up — text of the same shape and length that reads
    /// back to the same bits. Returns whether the text differed.
    fn check(v: f64) -> bool {
        let mut bytes = Vec::new();
        push_f64(&mut bytes, &mut ryu::Buffer::new(), v);
        let s = String::from_utf8(bytes).unwrap();
        let want = format!("{v}");
        if s == want {
            return false;
        }
        let back: f64 = s.parse().unwrap();
        assert_eq!(back.to_bits(), v.to_bits(), "{s} vs {want}");
        assert_eq!(s.len(), want.len(), "{s} vs {want}");
        assert_eq!(s.find('.'), want.find('.'), "{s} vs {want}");
        true
    }

    /// `push_f64` writes what `{}` writes (up to ties, see [`push_f64`]), for special
    /// values, the magnitudes of a trajectory file and random bit patterns (every
    /// exponent).
    #[test]
    fn push_f64_matches_display() {
        for v in [
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.1,
            1e-7,
            1e21,
            1e22,
            1e300,
            5e-324,
            f64::MAX,
            f64::MIN_POSITIVE,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            123456789.0,
            0.000003556491472219315,
            -7.7,
        ] {
            assert!(!check(v));
        }
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut differ = 0;
        for i in 0..1_000_000 {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let v = if i % 2 == 0 {
                f64::from_bits(state)
            } else {
                // Values of the scale of a run: ±1e-8 … ±1e4.
                let m = (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
                m * 10f64.powi((state % 13) as i32 - 8)
            };
            differ += check(v) as usize;
        }
        // Measured: about 100 in 10⁶ (exact ties at the last digit).
        assert!(
            differ < 1000,
            "{differ} of 1,000,000 texts differ from `{{}}`"
        );
    }
}

/// An observer that records every `every`-th step (and the final state).
#[derive(Clone, Debug)]
pub struct Recorder {
    /// Look-ahead distance of the output point (m); 0 for the axle midpoint.
    pub lookahead: f64,
    /// Record one step in this many.
    pub every: usize,
    /// The recording so far.
    pub recording: Recording,
}

impl Recorder {
    /// A recorder for an output of dimension `n_sliding`.
    pub fn new(n_sliding: usize, lookahead: f64, every: usize, capacity: usize) -> Self {
        Recorder {
            lookahead,
            every: every.max(1),
            recording: Recording {
                n_sliding,
                samples: Vec::with_capacity(capacity),
            },
        }
    }
}

impl crate::simulation::Observer for Recorder {
    fn on_step(&mut self, step: &crate::simulation::Step) -> std::ops::ControlFlow<()> {
        if step.index.is_multiple_of(self.every) || step.dt == 0.0 {
            let q = step.state.q;
            let mut qa = [0.0; 5];
            qa.copy_from_slice(q.as_slice());
            self.recording.samples.push(Sample {
                t: step.t,
                q: qa,
                dphi: [step.state.dphi.x, step.state.dphi.y],
                tau: [step.tau.x, step.tau.y],
                cost: step.diag.cost,
                lyapunov: step.diag.lyapunov(),
                s: step.diag.s,
                output_point: [
                    q[0] + self.lookahead * q[2].cos(),
                    q[1] + self.lookahead * q[2].sin(),
                ],
            });
        }
        std::ops::ControlFlow::Continue(())
    }
}
