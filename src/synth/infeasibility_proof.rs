//! An independent check of a claim that a set of plants is *not* quadratically stabilisable,
//! from the dual (Farkas) certificate of the stabilisability SDP, in rounding-aware arithmetic.
//!
//! With `L_i(X, Y) = M_i X + X M_iᵀ + B_i Y + Yᵀ B_iᵀ`, `M_i = A_i + αI`, take any
//! `Z_i = R_i R_iᵀ ⪰ 0` (not all zero) and form
//!
//! ```text
//!   G = Σ_i (M_iᵀ Z_i + Z_i M_i),     E = Σ_i B_iᵀ Z_i,
//!   Σ_i ⟨Z_i, L_i(X, Y)⟩ = ⟨G, X⟩ + 2⟨E, Y⟩.
//! ```
//! For a gain `F` (closed loop `A_i + B_i F`, `F = −K` in lmisyn's `u = −Kx`) and `Y = F X` with
//! `X ≻ 0`: `⟨G, X⟩ ≥ λ_min(G) tr X` and `|⟨E, F X⟩| ≤ ‖E‖₂ ‖F‖₂ tr X`. So if
//! `c = λ_min(G) > 0`, every `F` with `‖F‖₂ < κ = c / (2‖E‖₂)` gives `Σ⟨Z_i, L_i⟩ > 0`, which
//! `L_i ⪯ 0` at every point (`Σ⟨Z_i, L_i⟩ ≤ 0`) forbids: **no gain with `‖K‖₂ < κ` has a common
//! Lyapunov matrix proving decay rate α at these points** (κ = ∞ when `E = 0`). The points may be
//! a subset of the box's vertices; infeasibility there is infeasibility for the box.
//!
//! The `Z_i` come from the solver, but the proof does not trust it: they are replaced by their
//! PSD parts in factored form `R_i R_iᵀ` (PSD by construction), and `G`, `E` are formed in
//! floating point with a priori bounds on the rounding (`γ_k = kε/(1−kε)` times the products of
//! magnitudes), subtracted in the safe direction, plus a bound on the symmetric eigensolver's
//! error. A claim survives only when the rounding-aware `c` is positive and κ exceeds
//! [`VERDICT_GAIN_FACTOR`] times the gain scale `(max ‖A_i‖₂ + α + 1) / max ‖B_i‖₂` of the
//! plants ([`gain_scale`]: the gain that moves their poles by about their own size). Every verdict states what it proves:
//! the gain limit κ and the decay rate (see [`proof_decay_rates`]); a claim that cannot be
//! proven so is no verdict (exit 3, with what the check found).

use crate::lmi::{
    AffineForm, AffineMatrix, LmiError, LmiProblem, ScalarVar, SymmetricVar, Variable,
};
use nalgebra::DMatrix;

/// A gain limit κ at least this many times the plant's gain scale makes an infeasibility claim
/// a verdict ("no controller exists", exit 1); below it the claim is reported as undecided.
pub const VERDICT_GAIN_FACTOR: f64 = 1e3;

/// What the certificate proves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StabilizabilityProof {
    /// Rounding-aware `λ_min(G)` of the normalised certificate (`Σ tr Z_i = 1`); `> 0`.
    pub margin: f64,
    /// κ: no gain with `‖K‖₂ < κ` works (∞ when `E` is zero).
    pub gain_limit: f64,
    /// The decay rate α the proof holds for (no gain below κ gives every point decay ≥ α).
    pub decay_rate: f64,
}

/// Why a certificate proves nothing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ProofFailure {
    /// No dual matrices, or all of them zero after taking PSD parts.
    Empty,
    /// The rounding-aware `λ_min(G)` is not positive.
    NotPositive {
        /// λ_min of the computed G.
        lambda_min: f64,
        /// The rounding bound subtracted from it.
        rounding: f64,
    },
}

/// `γ_k = kε/(1 − kε)`, the classical bound on relative rounding of a k-term dot product.
fn gamma_k(k: usize) -> f64 {
    let u = f64::EPSILON / 2.0;
    let ku = k as f64 * u;
    ku / (1.0 - ku)
}

