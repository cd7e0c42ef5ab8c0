//! Recentred state coordinates for the SDPs.
//!
//! Near the optimal γ the Lyapunov matrix X of an H∞ design turns nearly singular (the optimal
//! gains grow without bound), and an interior-point solver loses accuracy. The closed-loop norms
//! are invariant under a change of state coordinates `x̃ = T x`, under which
//! `X̃ = T X Tᵀ`, `Ỹ = Y Tᵀ` (since `F̃ = F T⁻¹`), and the plant becomes
//! `(T A T⁻¹, T B1, T B2, C1 T⁻¹, D11, D12)`. Choosing `T = X₀^{-1/2}` at the last verified
//! solution `X₀` makes `X̃₀ = I`: the next SDP, at a slightly smaller γ, sees a well-conditioned
//! starting geometry, and its strictness margin `X̃ ⪰ εI` becomes the relative margin `X ⪰ ε X₀`.
//! Certificates are always mapped back and checked in the original coordinates.
//!
//! The first SDPs run in the plant's own coordinates; when they fail there, the run switches to
//! [`Coordinates::balanced`]: a diagonal power-of-two scaling that balances the plant data
//! ([`crate::plant::balance`]).

use crate::linalg::rows::spd_sqrt_and_inverse;
use crate::plant::balance::{balancing_scaling, ScalingPattern};
use crate::plant::{Plant, UncertainPlant};
use nalgebra::{DMatrix, DVector};

/// Least factor by which balancing must shrink the plant data (`‖[A B; C 0]‖_F` of the
/// magnitudes) for [`Coordinates::balanced`] to offer it. The SDPs switch to balanced coordinates
/// only after failing in the plant's own (see `Run::adopt_balanced_coordinates`), and a failure
/// there is not always one of scaling: on the TWIP boxes near their limit (balancing gain 12–16)
/// the robust H2 retry in balanced coordinates kept adding vertices for minutes where the plant's
/// own coordinates end in a clear verdict within seconds. The badly scaled COMPleib plants it
/// rescues have gains of 25 (CM2) to 12,000 (AC10).
pub const MIN_BALANCING_GAIN: f64 = 20.0;

/// Least balancing gain at which the H∞ SDPs run in balanced coordinates: the margin SDPs are
/// posed there from the start (the TWIP, gain 12–16: in its own coordinates B2 ≈ 650 against
/// D12 = I, and the repaired dual bound loses ~1 % to that imbalance; balanced, the solves end
/// "solved" and the bound is tight).
pub const HINF_MIN_BALANCING_GAIN: f64 = 2.0;

/// A state transformation `x̃ = T x` with its inverse.
#[derive(Debug, Clone, PartialEq)]
pub struct Coordinates {
    pub t: DMatrix<f64>,
    pub t_inv: DMatrix<f64>,
}

impl Coordinates {
    /// The original coordinates (T = I).
    pub fn identity(n: usize) -> Self {
        Coordinates {
            t: DMatrix::identity(n, n),
            t_inv: DMatrix::identity(n, n),
        }
    }

    /// The balancing diagonal scaling `T = diag(t)` of the box's data: the nominal plant's
    /// magnitudes plus each parameter direction's, weighted by the larger end of its interval;
    /// `None` unless it shrinks `‖[A B; C 0]‖_F` of those magnitudes by at least
    /// [`MIN_BALANCING_GAIN`].
    pub fn balanced(plant: &UncertainPlant) -> Option<Self> {
        Self::balanced_with(plant, MIN_BALANCING_GAIN)
    }

    /// [`Coordinates::balanced`] with another threshold on the balancing gain (`None` unless
    /// balancing shrinks the data's norm by at least `min_gain`).
    pub fn balanced_with(plant: &UncertainPlant, min_gain: f64) -> Option<Self> {
        let mut pattern = ScalingPattern::of(&plant.nominal);
        for p in &plant.parameters {
            let d = &p.direction;
            let b = match (&d.b1, &d.b2) {
                (None, None) => None,
                (b1, b2) => {
                    let b1 = b1.clone().unwrap_or_else(|| plant.nominal.b1.map(|_| 0.0));
                    let b2 = b2.clone().unwrap_or_else(|| plant.nominal.b2.map(|_| 0.0));
                    Some(nalgebra::stack![b1, b2])
                }
            };
            pattern.add(p.lo.abs().max(p.hi.abs()), d.a.as_ref(), b, d.c1.as_ref());
        }
        let t = balancing_scaling(&pattern);
        let ones = DVector::from_element(t.len(), 1.0);
        if pattern.scaled_norm(&ones) < min_gain * pattern.scaled_norm(&t) {
            return None;
        }
        Some(Coordinates {
            t: DMatrix::from_diagonal(&t),
            t_inv: DMatrix::from_diagonal(&t.map(|v| 1.0 / v)),
        })
    }

