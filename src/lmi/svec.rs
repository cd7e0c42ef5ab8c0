//! The one `svec`/`smat` pair: Clarabel's vectorisation of symmetric matrices.
//!
//! Clarabel's `PSDTriangleConeT(n)` takes the upper triangle column by column, off-diagonal
//! entries scaled by √2, so that the Frobenius inner product is preserved:
//!
//! ```text
//!   svec(M) = [M₁₁, √2 M₁₂, M₂₂, √2 M₁₃, √2 M₂₃, M₃₃, …],      ⟨A, B⟩_F = svec(A) · svec(B)
//! ```
//! For a matrix that is only numerically symmetric the pair (i, j), (j, i) is averaged, exactly as
//! Clarabel's own `mat_to_svec` does: `svec(M)_k = w_ij (M_ij + M_ji)` with `w_ii = 1/2`,
//! `w_ij = 1/√2`. The compiler in [`super::compile`] walks the same [`svec_layout`], so the
//! ordering and scaling live here only.

use nalgebra::DMatrix;
use std::f64::consts::FRAC_1_SQRT_2;

/// Length of `svec` of an `n × n` matrix: `n (n + 1) / 2`.
pub fn triangle_len(n: usize) -> usize {
    n * (n + 1) / 2
}

/// Position of upper-triangle entry `(row, col)`, `row ≤ col`, in the column-by-column order:
/// `col (col + 1) / 2 + row`.
pub fn triangle_index(row: usize, col: usize) -> usize {
    debug_assert!(row <= col);
    col * (col + 1) / 2 + row
}

/// One slot of `svec`: entries `(row, col)` and `(col, row)` are combined with `weight`
/// (`1/2` on the diagonal, `1/√2` off it) into `svec_k = weight (M_row,col + M_col,row)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SvecSlot {
    pub row: usize,
    pub col: usize,
    pub weight: f64,
}

/// The slots of `svec` for an `n × n` matrix, in Clarabel's order.
pub fn svec_layout(n: usize) -> impl Iterator<Item = SvecSlot> {
    (0..n).flat_map(|col| {
        (0..=col).map(move |row| SvecSlot {
            row,
            col,
            weight: if row == col { 0.5 } else { FRAC_1_SQRT_2 },
        })
    })
}

/// `svec(M)` for a square `M` (symmetrised as described in the module docs).
///
/// Panics if `M` is not square (a programming error: callers build the matrices).
#[cfg(test)]
pub fn svec(m: &DMatrix<f64>) -> Vec<f64> {
    assert_eq!(m.nrows(), m.ncols(), "svec needs a square matrix");
    svec_layout(m.nrows())
        .map(|s| s.weight * (m[(s.row, s.col)] + m[(s.col, s.row)]))
        .collect()
}

/// `smat(v)`, the inverse of [`svec`]: the symmetric `n × n` matrix with `svec(smat(v)) = v`.
/// Returns `None` if `v.len()` is not a triangular number.
pub fn smat(v: &[f64]) -> Option<DMatrix<f64>> {
    let n = side_of_triangle(v.len())?;
    let mut m = DMatrix::zeros(n, n);
    for (s, &value) in svec_layout(n).zip(v) {
        // svec_k = 2 w M_ij  ⇒  M_ij = svec_k / (2 w)
        let entry = value / (2.0 * s.weight);
        m[(s.row, s.col)] = entry;
        m[(s.col, s.row)] = entry;
    }
    Some(m)
}

/// `n` with `n (n + 1) / 2 = len`, if there is one.
pub fn side_of_triangle(len: usize) -> Option<usize> {
    let n = (((8 * len + 1) as f64).sqrt() as usize).saturating_sub(1) / 2;
    (n.saturating_sub(1)..=n + 1).find(|&k| triangle_len(k) == len)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn random_symmetric(n: usize, rng: &mut ChaCha8Rng) -> DMatrix<f64> {
        let g = DMatrix::from_fn(n, n, |_, _| rng.gen_range(-1.0..1.0));
        (&g + g.transpose()) * 0.5
    }

    #[test]
    fn layout_matches_clarabel_order_for_three_by_three() {
        // Clarabel docs: [M11, √2 M12, M22, √2 M13, √2 M23, M33].
        let m = DMatrix::from_row_slice(3, 3, &[1.0, 2.0, 4.0, 2.0, 3.0, 5.0, 4.0, 5.0, 6.0]);
        let r2 = 2f64.sqrt();
        let expected = [1.0, r2 * 2.0, 3.0, r2 * 4.0, r2 * 5.0, 6.0];
        let v = svec(&m);
        for (a, b) in v.iter().zip(expected) {
            assert!((a - b).abs() < 1e-15);
        }
        assert_eq!(triangle_index(1, 2), 4);
    }

    #[test]
    fn round_trip_and_inner_product_for_sizes_one_to_twenty() {
        let mut rng = ChaCha8Rng::seed_from_u64(20240611);
        for n in 1..=20 {
            let a = random_symmetric(n, &mut rng);
            let b = random_symmetric(n, &mut rng);
            let va = svec(&a);
            assert_eq!(va.len(), triangle_len(n));
            assert_eq!(side_of_triangle(va.len()), Some(n));
            let back = smat(&va).unwrap();
            let scale = a.amax().max(1.0);
            assert!((&back - &a).amax() <= 4.0 * f64::EPSILON * scale, "n = {n}");
            // ⟨A, B⟩_F = trace(A B) computed independently of svec.
            let frob = (&a * &b).trace();
            let dot: f64 = va.iter().zip(svec(&b)).map(|(x, y)| x * y).sum();
            let tol = 1e-13 * (n * n) as f64;
            assert!((frob - dot).abs() <= tol, "n = {n}: {frob} vs {dot}");
        }
    }

    #[test]
    fn smat_rejects_non_triangular_lengths() {
        assert!(smat(&[1.0, 2.0]).is_none());
        assert_eq!(side_of_triangle(0), Some(0));
        assert_eq!(side_of_triangle(7), None);
    }
}
