//! A certified lower bound on the H∞ LMI optimum from the dual of a bounded-real SDP.
//!
//! With `F_i(X, Y, γ)` the bounded-real matrix of vertex i (see [`super::formulation`]) and any
//! `Z_i ⪰ 0`, not all zero, every LMI solution (`X ≻ 0`, `F_i ≺ 0` at every vertex) has
//! `Σ_i ⟨Z_i, F_i⟩ < 0`. Partitioning `Z_i` like `F_i` (blocks of n, nw, nz rows),
//!
//! ```text
//!   Σ_i ⟨Z_i, F_i⟩ = ⟨G, X⟩ + 2⟨E, Y⟩ + c₀ − γ c_J,
//!   G   = Σ_i Z11 A + Aᵀ Z11 + 2α Z11 + Z31ᵀ C1 + C1ᵀ Z31       (n × n, symmetric)
//!   E   = Σ_i B2ᵀ Z11 + D12ᵀ Z31                                (nu × n)
//!   c₀  = Σ_i 2⟨Z21, B1ᵀ⟩ + 2⟨Z32, D11⟩,     c_J = Σ_i tr Z22 + tr Z33.
//! ```
//!
//! If `G ⪰ g I` with `g > 0` and `E = 0`, then `c₀ − γ c_J < 0`, i.e. **γ > c₀ / c_J for every
//! LMI solution** — the Lagrange dual bound, for the LMIs without strictness margins. Clarabel's
//! dual of a margin SDP ([`super::margin`]) satisfies these conditions only to its tolerances
//! (and `G ≈ 0`: the dual of `X ⪰ εI` vanishes when that floor is inactive), so it is
//! **repaired** first, at one vertex j (the one carrying the most dual weight), in this order:
//!
//! 1. `Z_i += (η/λ_min(P)) V P Vᵀ` with `V = [I; 0; L]`, `D12ᵀL = −B2ᵀ`, and `Z22 += η I`, at
//!    every vertex: the leading `(n + nw)` block becomes positive definite with room for
//!    rounding, and E does not change (`E(V P Vᵀ) = (B2ᵀ + D12ᵀL) P = 0`). `(P, L)` is the
//!    vertex's anti-stable direction of step 3 where it exists, so that G *gains*
//!    `η He(P Ā)/λ_min(P) ≻ 0` here too; else `P = I`, `L = −D12 R⁻¹ B2ᵀ` (`R = D12ᵀD12`), and
//!    G changes by `η He(Ā₀)`, of either sign (with that plain direction everywhere, COMPleib
//!    TG1's bound was 2.504 against γ* = 3.465; with the anti-stable one 3.327). η is of the
//!    order of the correction ‖D‖ of step 2, which then costs about ‖D‖²/η in step 4;
//! 2. `Z31_j −= D12 (D12ᵀD12)⁻¹ E`: the Y-residual vanishes (needs D12 of full column rank);
//! 3. `G ⪰ g I` (g a small target) at vertex j: when its direction of step 1 has
//!    `He(P Ā) ≻ 0`, `Z_j += η V P Vᵀ` with η = 1.5·deficit/λ_min(He(P Ā)) — positive
//!    semidefinite, `E` unchanged, `G` gains `η He(P Ā)`, `Ā = A + αI + LᵀC1`. The anti-stable
//!    direction `L = −D12 R⁻¹ B2ᵀ + N Cn S` (`N` a basis of `ker D12ᵀ`, `Cn = NᵀC1`) has it for
//!    `P = S⁻¹`, S the stabilising solution of the filter Riccati equation of `(−Ā₀, Cn)`
//!    ([`RepairDirection`]); it exists when the modes of `Ā₀ = A + αI − B2 R⁻¹ D12ᵀ C1` that
//!    `Cn` does not see are unstable (most COMPleib plants: `z = [C x; u]` with C of rank below
//!    n). Otherwise `Z31_j += N W` with `W = (C1ᵀN)⁺ (d/2)`: `G` gains `d I` without touching
//!    `E`; this needs `C1ᵀN` of rank n (the outputs that u cannot reach see every state);
//! 4. `Z33 += μ I` at every vertex, μ from the Schur complement, so that every `Z_i` is positive
//!    definite by more than the eigensolver's error (this only lowers the bound, through c_J).
//!
//! The remaining residual `E` is rounding; it is accounted for by a **gain limit**: with `Y = F X`
//! (`F = −K`), `|2⟨E, Y⟩| ≤ 2‖E‖_* ‖F‖₂ tr X` while `⟨G, X⟩ ≥ g tr X`, so the bound holds for every
//! gain with `‖K‖₂ ≤ g / (2‖E‖_*)`, reported as [`DualBound::gain_limit`]. Every quantity is
//! evaluated with an a-priori bound on its floating-point error, and those bounds are subtracted
//! (or added) in the direction that keeps the statement true.

