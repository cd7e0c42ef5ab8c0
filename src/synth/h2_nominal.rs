//! Nominal H2 gains read from approximations P of the stabilising CARE solution — the dual of the
//! (X, Y) SDP's Lyapunov LMI, and the maximiser of the LQR LMI ([`super::lqr_lmi`]) — with the
//! Lyapunov certificate X built for the chosen one, and the LQR LMI's certified lower bound on
//! the optimal H2 norm.
//!
//! Both read `K = R⁻¹ (B2ᵀP + D12ᵀC1)`, `R = D12ᵀD12`. The (X, Y) SDP's gain `−Y X⁻¹` is only
//! determined on the states B1 excites, and only to about √(solver gap) there; the LQR LMI with
//! a weight `W ≻ 0` fixes P on every state, to first order in the gap.

use super::certificate::h2_residuals;
use super::coordinates::Coordinates;
use super::error::SynthError;
use super::formulation::h2_output_cost;
use super::lqr_lmi::{lqr_lmi, lqr_matrix};
use super::note::{GainSource, LowerBoundSource, Note};
use super::result::SynthResult;
use super::run::Run;
use crate::analysis::h2_norm;
use crate::linalg::lyapunov::solve_lyapunov;
use crate::lmi::AffineMatrix;
use crate::plant::Plant;
use nalgebra::{DMatrix, DVector};

/// A nominal gain `K = R⁻¹ (B2ᵀP + D12ᵀC1)` read from an approximation P of the stabilising CARE
/// solution, with where P came from (for the note).
#[derive(Debug, Clone, PartialEq)]
pub(super) struct RiccatiGain {
    pub k: DMatrix<f64>,
    pub source: GainSource,
}

/// The gain `K = (D12ᵀD12)⁻¹ (B2ᵀ P + D12ᵀ C1)` from the dual `P ⪰ 0` of the Lyapunov LMI of a
/// nominal H2 solve, mapped back to the original coordinates (`K = K̃ T`); `None` when D12 has
/// not full column rank.
///
/// The KKT conditions of `min t` (see [`super::formulation`]) make P the LQR Riccati solution:
/// stationarity in W, Y and X gives `S₁₁ = I`, `R S₁₂ = B2ᵀP + D12ᵀC1` and
/// `AᵀP + PA + C1ᵀC1 = S₂₂` for the dual `S` of `[[W, RY], [YᵀR, X]]`, and complementary slackness
/// `S₁₂ = −R Y X⁻¹ = R K`. So both `−Y X⁻¹` and this K are the optimal gain, but near an
/// optimum where X is nearly singular (B1 barely excites some states; COMPleib TF1) `Y X⁻¹` is
/// poorly determined while P, the closed loop's observability Gramian, is not: on TF1 the
/// primal gain is 7e-3 from the LQR gain, this one 4e-5.
pub(super) fn riccati_gain(
    plant: &Plant,
    p: &DMatrix<f64>,
    t: &DMatrix<f64>,
) -> Option<DMatrix<f64>> {
    let r = plant.d12.transpose() * &plant.d12;
    let rhs = plant.b2.transpose() * p + plant.d12.transpose() * &plant.c1;
    let k = r.cholesky()?.solve(&rhs) * t;
    k.iter().all(|v| v.is_finite()).then_some(k)
}

pub(super) fn from_dual(k: &DMatrix<f64>) -> RiccatiGain {
    RiccatiGain {
        k: k.clone(),
        source: GainSource::H2SdpDual,
    }
}

/// What the LQR LMI solves gave: their gains, and the certified lower bound on the H2 norm of
/// every stabilising gain.
#[derive(Debug, Clone, Default)]
pub(super) struct LqrLmiOutcome {
    pub gains: Vec<RiccatiGain>,
    pub lower_bound: Option<f64>,
}

