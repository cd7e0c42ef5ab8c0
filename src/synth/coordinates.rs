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

use crate::linalg::rows::spd_sqrt_and_inverse;
use crate::plant::Plant;
use nalgebra::DMatrix;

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

    /// `T = X^{-1/2}` so that X itself becomes the identity; `None` if X is not positive definite.
    pub fn centred_at(x: &DMatrix<f64>) -> Option<Self> {
        let (sqrt, inv_sqrt) = spd_sqrt_and_inverse(x)?;
        Some(Coordinates {
            t: inv_sqrt,
            t_inv: sqrt,
        })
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

    #[test]
    fn recentred_gain_maps_back_exactly() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
        let n = 4;
        let r = DMatrix::from_fn(n, n, |_, _| rng.gen_range(-1.0..1.0));
        let x0 = &r * r.transpose() + DMatrix::identity(n, n) * 0.1;
        let c = Coordinates::centred_at(&x0).unwrap();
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