use crate::plant::Plant;
use nalgebra::DMatrix;

/// Unit roundoff of f64.
const U: f64 = f64::EPSILON * 0.5;

/// A certified lower bound on γ over the bounded-real LMIs (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DualBound {
    /// No gain with `‖K‖₂ ≤ gain_limit` has a common-Lyapunov certificate (X, Y) at any γ below
    /// this value (≥ 0).
    pub gamma: f64,
    /// The largest `‖K‖₂` the bound is proven for (rounding in the repaired dual).
    pub gain_limit: f64,
}

/// Why no bound was certified.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DualBoundError {
    #[error("no dual matrices")]
    Empty,
    #[error("dual matrix {vertex} is {found}x{found}, expected {expected}x{expected}")]
    Shape {
        vertex: usize,
        expected: usize,
        found: usize,
    },
    #[error("the dual matrices are zero or not finite")]
    Degenerate,
    #[error("D12 does not have full column rank at the repaired vertex: the Y-residual cannot be removed")]
    D12RankDeficient,
    #[error("the outputs that u cannot reach do not see every state (C1' N has rank below n): G cannot be made positive definite")]
    NoPositiveDirection,
    #[error("the repaired dual is not positive definite beyond rounding ({what})")]
    NotPositive { what: &'static str },
}

fn sym(m: &DMatrix<f64>) -> DMatrix<f64> {
    (m + m.transpose()) * 0.5
}

/// A bound on the rounding error of a product `a b` computed in floating point, entrywise in
/// Frobenius norm: `|fl(ab) − ab| ≤ k u |a||b|` with k the inner dimension (Higham, Thm 3.5).
fn product_error(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    let k = a.ncols() as f64;
    1.01 * k * U * a.abs().norm() * b.abs().norm()
}

/// Rounding error of a symmetric eigenvalue computed by nalgebra's QR iteration: a backward
/// error of a modest multiple of `n u ‖M‖_F`, hence (Weyl) the same bound on each eigenvalue.
fn eigen_error(m: &DMatrix<f64>) -> f64 {
    16.0 * m.nrows() as f64 * U * m.norm()
}

fn block(z: &DMatrix<f64>, r: std::ops::Range<usize>, c: std::ops::Range<usize>) -> DMatrix<f64> {
    z.view((r.start, c.start), (r.len(), c.len())).into_owned()
}