/// Nominal designs with D12 of full column rank and no decay rate: the LQR gain from the LQR LMI
/// (`max ⟨I, P⟩` s.t. `M(P) ⪰ 0`, see [`super::lqr_lmi`]), solved in the base coordinates and
/// once more in coordinates where that solve's P is the identity — weight I there is `P₀⁻¹` in
/// the base ones, so every direction of P is fixed to the same relative accuracy (COMPleib BDT1:
/// 1.3e-4 from the LQR gain after the first solve, 5.5e-11 after the second). Most accurate
/// first. A P with `M(P) ⪰ 0` (checked, in the original coordinates) also bounds every
/// stabilising gain's H2 norm from below by `√trace(B1ᵀ P B1)`: the closed loop's observability
/// Gramian `P_K` satisfies `(A−B2K)ᵀ(P_K − P) + (P_K − P)(A−B2K) + [I; −K]ᵀ M(P) [I; −K] = 0`,
/// so `P_K ⪰ P`.
pub(super) fn lqr_lmi_gains(run: &mut Run) -> Result<LqrLmiOutcome, SynthError> {
    let plant = run.points.uncertain_plant().nominal.clone();
    let mut out = LqrLmiOutcome::default();
    let r = plant.d12.transpose() * &plant.d12;
    if !run.points.is_nominal() || run.options.decay_rate != 0.0 || r.cholesky().is_none() {
        return Ok(out);
    }
    // The first solve in the run's base coordinates, else in balanced ones (COMPleib AC10 and
    // JE1: Clarabel fails in the plant's own), then once more where its P is I.
    let mut starts = vec![run.base_coords.clone()];
    starts.extend(run.balanced.clone().filter(|b| *b != run.base_coords));
    let mut first = None;
    for coords in starts {
        if let Some(p) = lqr_lmi_stage(
            run,
            &plant,
            &coords,
            "h2: LQR LMI",
            GainSource::LqrLmi,
            &mut out,
        )? {
            first = Some(p);
            break;
        }
    }
    let Some(p) = first else {
        return Ok(out);
    };
    // P₊ is singular where C1 does not see some states (COMPleib AC7: rank 2 of 9, the solver's
    // P with eigenvalues ±1e-8 there); its eigenvalues are raised to 1e-4 of the largest, so
    // the coordinates stay within a condition number of 1e4 (at 1e-8 Clarabel failed there).
    let eig = ((&p + p.transpose()) * 0.5).symmetric_eigen();
    let floor = 1e-4 * eig.eigenvalues.amax();
    let raised = eig.eigenvalues.map(|l| l.max(floor));
    let regular =
        &eig.eigenvectors * DMatrix::from_diagonal(&raised) * eig.eigenvectors.transpose();
    if let Some(coords) = Coordinates::whitening(&regular) {
        lqr_lmi_stage(
            run,
            &plant,
            &coords,
            "h2: LQR LMI (P = I)",
            GainSource::LqrLmiRecentered,
            &mut out,
        )?;
    }
    Ok(out)
}

/// One LQR LMI solve in `coords`: its gain is put first in `out.gains` and its lower bound
/// kept if it is the best; returns P in the original coordinates, `None` if the solve failed.
fn lqr_lmi_stage(
    run: &mut Run,
    plant: &Plant,
    coords: &Coordinates,
    label: &str,
    source: GainSource,
    out: &mut LqrLmiOutcome,
) -> Result<Option<DMatrix<f64>>, SynthError> {
    let n = plant.n_states();
    let local = coords.plant(plant);
    let lmi = lqr_lmi(&local, &DMatrix::identity(n, n), 0.0)?;
    let sol = run.solve_with_retry(label, &lmi.problem, n)?;
    if !sol.status.has_solution() {
        return Ok(None);
    }
    let p_local = sol.value(&lmi.p);
    if let Some(k) = riccati_gain(&local, &p_local, &coords.t) {
        out.gains.insert(0, RiccatiGain { k, source });
    }
    let p = coords.form_to_original(&p_local);
    if let Some(bound) = lqr_lower_bound(plant, &p) {
        out.lower_bound = Some(out.lower_bound.map_or(bound, |b: f64| b.max(bound)));
    }
    Ok(Some(p))
}

/// Whether `M(P) ⪰ 0` holds for the exact plant data and this (floating-point) P, by a
/// backward-error argument: with `D = diag(M_ii)^{-1/2}`, `λ_min(D M D)` computed must exceed
/// `τ = ‖D F D‖_F + 4 (n + m) ε ‖D M D‖_F`, where F bounds entrywise the rounding in forming M
/// (`γ_k (|A|ᵀ|P| + |P||A|) + γ_k |C1|ᵀ|C1|` and so on, `γ_k = k ε / (1 − k ε)`) and the second
/// term the symmetric eigensolver's error (Weyl). A plain `λ_min ≥ 0` is not enough: on a badly
/// scaled plant rounding in M is far above the solver's distance to the boundary, and a P above
/// P₊ (hence an invalid bound) passes it.
fn certifies_lqr_lmi(plant: &Plant, p: &DMatrix<f64>) -> bool {
    lqr_matrix_at(plant, p).is_some_and(|m| certifies_at(plant, p, &m))
}

