//! Nonlinear TWIP equations of motion from the Lagrangian of body + two rolling wheels
//! (derivation in `docs/twip_dynamics.md`). State `[x, v, ψ, ω, φ, φ̇]` with `v = ẋ` the forward
//! speed of the axle midpoint along the heading, `ω = ψ̇` the yaw rate, `φ` the pitch
//! (positive = leaning towards +x); input `[T1, T2]`, the motor torques on the right and left wheel.
//!
//! ```text
//!   m_x v̇ + p cosφ φ̈                 = p sinφ (φ̇² + ω²)                      + Q_x
//!   p cosφ v̇ + J_φ φ̈                 = p g sinφ + J_t sinφ cosφ ω²             + Q_φ
//!   J_ψ(φ) ω̇                          = −2 J_t sinφ cosφ φ̇ ω − p v ω sinφ      + Q_ψ
//! ```
//! with `p = Mb h`, `m_x = Mb + 2Mw + 2Ia/R²`, `J_φ = Mb h² + Ix`, `J_ψ(φ) = J_ψ0 + J_t sin²φ`,
//! `J_ψ0 = 2(Mw + Ia/R²) l² + Iz`, `J_t = Mb h² + Iy − Iz`, and generalised forces
//! `Q = G [T1; T2]`. For the physical model `G = [[1/R, 1/R], [−1, −1], [l/R, −l/R]]`
//! (rows x, φ, ψ). The terms `p ω² sinφ` and `−p v ω sinφ` come from the non-holonomic rolling
//! constraint (they do no work). Each evaluation solves the 2×2 (v̇, φ̈) mass-matrix block
//! (determinant `m_x J_φ − p² cos²φ ≥ Δ > 0`) and divides by `J_ψ(φ)`.

use super::error::{positive, TwipError};
use super::linear::TwipCoefficients;
use super::physical::TwipPhysical;

/// Lumped parameters of the nonlinear model (see the module documentation for the formula).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TwipNonlinear {
    /// Effective translational mass `m_x`.
    pub mass: f64,
    /// Body mass times centre-of-mass height `p = Mb h`.
    pub mbh: f64,
    /// Body pitch inertia about the axle `J_φ`.
    pub pitch_inertia: f64,
    /// Yaw inertia at upright `J_ψ0`.
    pub yaw_inertia: f64,
    /// `J_t`, the `sin²φ` coefficient of the yaw inertia.
    pub yaw_tilt_inertia: f64,
    /// Gravity `g`.
    pub g: f64,
    /// Generalised forces per unit torque, rows `(x, φ, ψ)`, columns `(T1, T2)`.
    pub input: [[f64; 2]; 3],
}

impl TwipNonlinear {
    /// `self` if its mass matrix is positive definite for every pitch angle and every entry is
    /// finite, else [`TwipError::NotRealisable`].
    pub fn validated(self) -> Result<Self, TwipError> {
        let m = self;
        let check = |quantity, value: f64| {
            if value.is_finite() && value > 0.0 {
                Ok(())
            } else {
                Err(TwipError::NotRealisable {
                    quantity,
                    value,
                    expected: "finite and > 0",
                })
            }
        };
        check("m_x", m.mass)?;
        check("J_phi", m.pitch_inertia)?;
        check("m_x J_phi - p^2", m.mass * m.pitch_inertia - m.mbh * m.mbh)?;
        check("J_psi0", m.yaw_inertia)?;
        check(
            "min J_psi(phi)",
            m.yaw_inertia + m.yaw_tilt_inertia.min(0.0),
        )?;
        for (q, v) in [("p", m.mbh), ("g", m.g)] {
            if !v.is_finite() {
                return Err(TwipError::NotRealisable {
                    quantity: q,
                    value: v,
                    expected: "finite",
                });
            }
        }
        if m.input.iter().flatten().any(|v| !v.is_finite()) {
            return Err(TwipError::NotRealisable {
                quantity: "input matrix G",
                value: f64::NAN,
                expected: "finite",
            });
        }
        Ok(m)
    }