/// The repaired dual bound from the dual matrices `duals[i]` of the full bounded-real LMIs
/// `F_i ≺ 0` of `plants[i]` (same coordinates as the SDP that produced them), decay rate α.
pub fn hinf_dual_bound(
    plants: &[&Plant],
    duals: &[DMatrix<f64>],
    decay_rate: f64,
) -> Result<DualBound, DualBoundError> {
    let first = plants.first().ok_or(DualBoundError::Empty)?;
    let (n, nw, nu, nz) = (
        first.n_states(),
        first.n_disturbances(),
        first.n_inputs(),
        first.n_outputs(),
    );
    let size = n + nw + nz;
    if duals.len() != plants.len() {
        return Err(DualBoundError::Empty);
    }
    for (vertex, z) in duals.iter().enumerate() {
        if z.nrows() != size || z.ncols() != size {
            return Err(DualBoundError::Shape {
                vertex,
                expected: size,
                found: z.nrows(),
            });
        }
    }
    // Normalise so that c_J = 1 (the bound is a ratio; this only keeps magnitudes near 1).
    let cj: f64 = duals.iter().map(|z| gamma_weight(z, n)).sum();
    if !(cj.is_finite() && cj > 0.0) {
        return Err(DualBoundError::Degenerate);
    }
    let mut z: Vec<DMatrix<f64>> = duals.iter().map(|d| sym(d) / cj).collect();
    let (x_r, w_r, z_r) = (0..n, n..n + nw, n + nw..size);

    // The vertex that carries the most dual weight takes the repairs.
    let j = (0..z.len())
        .max_by(|&a, &b| gamma_weight(&z[a], n).total_cmp(&gamma_weight(&z[b], n)))
        .unwrap_or(0);
    let pj = plants[j];
    let r = pj.d12.transpose() * &pj.d12;
    let Some(r_chol) = r.clone().cholesky() else {
        return Err(DualBoundError::D12RankDeficient);
    };
    let svd_r = r.singular_values();
    if svd_r.min() <= 1e-12 * svd_r.max().max(f64::MIN_POSITIVE) {
        return Err(DualBoundError::D12RankDeficient);
    }
    // 1. Leading block positive definite with room, without touching E: add η V P Vᵀ with
    //    V = [I; 0; L], D12ᵀL = −B2ᵀ (so E(V P Vᵀ) = (B2ᵀ + D12ᵀL) P = 0), and η I to Z22. The
    //    direction is the anti-stable one of step 3 where it exists (then G gains too), else
    //    P = I, L = −D12 R⁻¹ B2ᵀ (G changes by η He(Ā₀), of either sign). The room η is of the
    //    order of the Y-residual's correction ‖D‖ (which then costs about ‖D‖²/η in Z33 below).
    let d_estimate = (&pj.d12 * r_chol.solve(&y_residual(plants, &z, n, nw))).norm();
    let directions: Vec<RepairDirection> = plants
        .iter()
        .map(|p| RepairDirection::for_plant(p, decay_rate))
        .collect::<Result<_, _>>()?;
    for (zi, dir) in z.iter_mut().zip(&directions) {
        let lead = block(zi, 0..n + nw, 0..n + nw);
        let eig = lead.clone().symmetric_eigen().eigenvalues.min();
        let eta = (1e-9 * zi.norm())
            .max(2.0 * d_estimate)
            .max(64.0 * eigen_error(&lead))
            + (-eig).max(0.0);
        for k in n..n + nw {
            zi[(k, k)] += eta;
        }
        dir.scaled(eta / dir.p_min).add_to(zi, n, nw);
    }

    // 2. Y-residual: Z31_j −= D12 (D12ᵀD12)⁻¹ E.
    let e = y_residual(plants, &z, n, nw);
    let correction = -(&pj.d12 * r_chol.solve(&e));
    add_z31(&mut z[j], &correction, n, nw);

    // 3. G ⪰ g I through the unreachable outputs: Z31_j += N W.
    let g = x_coefficient(plants, &z, n, nw, decay_rate);
    // The scale of G's terms: the target is far above their rounding (~1e-16 of it), far below
    // what it costs in the bound (through μ below, ~1e-7 relative).
    let g_scale: f64 = plants
        .iter()
        .zip(&z)
        .map(|(p, zi)| {
            let (z11, z31) = parts(zi, n, nw);
            z11.norm() * (p.a.norm() + decay_rate) + z31.norm() * p.c1.norm()
        })
        .sum();
    let g_target = 1e-10 * g_scale;
    let lambda = g.clone().symmetric_eigen().eigenvalues.min();
    let deficit = g_target - lambda;
    if deficit > 0.0 {
        let dir = &directions[j];
        if dir.g_gain > 0.0 {
            dir.scaled(1.5 * deficit / dir.g_gain)
                .add_to(&mut z[j], n, nw);
        } else {
            let null = left_null_basis(&pj.d12);
            let add = unreached_output_direction(pj, &null, deficit)
                .ok_or(DualBoundError::NoPositiveDirection)?;
            add_z31(&mut z[j], &add, n, nw);
        }
    }

    // 4. Every Z_i positive definite beyond rounding: Z33 += μ I by the Schur complement.
    for zi in z.iter_mut() {
        let lead = block(zi, 0..n + nw, 0..n + nw);
        let Some(chol) = lead.clone().cholesky() else {
            return Err(DualBoundError::NotPositive {
                what: "leading block",
            });
        };
        let b = block(zi, 0..n + nw, z_r.clone());
        let schur = block(zi, z_r.clone(), z_r.clone()) - b.transpose() * chol.solve(&b);
        let need = (-schur.symmetric_eigen().eigenvalues.min()).max(0.0);
        // Room above the Schur complement's edge: the leading block's own shift.
        let room = block(zi, 0..n + nw, 0..n + nw)
            .symmetric_eigen()
            .eigenvalues
            .min();
        let mu = need * (1.0 + 1e-6) + room.max(0.0) + 64.0 * eigen_error(zi);
        for k in z_r.clone() {
            zi[(k, k)] += mu;
        }
        // Rigorous check of the float matrix that the bound below uses.
        let lmin = zi.clone().symmetric_eigen().eigenvalues.min();
        if lmin <= 2.0 * eigen_error(zi) {
            return Err(DualBoundError::NotPositive { what: "Z" });
        }
    }

    // Certified quantities with their rounding.
    let g = x_coefficient(plants, &z, n, nw, decay_rate);
    let g_err = x_coefficient_error(plants, &z, n, nw, decay_rate) + eigen_error(&g);
    let g_cert = g.clone().symmetric_eigen().eigenvalues.min() - g_err;
    if g_cert <= 0.0 {
        return Err(DualBoundError::NotPositive { what: "G" });
    }
    let e = y_residual(plants, &z, n, nw);
    let e_err = y_residual_error(plants, &z, n, nw);
    // ‖E‖_* ≤ √rank ‖E‖_F.
    let e_nuclear = (nu.min(n) as f64).sqrt() * (e.norm() + e_err);
    let gain_limit = if e_nuclear > 0.0 {
        g_cert / (2.0 * e_nuclear)
    } else {
        f64::INFINITY
    };
    let mut c0 = 0.0;
    let mut c0_err = 0.0;
    let mut c_j = 0.0;
    for (p, zi) in plants.iter().zip(&z) {
        let z21 = block(zi, w_r.clone(), x_r.clone());
        let z32 = block(zi, z_r.clone(), w_r.clone());
        let b1t = p.b1.transpose();
        c0 += 2.0 * z21.dot(&b1t) + 2.0 * z32.dot(&p.d11);
        c0_err += 2.0
            * (n * nw + nz * nw + 2) as f64
            * U
            * (z21.abs().dot(&b1t.abs()) + z32.abs().dot(&p.d11.abs()));
        c_j += gamma_weight(zi, n);
    }
    let cj_err = 2.0 * size as f64 * U * c_j * z.len() as f64;
    let lower = (c0 - c0_err) / (c_j + cj_err);
    Ok(DualBound {
        gamma: lower.max(0.0),
        gain_limit,
    })
}

