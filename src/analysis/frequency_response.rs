//! Frequency response `G(jω) = C (jωI − A)⁻¹ B + D` and its largest singular value σ_max(G(jω)).
//!
//! The resolvent is applied by a complex LU factorisation of `jωI − A` (partial pivoting); σ_max by
//! the complex SVD. `ω = ∞` gives `G(j∞) = D`.

use super::norm::NumericalFailure;
use crate::plant::StateSpace;
use nalgebra::DMatrix;
use num_complex::Complex64;

/// Largest singular value of a complex matrix (0 for an empty matrix).
pub fn sigma_max_complex(g: &DMatrix<Complex64>) -> Result<f64, NumericalFailure> {
    if g.is_empty() {
        return Ok(0.0);
    }
    let svd = nalgebra::SVD::try_new(g.clone(), false, false, f64::EPSILON, 1000)
        .ok_or(NumericalFailure::SingularValues)?;
    Ok(svd.singular_values.iter().copied().fold(0.0, f64::max))
}

/// Largest singular value of a real matrix (0 for an empty matrix).
pub fn sigma_max_real(m: &DMatrix<f64>) -> Result<f64, NumericalFailure> {
    if m.is_empty() {
        return Ok(0.0);
    }
    let svd = nalgebra::SVD::try_new(m.clone(), false, false, f64::EPSILON, 1000)
        .ok_or(NumericalFailure::SingularValues)?;
    Ok(svd.singular_values.iter().copied().fold(0.0, f64::max))
}

/// `G(jω) = C (jωI − A)⁻¹ B + D` for finite ω ≥ 0, or `D` for ω = +∞.
pub fn frequency_response(
    sys: &StateSpace,
    omega: f64,
) -> Result<DMatrix<Complex64>, NumericalFailure> {
    let d = sys.d.map(Complex64::from);
    if omega.is_infinite() || sys.n_states() == 0 || d.is_empty() {
        return Ok(d);
    }
    let n = sys.n_states();
    let resolvent_arg = DMatrix::from_fn(n, n, |i, j| {
        let diag = if i == j {
            Complex64::new(0.0, omega)
        } else {
            Complex64::new(0.0, 0.0)
        };
        diag - sys.a[(i, j)]
    });
    let b = sys.b.map(Complex64::from);
    let x = resolvent_arg
        .lu()
        .solve(&b)
        .ok_or(NumericalFailure::SingularResolvent)?;
    if x.iter().any(|v| !v.re.is_finite() || !v.im.is_finite()) {
        return Err(NumericalFailure::SingularResolvent);
    }
    Ok(sys.c.map(Complex64::from) * x + d)
}

/// `σ_max(G(jω))` (ω = +∞ allowed).
pub fn gain_at(sys: &StateSpace, omega: f64) -> Result<f64, NumericalFailure> {
    let g = frequency_response(sys, omega)?;
    let s = sigma_max_complex(&g)?;
    if s.is_finite() {
        Ok(s)
    } else {
        Err(NumericalFailure::SingularResolvent)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn first_order_response_matches_closed_form() {
        // G(s) = b c / (s + a) + d  →  G(jω) = b c (a − jω) / (a² + ω²) + d.
        let (a, b, c, d) = (2.0, 3.0, -0.5, 0.25);
        let m = |v: f64| DMatrix::from_element(1, 1, v);
        let sys = StateSpace {
            a: m(-a),
            b: m(b),
            c: m(c),
            d: m(d),
        };
        for omega in [0.0, 0.3, 2.0, 1e3] {
            let g = frequency_response(&sys, omega).unwrap()[(0, 0)];
            let want = Complex64::new(a, -omega) * (b * c) / (a * a + omega * omega) + d;
            assert!(
                (g - want).norm() < 1e-14 * want.norm().max(1.0),
                "ω={omega}"
            );
        }
        assert_eq!(gain_at(&sys, f64::INFINITY).unwrap(), 0.25);
    }

    #[test]
    fn sigma_max_of_a_known_matrix() {
        // [[3, 0], [4, 5]]: σ² are the eigenvalues of AᵀA = [[25, 20], [20, 25]] → 45, 5.
        let m = DMatrix::from_row_slice(2, 2, &[3.0, 0.0, 4.0, 5.0]);
        assert!((sigma_max_real(&m).unwrap() - 45f64.sqrt()).abs() < 1e-14 * 7.0);
        let mc = m.map(|v| Complex64::new(0.0, v)); // multiplying by i keeps singular values
        assert!((sigma_max_complex(&mc).unwrap() - 45f64.sqrt()).abs() < 1e-14 * 7.0);
        assert_eq!(sigma_max_real(&DMatrix::zeros(0, 3)).unwrap(), 0.0);
    }
}
