//! Physical TWIP parameters (the paper's Table 2.1) and their map to the linear coefficients by
//! eqs. (8)–(10) as printed. With the effective translational mass `R² m_x = (Mb + 2Mw) R² + 2Ia`
//! and `R² Δ = (Mb h² + Ix) R² m_x − (Mb R h)²`:
//!
//! ```text
//!   a1 = Mb² g R² h² / (R²Δ)              a2 = R² m_x Mb g h / D2
//!   b1 = b2 = R (Mb h² + Mb h R + Ix) / (R²Δ)
//!   b3 = b4 = l / (R [2 (Mw + Ia/R²) l² + Iz])
//!   b5 = b6 = (R² m_x + Mb h R) / D2,      D2 = R² m_x Ix + 2 Mb h² (Mw R² + Ia)
//! ```
//! `D2 = R²Δ` identically, so the printed formulas are exactly the linearisation of the
//! Lagrangian model in [`super::nonlinear`] (see `docs/twip_dynamics.md`). `l` is the distance
//! from the body's centre line to each wheel (half the track), `R` the wheel radius.
//!
//! `Iy` (body inertia about its forward axis) is not given in the paper; it only enters the
//! nonlinear yaw inertia `J_ψ(φ)` through `sin²φ`. When absent we assume `Iy = Ix` (a body that is
//! symmetric about its long axis in the two horizontal directions).

use super::error::{non_negative, positive, TwipError};
use super::linear::TwipCoefficients;
use serde::{Deserialize, Serialize};

/// Physical parameters in SI units (kg, m, kg·m², m/s²).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TwipPhysical {
    /// Body mass `Mb`.
    pub mb: f64,
    /// Mass of each wheel `Mw`.
    pub mw: f64,
    /// Axle-to-body-centre-of-mass distance `h`.
    pub h: f64,
    /// Wheel radius `R`.
    pub r: f64,
    /// Half track: body centre line to each wheel, `l`.
    pub l: f64,
    /// Body pitch inertia about its centre of mass (axis parallel to the axle), `Ix`.
    pub ix: f64,
    /// Body inertia about its forward (roll) axis `Iy`; `None` means `Iy = Ix`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub iy: Option<f64>,
    /// Body inertia about its long (vertical when upright) axis, `Iz`.
    pub iz: f64,
    /// Wheel spin inertia about the axle, `Ia`.
    pub ia: f64,
    /// Gravity `g`.
    pub g: f64,
}

impl TwipPhysical {
    /// The paper's Table 2.1 (with `Iy = Ix`, not given in the paper).
    pub const TABLE_2_1: TwipPhysical = TwipPhysical {
        mb: 0.502,
        mw: 0.054,
        h: 0.31,
        r: 0.065,
        l: 0.18,
        ix: 9.1196e-4,
        iy: None,
        iz: 6.693e-3,
        ia: 2.851585e-5,
        g: 9.81,
    };

    /// Table 2.1 with `R = 0.0325 m`, i.e. reading the table's 0.065 m as the wheel *diameter*.
    /// This set reproduces the paper's printed open-loop poles ±10.9719 to all printed digits
    /// (Table 2.1 as printed gives ±12.17); see `docs/twip_dynamics.md`.
    pub const TABLE_2_1_HALF_RADIUS: TwipPhysical = TwipPhysical {
        r: 0.0325,
        ..Self::TABLE_2_1
    };

    /// `Iy`, defaulting to `Ix`.
    pub fn iy(&self) -> f64 {
        self.iy.unwrap_or(self.ix)
    }