/// `c_J = tr Z22 + tr Z33` of one dual matrix.
fn gamma_weight(z: &DMatrix<f64>, n: usize) -> f64 {
    (n..z.nrows()).map(|k| z[(k, k)]).sum::<f64>().max(0.0)
}

fn add_z31(z: &mut DMatrix<f64>, d: &DMatrix<f64>, n: usize, nw: usize) {
    let nz = d.nrows();
    for r in 0..nz {
        for c in 0..n {
            z[(n + nw + r, c)] += d[(r, c)];
            z[(c, n + nw + r)] += d[(r, c)];
        }
    }
}

fn parts(z: &DMatrix<f64>, n: usize, nw: usize) -> (DMatrix<f64>, DMatrix<f64>) {
    let size = z.nrows();
    (block(z, 0..n, 0..n), block(z, n + nw..size, 0..n))
}

/// `E = Σ_i B2ᵀ Z11 + D12ᵀ Z31`.
fn y_residual(plants: &[&Plant], z: &[DMatrix<f64>], n: usize, nw: usize) -> DMatrix<f64> {
    let mut e = DMatrix::zeros(plants[0].n_inputs(), n);
    for (p, zi) in plants.iter().zip(z) {
        let (z11, z31) = parts(zi, n, nw);
        e += p.b2.transpose() * z11 + p.d12.transpose() * z31;
    }
    e
}

