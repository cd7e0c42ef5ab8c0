//! The linear TWIP model in the paper's coefficient form (eqs. 11–12), state
//! `x = [x, ẋ, ψ, ψ̇, φ, φ̇]` (position, yaw, pitch and their rates), input `u = [T1, T2]`:
//!
//! ```text
//!   ẍ = −a1 φ + b1 T1 + b2 T2
//!   ψ̈ =        b3 T1 − b4 T2
//!   φ̈ =  a2 φ − b5 T1 − b6 T2
//! ```
//! so `A` has `A[1,4] = −a1`, `A[5,4] = a2` and the three kinematic ones, and
//! `B2 = [[0,0], [b1,b2], [0,0], [b3,−b4], [0,0], [−b5,−b6]]`.
//! Both matrices are linear in the coefficient vector, which is what makes the relative
//! uncertainty `c → c(1+δ)` an affine direction.

use super::error::{positive, TwipError};
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

/// Number of states `[x, ẋ, ψ, ψ̇, φ, φ̇]`.
pub const N_STATES: usize = 6;
/// Number of inputs `[T1, T2]` (right and left wheel torque, N·m).
pub const N_INPUTS: usize = 2;
/// State names as used in problem files (`twip.weights.disturbance`).
pub const STATE_NAMES: [&str; N_STATES] = ["x", "xdot", "psi", "psidot", "phi", "phidot"];
/// Coefficient names, in the order of [`TwipCoefficients::to_array`] (the paper's δa1 … δb6).
pub const COEFFICIENT_NAMES: [&str; 8] = ["a1", "a2", "b1", "b2", "b3", "b4", "b5", "b6"];

/// The eight coefficients of the linear model. All are positive for a physical TWIP; the signs
/// of the model are fixed by its structure.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TwipCoefficients {
    /// Pitch → forward acceleration, `ẍ = −a1 φ + …` (m/s² per rad).
    pub a1: f64,
    /// Pitch gravity term, `φ̈ = a2 φ − …` (1/s²); the open-loop pitch poles are `±√a2`.
    pub a2: f64,
    /// Right-wheel torque T1 → forward acceleration, `ẍ = … + b1 T1` (1/(kg·m)).
    pub b1: f64,
    /// Left-wheel torque T2 → forward acceleration, `ẍ = … + b2 T2` (1/(kg·m)).
    pub b2: f64,
    /// T1 → yaw acceleration, `ψ̈ = b3 T1 − …` (1/(kg·m²)).
    pub b3: f64,
    /// T2 → yaw acceleration, entering with a minus sign: `ψ̈ = … − b4 T2` (1/(kg·m²)).
    pub b4: f64,
    /// T1 → pitch acceleration, entering with a minus sign: `φ̈ = … − b5 T1` (1/(kg·m²)).
    pub b5: f64,
    /// T2 → pitch acceleration, entering with a minus sign: `φ̈ = … − b6 T2` (1/(kg·m²)).
    pub b6: f64,
}

impl TwipCoefficients {
    /// The model recovered from the paper's printed gains and eigenvalues (docs/twip_model.md).
    pub const PAPER_RECOVERED: TwipCoefficients = TwipCoefficients {
        a1: 28.09,
        a2: 120.11,
        b1: 197.74,
        b2: 197.74,
        b3: 464.02,
        b4: 464.02,
        b5: 646.94,
        b6: 646.94,
    };

    /// `[a1, a2, b1, b2, b3, b4, b5, b6]`.
    pub fn to_array(&self) -> [f64; 8] {
        [
            self.a1, self.a2, self.b1, self.b2, self.b3, self.b4, self.b5, self.b6,
        ]
    }

    /// Inverse of [`TwipCoefficients::to_array`].
    pub fn from_array(c: [f64; 8]) -> Self {
        let [a1, a2, b1, b2, b3, b4, b5, b6] = c;
        TwipCoefficients {
            a1,
            a2,
            b1,
            b2,
            b3,
            b4,
            b5,
            b6,
        }
    }

    /// Checks that every coefficient is finite and positive; `prefix` is the field path used in
    /// messages (e.g. `twip.coefficients`).
    pub fn validate(&self, prefix: &str) -> Result<(), TwipError> {
        for (name, value) in COEFFICIENT_NAMES.iter().zip(self.to_array()) {
            positive(&format!("{prefix}.{name}"), value)?;
        }
        Ok(())
    }

