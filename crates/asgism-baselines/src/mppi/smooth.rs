//! Step 5 of the law: the optional Savitzky–Golay smoothing of the new sequence
//! (see the module documentation of [`super`]).

use super::Mppi;

/// The 9-point quadratic Savitzky–Golay smoothing weights (sum 231).
const SGF: [f64; 9] = [-21.0, 14.0, 39.0, 54.0, 59.0, 54.0, 39.0, 14.0, -21.0];

impl Mppi {
    /// Savitzky–Golay smoothing of `next_*` (step 5) with the last four commands before
    /// the sequence and its last value after it.
    pub(super) fn smooth(&mut self) {
        let n = self.params.time_steps;
        let at = |seq: &[f64], hist: &[(f64, f64); 4], pick: fn(&(f64, f64)) -> f64, i: isize| {
            if i < 0 {
                pick(&hist[(4 + i) as usize])
            } else {
                seq[(i as usize).min(n - 1)]
            }
        };
        // Written into mean_* (the old mean is no longer needed), then copied back.
        for t in 0..n {
            let (mut sv, mut sw) = (0.0, 0.0);
            for (j, c) in SGF.iter().enumerate() {
                let i = t as isize + j as isize - 4;
                sv += c * at(&self.next_v, &self.history, |h| h.0, i);
                sw += c * at(&self.next_w, &self.history, |h| h.1, i);
            }
            self.mean_v[t] = sv / 231.0;
            self.mean_w[t] = sw / 231.0;
        }
        self.next_v.copy_from_slice(&self.mean_v);
        self.next_w.copy_from_slice(&self.mean_w);
    }
}