fn y_residual_error(plants: &[&Plant], z: &[DMatrix<f64>], n: usize, nw: usize) -> f64 {
    let mut err = 0.0;
    for (p, zi) in plants.iter().zip(z) {
        let (z11, z31) = parts(zi, n, nw);
        err += product_error(&p.b2.transpose(), &z11) + product_error(&p.d12.transpose(), &z31);
        // The sum of the two products and over vertices.
        err += 2.0 * U * ((p.b2.transpose() * &z11).norm() + (p.d12.transpose() * &z31).norm());
    }
    err * (1.0 + plants.len() as f64 * U)
}

/// `G = Σ_i Z11 A + Aᵀ Z11 + 2α Z11 + Z31ᵀ C1 + C1ᵀ Z31`.
fn x_coefficient(
    plants: &[&Plant],
    z: &[DMatrix<f64>],
    n: usize,
    nw: usize,
    decay_rate: f64,
) -> DMatrix<f64> {
    let mut g = DMatrix::zeros(n, n);
    for (p, zi) in plants.iter().zip(z) {
        let (z11, z31) = parts(zi, n, nw);
        let za = &z11 * &p.a;
        let zc = z31.transpose() * &p.c1;
        g += &za + za.transpose() + &z11 * (2.0 * decay_rate) + &zc + zc.transpose();
    }
    sym(&g)
}

fn x_coefficient_error(
    plants: &[&Plant],
    z: &[DMatrix<f64>],
    n: usize,
    nw: usize,
    decay_rate: f64,
) -> f64 {
    let mut err = 0.0;
    for (p, zi) in plants.iter().zip(z) {
        let (z11, z31) = parts(zi, n, nw);
        err += 2.0 * product_error(&z11, &p.a) + 2.0 * product_error(&z31.transpose(), &p.c1);
        let terms = 2.0 * (&z11 * &p.a).norm()
            + 2.0 * (z31.transpose() * &p.c1).norm()
            + 2.0 * decay_rate * z11.norm();
        err += 6.0 * U * terms;
    }
    err * (1.0 + plants.len() as f64 * U)
}

/// Step 3 when the outputs that u cannot reach see every state: `Z31 += N W` with
/// `W = (C1ᵀN)⁺ (3d/4)`, so that G gains `1.5 d I` (E does not change: `D12ᵀ N = 0`). `None`
/// when `C1ᵀN` has rank below n.
fn unreached_output_direction(
    p: &Plant,
    null: &DMatrix<f64>,
    deficit: f64,
) -> Option<DMatrix<f64>> {
    let n = p.n_states();
    if null.ncols() == 0 {
        return None;
    }
    let m = p.c1.transpose() * null; // n × (nz − rank)
    let svd = m.clone().svd(true, true);
    let smax = svd.singular_values.max();
    let rank = svd
        .singular_values
        .iter()
        .filter(|s| **s > 1e-10 * smax)
        .count();
    if rank < n {
        return None;
    }
    let m_pinv = svd.pseudo_inverse(1e-10 * smax).ok()?;
    Some(null * (m_pinv * (0.5 * deficit * 1.5)))
}