    /// The relatively perturbed coefficients `c_i (1 + δ_i)`.
    pub fn scaled(&self, delta: &[f64; 8]) -> Self {
        let mut c = self.to_array();
        for (ci, di) in c.iter_mut().zip(delta) {
            *ci *= 1.0 + di;
        }
        Self::from_array(c)
    }

    /// The coefficients with only entry `index` kept (others zero): because `A` and `B2` are
    /// linear in the coefficients, `only(i)` gives the direction matrices of `c_i → c_i(1+δ_i)`.
    pub fn only(&self, index: usize) -> Self {
        let mut c = [0.0; 8];
        c[index] = self.to_array()[index];
        Self::from_array(c)
    }

    /// `A` (6×6): the kinematic ones, `A[1,4] = −a1`, `A[5,4] = a2`.
    pub fn a_matrix(&self) -> DMatrix<f64> {
        let mut a = self.a_gravity_only();
        for i in [0, 2, 4] {
            a[(i, i + 1)] = 1.0;
        }
        a
    }

    /// The φ-column part of `A` alone (no kinematic ones): the part that depends on a1, a2.
    pub fn a_gravity_only(&self) -> DMatrix<f64> {
        let mut a = DMatrix::zeros(N_STATES, N_STATES);
        a[(1, 4)] = -self.a1;
        a[(5, 4)] = self.a2;
        a
    }

    /// `B2` (6×2) = `[[0,0], [b1,b2], [0,0], [b3,−b4], [0,0], [−b5,−b6]]`.
    pub fn b_matrix(&self) -> DMatrix<f64> {
        let mut b = DMatrix::zeros(N_STATES, N_INPUTS);
        b[(1, 0)] = self.b1;
        b[(1, 1)] = self.b2;
        b[(3, 0)] = self.b3;
        b[(3, 1)] = -self.b4;
        b[(5, 0)] = -self.b5;
        b[(5, 1)] = -self.b6;
        b
    }

