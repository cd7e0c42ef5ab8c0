//! Analysis LMIs for a fixed gain over the box: certified upper bounds on the worst spectral
//! abscissa and the worst H∞ norm.
//!
//! The vertex closed loops `(A_i, B_i, C_i, D_i)` = `(A − B2 K, B1, C1 − D12 K, D11)` at vertex i
//! (`src/analysis/affine_loop.rs`: the image of the box is their convex hull). Two certificates:
//!
//! **Common P** (quadratic stability; covers time-varying δ(t) in the box, at any rate):
//!
//! ```text
//!   P ≻ 0,   (A_i − uI)ᵀ P + P (A_i − uI) ≺ 0  ∀i          ⇒  Re λ(A(δ)) < u on the box
//!   [[A_iᵀP + PA_i, P B_i, C_iᵀ], [B_iᵀP, −γI, D_iᵀ], [C_i, D_i, −γI]] ≺ 0  ∀i
//!                                                         ⇒  ‖T(δ)‖∞ < γ (L2 gain < γ, also time-varying)
//! ```
//! Both are affine in the vertex data for a fixed P, so they hold on the hull.
//!
//! **Vertex P with slack** (parameter-dependent Lyapunov matrix `P(θ) = Σ θ_i P_i`, common slack
//! F, H; Peaucelle, Arzelier, Bachelier & Bernussou, Systems & Control Letters 40, 2000; covers
//! constant δ only):
//!
//! ```text
//!   P_i ≻ 0,   [[He(F Ã_i), P_i − F + Ã_iᵀHᵀ], [·, −He(H)]] ≺ 0      Ã_i = A_i − uI
//!   [[He(F A_i), P_i − F + A_iᵀHᵀ, F B_i, C_iᵀ],
//!    [·,         −He(H),          H B_i, 0    ],
//!    [·,         ·,               −γI,   D_iᵀ ],    ≺ 0
//!    [·,         ·,               ·,     −γI  ]]
//! ```
//! Derivation (checked here, not recalled): along `ẋ = Ax + Bw`, i.e. `[A, −I, B] ξ = 0` for
//! `ξ = (x, ẋ, w)`, the bounded-real inequality is `2xᵀPẋ − γ|w|² + |Cx + Dw|²/γ < 0`. Finsler's
//! lemma with the multiplier `[F; H; 0]` adds `He([F; H; 0] [A, −I, B])`, which vanishes on
//! that subspace, and a Schur complement of the `|z|²/γ` term gives the matrix above: if it is
//! ≺ 0 with `P ≻ 0`, then on every trajectory `d/dt xᵀPx < γ|w|² − |z|²/γ` (and, with w = 0,
//! `xᵀ(AᵀP + PA)x < 0`): the system is stable with ‖T‖∞ < γ. The stability form is the same
//! without the w and z blocks (`[x; ẋ]ᵀ[[0, P], [P, 0]][x; ẋ] = 2xᵀP(Ax)`). For fixed F, H the
//! matrix is affine in `(P_i, A_i, B_i, C_i, D_i)`, so vertex LMIs give the inequality at every
//! convex combination with `P(θ) = Σ θ_i P_i ≻ 0` — every constant δ in the box. With `F = P`,
//! `H = εI` the stability form is `[[He(PA), εAᵀ], [εA, −2εI]]`, whose Schur complement is
//! `He(PA) + (ε/2)AᵀA`: a strict common-P certificate gives a vertex-P one for small ε, so the
//! vertex bound is never worse (`tests` check both on closed forms).
//!
//! **Bounds.** The stability LMIs are not jointly convex in u; the smallest certified u is found
//! by bisection between the search's lower bound and the free bound of `P = I`
//! (`max_i λ_max(A_i + A_iᵀ)/2`), each level an SDP `min s` with the LMIs `⪯ sI` and a trace
//! normalisation (`s < 0` ⇔ a certificate at that level). For the common P, the level each
//! solved P proves is computed exactly (`u(P) = max_i λ_max(L⁻¹ He(P A_i) L⁻ᵀ)/2`, `P = LLᵀ`).
//! The H∞ LMIs are linear in γ: one SDP `min γ` each, then the exact level of the solved
//! matrices by the Schur complement of the `−γI` block: `γ(P…) = max_i λ_max(S₀ + Rᵀ(−Q)⁻¹R)` for
//! `M_i = [[Q, R], [Rᵀ, S₀ − γI]]`.
//!
//! **Verification.** No bound is reported on the solver's word: every certificate is assembled
//! again from the solved numbers and the vertex data with rounding bounds
//! (`src/analysis/rounding.rs`: `Bounded`), and counts only when the rounding-aware
//! `λ_max` of every LMI is negative and the rounding-aware `λ_min` of every P (P_i) positive, at
//! the level reported — so the inequality holds exactly for the stored plant data, gain and
//! certificate. The level is raised step by step (1e-12 … 1e-6 relative) until that check passes.

