//! Test problems with known answers, shared by unit tests, integration tests and benches.

use super::Plant;
use nalgebra::DMatrix;

/// The scalar plant `x' = a x + w + b u`, `z = [x; u]` (`B1 = 1`, `C1 = [1; 0]`, `D12 = [0; 1]`).
///
/// Known answers (derivations in the tests that use them):
/// * LQR / H2: `P = (a + √(a² + b²)) / b²`, `K = b P`, optimal `‖T‖₂ = √P`.
/// * H∞ state feedback (b = 1): `γ* = 1` for `a ≥ 0` (not attained, K → ∞) and
///   `γ* = 1/√(1 + a²)` for `a < 0`.
pub fn scalar_plant(a: f64, b: f64) -> Plant {
    Plant::new(
        DMatrix::from_element(1, 1, a),
        DMatrix::from_element(1, 1, 1.0),
        DMatrix::from_element(1, 1, b),
        DMatrix::from_column_slice(2, 1, &[1.0, 0.0]),
        None,
        DMatrix::from_column_slice(2, 1, &[0.0, 1.0]),
    )
    .expect("consistent dimensions")
}

/// `ωn² / (s² + 2ζωn s + ωn²)` in controllable canonical form. Known answers:
/// `‖G‖∞ = 1/(2ζ√(1−ζ²))` for ζ < 1/√2 (else 1, at ω = 0) and `‖G‖₂ = √(ωn/(4ζ))`.
pub fn second_order(zeta: f64, wn: f64) -> super::StateSpace {
    super::StateSpace {
        a: DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -wn * wn, -2.0 * zeta * wn]),
        b: DMatrix::from_row_slice(2, 1, &[0.0, 1.0]),
        c: DMatrix::from_row_slice(1, 2, &[wn * wn, 0.0]),
        d: DMatrix::zeros(1, 1),
    }
}

/// The double integrator `x1' = x2, x2' = u + w`, `z = [x1; u]`. Known answers: the LQR / H2
/// gain `K = [1, √2]` (CARE by hand: `P = [[√2, 1], [1, √2]]`, `K = B2ᵀP`), and the H∞ infimum
/// γ* = 1, approached only as ‖K‖ → ∞ (at ω → 0 the loop shuts out w only with infinite gain).
pub fn double_integrator() -> Plant {
    Plant::new(
        DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]),
        DMatrix::from_row_slice(2, 1, &[0.0, 1.0]),
        DMatrix::from_row_slice(2, 1, &[0.0, 1.0]),
        DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, 0.0]),
        None,
        DMatrix::from_row_slice(2, 1, &[0.0, 1.0]),
    )
    .expect("consistent dimensions")
}

/// Two decoupled channels with the second state unweighted: `x1' = −x1 + w1 + u1`,
/// `x2' = a2 x2 + w2 + 2 u2`, `z = [x1; u1; u2]`. Known answer (H∞ state feedback, a2 > 0):
/// the first channel alone has `γ₁* = 1/√2` (the scalar plant); the second,
/// `|u2/w2| = K/(jω + 2K − a2)`, has infimum `1/2` (as K → ∞); so `γ* = 1/√2`. The outputs
/// that u cannot reach (`x1`) do not see `x2`, so the dual bound's repair needs the general
/// lift of `synth::dual_bound` (it exists for a2 > 0, not for a2 < 0).
pub fn unweighted_state_plant(a2: f64) -> Plant {
    Plant::new(
        DMatrix::from_row_slice(2, 2, &[-1.0, 0.0, 0.0, a2]),
        DMatrix::identity(2, 2),
        DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, 2.0]),
        DMatrix::from_row_slice(3, 2, &[1.0, 0.0, 0.0, 0.0, 0.0, 0.0]),
        None,
        DMatrix::from_row_slice(3, 2, &[0.0, 0.0, 1.0, 0.0, 0.0, 1.0]),
    )
    .expect("consistent dimensions")
}