/// The PSD factor `R` with `R Rᵀ` = the PSD part of `sym(z)` (eigenvalues clipped at 0).
fn psd_factor(z: &DMatrix<f64>) -> DMatrix<f64> {
    let s = (z + z.transpose()) * 0.5;
    let eig = s.symmetric_eigen();
    let mut r = eig.eigenvectors.clone();
    for (j, &l) in eig.eigenvalues.iter().enumerate() {
        let f = if l > 0.0 { l.sqrt() } else { 0.0 };
        r.column_mut(j).scale_mut(f);
    }
    r
}

/// The certificate SDP: the dual of quadratic stabilisability, posed with margins so that a
/// proof, when one exists, is strictly inside its cone:
///
/// ```text
///   max c   s.t.   Z_i ⪰ ρ I,   Σ_i (M_iᵀ Z_i + Z_i M_i) ⪰ c I,   Σ_i tr Z_i = 1,   Σ_i B_iᵀ Z_i = 0,
/// ```
/// with `M_i = A_i + αI` and the floor `ρ` = [`CERTIFICATE_FLOOR`]`/(k n)`. Bounded
/// (`c ≤ 2 max ‖M_i‖₂`); `c* > 0` is the solver's claim of infeasibility, which [`check`] then
/// proves or refutes. The floor keeps every `Z_i` definite, so the solution can be moved
/// exactly onto `E = 0` ([`project_onto_balanced`]) without leaving the PSD cone: that is what
/// turns the solver's equality residual (~1e-9) into rounding (~1e-16) and the gain limit κ of
/// the proof from ~c/1e-9 into ~c/1e-16.
///
/// When every `B_i` is the same `B` (no uncertain input matrix), `E = 0` forces
/// `Z_i = N Z̃_i Nᵀ` with N an orthonormal basis of `ker Bᵀ`; that parametrisation replaces the
/// equalities and the floor applies to `Z̃_i`.
///
/// A state that no other state sees in any `A_i` (a zero column off the diagonal, e.g. a pure
/// integrator such as the TWIP's position) makes `G` singular at α = 0 (`e_jᵀ G e_j = 2α Σ(Z_i)_jj`),
/// so no strict proof exists at α = 0; the callers then prove the claim at a small decay rate
/// ([`proof_decay_rate`]) and say so.
pub struct CertificateProgram {
    /// The problem (minimises −c).
    pub problem: LmiProblem,
    /// `Z̃_i`, one per plant.
    pub z: Vec<SymmetricVar>,
    /// The margin c.
    pub c: ScalarVar,
    /// `Some(N)` when the common-B parametrisation `Z_i = N Z̃_i Nᵀ` is used.
    pub basis: Option<DMatrix<f64>>,
}

/// The decay rates at which an infeasibility claim is tried, weakest claim last: the requested
/// α itself when it is positive, then `max(α, f ‖A‖₂)` for f = 1e-6, 1e-5, 1e-4, 1e-3 of the
/// nominal plant's `‖A‖₂` (see [`CertificateProgram`] for why α = 0 itself cannot be proven
/// for plants with pure integrators). A loop slower than `1e-3 ‖A‖₂` is no controller anyone
/// would use; the claim states the rate it proves.
pub fn proof_decay_rates(alpha: f64, a: &DMatrix<f64>) -> Vec<f64> {
    let norm = if a.is_empty() {
        0.0
    } else {
        a.singular_values().max()
    };
    let mut rates = Vec::new();
    if alpha > 0.0 {
        rates.push(alpha);
    }
    for f in PROOF_DECAY_FACTORS {
        let r = alpha.max(f * norm);
        if r > 0.0 && rates.last().is_none_or(|&last| r > last) {
            rates.push(r);
        }
    }
    rates
}

/// The factors of `‖A‖₂` in [`proof_decay_rates`].
pub const PROOF_DECAY_FACTORS: [f64; 4] = [1e-6, 1e-5, 1e-4, 1e-3];