use super::affine_loop::{AffineLoop, BoundedLoop};
use super::rounding::Bounded;
use crate::lmi::{
    AffineForm, AffineMatrix, LmiError, LmiProblem, MatrixVar, SolverSettings, SymmetricVar,
    Variable,
};
use nalgebra::DMatrix;
use rayon::prelude::*;
use serde::Serialize;
use std::time::Instant;

/// Most vertices for the common-P LMIs (one LMI per vertex).
pub const MAX_COMMON_VERTICES: u64 = 4096;
/// Most vertices for the vertex-P LMIs (a Lyapunov matrix per vertex).
pub const MAX_SLACK_VERTICES: u64 = 1024;

/// Relative steps by which a computed level is raised until its certificate verifies.
const LEVEL_STEPS: [f64; 5] = [1e-12, 1e-10, 1e-9, 1e-8, 1e-6];

/// Which LMI certificate a bound comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum CertificateKind {
    /// One Lyapunov matrix at every vertex: covers time-varying parameters as well.
    Common,
    /// A Lyapunov matrix per vertex with common slack variables: constant parameters only.
    Vertex,
}

impl CertificateKind {
    /// `"common"` or `"vertex"`.
    pub fn name(self) -> &'static str {
        match self {
            CertificateKind::Common => "common",
            CertificateKind::Vertex => "vertex",
        }
    }
}

/// The vertex closed loops with rounding bounds.
pub struct VertexLoops {
    loops: Vec<BoundedLoop>,
    /// `max(1, max_i ‖A_i‖_F)`: the scale of the levels.
    scale: f64,
}

impl VertexLoops {
    /// Every vertex of `family` (the caller checks the count against the caps above).
    pub fn of(family: &AffineLoop) -> Self {
        let count = 1u64 << family.n_parameters();
        let loops: Vec<BoundedLoop> = (0..count)
            .into_par_iter()
            .map(|i| family.vertex_bounded(i))
            .collect();
        let scale = loops.iter().map(|l| l.a.value.norm()).fold(1.0, f64::max);
        VertexLoops { loops, scale }
    }

    /// Number of vertices.
    pub fn len(&self) -> usize {
        self.loops.len()
    }

    fn n(&self) -> usize {
        self.loops[0].a.value.nrows()
    }

    /// The free common-P bound of `P = I`: `max_i λ_max((A_i + A_iᵀ)/2)`, verified.
    pub fn identity_level(&self) -> Option<f64> {
        let n = self.n();
        let level = self
            .loops
            .iter()
            .map(|l| {
                ((&l.a.value + l.a.value.transpose()) * 0.5)
                    .symmetric_eigen()
                    .eigenvalues
                    .max()
            })
            .fold(f64::NEG_INFINITY, f64::max);
        self.verify_common_stability(&DMatrix::identity(n, n), level)
    }

