//! Nonholonomic differential-drive vehicle, section 4 of the seed paper.
//!
//! Generalised coordinates `q = (x_a, y_a, θ, φ_R, φ_L)` (eq. (11)): the axle midpoint A
//! (m), the heading (rad) and the two wheel angles (rad). The reduced state is
//! `(q, φ̇)` with `q̇ = S(q) φ̇` (eq. (23)) and the reduced dynamics (28)
//!
//! ```text
//! D(q) φ̈ + V̄(q, q̇) φ̇ = B̄ τ + F̄(q, q̇),   B̄ = I₂.
//! ```
//!
//! `M` and `V` are derived from the kinetic energy `T` with the centre of mass at
//! `(x_a + d cos θ, y_a + d sin θ)` and the right/left wheels at
//! `(x_a ± L sin θ, y_a ∓ L cos θ)`; see `docs/errata.md` (E1–E3) for where this differs
//! from the printed matrices.

use libm::sincos;
use nalgebra::{Matrix2, Matrix3x5, Matrix5, Matrix5x2, SMatrix, Vector2, Vector5};

/// 7-dimensional reduced state vector `(q, φ̇)`.
pub type StateVector = SMatrix<f64, 7, 1>;

/// Physical parameters of the vehicle (SI units).
///
/// Defaults are a Pioneer 3-DX-like set: the paper gives no numbers.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields, default))]
pub struct DiffDriveParams {
    /// Mass of the platform without wheels and motors `m_c` (kg). Default 16.
    pub m_c: f64,
    /// Mass of each driving wheel with its motor `m_w` (kg). Default 1.5.
    pub m_w: f64,
    /// Moment of inertia of the platform about the vertical axis through C `I_c` (kg m²). Default 0.1307.
    pub i_c: f64,
    /// Moment of inertia of each wheel about its axle `I_w` (kg m²). Default 0.04.
    pub i_w: f64,
    /// Moment of inertia of each wheel about a diameter `I_m` (kg m²). Default 0.02.
    pub i_m: f64,
    /// Distance from the axle midpoint A to the centre of mass C `d` (m). Default 0.04451.
    pub d: f64,
    /// Half the distance between the wheels `L` (m). Default 0.1655.
    pub l: f64,
    /// Wheel radius `R` (m). Default 0.0975.
    pub r: f64,
}

impl Default for DiffDriveParams {
    fn default() -> Self {
        DiffDriveParams {
            m_c: 16.0,
            m_w: 1.5,
            i_c: 0.1307,
            i_w: 0.04,
            i_m: 0.02,
            d: 0.04451,
            l: 0.1655,
            r: 0.0975,
        }
    }
}

/// Reduced state `(q, φ̇)` of the vehicle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct State {
    /// Generalised coordinates `q = (x_a, y_a, θ, φ_R, φ_L)` (m, m, rad, rad, rad).
    pub q: Vector5<f64>,
    /// Wheel rates `φ̇ = (φ̇_R, φ̇_L)` (rad/s).
    pub dphi: Vector2<f64>,
}

impl State {
    /// At rest at `(x, y)` with heading `theta`, wheel angles zero.
    pub fn at_rest(x: f64, y: f64, theta: f64) -> Self {
        State {
            q: Vector5::new(x, y, theta, 0.0, 0.0),
            dphi: Vector2::zeros(),
        }
    }

    /// Packs into a 7-vector `(q, φ̇)`.
    pub fn to_vector(&self) -> StateVector {
        let mut v = StateVector::zeros();
        v.fixed_rows_mut::<5>(0).copy_from(&self.q);
        v.fixed_rows_mut::<2>(5).copy_from(&self.dphi);
        v
    }

    /// Unpacks a 7-vector `(q, φ̇)`.
    pub fn from_vector(v: &StateVector) -> Self {
        State {
            q: v.fixed_rows::<5>(0).into_owned(),
            dphi: v.fixed_rows::<2>(5).into_owned(),
        }
    }

    /// Whether every component is finite.
    pub fn is_finite(&self) -> bool {
        self.q.iter().chain(self.dphi.iter()).all(|v| v.is_finite())
    }
}

impl DiffDriveParams {
    /// Total mass `m = m_c + 2 m_w` (kg).
    pub fn total_mass(&self) -> f64 {
        self.m_c + 2.0 * self.m_w
    }

    /// Total equivalent moment of inertia `I = I_c + m_c d² + 2 m_w L² + 2 I_m` (kg m²).
    pub fn total_inertia(&self) -> f64 {
        self.i_c + self.m_c * self.d * self.d + 2.0 * self.m_w * self.l * self.l + 2.0 * self.i_m
    }