    /// Checks signs and finiteness; `prefix` is the field path used in messages.
    pub fn validate(&self, prefix: &str) -> Result<(), TwipError> {
        let f = |name: &str| format!("{prefix}.{name}");
        positive(&f("mb"), self.mb)?;
        non_negative(&f("mw"), self.mw)?;
        positive(&f("h"), self.h)?;
        positive(&f("r"), self.r)?;
        positive(&f("l"), self.l)?;
        non_negative(&f("ix"), self.ix)?;
        if let Some(iy) = self.iy {
            non_negative(&f("iy"), iy)?;
        }
        non_negative(&f("iz"), self.iz)?;
        non_negative(&f("ia"), self.ia)?;
        positive(&f("g"), self.g)?;
        // Δ = m_x (Mb h² + Ix) − (Mb h)² = (2Mw + 2Ia/R²) Mb h² + m_x Ix must be > 0.
        positive(
            &format!("{prefix} (mw, ia, ix all zero: singular mass matrix)"),
            self.delta(),
        )?;
        // The yaw inertia at upright must be > 0.
        positive(
            &format!("{prefix} (mw, ia, iz all zero: zero yaw inertia)"),
            self.yaw_inertia(),
        )?;
        Ok(())
    }

    /// Effective translational mass `m_x = Mb + 2 Mw + 2 Ia / R²`.
    pub fn translational_mass(&self) -> f64 {
        self.mb + 2.0 * self.mw + 2.0 * self.ia / (self.r * self.r)
    }

    /// Body pitch inertia about the axle `J_φ = Mb h² + Ix`.
    pub fn pitch_inertia(&self) -> f64 {
        self.mb * self.h * self.h + self.ix
    }

    /// Yaw inertia at upright `J_ψ0 = 2 (Mw + Ia/R²) l² + Iz`.
    pub fn yaw_inertia(&self) -> f64 {
        2.0 * (self.mw + self.ia / (self.r * self.r)) * self.l * self.l + self.iz
    }

    /// The `sin²φ` growth of the yaw inertia, `J_t = Mb h² + Iy − Iz`:
    /// `J_ψ(φ) = J_ψ0 + J_t sin²φ`.
    pub fn yaw_tilt_inertia(&self) -> f64 {
        self.mb * self.h * self.h + self.iy() - self.iz
    }

    /// Determinant of the upright pitch/forward mass matrix, `Δ = m_x J_φ − (Mb h)²`.
    pub fn delta(&self) -> f64 {
        let mbh = self.mb * self.h;
        self.translational_mass() * self.pitch_inertia() - mbh * mbh
    }