    /// The smallest `u' ≥ u` (stepping as [`LEVEL_STEPS`]) at which `P` verifiably proves
    /// `Re λ < u'` at every vertex.
    fn verify_common_stability(&self, p: &DMatrix<f64>, u: f64) -> Option<f64> {
        if !u.is_finite() || Bounded::exact(p).lambda_min_bound() <= 0.0 {
            return None;
        }
        let pb = Bounded::exact(p);
        let n = self.n();
        LEVEL_STEPS.iter().find_map(|&step| {
            let level = u + step * self.scale;
            let shift = Bounded::exact(&(DMatrix::identity(n, n) * level));
            let ok = self.loops.par_iter().all(|l| {
                let m = pb.mul(&l.a.minus(&shift)).plus_transpose();
                m.lambda_max_bound() < 0.0
            });
            ok.then_some(level)
        })
    }

    /// Whether the vertex-P certificate `(P_i, F, H)` verifiably proves `Re λ < u` at every
    /// constant δ of the box.
    fn verify_vertex_stability(
        &self,
        p: &[DMatrix<f64>],
        f: &DMatrix<f64>,
        h: &DMatrix<f64>,
        u: f64,
    ) -> bool {
        let n = self.n();
        let (fb, hb) = (Bounded::exact(f), Bounded::exact(h));
        let shift = Bounded::exact(&(DMatrix::identity(n, n) * u));
        let neg_he_h = hb.plus_transpose().scaled(-1.0);
        self.loops.par_iter().zip(p).all(|(l, pi)| {
            let pb = Bounded::exact(pi);
            if pb.lambda_min_bound() <= 0.0 {
                return false;
            }
            let a = l.a.minus(&shift);
            let m11 = fb.mul(&a).plus_transpose();
            let m12 = pb.minus(&fb).plus(&hb.mul(&a).transpose());
            let m = Bounded::blocks(
                &[n, n],
                &[n, n],
                &[
                    vec![Some(&m11), Some(&m12)],
                    vec![Some(&m12.transpose()), Some(&neg_he_h)],
                ],
            );
            m.lambda_max_bound() < 0.0
        })
    }

    fn settings(deadline: Option<Instant>) -> Option<SolverSettings> {
        let mut s = SolverSettings::default();
        if let Some(d) = deadline {
            let left = d.saturating_duration_since(Instant::now()).as_secs_f64();
            if left <= 0.0 {
                return None;
            }
            s.time_limit = Some(left);
        }
        Some(s)
    }

    /// The common-P SDP at level u: `min s` s.t. `He(P(A_i − uI)) ⪯ sI`, `P ⪰ 0`, `tr P = n`.
    /// Returns the level its P verifiably proves, when `s < 0`.
    fn common_stability_at(
        &self,
        u: f64,
        deadline: Option<Instant>,
    ) -> Result<Option<f64>, LmiError> {
        let Some(settings) = Self::settings(deadline) else {
            return Ok(None);
        };
        let n = self.n();
        let mut prob = LmiProblem::new();
        let p = prob.symmetric(n);
        let s = prob.scalar();
        let s_eye = AffineMatrix::identity_times(n, &s.form());
        for l in &self.loops {
            let a = &l.a.value - DMatrix::identity(n, n) * u;
            let he = p.expr().right_mul(&a)?.plus_transpose()?;
            prob.add_negative(he.minus(&s_eye)?, 0.0)?;
        }
        prob.add_positive(p.expr(), 0.0)?;
        prob.add_equality(p.expr().trace().plus(&AffineForm::constant(-(n as f64))))?;
        prob.minimize(s.form())?;
        let sol = prob.solve(&settings)?;
        if !sol.status.has_solution() || !(sol.scalar(&s) < 0.0) {
            return Ok(None);
        }
        let pm = sol.value(&p);
        let pm = (&pm + pm.transpose()) * 0.5;
        Ok(self
            .common_level_of(&pm)
            .and_then(|lv| self.verify_common_stability(&pm, lv.min(u))))
    }