/// A positive semidefinite repair direction `V P Vᵀ`, `V = [I; 0; L]` with `D12ᵀ L = −B2ᵀ`,
/// so that adding it to a dual matrix leaves `E` unchanged and changes `G` by `He(P Ā)`,
/// `Ā = A + αI + Lᵀ C1`.
///
/// The anti-stable direction: `L = −D12 R⁻¹ B2ᵀ + N Cn S` (`Cn = Nᵀ C1`, N a basis of
/// `ker D12ᵀ`), so `Ā = Ā₀ + S Cnᵀ Cn` with `Ā₀ = A + αI − B2 R⁻¹ D12ᵀ C1`. With S the
/// stabilising solution of the filter Riccati equation `A₀ S + S A₀ᵀ − S Cnᵀ Cn S + I = 0` for
/// `A₀ = −Ā₀` (a Lyapunov equation when `Cn` is empty) and `P = S⁻¹`, `−Ā = A₀ − S CnᵀCn` is
/// stable and `He(P Ā) = S⁻² + Cnᵀ Cn ≻ 0`. It exists when every mode of `Ā₀` that `Cn` does
/// not see has `Re λ > 0`. Otherwise the plain direction `P = I`, `L = −D12 R⁻¹ B2ᵀ`, whose
/// `He(Ā₀)` may be indefinite (`g_gain ≤ 0`).
struct RepairDirection {
    p: DMatrix<f64>,
    l: DMatrix<f64>,
    /// λ_min(P).
    p_min: f64,
    /// λ_min(He(P Ā)).
    g_gain: f64,
}

/// The blocks `η P`, `η L P`, `η L P Lᵀ` of a scaled [`RepairDirection`].
struct Lift {
    z11: DMatrix<f64>,
    z31: DMatrix<f64>,
    z33: DMatrix<f64>,
}

impl Lift {
    fn add_to(&self, z: &mut DMatrix<f64>, n: usize, nw: usize) {
        let nz = self.z33.nrows();
        for r in 0..n {
            for c in 0..n {
                z[(r, c)] += self.z11[(r, c)];
            }
        }
        for r in 0..nz {
            for c in 0..nz {
                z[(n + nw + r, n + nw + c)] += self.z33[(r, c)];
            }
        }
        add_z31(z, &self.z31, n, nw);
    }
}

impl RepairDirection {
    fn for_plant(p: &Plant, decay_rate: f64) -> Result<Self, DualBoundError> {
        let chol = (p.d12.transpose() * &p.d12)
            .cholesky()
            .ok_or(DualBoundError::D12RankDeficient)?;
        let lift = -(&p.d12 * chol.solve(&p.b2.transpose()));
        let null = left_null_basis(&p.d12);
        Ok(
            Self::anti_stable(p, &lift, &null, decay_rate).unwrap_or_else(|| {
                let n = p.n_states();
                let a_bar0 =
                    &p.a + DMatrix::<f64>::identity(n, n) * decay_rate + lift.transpose() * &p.c1;
                let g_gain = (&a_bar0 + a_bar0.transpose())
                    .symmetric_eigen()
                    .eigenvalues
                    .min();
                RepairDirection {
                    p: DMatrix::identity(n, n),
                    l: lift,
                    p_min: 1.0,
                    g_gain,
                }
            }),
        )
    }

    fn anti_stable(
        p: &Plant,
        lift: &DMatrix<f64>,
        null: &DMatrix<f64>,
        decay_rate: f64,
    ) -> Option<Self> {
        let n = p.n_states();
        let identity = DMatrix::<f64>::identity(n, n);
        let a_bar0 = &p.a + &identity * decay_rate + lift.transpose() * &p.c1;
        let a0 = -&a_bar0;
        let cn = null.transpose() * &p.c1; // (nz − rank) × n
        let s = if cn.nrows() == 0 {
            crate::linalg::lyapunov::solve_lyapunov(&a0, &identity).ok()?
        } else {
            let r = DMatrix::<f64>::identity(cn.nrows(), cn.nrows());
            crate::riccati::solve_care(
                &a0.transpose(),
                &cn.transpose(),
                &identity,
                &r,
                None,
                &crate::riccati::CareOptions::default(),
            )
            .ok()?
            .p
        };
        let p_mat = sym(&sym(&s).cholesky()?.inverse());
        let l = lift + null * (&cn * &s); // nz × n
        let a_bar = &a_bar0 + (null * (&cn * &s)).transpose() * &p.c1;
        let pa = &p_mat * &a_bar;
        let g_gain = (&pa + pa.transpose()).symmetric_eigen().eigenvalues.min();
        let p_min = p_mat.clone().symmetric_eigen().eigenvalues.min();
        (g_gain.is_finite() && g_gain > 0.0 && p_min > 0.0).then_some(RepairDirection {
            p: p_mat,
            l,
            p_min,
            g_gain,
        })
    }