impl CertificateProgram {
    /// Builds the SDP for the plants `(A_i, B_i)` at decay rate `alpha`; `None` when no
    /// certificate can exist (a common B of rank n: every state is actuated).
    pub fn new(
        plants: &[(&DMatrix<f64>, &DMatrix<f64>)],
        alpha: f64,
    ) -> Result<Option<Self>, LmiError> {
        let Some(&(a0, b0)) = plants.first() else {
            return Ok(None);
        };
        let n = a0.nrows();
        let common_b = plants.iter().all(|(_, b)| *b == b0);
        let basis = if common_b {
            let nb = left_null_basis(b0);
            if nb.ncols() == 0 {
                return Ok(None);
            }
            Some(nb)
        } else {
            None
        };
        let r = basis.as_ref().map_or(n, |nb| nb.ncols());
        let mut problem = LmiProblem::new();
        let c = problem.scalar();
        let eye = DMatrix::<f64>::identity(n, n);
        let mut g = AffineMatrix::zeros(n, n);
        let mut e = AffineMatrix::zeros(b0.ncols(), n);
        let mut trace = AffineForm::constant(-1.0);
        let mut z = Vec::with_capacity(plants.len());
        for (a, b) in plants {
            let zt = problem.symmetric(r);
            problem.add_positive(zt.expr(), 0.0)?;
            let zi = match &basis {
                Some(nb) => zt.expr().left_mul(nb)?.right_mul(&nb.transpose())?,
                None => zt.expr(),
            };
            let m = *a + &eye * alpha;
            g = g.plus(&zi.left_mul(&m.transpose())?.plus_transpose()?)?;
            if basis.is_none() {
                e = e.plus(&zi.left_mul(&b.transpose())?)?;
            }
            trace = trace.plus(&zi.trace());
            z.push(zt);
        }
        let ci = AffineMatrix::identity_times(n, &c.form());
        problem.add_positive(g.minus(&ci)?, 0.0)?;
        problem.add_equality(trace)?;
        if basis.is_none() {
            for i in 0..e.nrows() {
                for j in 0..e.ncols() {
                    problem.add_equality(e.entry(i, j).clone())?;
                }
            }
        }
        problem.minimize(c.form().scaled(-1.0))?;
        Ok(Some(CertificateProgram {
            problem,
            z,
            c,
            basis,
        }))
    }

    /// The certificate `Z_i` (in the coordinates the program was built in) from a solution,
    /// moved onto `Σ B_iᵀ Z_i = 0` ([`project_onto_balanced`]) when the equalities were posed.
    pub fn certificate(
        &self,
        sol: &crate::lmi::Solution,
        b: &[&DMatrix<f64>],
    ) -> Vec<DMatrix<f64>> {
        let z: Vec<DMatrix<f64>> = self
            .z
            .iter()
            .map(|v| {
                let zt = sol.value(v);
                match &self.basis {
                    Some(nb) => nb * zt * nb.transpose(),
                    None => zt,
                }
            })
            .collect();
        match self.basis {
            Some(_) => z,
            None => project_onto_balanced(z, b),
        }
    }
}