    /// `u(P) = max_i λ_max(L⁻¹ He(P A_i) L⁻ᵀ)/2` with `P = LLᵀ` (floating point; verified by the
    /// caller).
    fn common_level_of(&self, p: &DMatrix<f64>) -> Option<f64> {
        let chol = p.clone().cholesky()?;
        let l = chol.l();
        let l_inv = l.clone().try_inverse()?;
        let level = self
            .loops
            .iter()
            .map(|lp| {
                let he = p * &lp.a.value + lp.a.value.transpose() * p;
                let m = &l_inv * he * l_inv.transpose();
                ((&m + m.transpose()) * 0.25)
                    .symmetric_eigen()
                    .eigenvalues
                    .max()
            })
            .fold(f64::NEG_INFINITY, f64::max);
        level.is_finite().then_some(level)
    }

    /// The vertex-P SDP at level u: `min s` s.t. the stability LMIs `⪯ sI`, `P_i ⪰ 0`,
    /// `Σ tr P_i = N n`; whether its solution verifiably certifies u.
    fn vertex_stability_at(&self, u: f64, deadline: Option<Instant>) -> Result<bool, LmiError> {
        let Some(settings) = Self::settings(deadline) else {
            return Ok(false);
        };
        let n = self.n();
        let mut prob = LmiProblem::new();
        let ps: Vec<SymmetricVar> = (0..self.len()).map(|_| prob.symmetric(n)).collect();
        let f = prob.matrix(n, n);
        let h = prob.matrix(n, n);
        let s = prob.scalar();
        let s_eye = AffineMatrix::identity_times(2 * n, &s.form());
        let neg_he_h = h.expr().plus_transpose()?.scaled(-1.0);
        let mut trace = AffineForm::constant(-((self.len() * n) as f64));
        for (l, p) in self.loops.iter().zip(&ps) {
            let a = &l.a.value - DMatrix::identity(n, n) * u;
            let m11 = f.expr().right_mul(&a)?.plus_transpose()?;
            let m12 = p
                .expr()
                .minus(&f.expr())?
                .plus(&h.expr().right_mul(&a)?.transpose())?;
            let m21 = m12.transpose();
            let m = AffineMatrix::blocks(&[
                vec![Some(&m11), Some(&m12)],
                vec![Some(&m21), Some(&neg_he_h)],
            ])?;
            prob.add_negative(m.minus(&s_eye)?, 0.0)?;
            prob.add_positive(p.expr(), 0.0)?;
            trace = trace.plus(&p.expr().trace());
        }
        prob.add_equality(trace)?;
        prob.minimize(s.form())?;
        let sol = prob.solve(&settings)?;
        if !sol.status.has_solution() || !(sol.scalar(&s) < 0.0) {
            return Ok(false);
        }
        let pv: Vec<DMatrix<f64>> = ps
            .iter()
            .map(|p| {
                let m = sol.value(p);
                (&m + m.transpose()) * 0.5
            })
            .collect();
        Ok(self.verify_vertex_stability(&pv, &sol.value(&f), &sol.value(&h), u))
    }

    /// Whether the certificate of `kind` verifiably proves every closed loop stable (decay rate
    /// 0: for the common P, a verified level below 0).
    pub fn stable_at_zero(
        &self,
        kind: CertificateKind,
        deadline: Option<Instant>,
    ) -> Result<bool, LmiError> {
        match kind {
            CertificateKind::Common => Ok(self
                .common_stability_at(0.0, deadline)?
                .is_some_and(|level| level < 0.0)),
            CertificateKind::Vertex => self.vertex_stability_at(0.0, deadline),
        }
    }