    /// The model of a physical parameter set.
    pub fn from_physical(p: &TwipPhysical) -> Result<Self, TwipError> {
        p.validate("physical")?;
        let (gx, gpsi) = (1.0 / p.r, p.l / p.r);
        TwipNonlinear {
            mass: p.translational_mass(),
            mbh: p.mb * p.h,
            pitch_inertia: p.pitch_inertia(),
            yaw_inertia: p.yaw_inertia(),
            yaw_tilt_inertia: p.yaw_tilt_inertia(),
            g: p.g,
            input: [[gx, gx], [-1.0, -1.0], [gpsi, -gpsi]],
        }
        .validated()
    }

    /// A model whose linearisation at upright is exactly the coefficient model `c`, any
    /// coefficients (also `b1 ≠ b2` at a box vertex). `p = Mb h`, `g`, `J_ψ0` and `J_t` are taken
    /// from the reference `body`; then
    /// `m_x = p a2 / a1`, `J_φ = p (g + a1) / a2` (so that `M(0)⁻¹ [0; p g] = [−a1; a2]`), and
    /// `G = M(0) B`: `G_(x,φ) = [[m_x, p], [p, J_φ]] [[b1, b2], [−b5, −b6]]`,
    /// `G_ψ = J_ψ0 [b3, −b4]`. For `c = body.coefficients()` this is [`Self::from_physical`].
    pub fn from_coefficients(c: &TwipCoefficients, body: &TwipPhysical) -> Result<Self, TwipError> {
        c.validate("coefficients")?;
        body.validate("physical")?;
        let p = body.mb * body.h;
        let g = positive("physical.g", body.g)?;
        let mass = p * c.a2 / c.a1;
        let pitch_inertia = p * (g + c.a1) / c.a2;
        let j0 = body.yaw_inertia();
        let input = [
            [mass * c.b1 - p * c.b5, mass * c.b2 - p * c.b6],
            [
                p * c.b1 - pitch_inertia * c.b5,
                p * c.b2 - pitch_inertia * c.b6,
            ],
            [j0 * c.b3, -j0 * c.b4],
        ];
        TwipNonlinear {
            mass,
            mbh: p,
            pitch_inertia,
            yaw_inertia: j0,
            yaw_tilt_inertia: body.yaw_tilt_inertia(),
            g,
            input,
        }
        .validated()
    }

    /// `d/dt [x, v, ψ, ω, φ, φ̇]` under torques `u = [T1, T2]`.
    pub fn derivative(&self, s: &[f64; 6], u: &[f64; 2]) -> Result<[f64; 6], TwipError> {
        let [_, v, _, w, phi, phid] = *s;
        if s.iter().chain(u).any(|z| !z.is_finite()) {
            return Err(TwipError::Evaluation {
                what: "non-finite state or input",
                phi,
            });
        }
        let (sp, cp) = phi.sin_cos();
        let p = self.mbh;
        let jt = self.yaw_tilt_inertia;
        let q = |row: usize| self.input[row][0] * u[0] + self.input[row][1] * u[1];
        let rhs_x = p * sp * (phid * phid + w * w) + q(0);
        let rhs_phi = p * self.g * sp + jt * sp * cp * w * w + q(1);
        let rhs_psi = -2.0 * jt * sp * cp * phid * w - p * v * w * sp + q(2);
        // [[m_x, p cosφ], [p cosφ, J_φ]] [v̇; φ̈] = [rhs_x; rhs_φ]
        let m12 = p * cp;
        let det = self.mass * self.pitch_inertia - m12 * m12;
        let j_psi = self.yaw_inertia + jt * sp * sp;
        if !(det > 0.0 && j_psi > 0.0) {
            return Err(TwipError::Evaluation {
                what: "singular mass matrix",
                phi,
            });
        }
        let vdot = (self.pitch_inertia * rhs_x - m12 * rhs_phi) / det;
        let phidd = (self.mass * rhs_phi - m12 * rhs_x) / det;
        let wdot = rhs_psi / j_psi;
        Ok([v, vdot, w, wdot, phid, phidd])
    }