    /// Forward speed and yaw rate `(v, ω)` of A from the wheel rates:
    /// `v = R(φ̇_R + φ̇_L)/2`, `ω = R(φ̇_R − φ̇_L)/(2L)` (rows 1–3 of eq. (24)).
    #[inline]
    pub fn body_rates(&self, dphi: &Vector2<f64>) -> (f64, f64) {
        (
            0.5 * self.r * (dphi.x + dphi.y),
            0.5 * self.r / self.l * (dphi.x - dphi.y),
        )
    }

    /// Constraint matrix `Λ(q)`, eq. (12): `Λ(q) q̇ = 0`.
    pub fn lambda(&self, q: &Vector5<f64>) -> Matrix3x5<f64> {
        let (s, c) = sincos(q[2]);
        let (l, r) = (self.l, self.r);
        Matrix3x5::new(
            -s, c, 0.0, 0.0, 0.0, //
            c, s, l, -r, 0.0, //
            c, s, -l, 0.0, -r,
        )
    }

    /// Kinematic matrix `S(q)`, eq. (24): `q̇ = S(q) φ̇`.
    #[inline]
    pub fn s(&self, q: &Vector5<f64>) -> Matrix5x2<f64> {
        self.s_from(sincos(q[2]))
    }

    /// `S(q)` from `(sin θ, cos θ)` (callers that need both `S` and `Ṡ` share them).
    #[inline]
    pub fn s_from(&self, (s, c): (f64, f64)) -> Matrix5x2<f64> {
        let h = 0.5 * self.r;
        let w = h / self.l;
        Matrix5x2::new(
            h * c,
            h * c, //
            h * s,
            h * s, //
            w,
            -w, //
            1.0,
            0.0, //
            0.0,
            1.0,
        )
    }

    /// Time derivative `Ṡ(q, q̇)` of eq. (24) along the motion (`θ̇` from the wheel rates).
    #[inline]
    pub fn s_dot(&self, q: &Vector5<f64>, dphi: &Vector2<f64>) -> Matrix5x2<f64> {
        self.s_dot_from(sincos(q[2]), dphi)
    }

    /// `Ṡ` from `(sin θ, cos θ)` and the wheel rates.
    #[inline]
    pub fn s_dot_from(&self, (s, c): (f64, f64), dphi: &Vector2<f64>) -> Matrix5x2<f64> {
        let (_, w) = self.body_rates(dphi);
        let h = 0.5 * self.r;
        let mut m = Matrix5x2::zeros();
        m[(0, 0)] = -h * s * w;
        m[(0, 1)] = -h * s * w;
        m[(1, 0)] = h * c * w;
        m[(1, 1)] = h * c * w;
        m
    }

    /// Generalised velocity `q̇ = S(q) φ̇`, eq. (23).
    #[inline]
    pub fn qdot(&self, state: &State) -> Vector5<f64> {
        self.s(&state.q) * state.dphi
    }

    /// Inertia matrix `M(q)`, the Hessian of `T` in `q̇` (derived; the printed matrix
    /// below eq. (22) has sign and mass typos, erratum E1).
    pub fn mass_matrix(&self, q: &Vector5<f64>) -> Matrix5<f64> {
        let (s, c) = sincos(q[2]);
        let m = self.total_mass();
        let md = self.m_c * self.d;
        let i = self.total_inertia();
        let iw = self.i_w;
        Matrix5::new(
            m,
            0.0,
            -md * s,
            0.0,
            0.0, //
            0.0,
            m,
            md * c,
            0.0,
            0.0, //
            -md * s,
            md * c,
            i,
            0.0,
            0.0, //
            0.0,
            0.0,
            0.0,
            iw,
            0.0, //
            0.0,
            0.0,
            0.0,
            0.0,
            iw,
        )
    }

    /// Velocity matrix `V(q, q̇)` of eq. (22), with `m_c d` in place of the printed `m d`
    /// (erratum E1): `M q̈ + V q̇ = d/dt ∂T/∂q̇ − ∂T/∂q`.
    pub fn velocity_matrix(&self, q: &Vector5<f64>, qdot: &Vector5<f64>) -> Matrix5<f64> {
        let (s, c) = sincos(q[2]);
        let md = self.m_c * self.d;
        let w = qdot[2];
        let mut v = Matrix5::zeros();
        v[(0, 2)] = -md * w * c;
        v[(1, 2)] = -md * w * s;
        v
    }

    /// Input matrix `B` of the torques in `q` coordinates: the torques act on the wheel
    /// angles, so that `SᵀB = B̄ = I₂` (eq. (29); erratum E2 on the printed `B`).
    pub fn input_matrix(&self) -> Matrix5x2<f64> {
        let mut b = Matrix5x2::zeros();
        b[(3, 0)] = 1.0;
        b[(4, 1)] = 1.0;
        b
    }