    /// The smallest certified upper bound on the worst spectral abscissa by the given
    /// certificate, bisected between `lower` (no certificate can go below the true worst, which
    /// is at least `lower`) and `upper` (certified already, or +∞) to width `tolerance`.
    /// `None` when no level could be certified. Counts the SDPs in `solves`.
    pub fn abscissa_bound(
        &self,
        kind: CertificateKind,
        lower: f64,
        upper: Option<f64>,
        tolerance: f64,
        deadline: Option<Instant>,
        solves: &mut usize,
    ) -> Result<Option<f64>, LmiError> {
        let free = self.identity_level();
        let top = match (upper, free) {
            (Some(a), Some(b)) => a.min(b),
            (Some(a), None) => a,
            (None, Some(b)) => b,
            (None, None) => return Ok(None),
        };
        let probe = |u: f64, solves: &mut usize| -> Result<Option<f64>, LmiError> {
            *solves += 1;
            match kind {
                CertificateKind::Common => self.common_stability_at(u, deadline),
                CertificateKind::Vertex => Ok(self.vertex_stability_at(u, deadline)?.then_some(u)),
            }
        };
        // The P = I bound (and `upper`) are common certificates. The vertex SDPs are asked
        // inside the bracket only (a vertex certificate is never worse than a common one): on
        // the 256-vertex TWIP boxes each costs about 15 s, so the first probe is the midpoint.
        let mut certified = match kind {
            CertificateKind::Common => Some(top),
            CertificateKind::Vertex => None,
        };
        let (mut top, bracket_top) = (top, top);
        let mut lo = if lower.is_finite() && lower < top {
            lower
        } else {
            top - 1.0
        };
        let tol = tolerance * lo.abs().max(top.abs()).max(1e-6 * self.scale);
        while top - lo > tol {
            if deadline.is_some_and(|d| Instant::now() >= d) {
                break;
            }
            let mid = 0.5 * (lo + top);
            match probe(mid, solves)? {
                Some(c) => {
                    top = c.min(mid).max(lo);
                    certified = Some(certified.map_or(c, |b| b.min(c)));
                }
                None => lo = mid,
            }
        }
        if certified.is_none() && kind == CertificateKind::Vertex {
            // Nothing inside the bracket verified (the common bound may be tight): ask at its top,
            // a little higher until an answer verifies.
            for step in [0.0, 1e-9, 1e-7] {
                if deadline.is_some_and(|d| Instant::now() >= d) {
                    break;
                }
                let u = bracket_top + step * bracket_top.abs().max(1e-6 * self.scale);
                if let Some(c) = probe(u, solves)? {
                    certified = Some(c);
                    break;
                }
            }
        }
        Ok(certified)
    }

