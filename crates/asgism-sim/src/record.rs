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
    pub fn write_csv<W: Write>(&self, mut w: W) -> std::io::Result<()> {
        writeln!(w, "{}", self.csv_header())?;
        let mut line = String::with_capacity(256);
        for s in &self.samples {
            line.clear();
            use std::fmt::Write as _;
            let _ = write!(line, "{}", s.t);
            for v in s.q.iter().chain(&s.dphi).chain(&s.tau) {
                let _ = write!(line, ",{v}");
            }
            let _ = write!(line, ",{},{}", s.cost, s.lyapunov);
            for v in &s.s[..self.n_sliding] {
                let _ = write!(line, ",{v}");
            }
            let _ = write!(line, ",{},{}", s.output_point[0], s.output_point[1]);
            line.push('\n');
            w.write_all(line.as_bytes())?;
        }
        Ok(())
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
