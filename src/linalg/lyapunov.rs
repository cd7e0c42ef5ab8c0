//! Continuous Sylvester and Lyapunov equations by Bartels–Stewart (Schur forms + LAPACK `dtrsyl`).
//!
//! * Sylvester: `A X + X B = C`.
//! * Lyapunov:  `A X + X Aᵀ + Q = 0` (the controllability form; pass `Aᵀ` for the observability form
//!   `Aᵀ X + X A + Q = 0`). The solution is symmetrised on return.

use super::schur::RealSchur;
use super::LinalgError;
use nalgebra::DMatrix;

/// Solves `A X + X B = C` for X (A: m×m, B: n×n, C: m×n).
pub fn solve_sylvester(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    c: &DMatrix<f64>,
) -> Result<DMatrix<f64>, LinalgError> {
    let (m, n) = (a.nrows(), b.nrows());
    if c.nrows() != m || c.ncols() != n {
        return Err(LinalgError::Dimension {
            what: "C must be rows(A) x rows(B)",
        });
    }
    if c.iter().any(|v| !v.is_finite()) {
        return Err(LinalgError::NotFinite);
    }
    if m == 0 || n == 0 {
        return Ok(DMatrix::zeros(m, n));
    }
    let sa = RealSchur::new(a)?;
    let sb = RealSchur::new(b)?;
    // With A = Ua Ta Uaᵀ, B = Ub Tb Ubᵀ: Ta Y + Y Tb = Uaᵀ C Ub, X = Ua Y Ubᵀ.
    let mut y = sa.u.transpose() * c * &sb.u;
    let mut scale = [1.0f64];
    let mut info = 0;
    // SAFETY: Ta is m×m, Tb n×n, Y m×n, all column-major with leading dimensions as passed.
    unsafe {
        lapack::dtrsyl(
            b'N',
            b'N',
            &[1],
            m as i32,
            n as i32,
            sa.t.as_slice(),
            m as i32,
            sb.t.as_slice(),
            n as i32,
            y.as_mut_slice(),
            m as i32,
            &mut scale,
            &mut info,
        );
    }
    if info < 0 {
        return Err(LinalgError::Lapack {
            routine: "dtrsyl",
            info,
        });
    }
    // info = 1: A and -B have close eigenvalues; LAPACK perturbed them. Treat as singular.
    if info == 1 || scale[0] == 0.0 {
        return Err(LinalgError::Singular { scale: scale[0] });
    }
    y /= scale[0];
    Ok(&sa.u * y * sb.u.transpose())
}

/// Solves `A X + X Aᵀ + Q = 0`. For a stable A and Q ⪰ 0 the solution is X ⪰ 0.
pub fn solve_lyapunov(a: &DMatrix<f64>, q: &DMatrix<f64>) -> Result<DMatrix<f64>, LinalgError> {
    let n = a.nrows();
    if a.ncols() != n {
        return Err(LinalgError::NotSquare {
            rows: n,
            cols: a.ncols(),
        });
    }
    if q.nrows() != n || q.ncols() != n {
        return Err(LinalgError::Dimension {
            what: "Q must be the size of A",
        });
    }
    let x = solve_sylvester(a, &a.transpose(), &(-q))?;
    Ok((&x + x.transpose()) * 0.5)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    fn random(rng: &mut impl Rng, r: usize, c: usize) -> DMatrix<f64> {
        DMatrix::from_fn(r, c, |_, _| rng.gen_range(-1.0..1.0))
    }

    #[test]
    fn scalar_lyapunov_closed_form() {
        // 2 a x + q = 0 → x = -q / (2a).
        let x = solve_lyapunov(
            &DMatrix::from_element(1, 1, -3.0),
            &DMatrix::from_element(1, 1, 2.0),
        )
        .unwrap();
        assert!((x[(0, 0)] - 1.0 / 3.0).abs() < 1e-15);
    }

    #[test]
    fn lyapunov_residual_small_and_matches_kronecker() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        for n in [2usize, 4, 7, 15] {
            // Stable A: shift a random matrix left of its spectral abscissa.
            let m = random(&mut rng, n, n);
            let shift = m
                .complex_eigenvalues()
                .iter()
                .map(|e| e.re)
                .fold(f64::MIN, f64::max);
            let a = &m - DMatrix::identity(n, n) * (shift + 0.5);
            let b = random(&mut rng, n, 2);
            let q = &b * b.transpose();
            let x = solve_lyapunov(&a, &q).unwrap();
            let res = &a * &x + &x * a.transpose() + &q;
            let tol = 1e-12 * (n as f64) * (a.norm() * x.norm() + q.norm());
            assert!(res.norm() < tol, "n={n}: residual {}", res.norm());
            // Independent check: (I⊗A + A⊗I) vec X = -vec Q.
            let eye = DMatrix::<f64>::identity(n, n);
            let kron = eye.kronecker(&a) + a.kronecker(&eye);
            let vq = DMatrix::from_column_slice(n * n, 1, (-&q).as_slice());
            let vx = kron.lu().solve(&vq).unwrap();
            let xk = DMatrix::from_column_slice(n, n, vx.as_slice());
            assert!((xk - &x).norm() < 1e-9 * x.norm().max(1.0));
        }
    }

    #[test]
    fn sylvester_with_rectangular_c() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let a = random(&mut rng, 3, 3) + DMatrix::identity(3, 3) * 4.0;
        let b = random(&mut rng, 5, 5) + DMatrix::identity(5, 5) * 4.0;
        let c = random(&mut rng, 3, 5);
        let x = solve_sylvester(&a, &b, &c).unwrap();
        assert!((&a * &x + &x * &b - &c).norm() < 1e-12 * 10.0);
    }

    #[test]
    fn singular_equation_is_an_error() {
        // A with eigenvalue 0: A X + X Aᵀ is singular.
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]);
        let q = DMatrix::identity(2, 2);
        assert!(solve_lyapunov(&a, &q).is_err());
    }
}