/// `M(P)` evaluated (symmetrised) by the same builder the SDP used.
fn lqr_matrix_at(plant: &Plant, p: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let m = lqr_matrix(plant, &AffineMatrix::constant(p))
        .ok()?
        .constant_part();
    Some((&m + m.transpose()) * 0.5)
}

/// [`certifies_lqr_lmi`] with `M(P)` already evaluated.
fn certifies_at(plant: &Plant, p: &DMatrix<f64>, m: &DMatrix<f64>) -> bool {
    let (n, nu) = (p.nrows(), plant.n_inputs());
    let gamma = |k: usize| {
        let ke = (k + 3) as f64 * f64::EPSILON;
        ke / (1.0 - ke)
    };
    let (a, pa, b, c, d) = (
        plant.a.abs(),
        p.abs(),
        plant.b2.abs(),
        plant.c1.abs(),
        plant.d12.abs(),
    );
    let (gn, gz) = (gamma(n), gamma(plant.n_outputs()));
    let f11 = (a.transpose() * &pa + &pa * &a) * gn + c.transpose() * &c * gz;
    let f12 = &pa * &b * gn + c.transpose() * &d * gz;
    let f22 = d.transpose() * &d * gz;
    let f = nalgebra::stack![f11, f12; f12.transpose(), f22];
    let mut scale = DVector::from_element(n + nu, 1.0);
    for k in 0..n + nu {
        let diagonal = m[(k, k)];
        if diagonal < 0.0 || !diagonal.is_finite() {
            return false;
        }
        if diagonal > 0.0 {
            scale[k] = 1.0 / diagonal.sqrt();
        }
    }
    let scaled = |x: &DMatrix<f64>| {
        DMatrix::from_fn(x.nrows(), x.ncols(), |i, j| scale[i] * x[(i, j)] * scale[j])
    };
    let (md, fd) = (scaled(m), scaled(&f));
    let tau = fd.norm() + 4.0 * (n + nu) as f64 * f64::EPSILON * md.norm();
    md.symmetric_eigen().eigenvalues.min() >= tau
}

/// `√trace(B1ᵀ P' B1)` for a P' with `M(P') ⪰ 0` ([`certifies_lqr_lmi`]; see
/// [`lqr_lmi_gains`]): P itself, or, since an interior-point P sits on the boundary where `M(P)`
/// may miss by more than the check allows, P lowered into the LMI. With K the gain of P,
/// `A_K = A − B2 K`, `G = B2 R⁻¹ B2ᵀ` and `E ⪰ 0`, the solution `U ⪰ 0` of
/// `A_Kᵀ U + U A_K + E = 0` gives `Ric(P − sU) = Ric(P) + sE − s² U G U` (exactly), at a loss of
/// `s·trace(B1ᵀ U B1)` in the bound. E is the negative part of `Ric(P)` (the Schur complement of
/// R in `M(P)`) plus `η I`, so the lift acts where `Ric(P)` misses rather than on every state:
/// on a slow closed loop `trace(B1ᵀ U B1)` for `E = I` is large (COMPleib AC7: 2.7e3, a 6 %
/// loss). Which η works best depends on the plant's scaling (too small and the check's margin
/// is not reached; too large and it costs bound), so η runs over 1e-12 … 1e-3 of `‖M‖_F` and
/// 1e-6 … 1 of `|λ_min(Ric)|`, each with s = 2, 8, 32, … until the check passes, and the
/// largest bound is kept.
fn lqr_lower_bound(plant: &Plant, p: &DMatrix<f64>) -> Option<f64> {
    let n = p.nrows();
    let bound = |p: &DMatrix<f64>| {
        let cost = (plant.b1.transpose() * p * &plant.b1).trace();
        (cost >= 0.0 && cost.is_finite()).then(|| cost.sqrt())
    };
    let m = lqr_matrix_at(plant, p)?;
    if certifies_at(plant, p, &m) {
        return bound(p);
    }
    let (m11, m12) = (m.view((0, 0), (n, n)), m.view((0, n), (n, m.ncols() - n)));
    let r = m
        .view((n, n), (m.ncols() - n, m.ncols() - n))
        .clone_owned()
        .cholesky()?;
    let ric = m11 - m12 * r.solve(&m12.transpose());
    let eig = ((&ric + ric.transpose()) * 0.5).symmetric_eigen();
    let k = riccati_gain(plant, p, &DMatrix::identity(n, n))?;
    let a_k = (&plant.a - &plant.b2 * &k).transpose();
    let missed = eig.eigenvalues.min().min(0.0).abs();
    let etas = [1e-12, 1e-9, 1e-6, 1e-3]
        .map(|f| f * m.norm())
        .into_iter()
        .chain([1e-6, 1e-3, 1.0].map(|f| f * missed))
        .filter(|eta| *eta > 0.0);
    let mut best: Option<f64> = None;
    for eta in etas {
        let part = eig.eigenvalues.map(|l| (-l).max(0.0) + eta);
        let e = &eig.eigenvectors * DMatrix::from_diagonal(&part) * eig.eigenvectors.transpose();
        let Ok(u) = solve_lyapunov(&a_k, &e) else {
            continue;
        };
        let u = (&u + u.transpose()) * 0.5;
        let mut s = 2.0;
        for _ in 0..6 {
            let lowered = p - &u * s;
            if certifies_lqr_lmi(plant, &lowered) {
                if let Some(b) = bound(&lowered) {
                    best = Some(best.map_or(b, |v: f64| v.max(b)));
                }
                break;
            }
            s *= 4.0;
        }
    }
    best
}

