//! Matrices as JSON arrays of rows (the contract of docs/contracts.md#json-output for `K`, `X`, ...).

use nalgebra::DMatrix;
use serde::Serializer;

/// The rows of a matrix as vectors.
pub fn to_rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    m.row_iter().map(|r| r.iter().copied().collect()).collect()
}

/// `serialize_with` helper for an optional matrix (`null` when absent).
pub fn serialize_optional_rows<S: Serializer>(
    m: &Option<DMatrix<f64>>,
    s: S,
) -> Result<S::Ok, S::Error> {
    serde::Serialize::serialize(&m.as_ref().map(to_rows), s)
}

/// The symmetric square root `M^{1/2}` and its inverse of a symmetric positive definite matrix,
/// by the symmetric eigendecomposition; `None` when M is not numerically positive definite.
pub fn spd_sqrt_and_inverse(m: &DMatrix<f64>) -> Option<(DMatrix<f64>, DMatrix<f64>)> {
    let sym = (m + m.transpose()) * 0.5;
    let eig = sym.symmetric_eigen();
    if eig
        .eigenvalues
        .iter()
        .any(|&l| !(l > 0.0) || !l.is_finite())
    {
        return None;
    }
    let q = &eig.eigenvectors;
    let root = eig.eigenvalues.map(f64::sqrt);
    let sqrt = q * DMatrix::from_diagonal(&root) * q.transpose();
    let inv = q * DMatrix::from_diagonal(&root.map(|r| 1.0 / r)) * q.transpose();
    Some((sqrt, inv))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_and_square_root() {
        let m = DMatrix::from_row_slice(2, 2, &[4.0, 1.0, 1.0, 3.0]);
        assert_eq!(to_rows(&m), vec![vec![4.0, 1.0], vec![1.0, 3.0]]);
        let (s, si) = spd_sqrt_and_inverse(&m).unwrap();
        assert!((&s * &s - &m).norm() < 1e-14);
        assert!((&s * &si - DMatrix::identity(2, 2)).norm() < 1e-14);
        assert!(
            spd_sqrt_and_inverse(&DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 1.0])).is_none()
        );
    }
}