/// The least-squares move of `(Z_1, …, Z_k)` onto `E = Σ B_iᵀ Z_i = 0` inside the face of the
/// PSD cone the `Z_i` lie on: with `Z_i = U_i S_i U_iᵀ` (U_i the eigenvectors of eigenvalues
/// above `1e-9` of the largest), the move is `Z_i ← U_i (S_i + ΔS_i) U_iᵀ` with
/// `ΔS_i = −U_iᵀ sym(B_i Λ) U_i` and Λ solving the `mn × mn` system
/// `Σ_i B_iᵀ U_i U_iᵀ sym(B_i Λ) U_i U_iᵀ = E` (the normal equations of the minimum-norm
/// `ΔS`); twice, the second pass removing the first's rounding. A `Z_i` whose move would
/// leave the cone keeps its PSD part (the check then sees the residual E). Staying on the face
/// matters: the solver's `Z_i` are singular, and a move off the face would leave the cone by
/// about as much as the E it removes.
pub fn project_onto_balanced(z: Vec<DMatrix<f64>>, b: &[&DMatrix<f64>]) -> Vec<DMatrix<f64>> {
    let Some(b0) = b.first() else {
        return z;
    };
    let (n, m) = (b0.nrows(), b0.ncols());
    let sym = |x: DMatrix<f64>| (&x + x.transpose()) * 0.5;
    // One eigendecomposition per Z_i: the largest eigenvalue over all of them sets the face cut.
    let eigs: Vec<_> = z
        .iter()
        .map(|zi| sym(zi.clone()).symmetric_eigen())
        .collect();
    let top = eigs.iter().map(|e| e.eigenvalues.max()).fold(0.0, f64::max);
    if !(top > 0.0) {
        return z;
    }
    // Faces: U_i (n × r_i) and S_i = U_iᵀ Z_i U_i.
    let faces: Vec<(DMatrix<f64>, DMatrix<f64>)> = z
        .iter()
        .zip(&eigs)
        .map(|(zi, eig)| {
            let keep: Vec<_> = (0..n)
                .filter(|&j| eig.eigenvalues[j] > 1e-9 * top)
                .map(|j| eig.eigenvectors.column(j).into_owned())
                .collect();
            let u = if keep.is_empty() {
                DMatrix::zeros(n, 0)
            } else {
                DMatrix::from_columns(&keep)
            };
            let s = u.transpose() * sym(zi.clone()) * &u;
            (u, s)
        })
        .collect();
    let projectors: Vec<DMatrix<f64>> = faces.iter().map(|(u, _)| u * u.transpose()).collect();
    let apply = |lambda: &DMatrix<f64>| -> DMatrix<f64> {
        b.iter()
            .zip(&projectors)
            .map(|(bi, p)| bi.transpose() * p * sym(*bi * lambda) * p)
            .fold(DMatrix::zeros(m, n), |acc, t| acc + t)
    };
    let mut op = DMatrix::<f64>::zeros(m * n, m * n);
    for col in 0..m * n {
        let mut unit = DMatrix::<f64>::zeros(m, n);
        unit[col] = 1.0;
        op.column_mut(col).copy_from_slice(apply(&unit).as_slice());
    }
    let Ok(pinv) = op
        .clone()
        .pseudo_inverse(1e-12 * op.norm().max(f64::MIN_POSITIVE))
    else {
        return z;
    };
    let mut s: Vec<DMatrix<f64>> = faces.iter().map(|(_, s)| s.clone()).collect();
    let rebuild = |s: &[DMatrix<f64>]| -> Vec<DMatrix<f64>> {
        faces
            .iter()
            .zip(s)
            .map(|((u, _), si)| u * si * u.transpose())
            .collect()
    };
    for _ in 0..2 {
        let zc = rebuild(&s);
        let e = zc
            .iter()
            .zip(b)
            .fold(DMatrix::zeros(m, n), |acc, (zi, bi)| {
                acc + bi.transpose() * zi
            });
        let lambda = DMatrix::from_column_slice(
            m,
            n,
            (&pinv * DMatrix::from_column_slice(m * n, 1, e.as_slice())).as_slice(),
        );
        for ((si, (u, _)), bi) in s.iter_mut().zip(&faces).zip(b) {
            let moved = &*si - u.transpose() * sym(*bi * &lambda) * u;
            let moved = sym(moved);
            if moved.is_empty() || moved.clone().symmetric_eigen().eigenvalues.min() >= 0.0 {
                *si = moved;
            }
        }
    }
    rebuild(&s)
}

/// An orthonormal basis N of `ker Bᵀ` (n × (n − rank B)), from the SVD of B.
fn left_null_basis(b: &DMatrix<f64>) -> DMatrix<f64> {
    let n = b.nrows();
    if b.ncols() == 0 {
        return DMatrix::identity(n, n);
    }
    // Full SVD through the eigenvectors of B Bᵀ (n × n, symmetric).
    let bbt = b * b.transpose();
    let eig = bbt.clone().symmetric_eigen();
    let top = eig.eigenvalues.max().max(0.0);
    let tol = top * (n as f64) * f64::EPSILON * 10.0;
    let cols: Vec<_> = (0..n)
        .filter(|&j| eig.eigenvalues[j] <= tol)
        .map(|j| eig.eigenvectors.column(j).into_owned())
        .collect();
    if cols.is_empty() {
        DMatrix::zeros(n, 0)
    } else {
        DMatrix::from_columns(&cols)
    }
}

