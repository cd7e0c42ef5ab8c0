//! Real Schur decomposition `A = U T Uᵀ` (T quasi-upper-triangular, U orthogonal) via LAPACK `dgees`.

use super::LinalgError;
use nalgebra::DMatrix;
use num_complex::Complex64;

/// The real Schur form of a square matrix.
#[derive(Debug, Clone)]
pub struct RealSchur {
    /// Quasi-upper-triangular factor T (1×1 and 2×2 diagonal blocks).
    pub t: DMatrix<f64>,
    /// Orthogonal Schur vectors U.
    pub u: DMatrix<f64>,
    /// Eigenvalues in the order of T's diagonal blocks.
    pub eigenvalues: Vec<Complex64>,
}

/// Which eigenvalues an ordered Schur form moves to the leading block.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ordering {
    /// No reordering.
    None,
    /// Eigenvalues with negative real part first (the stable invariant subspace).
    StableFirst,
}

extern "C" fn select_stable(re: *const f64, _im: *const f64) -> i32 {
    // SAFETY: LAPACK passes valid pointers to the real and imaginary parts of one eigenvalue.
    unsafe { (*re < 0.0) as i32 }
}

extern "C" fn select_none(_re: *const f64, _im: *const f64) -> i32 {
    0
}

impl RealSchur {
    /// Computes `A = U T Uᵀ`, optionally reordered (see [`Ordering`]). Returns also how many
    /// eigenvalues were selected (the dimension of the leading invariant subspace).
    pub fn new_ordered(a: &DMatrix<f64>, ordering: Ordering) -> Result<(Self, usize), LinalgError> {
        let n = a.nrows();
        if a.ncols() != n {
            return Err(LinalgError::NotSquare {
                rows: n,
                cols: a.ncols(),
            });
        }
        if a.iter().any(|v| !v.is_finite()) {
            return Err(LinalgError::NotFinite);
        }
        if n == 0 {
            let empty = DMatrix::zeros(0, 0);
            return Ok((
                RealSchur {
                    t: empty.clone(),
                    u: empty,
                    eigenvalues: vec![],
                },
                0,
            ));
        }
        let mut t = a.clone(); // column-major, as LAPACK wants
        let mut u = DMatrix::<f64>::zeros(n, n);
        let mut wr = vec![0.0; n];
        let mut wi = vec![0.0; n];
        let mut sdim = 0i32;
        let mut bwork = vec![0i32; n];
        let mut info = 0i32;
        let (sort, select): (u8, lapack::Select2F64) = match ordering {
            Ordering::None => (b'N', Some(select_none)),
            Ordering::StableFirst => (b'S', Some(select_stable)),
        };
        let ni = n as i32;
        // Workspace query.
        let mut work_query = [0.0f64];
        // SAFETY: all buffers have the sizes dgees documents for an n×n problem.
        unsafe {
            lapack::dgees(
                b'V',
                sort,
                select,
                ni,
                t.as_mut_slice(),
                ni,
                &mut sdim,
                &mut wr,
                &mut wi,
                u.as_mut_slice(),
                ni,
                &mut work_query,
                -1,
                &mut bwork,
                &mut info,
            );
        }
        if info != 0 {
            return Err(LinalgError::Lapack {
                routine: "dgees",
                info,
            });
        }
        let lwork = (work_query[0] as usize).max(3 * n);
        let mut work = vec![0.0; lwork];
        // SAFETY: as above, with the queried workspace.
        unsafe {
            lapack::dgees(
                b'V',
                sort,
                select,
                ni,
                t.as_mut_slice(),
                ni,
                &mut sdim,
                &mut wr,
                &mut wi,
                u.as_mut_slice(),
                ni,
                &mut work,
                lwork as i32,
                &mut bwork,
                &mut info,
            );
        }
        // info = n+2 means reordering failed because eigenvalues were too close (ill-conditioned).
        if info != 0 {
            return Err(LinalgError::Lapack {
                routine: "dgees",
                info,
            });
        }
        let eigenvalues = wr
            .iter()
            .zip(&wi)
            .map(|(&r, &i)| Complex64::new(r, i))
            .collect();
        Ok((RealSchur { t, u, eigenvalues }, sdim as usize))
    }

    /// Computes `A = U T Uᵀ` without reordering.
    pub fn new(a: &DMatrix<f64>) -> Result<Self, LinalgError> {
        Self::new_ordered(a, Ordering::None).map(|(s, _)| s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    #[test]
    fn schur_reconstructs_and_orders() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        for n in [1usize, 2, 5, 12] {
            let a = DMatrix::from_fn(n, n, |_, _| rng.gen_range(-1.0..1.0));
            let (s, k) = RealSchur::new_ordered(&a, Ordering::StableFirst).unwrap();
            let rec = &s.u * &s.t * s.u.transpose();
            assert!((rec - &a).norm() < 1e-12 * n as f64 * a.norm().max(1.0));
            let stable = s.eigenvalues.iter().filter(|e| e.re < 0.0).count();
            assert_eq!(k, stable);
            assert!(s.eigenvalues[..k].iter().all(|e| e.re < 0.0));
            // Orthogonality of U.
            let eye = DMatrix::<f64>::identity(n, n);
            assert!((s.u.transpose() * &s.u - eye).norm() < 1e-12 * n as f64);
        }
    }
}