    /// The eight coefficients by eqs. (8)–(10) exactly as printed in the paper.
    pub fn coefficients(&self) -> TwipCoefficients {
        let TwipPhysical {
            mb,
            mw,
            h,
            r,
            l,
            ix,
            iz,
            ia,
            g,
            ..
        } = *self;
        let r2 = r * r;
        let mx_r2 = (mb + 2.0 * mw) * r2 + 2.0 * ia;
        let d1 = (mb * h * h + ix) * mx_r2 - (mb * r * h).powi(2);
        let d2 = mx_r2 * ix + 2.0 * mb * h * h * (mw * r2 + ia);
        let a1 = mb * mb * g * r2 * h * h / d1;
        let a2 = mx_r2 * mb * g * h / d2;
        let b1 = r * (mb * h * h + mb * h * r + ix) / d1;
        let b3 = l / (r * (2.0 * (mw + ia / r2) * l * l + iz));
        let b5 = (mx_r2 + mb * h * r) / d2;
        TwipCoefficients {
            a1,
            a2,
            b1,
            b2: b1,
            b3,
            b4: b3,
            b5,
            b6: b5,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::twip::linear::tests::{
        paper_h2_gain, paper_hinf_gain, worst_relative_mismatch, PAPER_H2_EIGS, PAPER_HINF_EIGS,
    };

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs()
    }

    #[test]
    fn table_2_1_gives_the_recorded_coefficients() {
        // docs/twip_model.md, printed to two decimals.
        let c = TwipPhysical::TABLE_2_1.coefficients();
        for (value, printed) in [
            (c.a1, 36.95),
            (c.a2, 148.03),
            (c.b1, 141.81),
            (c.b3, 260.52),
            (c.b5, 469.31),
        ] {
            assert!((value - printed).abs() <= 0.005, "{value} vs {printed}");
        }
        assert_eq!((c.b2, c.b4, c.b6), (c.b1, c.b3, c.b5));
    }

    #[test]
    fn table_2_1_open_loop_poles_are_0_and_pm_12_17() {
        let a = TwipPhysical::TABLE_2_1.coefficients().a_matrix();
        let mut eig: Vec<_> = a.complex_eigenvalues().iter().copied().collect();
        eig.sort_by(|p, q| p.re.total_cmp(&q.re));
        assert!(
            (eig[0].re + 12.17).abs() < 5e-3 && eig[0].im == 0.0,
            "{eig:?}"
        );
        assert!(
            (eig[5].re - 12.17).abs() < 5e-3 && eig[5].im == 0.0,
            "{eig:?}"
        );
        assert!(eig[1..5].iter().all(|z| z.norm() < 1e-9), "{eig:?}");
    }

    #[test]
    fn printed_denominators_agree_with_the_mass_matrix_determinant() {
        // D1 = D2 = R² Δ: the printed a2/b5 denominator equals the a1/b1 one.
        let p = TwipPhysical {
            iy: Some(3e-3),
            ..TwipPhysical::TABLE_2_1
        };
        let c = p.coefficients();
        let mbh = p.mb * p.h;
        // Independent route: solve the upright mass-matrix system by Cramer's rule.
        let (mx, jp, d) = (p.translational_mass(), p.pitch_inertia(), p.delta());
        assert!(rel(c.a1, mbh * mbh * p.g / d) < 1e-13);
        assert!(rel(c.a2, mx * mbh * p.g / d) < 1e-13);
        assert!(rel(c.b1, (jp / p.r + mbh) / d) < 1e-13);
        assert!(rel(c.b5, (mx + mbh / p.r) / d) < 1e-13);
        assert!(rel(c.b3, p.l / p.r / p.yaw_inertia()) < 1e-13);
    }

    #[test]
    fn half_radius_table_reproduces_the_paper_open_loop_poles() {
        // The paper prints {0, 0, −10.9719, 10.9719, 0, 0}.
        let c = TwipPhysical::TABLE_2_1_HALF_RADIUS.coefficients();
        assert!(
            (c.unstable_pole() - 10.9719).abs() < 5e-5,
            "{}",
            c.unstable_pole()
        );
        // And lands within 0.5 % of every coefficient recovered from the gains (docs/twip_model.md).
        let recovered = TwipCoefficients::PAPER_RECOVERED.to_array();
        for (v, r) in c.to_array().iter().zip(recovered) {
            assert!(rel(*v, r) < 5e-3, "{v} vs {r}");
        }
    }

    #[test]
    fn half_radius_table_reproduces_the_paper_closed_loops() {
        let c = TwipPhysical::TABLE_2_1_HALF_RADIUS.coefficients();
        let h2 = c.a_matrix() - c.b_matrix() * paper_h2_gain();
        let hinf = c.a_matrix() - c.b_matrix() * paper_hinf_gain();
        let (w2, winf) = (
            worst_relative_mismatch(&h2, &PAPER_H2_EIGS),
            worst_relative_mismatch(&hinf, &PAPER_HINF_EIGS),
        );
        // H2 to about 3.5 digits; H∞ within 1 % (its gains are printed to 3 digits).
        assert!(w2 < 5e-4, "{w2}");
        assert!(winf < 0.01, "{winf}");
    }

    #[test]
    fn validation_rejects_negative_masses_and_names_the_field() {
        let p = TwipPhysical {
            mb: -0.5,
            ..TwipPhysical::TABLE_2_1
        };
        assert_eq!(
            p.validate("twip.physical").unwrap_err(),
            TwipError::NotPositive {
                field: "twip.physical.mb".into(),
                value: -0.5
            }
        );
        let p = TwipPhysical {
            mw: -0.1,
            ..TwipPhysical::TABLE_2_1
        };
        assert!(matches!(p.validate("twip.physical"),
            Err(TwipError::Negative { field, .. }) if field == "twip.physical.mw"));
        let p = TwipPhysical {
            g: f64::INFINITY,
            ..TwipPhysical::TABLE_2_1
        };
        assert!(p.validate("twip.physical").is_err());
        assert!(TwipPhysical::TABLE_2_1.validate("twip.physical").is_ok());
    }
}