    /// Total mechanical energy `½ m_x v² + p cosφ v φ̇ + ½ J_φ φ̇² + ½ J_ψ(φ) ω² + p g cosφ`
    /// (conserved when `T1 = T2 = 0`).
    pub fn energy(&self, s: &[f64; 6]) -> f64 {
        let [_, v, _, w, phi, phid] = *s;
        let (sp, cp) = phi.sin_cos();
        let j_psi = self.yaw_inertia + self.yaw_tilt_inertia * sp * sp;
        0.5 * self.mass * v * v
            + self.mbh * cp * v * phid
            + 0.5 * self.pitch_inertia * phid * phid
            + 0.5 * j_psi * w * w
            + self.mbh * self.g * cp
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector};
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Central-difference Jacobians `(∂f/∂s, ∂f/∂u)` at `(s, u)`, steps scaled by `1 + |s_i|`.
    fn jacobians(m: &TwipNonlinear, s: &[f64; 6], u: &[f64; 2]) -> (DMatrix<f64>, DMatrix<f64>) {
        let h = 1e-6;
        let mut a = DMatrix::zeros(6, 6);
        for j in 0..6 {
            let step = h * (1.0 + s[j].abs());
            let (mut sp, mut sm) = (*s, *s);
            sp[j] += step;
            sm[j] -= step;
            let (fp, fm) = (m.derivative(&sp, u).unwrap(), m.derivative(&sm, u).unwrap());
            for i in 0..6 {
                a[(i, j)] = (fp[i] - fm[i]) / (2.0 * step);
            }
        }
        let mut b = DMatrix::zeros(6, 2);
        for j in 0..2 {
            let step = h * (1.0 + u[j].abs());
            let (mut up, mut um) = (*u, *u);
            up[j] += step;
            um[j] -= step;
            let (fp, fm) = (m.derivative(s, &up).unwrap(), m.derivative(s, &um).unwrap());
            for i in 0..6 {
                b[(i, j)] = (fp[i] - fm[i]) / (2.0 * step);
            }
        }
        (a, b)
    }

    fn assert_close(found: &DMatrix<f64>, expected: &DMatrix<f64>, rel_tol: f64) {
        let scale = expected.amax().max(1.0);
        let err = (found - expected).amax();
        assert!(
            err <= rel_tol * scale,
            "error {err} (scale {scale})\n{found}\n{expected}"
        );
    }

    #[test]
    fn jacobian_at_upright_equals_the_printed_linearization() {
        // Two independent routes: finite differences of the mass-matrix EoM vs eqs. (8)–(10).
        for body in [
            TwipPhysical::TABLE_2_1,
            TwipPhysical::TABLE_2_1_HALF_RADIUS,
            TwipPhysical {
                iy: Some(4e-3),
                ..TwipPhysical::TABLE_2_1
            },
        ] {
            let m = TwipNonlinear::from_physical(&body).unwrap();
            let (a, b) = jacobians(&m, &[0.0; 6], &[0.0; 2]);
            let c = body.coefficients();
            assert_close(&a, &c.a_matrix(), 1e-7);
            assert_close(&b, &c.b_matrix(), 1e-7);
        }
    }

    #[test]
    fn coefficient_model_linearizes_to_its_coefficients_even_asymmetric() {
        let c = TwipCoefficients::PAPER_RECOVERED;
        let vertex = c.scaled(&[0.05, -0.05, -0.05, 0.05, 0.05, -0.05, 0.05, -0.05]);
        for coeffs in [c, vertex] {
            let m = TwipNonlinear::from_coefficients(&coeffs, &TwipPhysical::TABLE_2_1).unwrap();
            let (a, b) = jacobians(&m, &[0.3, 0.0, -1.0, 0.0, 0.0, 0.0], &[0.0; 2]);
            assert_close(&a, &coeffs.a_matrix(), 1e-7);
            assert_close(&b, &coeffs.b_matrix(), 1e-7);
        }
    }

    #[test]
    fn coefficient_model_of_a_physical_set_is_the_physical_model() {
        let body = TwipPhysical {
            iy: Some(2e-3),
            ..TwipPhysical::TABLE_2_1
        };
        let direct = TwipNonlinear::from_physical(&body).unwrap();
        let via = TwipNonlinear::from_coefficients(&body.coefficients(), &body).unwrap();
        let close = |x: f64, y: f64| (x - y).abs() <= 1e-12 * y.abs().max(1.0);
        assert!(close(via.mass, direct.mass) && close(via.pitch_inertia, direct.pitch_inertia));
        for (r1, r2) in via.input.iter().zip(direct.input) {
            assert!(
                close(r1[0], r2[0]) && close(r1[1], r2[1]),
                "{via:?}\n{direct:?}"
            );
        }
    }

