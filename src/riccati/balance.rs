//! Symplectic balancing of a Hamiltonian matrix by a diagonal change of state coordinates.
//!
//! With `x = D x̃` (D diagonal, entries powers of two so the scaling is exact), the Riccati data
//! transform as `F̃ = D⁻¹ F D`, `G̃ = D⁻¹ G D⁻¹`, `Q̃ = D Q D`, and the solution as
//! `P = D⁻¹ P̃ D⁻¹`. On the Hamiltonian this is the similarity `T⁻¹ H T`, `T = diag(D, D⁻¹)`,
//! which keeps the Hamiltonian structure (Benner, "Symplectic balancing of Hamiltonian
//! matrices", SIAM J. Sci. Comput. 22, 2001). D is the structure-preserving compromise
//! `d_i = 2^round((log₂ s_i − log₂ s_{n+i}) / 2)` between the two scale factors `s_i`, `s_{n+i}`
//! that LAPACK `dgebal` (scaling only) picks for `|H|` with its diagonal removed.

use crate::linalg::LinalgError;
use nalgebra::{DMatrix, DVector};

/// The diagonal of D for the Hamiltonian `h` (2n×2n). Returns all ones when `dgebal` would not
/// scale.
pub fn symplectic_scaling(h: &DMatrix<f64>) -> Result<DVector<f64>, LinalgError> {
    let m = h.nrows();
    if h.ncols() != m || !m.is_multiple_of(2) {
        return Err(LinalgError::Dimension {
            what: "Hamiltonian must be 2n x 2n",
        });
    }
    let n = m / 2;
    let mut abs = h.abs();
    abs.fill_diagonal(0.0);
    let mut scale = vec![1.0; m];
    let (mut ilo, mut ihi, mut info) = (0i32, 0i32, 0i32);
    // SAFETY: `abs` is m×m column-major with leading dimension m; `scale` has length m.
    unsafe {
        lapack::dgebal(
            b'S',
            m as i32,
            abs.as_mut_slice(),
            m as i32,
            &mut ilo,
            &mut ihi,
            &mut scale,
            &mut info,
        );
    }
    if info != 0 {
        return Err(LinalgError::Lapack {
            routine: "dgebal",
            info,
        });
    }
    Ok(DVector::from_fn(n, |i, _| {
        let exponent = ((scale[i].log2() - scale[n + i].log2()) / 2.0).round();
        exponent.exp2()
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn badly_scaled_state_gets_scaled_by_a_power_of_two() {
        // F0 = [[0,1],[1,0]], G0 = Q0 = I seen in coordinates x = D x̃, D = diag(2^20, 1):
        // F = D F0 D⁻¹, G = D G0 D, Q = D⁻¹ Q0 D⁻¹. Balancing must recover D up to a common
        // factor (d1/d2 = 2^20), in exact powers of two.
        let s = 2f64.powi(20);
        let n = 2;
        let f = DMatrix::from_row_slice(2, 2, &[0.0, s, 1.0 / s, 0.0]);
        let g = DMatrix::from_row_slice(2, 2, &[s * s, 0.0, 0.0, 1.0]);
        let q = DMatrix::from_row_slice(2, 2, &[1.0 / (s * s), 0.0, 0.0, 1.0]);
        let mut h = DMatrix::zeros(2 * n, 2 * n);
        h.view_mut((0, 0), (n, n)).copy_from(&f);
        h.view_mut((0, n), (n, n)).copy_from(&(-&g));
        h.view_mut((n, 0), (n, n)).copy_from(&(-&q));
        h.view_mut((n, n), (n, n)).copy_from(&(-f.transpose()));
        let d = symplectic_scaling(&h).unwrap();
        let ratio = d[0] / d[1];
        assert_eq!(ratio, s, "d = {d:?}");
        assert!(d.iter().all(|v| v.log2().fract() == 0.0));
    }
}