    /// The certified upper bound on the worst H∞ norm by the given certificate (one SDP
    /// `min γ`, then the exact level of its solution, verified). `None` without a certificate.
    pub fn hinf_bound(
        &self,
        kind: CertificateKind,
        deadline: Option<Instant>,
    ) -> Result<Option<f64>, LmiError> {
        let Some(settings) = Self::settings(deadline) else {
            return Ok(None);
        };
        let l0 = &self.loops[0];
        let (n, nw, nz) = (self.n(), l0.b.value.ncols(), l0.c.value.nrows());
        if nw == 0 || nz == 0 {
            return Ok(None);
        }
        let margin = 1e-9 * self.scale;
        let mut prob = LmiProblem::new();
        let gamma = prob.scalar();
        let g_w = AffineMatrix::identity_times(nw, &gamma.form().scaled(-1.0));
        let g_z = AffineMatrix::identity_times(nz, &gamma.form().scaled(-1.0));
        match kind {
            CertificateKind::Common => {
                let p = prob.symmetric(n);
                for l in &self.loops {
                    let (a, b, c, d) = (&l.a.value, &l.b.value, &l.c.value, &l.d.value);
                    let m11 = p.expr().right_mul(a)?.plus_transpose()?;
                    let m12 = p.expr().right_mul(b)?;
                    let m13 = AffineMatrix::constant(&c.transpose());
                    let m23 = AffineMatrix::constant(&d.transpose());
                    let m = AffineMatrix::blocks(&[
                        vec![Some(&m11), Some(&m12), Some(&m13)],
                        vec![Some(&m12.transpose()), Some(&g_w), Some(&m23)],
                        vec![Some(&m13.transpose()), Some(&m23.transpose()), Some(&g_z)],
                    ])?;
                    prob.add_negative(m, margin)?;
                }
                prob.add_positive(p.expr(), margin)?;
                prob.minimize(gamma.form())?;
                let sol = prob.solve(&settings)?;
                if !sol.status.has_solution() {
                    return Ok(None);
                }
                let pm = sol.value(&p);
                let pm = (&pm + pm.transpose()) * 0.5;
                Ok(self.verify_hinf(kind, &[pm], None))
            }
            CertificateKind::Vertex => {
                let ps: Vec<SymmetricVar> = (0..self.len()).map(|_| prob.symmetric(n)).collect();
                let f: MatrixVar = prob.matrix(n, n);
                let h: MatrixVar = prob.matrix(n, n);
                let neg_he_h = h.expr().plus_transpose()?.scaled(-1.0);
                for (l, p) in self.loops.iter().zip(&ps) {
                    let (a, b, c, d) = (&l.a.value, &l.b.value, &l.c.value, &l.d.value);
                    let m11 = f.expr().right_mul(a)?.plus_transpose()?;
                    let m12 = p
                        .expr()
                        .minus(&f.expr())?
                        .plus(&h.expr().right_mul(a)?.transpose())?;
                    let m13 = f.expr().right_mul(b)?;
                    let m14 = AffineMatrix::constant(&c.transpose());
                    let m23 = h.expr().right_mul(b)?;
                    let m34 = AffineMatrix::constant(&d.transpose());
                    let m = AffineMatrix::blocks(&[
                        vec![Some(&m11), Some(&m12), Some(&m13), Some(&m14)],
                        vec![Some(&m12.transpose()), Some(&neg_he_h), Some(&m23), None],
                        vec![
                            Some(&m13.transpose()),
                            Some(&m23.transpose()),
                            Some(&g_w),
                            Some(&m34),
                        ],
                        vec![
                            Some(&m14.transpose()),
                            None,
                            Some(&m34.transpose()),
                            Some(&g_z),
                        ],
                    ])?;
                    prob.add_negative(m, margin)?;
                    prob.add_positive(p.expr(), margin)?;
                }
                prob.minimize(gamma.form())?;
                let sol = prob.solve(&settings)?;
                if !sol.status.has_solution() {
                    return Ok(None);
                }
                let pv: Vec<DMatrix<f64>> = ps
                    .iter()
                    .map(|p| {
                        let m = sol.value(p);
                        (&m + m.transpose()) * 0.5
                    })
                    .collect();
                Ok(self.verify_hinf(kind, &pv, Some((&sol.value(&f), &sol.value(&h)))))
            }
        }
    }

    /// The blocks `(Q, R, S₀)` of the bounded-real matrix at vertex i, `M = [[Q, R], [Rᵀ, S₀ − γI]]`,
    /// with rounding bounds. `p` is P (common) or P_i; `slack` is `(F, H)` for the vertex form.
    fn hinf_blocks(
        &self,
        l: &BoundedLoop,
        p: &DMatrix<f64>,
        slack: Option<(&DMatrix<f64>, &DMatrix<f64>)>,
    ) -> (Bounded, Bounded, Bounded) {
        let n = self.n();
        let (nw, nz) = (l.b.value.ncols(), l.c.value.nrows());
        let pb = Bounded::exact(p);
        let ct = l.c.transpose();
        let s0 = Bounded::blocks(
            &[nw, nz],
            &[nw, nz],
            &[vec![None, Some(&l.d.transpose())], vec![Some(&l.d), None]],
        );
        match slack {
            None => {
                let q = pb.mul(&l.a).plus_transpose();
                let pbm = pb.mul(&l.b);
                let r = Bounded::blocks(&[n], &[nw, nz], &[vec![Some(&pbm), Some(&ct)]]);
                (q, r, s0)
            }
            Some((f, h)) => {
                let (fb, hb) = (Bounded::exact(f), Bounded::exact(h));
                let m11 = fb.mul(&l.a).plus_transpose();
                let m12 = pb.minus(&fb).plus(&hb.mul(&l.a).transpose());
                let m22 = hb.plus_transpose().scaled(-1.0);
                let q = Bounded::blocks(
                    &[n, n],
                    &[n, n],
                    &[
                        vec![Some(&m11), Some(&m12)],
                        vec![Some(&m12.transpose()), Some(&m22)],
                    ],
                );
                let fbm = fb.mul(&l.b);
                let hbm = hb.mul(&l.b);
                let r = Bounded::blocks(
                    &[n, n],
                    &[nw, nz],
                    &[vec![Some(&fbm), Some(&ct)], vec![Some(&hbm), None]],
                );
                (q, r, s0)
            }
        }
    }