    /// Open-loop poles in closed form: `0` (×4) and `±√a2`.
    pub fn unstable_pole(&self) -> f64 {
        self.a2.sqrt()
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use nalgebra::Complex;

    /// The paper's printed gains (section 5), shipped as CSV, `u = −K x`.
    fn paper_gain(csv: &str) -> DMatrix<f64> {
        let rows: Vec<Vec<f64>> = csv
            .lines()
            .filter(|l| !l.trim().is_empty())
            .map(|l| {
                l.split(',')
                    .map(|v| v.trim().parse::<f64>().unwrap())
                    .collect()
            })
            .collect();
        assert_eq!(rows.len(), N_INPUTS);
        DMatrix::from_fn(N_INPUTS, N_STATES, |i, j| rows[i][j])
    }

    pub(crate) fn paper_h2_gain() -> DMatrix<f64> {
        paper_gain(include_str!("../../problems/paper/K_h2.csv"))
    }
    pub(crate) fn paper_hinf_gain() -> DMatrix<f64> {
        paper_gain(include_str!("../../problems/paper/K_hinf.csv"))
    }

    /// The paper's printed closed-loop eigenvalues (section 5).
    pub(crate) const PAPER_H2_EIGS: [(f64, f64); 6] = [
        (-2.273, 1.784),
        (-2.273, -1.784),
        (-1.395, 0.0),
        (-1.0, 0.0),
        (-1070.739, 0.0),
        (-733.323, 0.0),
    ];
    pub(crate) const PAPER_HINF_EIGS: [(f64, f64); 6] = [
        (-23.66, 0.0),
        (-5.279, 0.0),
        (-0.97, 0.403),
        (-0.97, -0.403),
        (-12.746, 0.0),
        (-1.003, 0.0),
    ];

    /// Largest relative distance `|λ − λ_paper| / |λ_paper|` after pairing every printed
    /// eigenvalue with its nearest unused computed one.
    pub(crate) fn worst_relative_mismatch(m: &DMatrix<f64>, printed: &[(f64, f64)]) -> f64 {
        let mut computed: Vec<Complex<f64>> = m.complex_eigenvalues().iter().copied().collect();
        assert_eq!(computed.len(), printed.len());
        let mut worst: f64 = 0.0;
        for &(re, im) in printed {
            let target = Complex::new(re, im);
            let (k, dist) = computed
                .iter()
                .enumerate()
                .map(|(k, z)| (k, (z - target).norm()))
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .unwrap();
            computed.remove(k);
            worst = worst.max(dist / target.norm());
        }
        worst
    }

    fn closed_loop(c: &TwipCoefficients, k: &DMatrix<f64>) -> DMatrix<f64> {
        c.a_matrix() - c.b_matrix() * k
    }

    #[test]
    fn matrices_follow_the_printed_equations() {
        let c = TwipCoefficients::from_array([1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0]);
        let (a, b) = (c.a_matrix(), c.b_matrix());
        // x = [x, ẋ, ψ, ψ̇, φ, φ̇] with φ = 1, T = [10, 100]:
        let x = nalgebra::DVector::from_vec(vec![0.0, 0.0, 0.0, 0.0, 1.0, 0.0]);
        let u = nalgebra::DVector::from_vec(vec![10.0, 100.0]);
        let xdot = a * x + b * u;
        assert_eq!(xdot[1], -1.0 + 3.0 * 10.0 + 4.0 * 100.0); // ẍ = −a1 φ + b1 T1 + b2 T2
        assert_eq!(xdot[3], 5.0 * 10.0 - 6.0 * 100.0); // ψ̈ = b3 T1 − b4 T2
        assert_eq!(xdot[5], 2.0 - 7.0 * 10.0 - 8.0 * 100.0); // φ̈ = a2 φ − b5 T1 − b6 T2
        assert_eq!(xdot[4], 0.0); // φ̇ enters row 4 only
    }

    #[test]
    fn directions_sum_to_the_model() {
        let c = TwipCoefficients::PAPER_RECOVERED;
        let (mut a, mut b) = (DMatrix::zeros(6, 6), DMatrix::zeros(6, 2));
        for i in 0..8 {
            a += c.only(i).a_gravity_only();
            b += c.only(i).b_matrix();
        }
        assert_eq!(a, c.a_gravity_only());
        assert_eq!(b, c.b_matrix());
    }

    #[test]
    fn recovered_model_open_loop_poles_are_pm_10_96() {
        let c = TwipCoefficients::PAPER_RECOVERED;
        let mut eig: Vec<Complex<f64>> =
            c.a_matrix().complex_eigenvalues().iter().copied().collect();
        eig.sort_by(|p, q| p.re.total_cmp(&q.re));
        // √120.11 = 10.95947…, printed by docs/twip_model.md as ±10.96.
        assert!(
            (eig[0].re + 10.96).abs() < 5e-3 && eig[0].im == 0.0,
            "{eig:?}"
        );
        assert!(
            (eig[5].re - 10.96).abs() < 5e-3 && eig[5].im == 0.0,
            "{eig:?}"
        );
        assert!((eig[5].re - c.unstable_pole()).abs() < 1e-12 * c.a2);
        assert!(eig[1..5].iter().all(|z| z.norm() < 1e-9), "{eig:?}");
    }

    #[test]
    fn recovered_model_with_paper_h2_gain_reproduces_printed_eigenvalues() {
        let cl = closed_loop(&TwipCoefficients::PAPER_RECOVERED, &paper_h2_gain());
        let worst = worst_relative_mismatch(&cl, &PAPER_H2_EIGS);
        assert!(worst < 0.01, "worst relative mismatch {worst}");
    }

    #[test]
    fn recovered_model_with_paper_hinf_gain_reproduces_printed_eigenvalues() {
        let cl = closed_loop(&TwipCoefficients::PAPER_RECOVERED, &paper_hinf_gain());
        let worst = worst_relative_mismatch(&cl, &PAPER_HINF_EIGS);
        assert!(worst < 0.01, "worst relative mismatch {worst}");
    }

    #[test]
    fn a_wrong_model_is_rejected_by_the_eigenvalue_check() {
        // Table 2.1 as printed (docs/twip_model.md) must NOT reproduce the paper's closed loop: the check
        // above can fail.
        let table = TwipCoefficients {
            a1: 36.95,
            a2: 148.03,
            b1: 141.81,
            b2: 141.81,
            b3: 260.52,
            b4: 260.52,
            b5: 469.31,
            b6: 469.31,
        };
        let worst = worst_relative_mismatch(&closed_loop(&table, &paper_h2_gain()), &PAPER_H2_EIGS);
        assert!(worst > 0.05, "{worst}");
    }

    #[test]
    fn validation_names_the_field() {
        let mut c = TwipCoefficients::PAPER_RECOVERED;
        c.b4 = -1.0;
        let err = c.validate("twip.coefficients").unwrap_err();
        assert_eq!(
            err,
            TwipError::NotPositive {
                field: "twip.coefficients.b4".into(),
                value: -1.0
            }
        );
        c.b4 = f64::NAN;
        assert!(c.validate("twip.coefficients").is_err());
    }
}