/// Reports the LQR LMI's lower bound as `gamma_lower` of a verified nominal H2 result, unless it
/// exceeds γ (then something is inconsistent — the check of `M(P) ⪰ 0` leaves room for
/// rounding, so a valid bound stays below every verified norm — and a note says so).
pub(super) fn settle_lower_bound(r: &mut SynthResult, lower: Option<f64>) {
    let (Some(lower), Some(gamma)) = (lower, r.gamma) else {
        return;
    };
    if lower <= gamma {
        r.gamma_lower = Some(lower);
        r.notes.push(Note::LqrLowerBound {
            lower,
            gap: (gamma - lower) / gamma.max(f64::MIN_POSITIVE),
        });
    } else {
        r.notes.push(Note::LowerBoundRejected {
            source: LowerBoundSource::LqrLmi,
            bound: lower,
            verified: gamma,
            robust: false,
        });
    }
}

/// A gain with the Lyapunov certificate X that the H2 driver reports.
pub(super) struct CertifiedGain {
    pub k: DMatrix<f64>,
    pub x: DMatrix<f64>,
    /// Squared H2 bound X certifies.
    pub cost: f64,
    /// `λ_max` of the Lyapunov LMI at X.
    pub worst_residual: f64,
}

/// Nominal designs: the first of the Riccati-P gains whose closed-loop H2 norm is within 1e-12
/// (relative; rounding in the norm) of the smallest, if that is no larger than the primal gain's
/// `primal_norm` (the H2 cost exceeds its optimum by `trace(ΔKᵀ R ΔK G)` for a gain error ΔK, G
/// the closed loop's Gramian, so the smaller norm is the gain nearer the optimum where it
/// matters; among gains with equal norms the order decides, and the LQR LMI's come first: they
/// are accurate on every state, not only on the ones B1 excites); when a gain gets no
/// certificate, the next one in that order is tried. Its certificate `X = G + εU` solves
/// `A_cl X + X A_clᵀ + B1 B1ᵀ + εI = 0` (G, U: the closed loop's Gramians of `B1 B1ᵀ` and of I),
/// with `ε = min(√eps_mach ‖B1 B1ᵀ‖_F, 1e-9 trace(C G Cᵀ) / trace(C U Cᵀ))`, raised tenfold
/// until the Lyapunov LMI holds in floating point (checked; else `None`): a strict certificate
/// whose bound exceeds the H2 norm by about 1e-9 relative (a plain `√eps` margin inflated
/// AC10's bound from 1.75 to 77, its closed loop being slow).
/// Returns the gain with its closed-loop H2 norm.
pub(super) fn best_riccati_gain<'c>(
    run: &Run,
    candidates: &'c [RiccatiGain],
    primal_norm: f64,
) -> Option<(CertifiedGain, f64, &'c RiccatiGain)> {
    let plant = &run.points.uncertain_plant().nominal;
    let mut norms: Vec<(f64, &RiccatiGain)> = candidates
        .iter()
        .filter_map(|c| Some((h2_norm(&plant.closed_loop(&c.k)).value()?, c)))
        .filter(|(norm, _)| *norm <= primal_norm * (1.0 + 1e-12))
        .collect();
    let least = norms.iter().map(|n| n.0).fold(f64::INFINITY, f64::min);
    // Ties (to 1e-12) in the given order, then the rest by norm; the first with a certificate.
    norms.sort_by(|a, b| {
        let tied = |n: f64| n <= least * (1.0 + 1e-12);
        tied(b.0).cmp(&tied(a.0)).then(if tied(a.0) {
            std::cmp::Ordering::Equal
        } else {
            a.0.total_cmp(&b.0)
        })
    });
    norms
        .into_iter()
        .find_map(|(norm, chosen)| Some((gramian_certificate(run, &chosen.k)?, norm, chosen)))
}