    /// The exact H∞ level of the solved matrices (Schur complement of the `−γI` block, module
    /// docs), raised until the rounding-aware check of every LMI and every P passes.
    fn verify_hinf(
        &self,
        kind: CertificateKind,
        p: &[DMatrix<f64>],
        slack: Option<(&DMatrix<f64>, &DMatrix<f64>)>,
    ) -> Option<f64> {
        if p.iter()
            .any(|pi| Bounded::exact(pi).lambda_min_bound() <= 0.0)
        {
            return None;
        }
        let pick = |i: usize| match kind {
            CertificateKind::Common => &p[0],
            CertificateKind::Vertex => &p[i],
        };
        let blocks: Vec<(Bounded, Bounded, Bounded)> = self
            .loops
            .par_iter()
            .enumerate()
            .map(|(i, l)| self.hinf_blocks(l, pick(i), slack))
            .collect();
        let level = blocks
            .par_iter()
            .map(|(q, r, s0)| {
                let neg_q = (&q.value + q.value.transpose()) * -0.5;
                let chol = neg_q.cholesky()?;
                let m = r.value.transpose() * chol.solve(&r.value) + &s0.value;
                let top = ((&m + m.transpose()) * 0.5)
                    .symmetric_eigen()
                    .eigenvalues
                    .max();
                top.is_finite().then_some(top.max(0.0))
            })
            .try_reduce(|| 0.0, |a, b| Some(a.max(b)))?;
        let gamma_scale = level.max(f64::MIN_POSITIVE);
        LEVEL_STEPS.iter().find_map(|&step| {
            let gamma = level + step * gamma_scale.max(1e-3 * self.scale.min(1.0));
            let ok = blocks.par_iter().all(|(q, r, s0)| {
                let m_s = s0.minus(
                    &Bounded::exact(&DMatrix::identity(s0.value.nrows(), s0.value.nrows()))
                        .scaled(gamma),
                );
                let (hq, hs) = (q.value.nrows(), s0.value.nrows());
                let m = Bounded::blocks(
                    &[hq, hs],
                    &[hq, hs],
                    &[
                        vec![Some(q), Some(r)],
                        vec![Some(&r.transpose()), Some(&m_s)],
                    ],
                );
                m.lambda_max_bound() < 0.0
            });
            ok.then_some(gamma)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plant::{Plant, PlantDirection, UncertainParameter, UncertainPlant};

    fn m(r: usize, c: usize, v: &[f64]) -> DMatrix<f64> {
        DMatrix::from_row_slice(r, c, v)
    }

    /// `x' = a(δ) x + b(δ) w`, `z = c(δ) x`, `u` with no effect (B2 = 0, K = 0).
    fn scalar_family(a: (f64, f64), b: (f64, f64), c: (f64, f64), range: f64) -> AffineLoop {
        let nominal = Plant::new(
            m(1, 1, &[a.0]),
            m(1, 1, &[b.0]),
            m(1, 1, &[0.0]),
            m(1, 1, &[c.0]),
            None,
            m(1, 1, &[0.0]),
        )
        .unwrap();
        let param = UncertainParameter {
            name: "d".into(),
            lo: -range,
            hi: range,
            direction: PlantDirection {
                a: Some(m(1, 1, &[a.1])),
                b1: Some(m(1, 1, &[b.1])),
                c1: Some(m(1, 1, &[c.1])),
                ..Default::default()
            },
        };
        let plant = UncertainPlant::new(nominal, vec![param]).unwrap();
        AffineLoop::new(&plant, &m(1, 1, &[0.0]))
    }

    /// x' = −x + (1 + δ) w, z = (1 − δ) x, δ ∈ [−½, ½]: ‖T(δ)‖∞ = 1 − δ² (at ω = 0), worst 1 at
    /// δ = 0 while both vertices give ¾. Common P (scalar p): the bounded-real inequality at
    /// vertex (b, c) is `p² b² − 2pγ + c² < 0`, i.e. `γ > (p b² + c²/p)/2`; with the vertex pairs
    /// (½, 3⁄2) and (3⁄2, ½) the smallest max over p is at p = 1: γ = 5/4 — conservative. The
    /// vertex-P bound must lie in [1, 5/4] (sound: the hull contains δ = 0).
    #[test]
    fn hinf_common_bound_is_the_closed_form_and_vertex_bound_is_sound() {
        let family = scalar_family((-1.0, 0.0), (1.0, 1.0), (1.0, -1.0), 0.5);
        let v = VertexLoops::of(&family);
        let common = v
            .hinf_bound(CertificateKind::Common, None)
            .unwrap()
            .unwrap();
        assert!((common - 1.25).abs() < 1e-6, "{common}");
        assert!(common >= 1.25 - 1e-9, "not sound: {common}");
        let vertex = v
            .hinf_bound(CertificateKind::Vertex, None)
            .unwrap()
            .unwrap();
        assert!(
            vertex >= 1.0 - 1e-12 && vertex <= common * (1.0 + 1e-6),
            "{vertex}"
        );
    }

    /// x' = (−1 + δ) x + w, z = x, δ ∈ [−½, ½]: ‖T(δ)‖∞ = 1/|a(δ)|, worst 2 at δ = ½. The common
    /// P = 1 satisfies `p² + 2aγp + 1 < 0` at both vertices for every γ > 2: the bound is 2.
    #[test]
    fn hinf_bound_at_an_edge_worst_case_is_tight() {
        let family = scalar_family((-1.0, 1.0), (1.0, 0.0), (1.0, 0.0), 0.5);
        let v = VertexLoops::of(&family);
        for kind in [CertificateKind::Common, CertificateKind::Vertex] {
            let g = v.hinf_bound(kind, None).unwrap().unwrap();
            assert!((2.0..2.0 + 1e-6).contains(&g), "{kind:?}: {g}");
        }
    }

    /// Scalar a(δ) = −1 + δ, δ ∈ [−½, ½]: the worst abscissa is −½ at δ = ½, and every P
    /// proves exactly that: both certificates bracket −½ to 1e-6.
    #[test]
    fn abscissa_bounds_of_a_scalar_family_are_tight() {
        let family = scalar_family((-1.0, 1.0), (1.0, 0.0), (1.0, 0.0), 0.5);
        let v = VertexLoops::of(&family);
        let mut solves = 0;
        // The vertex SDPs are asked strictly inside the bracket: give it a weaker lower end.
        for (kind, lower) in [
            (CertificateKind::Common, -0.5),
            (CertificateKind::Vertex, -0.6),
        ] {
            let u = v
                .abscissa_bound(kind, lower, None, 1e-8, None, &mut solves)
                .unwrap()
                .unwrap();
            assert!((-0.5..-0.5 + 1e-6).contains(&u), "{kind:?}: {u}");
        }
    }
}