    /// `T = X^{-1/2}` so that X itself becomes the identity; `None` if X is not positive definite.
    pub fn centered_at(x: &DMatrix<f64>) -> Option<Self> {
        let (sqrt, inv_sqrt) = spd_sqrt_and_inverse(x)?;
        Some(Coordinates {
            t: inv_sqrt,
            t_inv: sqrt,
        })
    }

    /// `T = P^{1/2}` so that the quadratic form `xᵀ P x` becomes `x̃ᵀ x̃` (`P̃ = T⁻ᵀ P T⁻¹ = I`);
    /// `None` if P is not positive definite.
    pub fn whitening(p: &DMatrix<f64>) -> Option<Self> {
        let (sqrt, inv_sqrt) = spd_sqrt_and_inverse(p)?;
        Some(Coordinates {
            t: sqrt,
            t_inv: inv_sqrt,
        })
    }

    /// A quadratic form `P̃` in these coordinates mapped back: `P = Tᵀ P̃ T`.
    pub fn form_to_original(&self, p_t: &DMatrix<f64>) -> DMatrix<f64> {
        let p = self.t.transpose() * p_t * &self.t;
        (&p + p.transpose()) * 0.5
    }

    /// The plant in these coordinates.
    pub fn plant(&self, p: &Plant) -> Plant {
        p.in_coordinates(&self.t, &self.t_inv)
    }

    /// `(X, Y)` in the original coordinates from `(X̃, Ỹ)`: `X = T⁻¹ X̃ T⁻ᵀ`, `Y = Ỹ T⁻ᵀ`.
    pub fn to_original(
        &self,
        x_t: &DMatrix<f64>,
        y_t: &DMatrix<f64>,
    ) -> (DMatrix<f64>, DMatrix<f64>) {
        let x = &self.t_inv * x_t * self.t_inv.transpose();
        let x = (&x + x.transpose()) * 0.5;
        (x, y_t * self.t_inv.transpose())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// `R Rᵀ + 0.1 I` with R uniform in [−1, 1]: symmetric positive definite.
    fn random_spd(rng: &mut impl Rng, n: usize) -> DMatrix<f64> {
        let r = DMatrix::from_fn(n, n, |_, _| rng.gen_range(-1.0..1.0));
        &r * r.transpose() + DMatrix::identity(n, n) * 0.1
    }

    #[test]
    fn whitening_makes_the_form_the_identity() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let n = 5;
        let p0 = random_spd(&mut rng, n);
        let c = Coordinates::whitening(&p0).unwrap();
        let p_t = c.t_inv.transpose() * &p0 * &c.t_inv;
        let tol = 1e2 * n as f64 * f64::EPSILON * p0.norm();
        assert!((&p_t - DMatrix::identity(n, n)).norm() < tol);
        assert!((c.form_to_original(&p_t) - &p0).norm() < tol * p0.norm());
        // x'Px = x~'x~ for x~ = T x.
        let x = DMatrix::from_fn(n, 1, |_, _| rng.gen_range(-1.0..1.0));
        let xt = &c.t * &x;
        assert!(((x.transpose() * &p0 * &x)[0] - xt.norm_squared()).abs() < tol * x.norm_squared());
    }

    #[test]
    fn recentered_gain_maps_back_exactly() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
        let n = 4;
        let x0 = random_spd(&mut rng, n);
        let c = Coordinates::centered_at(&x0).unwrap();
        // X0 becomes the identity.
        let x_t = &c.t * &x0 * c.t.transpose();
        assert!((x_t - DMatrix::identity(n, n)).norm() < 1e-12);
        // A gain F̃ = Ỹ X̃⁻¹ in the new coordinates is F = F̃ T = Y X⁻¹ in the old ones.
        let y_t = DMatrix::from_fn(2, n, |_, _| rng.gen_range(-1.0..1.0));
        let x_t = DMatrix::identity(n, n) * 2.0;
        let (x, y) = c.to_original(&x_t, &y_t);
        let f = &y * x.clone().try_inverse().unwrap();
        let f_t = &y_t * x_t.try_inverse().unwrap();
        assert!((f - f_t * &c.t).norm() < 1e-10);
    }
}