    fn scaled(&self, eta: f64) -> Lift {
        let z11 = &self.p * eta;
        let z31 = &self.l * &z11;
        let z33 = sym(&(&z31 * self.l.transpose()));
        Lift { z11, z31, z33 }
    }
}

/// An orthonormal basis of `ker D12ᵀ` (the output directions u cannot reach), nz × (nz − rank).
fn left_null_basis(d12: &DMatrix<f64>) -> DMatrix<f64> {
    let (nz, nu) = d12.shape();
    if nu == 0 {
        return DMatrix::identity(nz, nz);
    }
    // Full SVD of D12 through the eigenvectors of D12 D12ᵀ (nz × nz, small).
    let dd = d12 * d12.transpose();
    let eig = sym(&dd).symmetric_eigen();
    let top = eig.eigenvalues.max().max(f64::MIN_POSITIVE);
    let cols: Vec<usize> = (0..nz)
        .filter(|&k| eig.eigenvalues[k] <= 1e-12 * top)
        .collect();
    let mut basis = DMatrix::zeros(nz, cols.len());
    for (c, &k) in cols.iter().enumerate() {
        basis.set_column(c, &eig.eigenvectors.column(k));
    }
    basis
}

#[cfg(test)]
mod tests {
    //! Closed form: the scalar plant `x' = a x + w + b u`, `z = [x; u]` has
    //! `γ* = 1/√(a² + b²)` for a < 0 (see the formulation tests).
    use super::*;
    use crate::lmi::{SolveStatus, SolverSettings};
    use crate::plant::examples::{scalar_plant, unweighted_state_plant};
    use crate::synth::formulation::{hinf_lmis, FormulationOptions, GammaSpec};

    fn direct_duals(plants: &[&Plant]) -> (f64, Vec<DMatrix<f64>>) {
        let opts = FormulationOptions {
            eliminate_disturbance: false,
            ..FormulationOptions::default()
        };
        let lmis = hinf_lmis(plants, GammaSpec::Minimize, &opts).unwrap();
        let sol = lmis.problem.solve(&SolverSettings::default()).unwrap();
        assert_eq!(sol.status, SolveStatus::Solved);
        let duals = lmis
            .vertex_lmis
            .iter()
            .map(|id| sol.dual(*id).unwrap())
            .collect();
        (lmis.gamma.value(&sol), duals)
    }

    #[test]
    fn repaired_dual_bound_brackets_the_scalar_closed_form() {
        for (a, b) in [(-1.0f64, 1.0f64), (-2.0, 0.5), (-0.3, 3.0)] {
            let gamma_star = 1.0 / (a * a + b * b).sqrt();
            let plant = scalar_plant(a, b);
            let (gamma_direct, duals) = direct_duals(&[&plant]);
            let bound = hinf_dual_bound(&[&plant], &duals, 0.0).unwrap();
            assert!(
                bound.gamma <= gamma_star,
                "a={a} b={b}: {} > γ* {gamma_star}",
                bound.gamma
            );
            assert!(
                bound.gamma >= gamma_star * (1.0 - 1e-6),
                "a={a} b={b}: bound {} far below γ* {gamma_star}",
                bound.gamma
            );
            assert!(gamma_direct >= bound.gamma);
            // The rounding left after the repair is tiny: the bound covers every sane gain.
            assert!(bound.gain_limit >= 1e6, "gain limit {}", bound.gain_limit);
        }
    }

    /// Two vertices with the minimax closed form γ* = √5/3 (formulation tests).
    #[test]
    fn robust_dual_bound_is_below_the_two_vertex_closed_form() {
        let (v1, v2) = (scalar_plant(-1.0, 1.0), scalar_plant(1.0, 2.0));
        let gamma_star = 5f64.sqrt() / 3.0;
        let (_, duals) = direct_duals(&[&v1, &v2]);
        let bound = hinf_dual_bound(&[&v1, &v2], &duals, 0.0).unwrap();
        assert!(
            bound.gamma <= gamma_star && bound.gamma >= gamma_star * (1.0 - 1e-6),
            "{}",
            bound.gamma
        );
    }