/// The certificate `X = G + εU` of a nominal gain described at [`best_riccati_gain`]; `None`
/// if no ε up to 1e12 times the first makes the Lyapunov LMI hold in floating point.
fn gramian_certificate(run: &Run, k: &DMatrix<f64>) -> Option<CertifiedGain> {
    let plant = &run.points.uncertain_plant().nominal;
    let cl = plant.closed_loop(k);
    let n = plant.n_states();
    let bbt = &cl.b * cl.b.transpose();
    let gramian = solve_lyapunov(&cl.a, &bbt).ok()?;
    let unit = solve_lyapunov(&cl.a, &DMatrix::identity(n, n)).ok()?;
    let trace_c = |m: &DMatrix<f64>| (&cl.c * m * cl.c.transpose()).trace();
    let mut epsilon = (f64::EPSILON.sqrt() * bbt.norm())
        .min(1e-9 * trace_c(&gramian) / trace_c(&unit).max(f64::MIN_POSITIVE))
        .max(f64::MIN_POSITIVE);
    // Raised tenfold while rounding in A_cl X + X A_clᵀ still hides the margin.
    for _ in 0..12 {
        let x = &gramian + &unit * epsilon;
        let x = (&x + x.transpose()) * 0.5;
        let y = -k * &x;
        let residual = h2_residuals(&run.points, &x, &y, run.options.decay_rate)[0].1;
        if residual < 0.0 {
            let cost = h2_output_cost(plant, &x, &y)?;
            return Some(CertifiedGain {
                k: k.clone(),
                x,
                cost,
                worst_residual: residual,
            });
        }
        epsilon *= 10.0;
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plant::examples::scalar_plant;

    /// Two decoupled scalar LQR problems, `ẋᵢ = aᵢ xᵢ + uᵢ`, `z = (c₁ξ₁, c₂ξ₂, u)`, rotated by θ
    /// (`x = R ξ`), w exciting the first: `P₊ = R diag(pᵢ) Rᵀ` with `pᵢ = aᵢ + √(aᵢ² + cᵢ²)`
    /// and the optimal cost² `p₁`, in closed form. `c₂` large makes M badly scaled.
    fn rotated_pair(c2: f64) -> (Plant, DMatrix<f64>, f64) {
        rotated_pair_with(c2, 0.0)
    }

    /// [`rotated_pair`] with P's first eigenvalue raised: `p₁ (1 + excess)`.
    fn rotated_pair_with(c2: f64, excess: f64) -> (Plant, DMatrix<f64>, f64) {
        let (a1, a2, c1, theta) = (1.0f64, -1.0f64, 1.0f64, 0.3f64);
        let rot =
            DMatrix::from_row_slice(2, 2, &[theta.cos(), -theta.sin(), theta.sin(), theta.cos()]);
        let p1 = a1 + (a1 * a1 + c1 * c1).sqrt();
        let p2 = a2 + (a2 * a2 + c2 * c2).sqrt();
        let a = &rot * DMatrix::from_diagonal(&DVector::from_vec(vec![a1, a2])) * rot.transpose();
        let c = DMatrix::from_diagonal(&DVector::from_vec(vec![c1, c2])) * rot.transpose();
        let c1m = nalgebra::stack![c; DMatrix::zeros(2, 2)];
        let d12 = nalgebra::stack![DMatrix::zeros(2, 2); DMatrix::identity(2, 2)];
        let b1 = &rot * DMatrix::from_column_slice(2, 1, &[1.0, 0.0]);
        let plant = Plant::new(a, b1, rot.clone(), c1m, None, d12).unwrap();
        let raised = p1 * (1.0 + excess);
        let p =
            &rot * DMatrix::from_diagonal(&DVector::from_vec(vec![raised, p2])) * rot.transpose();
        (plant, p, p1)
    }

    /// A P just above P₊ on a badly scaled plant is not a certificate: whatever the check
    /// accepts (P itself or P lowered) must bound the closed-form optimum from below. (A plain
    /// `λ_min(M) ≥ 0` test accepted P₊ with an entry raised by 7e-7 as it stood.)
    #[test]
    fn no_bound_above_the_optimum_on_a_badly_scaled_plant() {
        for c2 in [1e3, 1e5, 1e7] {
            let (plant, p_opt, optimum) = rotated_pair(c2);
            for excess in [0.0, 1e-12, 1e-9, 1e-7, 7e-7, 1e-5] {
                // Raised along the state w excites (the cost rises by `excess`), or one entry.
                let mut entry = p_opt.clone();
                entry[(0, 0)] *= 1.0 + excess;
                for p in [rotated_pair_with(c2, excess).1, entry] {
                    let Some(b) = lqr_lower_bound(&plant, &p) else {
                        continue;
                    };
                    {
                        assert!(
                            b * b <= optimum * (1.0 + 1e-14),
                            "c2 {c2:e}, excess {excess:e}: {} > {optimum}",
                            b * b
                        );
                    }
                }
            }
            // Below P₊ by a margin: a bound, tight where the scaling is moderate (the check's
            // rounding allowance grows with the spread of M's entries, the rotation mixing
            // them).
            let b = lqr_lower_bound(&plant, &(&p_opt * (1.0 - 1e-6)));
            if c2 <= 1e3 {
                let b = b.expect("feasible P");
                assert!(b * b >= optimum * (1.0 - 2e-6), "c2 {c2:e}: {b}");
            }
        }
    }

    /// K from P read in coordinates `x̃ = T x` and mapped back (`K = K̃ T`) is the K of P read
    /// in the original ones.
    #[test]
    fn riccati_gain_maps_back_from_other_coordinates() {
        let (plant, p, _) = rotated_pair(10.0);
        let direct = riccati_gain(&plant, &p, &DMatrix::identity(2, 2)).unwrap();
        let coords = Coordinates::whitening(&(&p + DMatrix::identity(2, 2))).unwrap();
        let p_local = coords.t_inv.transpose() * &p * &coords.t_inv;
        let mapped = riccati_gain(&coords.plant(&plant), &p_local, &coords.t).unwrap();
        assert!(
            (&mapped - &direct).norm() < 1e-12 * direct.norm(),
            "{mapped} vs {direct}"
        );
        assert!((coords.form_to_original(&p_local) - &p).norm() < 1e-12 * p.norm());
    }

    /// `ẋ = x + u + w`, `z = (x, u)`: P₊ = 1 + √2 and the optimal H2 cost² is `B1² P₊ = P₊`. A P
    /// just above P₊ misses `M(P) ⪰ 0`; lowered into it, it must still bound the optimum from
    /// below (closed form), and tightly when it missed by little.
    #[test]
    fn lowered_p_bounds_the_closed_form_optimum_from_below() {
        let plant = scalar_plant(1.0, 1.0);
        let optimum = 1.0 + 2f64.sqrt();
        let at = |p: f64| lqr_lower_bound(&plant, &DMatrix::from_element(1, 1, p));
        // Feasible as it stands: the bound is √P itself.
        let below = at(optimum * (1.0 - 1e-3)).unwrap();
        assert!((below * below - optimum * (1.0 - 1e-3)).abs() < 1e-12);
        for excess in [1e-12, 1e-9, 1e-6] {
            let b = at(optimum * (1.0 + excess)).expect("lowered into the LMI");
            assert!(
                b * b <= optimum * (1.0 + 1e-15),
                "{excess}: {} > {optimum}",
                b * b
            );
            assert!(
                b * b >= optimum * (1.0 - 1e3 * excess.max(1e-12)),
                "{excess}: {b}"
            );
        }
    }
}