/// Checks the certificate `Z_i` for the plants `(A_i, B_i)` at decay rate `alpha`, with the
/// nominal plant's `(A, B2)` for the gain scale. See the module docs for what a proof means.
pub fn check(
    plants: &[(&DMatrix<f64>, &DMatrix<f64>)],
    z: &[DMatrix<f64>],
    alpha: f64,
) -> Result<StabilizabilityProof, ProofFailure> {
    assert_eq!(plants.len(), z.len(), "one dual matrix per plant");
    let Some(&(a0, _)) = plants.first() else {
        return Err(ProofFailure::Empty);
    };
    let n = a0.nrows();
    let factors: Vec<DMatrix<f64>> = z.iter().map(psd_factor).collect();
    // Normalise Σ tr(R Rᵀ) = Σ ‖R‖_F² to 1 (scaling every R by one factor keeps the proof).
    let total: f64 = factors.iter().map(|r| r.norm_squared()).sum();
    if !(total > 0.0) || !total.is_finite() {
        return Err(ProofFailure::Empty);
    }
    let s = 1.0 / total.sqrt();
    let eye = DMatrix::<f64>::identity(n, n);
    let m_inputs = plants[0].1.ncols();
    let mut g = DMatrix::<f64>::zeros(n, n);
    let mut g_bound = DMatrix::<f64>::zeros(n, n);
    let mut e = DMatrix::<f64>::zeros(m_inputs, n);
    let mut e_bound = DMatrix::<f64>::zeros(m_inputs, n);
    for ((a, b), r) in plants.iter().zip(&factors) {
        let r = r * s;
        let m = *a + &eye * alpha;
        // Z = R Rᵀ is the exact certificate. Forming it costs |ΔZ| ≤ γ_n |R||R|ᵀ, the product
        // with M' (itself within u|M| of A + αI) another γ_n |M'||Z|, and the sums over the
        // points and the symmetric part k + 1 more terms: |ΔG| ≤ γ_{2n+k+2} (|M'||R||R|ᵀ + ...ᵀ).
        let zi = &r * r.transpose();
        let abs_r = r.abs();
        let abs_z = &abs_r * abs_r.transpose();
        let mz = m.transpose() * &zi;
        g += &mz + mz.transpose();
        let abs_mz = m.abs().transpose() * &abs_z;
        g_bound += (&abs_mz + abs_mz.transpose()) * gamma_k(2 * n + plants.len() + 2);
        e += b.transpose() * &zi;
        e_bound += b.abs().transpose() * &abs_z * gamma_k(2 * n + plants.len() + 2);
    }
    let g_sym = (&g + g.transpose()) * 0.5;
    let lambda_min = g_sym.clone().symmetric_eigen().eigenvalues.min();
    // Eigensolver error: backward stable, ≤ p(n)·ε·‖G‖₂ with p(n) taken as 10n.
    let rounding = g_bound.norm() + 10.0 * n as f64 * f64::EPSILON * g_sym.norm();
    let margin = lambda_min - rounding;
    if !(margin > 0.0) {
        return Err(ProofFailure::NotPositive {
            lambda_min,
            rounding,
        });
    }
    let e_norm = if e.is_empty() {
        0.0
    } else {
        e.singular_values().max() + e_bound.norm() + 10.0 * n as f64 * f64::EPSILON * e.norm()
    };
    let gain_limit = if e_norm > 0.0 {
        margin / (2.0 * e_norm)
    } else {
        f64::INFINITY
    };
    Ok(StabilizabilityProof {
        margin,
        gain_limit,
        decay_rate: alpha,
    })
}