    /// Without the repair, Clarabel's own dual fails the certificate's conditions: its Y-residual
    /// makes the gain limit meaningless and G is not positive definite.
    #[test]
    fn the_unrepaired_dual_is_no_certificate() {
        let plant = scalar_plant(-1.0, 1.0);
        let (_, duals) = direct_duals(&[&plant]);
        let z: Vec<DMatrix<f64>> = duals.iter().map(sym).collect();
        let cj: f64 = z.iter().map(|zi| gamma_weight(zi, 1)).sum();
        let z: Vec<DMatrix<f64>> = z.iter().map(|zi| zi / cj).collect();
        let g = x_coefficient(&[&plant], &z, 1, 1, 0.0);
        let e = y_residual(&[&plant], &z, 1, 1);
        let g_cert = g.symmetric_eigen().eigenvalues.min();
        // Either G is not positive or the residual limits the gains to a useless range.
        assert!(
            g_cert <= 0.0 || g_cert / (2.0 * e.norm()) < 1e6,
            "g {g_cert}, e {}",
            e.norm()
        );
    }

    /// `plant::examples::unweighted_state_plant`: γ* = 1/√2 and `C1ᵀN = [1; 0]` of rank 1 < n,
    /// so G gains its positive part through the anti-stable lift (step 3 in general), which
    /// exists because the mode that z does not see, `a2 = 1`, is unstable (`−Ā₀` is stable
    /// there). With a stable unseen mode (`a2 = −1`) no lift exists and no bound is claimed.
    #[test]
    fn dual_bound_through_the_anti_stable_lift_when_an_unstable_state_is_unweighted() {
        let gamma_star = 0.5f64.sqrt();
        let plant = unweighted_state_plant(1.0);
        let null = left_null_basis(&plant.d12);
        assert!(unreached_output_direction(&plant, &null, 1.0).is_none());
        let (gamma_direct, duals) = direct_duals(&[&plant]);
        let bound = hinf_dual_bound(&[&plant], &duals, 0.0).unwrap();
        assert!(
            bound.gamma <= gamma_star && bound.gamma >= gamma_star * (1.0 - 1e-5),
            "bound {} against γ* {gamma_star}",
            bound.gamma
        );
        assert!(gamma_direct >= bound.gamma);
        assert!(bound.gain_limit >= 1e6, "gain limit {}", bound.gain_limit);
        // The lift itself: ΔE = 0 and ΔG = η He(P Ā) positive definite, to rounding.
        let dir = RepairDirection::for_plant(&plant, 0.0).unwrap();
        assert!(dir.g_gain > 0.0);
        let Lift { z11, z31, .. } = dir.scaled(1e-3 / dir.g_gain);
        let de = plant.b2.transpose() * &z11 + plant.d12.transpose() * &z31;
        assert!(de.norm() <= 1e-12 * z11.norm(), "ΔE = {de}");
        let dg = &z11 * &plant.a
            + plant.a.transpose() * &z11
            + z31.transpose() * &plant.c1
            + plant.c1.transpose() * &z31;
        let lmin = dg.symmetric_eigen().eigenvalues.min();
        assert!((lmin - 1e-3).abs() <= 1e-9, "λ_min(ΔG) = {lmin}");
    }

    #[test]
    fn no_bound_is_claimed_when_a_stable_state_is_unweighted() {
        // The unseen mode a2 = −1 is stable: no anti-stable direction; the plain one's
        // He(Ā₀) = 2A is indefinite, and C1ᵀN = [1; 0] has rank 1 < n, so G cannot gain.
        let plant = unweighted_state_plant(-1.0);
        let dir = RepairDirection::for_plant(&plant, 0.0).unwrap();
        assert!(dir.g_gain <= 0.0);
        let (_, duals) = direct_duals(&[&plant]);
        assert!(matches!(
            hinf_dual_bound(&[&plant], &duals, 0.0),
            Err(DualBoundError::NoPositiveDirection)
        ));
    }
}
