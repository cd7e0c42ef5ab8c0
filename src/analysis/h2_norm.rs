//! H2 norm of `G(s) = C (sI − A)⁻¹ B + D` by the controllability Gramian:
//!
//! ```text
//!   ‖G‖₂ = √trace(C P Cᵀ),    A P + P Aᵀ + B Bᵀ = 0,
//! ```
//! finite only when A is stable (strictly, see [`super::eigen`]) and `D = 0`; otherwise
//! +∞ with the reason (`unstable` ≻ `marginal` ≻ `feedthrough` when several apply).

use super::eigen::{Spectrum, Stability};
use super::norm::{InfiniteReason, Norm, NumericalFailure};
use crate::linalg::lyapunov::solve_lyapunov;
use crate::plant::StateSpace;

/// `‖G‖₂`, classifying the stability of A itself.
pub fn h2_norm(sys: &StateSpace) -> Norm {
    match Spectrum::of(&sys.a) {
        Ok(spectrum) => h2_norm_with_stability(sys, spectrum.stability),
        Err(_) => Norm::Failed(NumericalFailure::Eigenvalues),
    }
}

/// `‖G‖₂` when the stability class of A is already known.
pub fn h2_norm_with_stability(sys: &StateSpace, stability: Stability) -> Norm {
    match stability {
        Stability::Unstable => return Norm::Infinite(InfiniteReason::Unstable),
        Stability::Marginal => return Norm::Infinite(InfiniteReason::Marginal),
        Stability::Stable => {}
    }
    if sys.d.iter().any(|&v| v != 0.0) {
        return Norm::Infinite(InfiniteReason::Feedthrough);
    }
    let bbt = &sys.b * sys.b.transpose();
    let p = match solve_lyapunov(&sys.a, &bbt) {
        Ok(p) => p,
        Err(_) => return Norm::Failed(NumericalFailure::Lyapunov),
    };
    let trace = (&sys.c * p * sys.c.transpose()).trace();
    if !trace.is_finite() {
        return Norm::Failed(NumericalFailure::Lyapunov);
    }
    // P ⪰ 0 in exact arithmetic; a tiny negative trace is round-off around zero.
    Norm::Finite(trace.max(0.0).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;
    use rand::{Rng, SeedableRng};

    fn scalar(v: f64) -> DMatrix<f64> {
        DMatrix::from_element(1, 1, v)
    }

    use crate::plant::examples::second_order;

    #[test]
    fn first_order_closed_form() {
        // b c / (s + a): ‖G‖₂ = |bc| / √(2a).
        for (a, b, c) in [(1.0, 1.0, 1.0), (0.01, 3.0, -2.0), (250.0, -0.1, 7.0)] {
            let sys = StateSpace {
                a: scalar(-a),
                b: scalar(b),
                c: scalar(c),
                d: scalar(0.0),
            };
            let want = (b * c).abs() / (2.0 * a).sqrt();
            let got = h2_norm(&sys).value().unwrap();
            assert!((got - want).abs() <= 1e-12 * want, "a={a}: {got} vs {want}");
        }
    }

    #[test]
    fn second_order_closed_form() {
        // ‖ωn²/(s² + 2ζωn s + ωn²)‖₂² = ωn / (4ζ).
        for (zeta, wn) in [(0.5f64, 1.0f64), (1e-3, 10.0), (2.0, 0.3), (0.05, 300.0)] {
            let want = (wn / (4.0 * zeta)).sqrt();
            let got = h2_norm(&second_order(zeta, wn)).value().unwrap();
            assert!(
                (got - want).abs() <= 1e-10 * want,
                "ζ={zeta}: {got} vs {want}"
            );
        }
    }

    #[test]
    fn random_mimo_agrees_with_observability_gramian() {
        // Independent route: ‖G‖₂² = trace(Bᵀ Q B),  Aᵀ Q + Q A + Cᵀ C = 0.
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2024);
        for n in 2..=12 {
            let (nw, nz) = (rng.gen_range(1..4), rng.gen_range(1..4));
            let m = DMatrix::from_fn(n, n, |_, _| rng.gen_range(-1.0..1.0));
            let alpha = m
                .complex_eigenvalues()
                .iter()
                .map(|e| e.re)
                .fold(f64::MIN, f64::max);
            let a = &m - DMatrix::identity(n, n) * (alpha + rng.gen_range(0.05..1.0));
            let b = DMatrix::from_fn(n, nw, |_, _| rng.gen_range(-1.0..1.0));
            let c = DMatrix::from_fn(nz, n, |_, _| rng.gen_range(-1.0..1.0));
            let q = solve_lyapunov(&a.transpose(), &(c.transpose() * &c)).unwrap();
            let want = (b.transpose() * q * &b).trace().sqrt();
            let sys = StateSpace {
                a,
                b,
                c,
                d: DMatrix::zeros(nz, nw),
            };
            let got = h2_norm(&sys).value().unwrap();
            assert!((got - want).abs() <= 1e-8 * want, "n={n}: {got} vs {want}");
        }
    }

    #[test]
    fn unstable_marginal_and_feedthrough_are_infinite() {
        let unstable = StateSpace {
            a: scalar(0.5),
            b: scalar(1.0),
            c: scalar(1.0),
            d: scalar(0.0),
        };
        assert_eq!(h2_norm(&unstable), Norm::Infinite(InfiniteReason::Unstable));
        let integrator = StateSpace {
            a: scalar(0.0),
            b: scalar(1.0),
            c: scalar(1.0),
            d: scalar(0.0),
        };
        assert_eq!(
            h2_norm(&integrator),
            Norm::Infinite(InfiniteReason::Marginal)
        );
        assert_eq!(
            h2_norm(&second_order(0.0, 2.0)),
            Norm::Infinite(InfiniteReason::Marginal)
        );
        let direct = StateSpace {
            a: scalar(-1.0),
            b: scalar(1.0),
            c: scalar(1.0),
            d: scalar(1e-3),
        };
        assert_eq!(
            h2_norm(&direct),
            Norm::Infinite(InfiniteReason::Feedthrough)
        );
        // Instability outranks feedthrough.
        let both = StateSpace {
            d: scalar(1.0),
            ..unstable
        };
        assert_eq!(h2_norm(&both), Norm::Infinite(InfiniteReason::Unstable));
    }

    #[test]
    fn empty_systems_have_zero_norm() {
        let none = StateSpace {
            a: DMatrix::zeros(0, 0),
            b: DMatrix::zeros(0, 2),
            c: DMatrix::zeros(3, 0),
            d: DMatrix::zeros(3, 2),
        };
        assert_eq!(h2_norm(&none), Norm::Finite(0.0));
        let no_input = StateSpace {
            a: scalar(-1.0),
            b: DMatrix::zeros(1, 0),
            c: scalar(1.0),
            d: DMatrix::zeros(1, 0),
        };
        assert_eq!(h2_norm(&no_input), Norm::Finite(0.0));
    }
}