/// The gain scale `(max_i ‖A_i‖₂ + α + 1) / max_i ‖B_i‖₂` of the plants: about the gain that
/// moves their poles by their own size. [`VERDICT_GAIN_FACTOR`] times this is the least κ taken
/// as a verdict.
pub fn gain_scale(plants: &[(&DMatrix<f64>, &DMatrix<f64>)], alpha: f64) -> f64 {
    let norm2 = |m: &DMatrix<f64>| {
        if m.is_empty() {
            0.0
        } else {
            m.singular_values().max()
        }
    };
    let a = plants.iter().map(|(a, _)| norm2(a)).fold(0.0, f64::max);
    let b = plants.iter().map(|(_, b)| norm2(b)).fold(0.0, f64::max);
    if b > 0.0 {
        (a + alpha.abs() + 1.0) / b
    } else {
        f64::INFINITY
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::dmatrix;

    /// ẋ = a x + b u with two vertices b = ±1 (a common gain cannot stabilise both when a ≥ 0):
    /// Z₁ = Z₂ = ½ gives E = ½(1 − 1) = 0 and G = 2a (+2α), so the claim is proven with κ = ∞
    /// exactly when a + α > 0.
    #[test]
    fn opposite_input_signs_are_proven_unstabilisable() {
        let (a, bp, bm) = (dmatrix![0.5], dmatrix![1.0], dmatrix![-1.0]);
        let z = vec![dmatrix![0.5], dmatrix![0.5]];
        let p = check(&[(&a, &bp), (&a, &bm)], &z, 0.0).unwrap();
        assert!(
            (p.margin - 1.0).abs() < 1e-12,
            "G = 2a·Σ tr Z = 1: {}",
            p.margin
        );
        // E is exactly 0 here, but the a priori rounding bound on it is not: κ is finite, huge.
        assert!(p.gain_limit > 1e14, "{}", p.gain_limit);
        // A stable a with no decay demanded: nothing to prove (a common gain 0 works).
        let stable = dmatrix![-0.5];
        assert!(matches!(
            check(&[(&stable, &bp), (&stable, &bm)], &z, 0.0),
            Err(ProofFailure::NotPositive { .. })
        ));
        // The same stable a with decay rate 1: a + α = 0.5 > 0, proven again.
        let p = check(&[(&stable, &bp), (&stable, &bm)], &z, 1.0).unwrap();
        assert!((p.margin - 1.0).abs() < 1e-12);
    }

    /// An unbalanced certificate (E ≠ 0) proves only a gain limit: with Z₁ = 0.6, Z₂ = 0.4,
    /// E = 0.2 and G = 2a = 1, so κ = 1/(2·0.2) = 2.5: for |F| < 2.5,
    /// `Σ Z_i L_i = 2X(0.6(0.5 + F) + 0.4(0.5 − F)) = 2X(0.5 + 0.2F) > 0`. (No F at all works —
    /// a ± F cannot both be negative — but this certificate proves only the limit.)
    #[test]
    fn an_unbalanced_certificate_gives_a_gain_limit() {
        let (a, bp, bm) = (dmatrix![0.5], dmatrix![1.0], dmatrix![-1.0]);
        let z = vec![dmatrix![0.6], dmatrix![0.4]];
        let p = check(&[(&a, &bp), (&a, &bm)], &z, 0.0).unwrap();
        assert!((p.gain_limit - 2.5).abs() < 1e-9, "{}", p.gain_limit);
    }

    /// A stabilisable pair: no PSD Z can make G positive with E = 0 (the double integrator has
    /// a gain), and the solver-free check refuses a bogus certificate.
    #[test]
    fn a_bogus_certificate_is_refused() {
        let a = dmatrix![0.0, 1.0; 0.0, 0.0];
        let b = dmatrix![0.0; 1.0];
        let z = vec![dmatrix![1.0, 0.0; 0.0, 0.0]];
        // G = A'Z + ZA = [[0,0],[1,0]] + [[0,1],[0,0]] → eigenvalues ±1: not positive.
        assert!(matches!(
            check(&[(&a, &b)], &z, 0.0),
            Err(ProofFailure::NotPositive { .. })
        ));
        let zero = vec![DMatrix::zeros(2, 2)];
        assert_eq!(check(&[(&a, &b)], &zero, 0.0), Err(ProofFailure::Empty));
    }
}