    /// Kinetic energy `T(q, q̇)` (J) as defined in section 4.1.3 (wheels at
    /// `(x_a ± L sin θ, y_a ∓ L cos θ)`).
    pub fn kinetic_energy(&self, q: &Vector5<f64>, qdot: &Vector5<f64>) -> f64 {
        0.5 * qdot.dot(&(self.mass_matrix(q) * qdot))
    }

    /// Reduced inertia `D(q) = SᵀMS`, eq. (29), in closed form:
    /// `D = [[a + b + I_w, a − b], [a − b, a + b + I_w]]`, `a = mR²/4`, `b = IR²/(4L²)`.
    /// It does not depend on `q`.
    #[inline]
    pub fn d_matrix(&self) -> Matrix2<f64> {
        let r2 = self.r * self.r;
        let a = self.total_mass() * r2 / 4.0;
        let b = self.total_inertia() * r2 / (4.0 * self.l * self.l);
        Matrix2::new(a + b + self.i_w, a - b, a - b, a + b + self.i_w)
    }

    /// Reduced velocity matrix `V̄ = Sᵀ(MṠ + VS)`, eq. (29), in closed form:
    /// `V̄ = (R² m_c d θ̇ / (2L)) [[0, 1], [−1, 0]]`.
    #[inline]
    pub fn v_bar(&self, dphi: &Vector2<f64>) -> Matrix2<f64> {
        let (_, w) = self.body_rates(dphi);
        let k = self.r * self.r * self.m_c * self.d * w / (2.0 * self.l);
        Matrix2::new(0.0, k, -k, 0.0)
    }

    /// Wheel accelerations from the reduced dynamics (28):
    /// `φ̈ = D⁻¹ (τ + F̄ − V̄ φ̇)`.
    #[inline]
    pub fn wheel_accel(
        &self,
        state: &State,
        tau: &Vector2<f64>,
        f_bar: &Vector2<f64>,
    ) -> Vector2<f64> {
        let rhs = tau + f_bar - self.v_bar(&state.dphi) * state.dphi;
        solve2(&self.d_matrix(), &rhs)
    }

    /// Right-hand side of the reduced dynamics as a 7-vector `(q̇, φ̈)`.
    #[inline]
    pub fn state_derivative(
        &self,
        state: &State,
        tau: &Vector2<f64>,
        f_bar: &Vector2<f64>,
    ) -> StateVector {
        let qd = self.qdot(state);
        let acc = self.wheel_accel(state, tau, f_bar);
        let mut v = StateVector::zeros();
        v.fixed_rows_mut::<5>(0).copy_from(&qd);
        v.fixed_rows_mut::<2>(5).copy_from(&acc);
        v
    }

    /// Whether every parameter is finite and the physical ones positive
    /// (`d` may be zero or negative: C may sit behind the axle).
    pub fn is_valid(&self) -> bool {
        let pos = [
            self.m_c, self.m_w, self.i_c, self.i_w, self.i_m, self.l, self.r,
        ];
        pos.iter().all(|v| v.is_finite() && *v > 0.0) && self.d.is_finite()
    }
}

/// Solves the 2×2 system `A x = b` by Cramer's rule (NaN if singular).
#[inline]
pub fn solve2(a: &Matrix2<f64>, b: &Vector2<f64>) -> Vector2<f64> {
    let det = a[(0, 0)] * a[(1, 1)] - a[(0, 1)] * a[(1, 0)];
    Vector2::new(
        (b.x * a[(1, 1)] - a[(0, 1)] * b.y) / det,
        (a[(0, 0)] * b.y - b.x * a[(1, 0)]) / det,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// `libm::sincos` is bit-for-bit `(libm::sin, libm::cos)` (same argument reduction
    /// and kernels), so sharing it changes no result.
    #[test]
    fn sincos_is_sin_and_cos_bitwise() {
        let mut x = -1.0e3;
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        for _ in 0..1_000_000 {
            let (s, c) = sincos(x);
            assert_eq!(s.to_bits(), libm::sin(x).to_bits(), "sin {x}");
            assert_eq!(c.to_bits(), libm::cos(x).to_bits(), "cos {x}");
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            // Mostly headings of a few turns, with tiny and huge magnitudes mixed in.
            x = match state >> 62 {
                0 => f64::from_bits(state >> 2) % 1e6,
                1 => ((state >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 1e-6,
                _ => ((state >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 40.0,
            };
        }
    }

    #[test]
    fn s_and_s_dot_consistent() {
        let p = DiffDriveParams::default();
        let q = Vector5::new(0.3, -1.0, 0.7, 2.0, -1.0);
        let dphi = Vector2::new(3.0, -1.5);
        let st = State { q, dphi };
        let h = 1e-6;
        let qd = p.qdot(&st);
        let sp = p.s(&(q + h * qd));
        let sm = p.s(&(q - h * qd));
        let num = (sp - sm) / (2.0 * h);
        assert_relative_eq!(num, p.s_dot(&q, &dphi), epsilon = 1e-7);
    }
}