    fn rk4(m: &TwipNonlinear, s: [f64; 6], dt: f64) -> [f64; 6] {
        let add = |a: &[f64; 6], k: &[f64; 6], h: f64| std::array::from_fn(|i| a[i] + h * k[i]);
        let u = [0.0; 2];
        let k1 = m.derivative(&s, &u).unwrap();
        let k2 = m.derivative(&add(&s, &k1, dt / 2.0), &u).unwrap();
        let k3 = m.derivative(&add(&s, &k2, dt / 2.0), &u).unwrap();
        let k4 = m.derivative(&add(&s, &k3, dt), &u).unwrap();
        std::array::from_fn(|i| s[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
    }

    #[test]
    fn energy_is_conserved_without_torque() {
        // A falling, turning robot: the pendulum swings through large angles while yawing.
        let body = TwipPhysical {
            iy: Some(2e-3),
            ..TwipPhysical::TABLE_2_1
        };
        let m = TwipNonlinear::from_physical(&body).unwrap();
        let mut s = [0.0, 0.4, 0.0, 3.0, 0.3, -1.0];
        let e0 = m.energy(&s);
        let mut max_phi: f64 = 0.0;
        for _ in 0..20_000 {
            s = rk4(&m, s, 1e-4);
            max_phi = max_phi.max(s[4].abs());
        }
        assert!(
            max_phi > 1.5,
            "the test should exercise large angles, max φ = {max_phi}"
        );
        let drift = (m.energy(&s) - e0).abs() / e0.abs();
        assert!(drift < 1e-8, "relative energy drift {drift}");
    }

    /// Lagrange–d'Alembert in the full coordinates q = (X, Y, ψ, φ, θ1, θ2) with the three
    /// rolling constraints, every derivative of the Lagrangian taken numerically: an independent
    /// check of the reduced equations, including the non-holonomic terms.
    fn full_coordinate_accelerations(
        b: &TwipPhysical,
        q: &[f64; 6],
        qd: &[f64; 6],
        t: [f64; 2],
    ) -> DVector<f64> {
        let lagrangian = |q: &[f64; 6], qd: &[f64; 6]| {
            let (s, c) = q[2].sin_cos();
            let (sp, cp) = q[3].sin_cos();
            let (u, w) = (qd[0] * c + qd[1] * s, -qd[0] * s + qd[1] * c);
            let (psid, phid) = (qd[2], qd[3]);
            let body = 0.5
                * b.mb
                * ((u + b.h * cp * phid).powi(2)
                    + (w + b.h * sp * psid).powi(2)
                    + (b.h * sp * phid).powi(2))
                + 0.5
                    * (b.ix * phid * phid
                        + b.iy() * (psid * sp).powi(2)
                        + b.iz * (psid * cp).powi(2));
            let wheels =
                0.5 * b.mw * ((u + b.l * psid).powi(2) + (u - b.l * psid).powi(2) + 2.0 * w * w)
                    + 0.5 * b.ia * (qd[4] * qd[4] + qd[5] * qd[5]);
            body + wheels - b.mb * b.g * b.h * cp
        };
        let constraints = |q: &[f64; 6]| {
            let (s, c) = q[2].sin_cos();
            DMatrix::from_row_slice(
                3,
                6,
                &[
                    -s, c, 0.0, 0.0, 0.0, 0.0, -c, -s, -b.l, 0.0, b.r, 0.0, -c, -s, b.l, 0.0, 0.0,
                    b.r,
                ],
            )
        };
        let shift = |v: &[f64; 6], i: usize, h: f64| {
            let mut o = *v;
            o[i] += h;
            o
        };
        let dl_dqd = |q: &[f64; 6], qd: &[f64; 6], i: usize| {
            let h = 1e-3;
            (lagrangian(q, &shift(qd, i, h)) - lagrangian(q, &shift(qd, i, -h))) / (2.0 * h)
        };
        let hq = 1e-5;
        let mut mass = DMatrix::zeros(6, 6);
        let mut rhs = DVector::zeros(6);
        for i in 0..6 {
            for k in 0..6 {
                let h = 1e-3;
                mass[(i, k)] =
                    (dl_dqd(q, &shift(qd, k, h), i) - dl_dqd(q, &shift(qd, k, -h), i)) / (2.0 * h);
            }
            let mixed: f64 = (0..6)
                .map(|j| {
                    (dl_dqd(&shift(q, j, hq), qd, i) - dl_dqd(&shift(q, j, -hq), qd, i))
                        / (2.0 * hq)
                        * qd[j]
                })
                .sum();
            let dl_dq =
                (lagrangian(&shift(q, i, hq), qd) - lagrangian(&shift(q, i, -hq), qd)) / (2.0 * hq);
            rhs[i] = dl_dq - mixed;
        }
        // Motor torques act between wheel and body: Q_θi = T_i, Q_φ = −(T1 + T2).
        rhs[3] -= t[0] + t[1];
        rhs[4] += t[0];
        rhs[5] += t[1];
        let a = constraints(q);
        let q_plus: [f64; 6] = std::array::from_fn(|i| q[i] + hq * qd[i]);
        let q_minus: [f64; 6] = std::array::from_fn(|i| q[i] - hq * qd[i]);
        let adot_qd = (constraints(&q_plus) - constraints(&q_minus)) / (2.0 * hq)
            * DVector::from_column_slice(qd);
        // [[M, −Aᵀ], [A, 0]] [q̈; λ] = [rhs; −Ȧ q̇]
        let mut kkt = DMatrix::zeros(9, 9);
        kkt.view_mut((0, 0), (6, 6)).copy_from(&mass);
        kkt.view_mut((0, 6), (6, 3)).copy_from(&(-a.transpose()));
        kkt.view_mut((6, 0), (3, 6)).copy_from(&a);
        let mut r = DVector::zeros(9);
        r.rows_mut(0, 6).copy_from(&rhs);
        r.rows_mut(6, 3).copy_from(&(-adot_qd));
        kkt.lu().solve(&r).unwrap().rows(0, 6).into_owned()
    }

    #[test]
    fn reduced_equations_match_full_coordinate_lagrange_dalembert() {
        let mut rng = ChaCha8Rng::seed_from_u64(20240521);
        let body = TwipPhysical {
            iy: Some(2.5e-3),
            ..TwipPhysical::TABLE_2_1
        };
        let model = TwipNonlinear::from_physical(&body).unwrap();
        for _ in 0..5 {
            let (psi, phi): (f64, f64) = (rng.gen_range(-3.0..3.0), rng.gen_range(-1.2..1.2));
            let (v, w, phid): (f64, f64, f64) = (
                rng.gen_range(-1.0..1.0),
                rng.gen_range(-3.0..3.0),
                rng.gen_range(-2.0..2.0),
            );
            let t = [rng.gen_range(-0.2..0.2), rng.gen_range(-0.2..0.2)];
            let q = [0.7, -0.2, psi, phi, 0.0, 0.0];
            let qd = [
                v * psi.cos(),
                v * psi.sin(),
                w,
                phid,
                (v + body.l * w) / body.r,
                (v - body.l * w) / body.r,
            ];
            let qdd = full_coordinate_accelerations(&body, &q, &qd, t);
            // v̇ = Ẍ cosψ + Ÿ sinψ + ψ̇ (−Ẋ sinψ + Ẏ cosψ), the last factor being 0.
            let vdot = qdd[0] * psi.cos() + qdd[1] * psi.sin();
            let reduced = model.derivative(&[0.0, v, psi, w, phi, phid], &t).unwrap();
            for (found, expected) in [
                (reduced[1], vdot),
                (reduced[3], qdd[2]),
                (reduced[5], qdd[3]),
            ] {
                assert!(
                    (found - expected).abs() < 1e-5 * (1.0 + expected.abs()),
                    "{found} vs {expected}"
                );
            }
        }
    }

    #[test]
    fn non_finite_state_is_a_status_not_a_panic() {
        let m = TwipNonlinear::from_physical(&TwipPhysical::TABLE_2_1).unwrap();
        let err = m
            .derivative(&[0.0, 0.0, 0.0, 0.0, f64::NAN, 0.0], &[0.0; 2])
            .unwrap_err();
        assert!(matches!(err, TwipError::Evaluation { .. }));
        let bad = TwipNonlinear {
            yaw_tilt_inertia: -1.0,
            ..m
        };
        assert!(matches!(
            bad.validated(),
            Err(TwipError::NotRealisable { .. })
        ));
    }
}
