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
//! **Coordinates.** Everything above is posed in state coordinates `x̃ = T x`
//! ([`AnalysisCoordinates`], by default recentred at the nominal closed loop's Lyapunov matrix):
//! the vertex data `Ã_i = T A_i T⁻¹`, `B̃_i = T B_i`, `C̃_i = C_i T⁻¹`, and a certificate `P̃`
//! stands for `P = Tᵀ P̃ T`. With `E = T T⁻¹` for the *computed* `T⁻¹` (≈ I, with rounding
//! bounds), the congruence by `T⁻¹` maps `He(P A_i)` to `He(Eᵀ P̃ Ã_i)`, `P` to `Eᵀ P̃ E`, the
//! H∞ blocks `P B_i`, `C_iᵀ` to `Eᵀ P̃ B̃_i`, `C̃_iᵀ`, and the slack blocks with `F = Tᵀ F̃ T`,
//! `H = Tᵀ H̃ T` to `Eᵀ F̃ Ã_i`, `Eᵀ(P̃_i − F̃)E + Ã_iᵀ H̃ᵀ E`, `−He(Eᵀ H̃ E)`, `Eᵀ F̃ B̃_i`,
//! `Eᵀ H̃ B̃_i`. A congruent `Sᵀ M S` that is strictly definite forces S to be nonsingular, so
//! its check proves the original inequality for the exact real matrix P, whether or not the
//! computed `T⁻¹` is an exact inverse. The SDPs themselves use `E = I`.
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

/// How a common-P stability SDP ended.
enum Attempt {
    /// A verified level with its P̃.
    Certified(f64, DMatrix<f64>),
    /// No verified level; the solved P̃ when it is positive definite.
    Missed(Option<DMatrix<f64>>),
}

/// Times a missed common-P stability SDP is solved again, recentred at its own P̃.
const RECENTRE_RETRIES: usize = 3;

/// Vertices added to the active set of a common-P stability SDP at a time.
const ACTIVE_BATCH: usize = 16;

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

/// State coordinates `x̃ = T x` in which the analysis LMIs are posed (module docs,
/// "Coordinates"). `t_inv` is a computed approximation of `T⁻¹`; nothing relies on it being exact.
#[derive(Debug, Clone, PartialEq)]
pub struct AnalysisCoordinates {
    t: DMatrix<f64>,
    t_inv: DMatrix<f64>,
}

impl AnalysisCoordinates {
    /// The plant's own coordinates (`T = I`).
    pub fn identity(n: usize) -> Self {
        AnalysisCoordinates {
            t: DMatrix::identity(n, n),
            t_inv: DMatrix::identity(n, n),
        }
    }

    /// Recentred at the nominal closed loop: `T = P₀^{1/2}` for the solution of
    /// `A₀ᵀ P₀ + P₀ A₀ + I = 0` at δ = 0, scaled to unit determinant, so that `P₀` becomes the
    /// identity. The plant's own coordinates when `A₀` is not stable or the solve fails.
    pub fn recentred(family: &AffineLoop) -> Self {
        let n = family.n_states();
        let a0 = family.a_at(&vec![0.0; family.n_parameters()]);
        let p0 = crate::linalg::solve_lyapunov(&a0.transpose(), &DMatrix::identity(n, n));
        p0.ok()
            .and_then(|p0| Self::identity(n).recentred_at(&p0))
            .unwrap_or_else(|| Self::identity(n))
    }

    /// The coordinates in which the quadratic form `P̃` of these coordinates becomes the identity:
    /// `T' = P̃^{1/2} T` (scaled to unit determinant), `P = Tᵀ P̃ T = c T'ᵀ T'`. `None` unless `P̃`
    /// is positive definite with a finite result.
    pub fn recentred_at(&self, p_t: &DMatrix<f64>) -> Option<Self> {
        let n = p_t.nrows();
        let eig = ((p_t + p_t.transpose()) * 0.5).symmetric_eigen();
        if eig.eigenvalues.iter().any(|&l| !(l > 0.0 && l.is_finite())) {
            return None;
        }
        // Unit determinant: the geometric mean of the eigenvalues becomes 1, so that `T B` and
        // `C T⁻¹` keep the size of B and C on average.
        let mean_log = eig.eigenvalues.iter().map(|l| l.ln()).sum::<f64>() / n as f64;
        let root = eig.eigenvalues.map(|l| (0.5 * (l.ln() - mean_log)).exp());
        let q = &eig.eigenvectors;
        let sqrt = q * DMatrix::from_diagonal(&root) * q.transpose();
        let inv_sqrt = q * DMatrix::from_diagonal(&root.map(|r| 1.0 / r)) * q.transpose();
        let out = AnalysisCoordinates {
            t: sqrt * &self.t,
            t_inv: &self.t_inv * inv_sqrt,
        };
        out.t
            .iter()
            .chain(out.t_inv.iter())
            .all(|v| v.is_finite())
            .then_some(out)
    }

    /// `T X T⁻¹`-type products with rounding bounds: `(T A T⁻¹, T B, C T⁻¹, D)` of a loop.
    fn transform(&self, l: &BoundedLoop) -> BoundedLoop {
        let (t, ti) = (Bounded::exact(&self.t), Bounded::exact(&self.t_inv));
        BoundedLoop {
            a: t.mul(&l.a).mul(&ti),
            b: t.mul(&l.b),
            c: l.c.mul(&ti),
            d: l.d.clone(),
        }
    }
}

/// The vertex closed loops with rounding bounds, in the coordinates `x̃ = T x`.
pub struct VertexLoops {
    /// The vertex loops in the plant's coordinates.
    original: Vec<BoundedLoop>,
    /// The same in the analysis coordinates: `(T A_i T⁻¹, T B_i, C_i T⁻¹, D_i)`.
    loops: Vec<BoundedLoop>,
    /// `E = T T⁻¹` (≈ I) with rounding bounds: the congruences of the module docs use it.
    e: Bounded,
    coordinates: AnalysisCoordinates,
    /// `max(1, max_i ‖A_i‖_F)` (plant coordinates): the scale of the levels.
    scale: f64,
}

impl VertexLoops {
    /// Every vertex of `family` (the caller checks the count against the caps above), in
    /// coordinates recentred at the nominal closed loop ([`AnalysisCoordinates::recentred`]).
    pub fn of(family: &AffineLoop) -> Self {
        Self::in_coordinates(family, AnalysisCoordinates::recentred(family))
    }

    /// Every vertex of `family` in the given coordinates.
    pub fn in_coordinates(family: &AffineLoop, coordinates: AnalysisCoordinates) -> Self {
        let count = 1u64 << family.n_parameters();
        let original: Vec<BoundedLoop> = (0..count)
            .into_par_iter()
            .map(|i| family.vertex_bounded(i))
            .collect();
        Self::from_original(original, coordinates)
    }

    fn from_original(original: Vec<BoundedLoop>, coordinates: AnalysisCoordinates) -> Self {
        let loops: Vec<BoundedLoop> = original
            .par_iter()
            .map(|l| coordinates.transform(l))
            .collect();
        let e = Bounded::exact(&coordinates.t).mul(&Bounded::exact(&coordinates.t_inv));
        let scale = original
            .iter()
            .map(|l| l.a.value.norm())
            .fold(1.0, f64::max);
        VertexLoops {
            original,
            loops,
            e,
            coordinates,
            scale,
        }
    }

    /// The same vertices in coordinates where the quadratic form `p_t` (of the current
    /// coordinates) is the identity; `None` unless `p_t` is positive definite.
    pub fn recentred_at(&self, p_t: &DMatrix<f64>) -> Option<Self> {
        let coordinates = self.coordinates.recentred_at(p_t)?;
        Some(Self::from_original(self.original.clone(), coordinates))
    }

    /// Number of vertices.
    pub fn len(&self) -> usize {
        self.loops.len()
    }

    fn n(&self) -> usize {
        self.loops[0].a.value.nrows()
    }

    /// The free common-P bound of `P̃ = I` (in the analysis coordinates, i.e. `P = TᵀT`):
    /// `max_i λ_max((Ã_i + Ã_iᵀ)/2)`, verified.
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

    /// `Eᵀ X̃ E` for a form `X̃` of the analysis coordinates: `T⁻ᵀ X T⁻¹` for `X = Tᵀ X̃ T`.
    fn congruent(&self, x: &Bounded) -> Bounded {
        self.e.transpose().mul(x).mul(&self.e)
    }

    /// The smallest `u' ≥ u` (stepping as [`LEVEL_STEPS`]) at which `P = Tᵀ P̃ T` verifiably
    /// proves `Re λ < u'` at every vertex: `Eᵀ P̃ E ≻ 0` and `He(Eᵀ P̃ (Ã_i − u'E)) ≺ 0`, the
    /// congruences by `T⁻¹` of `P ≻ 0` and `He(P (A_i − u'I)) ≺ 0` (module docs).
    fn verify_common_stability(&self, p: &DMatrix<f64>, u: f64) -> Option<f64> {
        let pb = Bounded::exact(p);
        if !u.is_finite() || self.congruent(&pb).lambda_min_bound() <= 0.0 {
            return None;
        }
        let ep = self.e.transpose().mul(&pb);
        LEVEL_STEPS.iter().find_map(|&step| {
            let level = u + step * self.scale;
            let shift = self.e.scaled(level);
            let ok = self.loops.par_iter().all(|l| {
                let m = ep.mul(&l.a.minus(&shift)).plus_transpose();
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
        let shift = self.e.scaled(u);
        let et = self.e.transpose();
        let (ef, eh) = (et.mul(&fb), et.mul(&hb));
        let neg_he_h = eh.mul(&self.e).plus_transpose().scaled(-1.0);
        self.loops.par_iter().zip(p).all(|(l, pi)| {
            let pb = Bounded::exact(pi);
            if self.congruent(&pb).lambda_min_bound() <= 0.0 {
                return false;
            }
            let a = l.a.minus(&shift);
            let m11 = ef.mul(&a).plus_transpose();
            let m12 = self.congruent(&pb.minus(&fb)).plus(&eh.mul(&a).transpose());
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

    /// The common-P SDP at level u in the analysis coordinates: `min s` s.t.
    /// `He(P̃(Ã_i − uI)) ⪯ sI`, `P̃ ⪰ 0`, `tr P̃ = n`, over an active set of vertices: first the
    /// [`ACTIVE_BATCH`] with the largest level of `P̃ = I`, then, while the solved P̃ misses u at
    /// some vertex, the batch of those with the largest level of that P̃ is added and the SDP
    /// solved again (the certificate is checked at every vertex in any case). Returns the level
    /// its P̃ verifiably proves at every vertex, with P̃ in these coordinates, when `s < 0`.
    ///
    /// When the SDP misses (`s ≥ 0` or no verified level below u) with a positive definite P̃,
    /// it is solved again in coordinates recentred at that P̃, up to [`RECENTRE_RETRIES`] times:
    /// on stiff loops (poles from −1 to −10⁴) the certificate is far from the nominal Lyapunov
    /// matrix, and each recentring moves the SDP's geometry towards it.
    fn common_stability_at(
        &self,
        u: f64,
        deadline: Option<Instant>,
    ) -> Result<Option<(f64, DMatrix<f64>)>, LmiError> {
        let mut recentred: Option<VertexLoops> = None;
        for _ in 0..=RECENTRE_RETRIES {
            let current = recentred.as_ref().unwrap_or(self);
            match current.common_stability_once(u, deadline)? {
                Attempt::Certified(level, p) => {
                    // P̃ of `current`'s coordinates as a form of ours: P = T_cᵀ P̃ T_c = Tᵀ P' T.
                    let p_here = if recentred.is_some() {
                        self.form_of(current, &p)
                    } else {
                        Some(p)
                    };
                    return Ok(p_here.map(|p| (level, p)));
                }
                Attempt::Missed(Some(p)) => match current.recentred_at(&p) {
                    Some(next) => recentred = Some(next),
                    None => return Ok(None),
                },
                Attempt::Missed(None) => return Ok(None),
            }
        }
        Ok(None)
    }

    /// A form `P̃_c` of `other`'s coordinates (the same vertices) as a form of these:
    /// `P' = T_c' P̃_c T_c'` with `T_c' = T_c T⁻¹`, `None` unless finite. Only used to recentre
    /// (the certificate itself was verified in `other`'s coordinates).
    fn form_of(&self, other: &VertexLoops, p: &DMatrix<f64>) -> Option<DMatrix<f64>> {
        let t = &other.coordinates.t * &self.coordinates.t_inv;
        let out = t.transpose() * p * &t;
        let out = (&out + out.transpose()) * 0.5;
        out.iter().all(|v| v.is_finite()).then_some(out)
    }

    fn common_stability_once(
        &self,
        u: f64,
        deadline: Option<Instant>,
    ) -> Result<Attempt, LmiError> {
        let n = self.n();
        let mut active = vec![false; self.len()];
        let add = |levels: &[f64], active: &mut Vec<bool>| {
            let mut order: Vec<usize> = (0..levels.len())
                .filter(|&i| !active[i] && !(levels[i] < u))
                .collect();
            order.sort_by(|&a, &b| levels[b].total_cmp(&levels[a]));
            order.truncate(ACTIVE_BATCH);
            order.iter().for_each(|&i| active[i] = true);
            !order.is_empty()
        };
        let identity = DMatrix::identity(n, n);
        let first = self
            .vertex_levels(&identity)
            .unwrap_or_else(|| vec![0.0; self.len()]);
        // The first batch: the largest levels of P̃ = I, whatever u.
        let mut order: Vec<usize> = (0..self.len()).collect();
        order.sort_by(|&a, &b| first[b].total_cmp(&first[a]));
        order
            .iter()
            .take(ACTIVE_BATCH)
            .for_each(|&i| active[i] = true);
        loop {
            let Some(settings) = Self::settings(deadline) else {
                return Ok(Attempt::Missed(None));
            };
            let mut prob = LmiProblem::new();
            let p = prob.symmetric(n);
            let s = prob.scalar();
            let s_eye = AffineMatrix::identity_times(n, &s.form());
            for (l, _) in self.loops.iter().zip(&active).filter(|(_, &on)| on) {
                let a = &l.a.value - &identity * u;
                let he = p.expr().right_mul(&a)?.plus_transpose()?;
                prob.add_negative(he.minus(&s_eye)?, 0.0)?;
            }
            prob.add_positive(p.expr(), 0.0)?;
            prob.add_equality(p.expr().trace().plus(&AffineForm::constant(-(n as f64))))?;
            prob.minimize(s.form())?;
            let sol = prob.solve(&settings)?;
            if !sol.status.has_solution() {
                return Ok(Attempt::Missed(None));
            }
            let pm = sol.value(&p);
            let pm = (&pm + pm.transpose()) * 0.5;
            let Some(levels) = self.vertex_levels(&pm) else {
                return Ok(Attempt::Missed(None));
            };
            if !(sol.scalar(&s) < 0.0) {
                return Ok(Attempt::Missed(Some(pm)));
            }
            let level = levels.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            if !(level < u) && add(&levels, &mut active) {
                continue;
            }
            return Ok(match self.verify_common_stability(&pm, level.min(u)) {
                Some(level) => Attempt::Certified(level, pm),
                None => Attempt::Missed(Some(pm)),
            });
        }
    }

    /// `u_i(P) = λ_max(L⁻¹ He(P Ã_i) L⁻ᵀ)/2` at every vertex, `P = LLᵀ` (floating point; the
    /// level of P is their maximum, verified by the caller).
    fn vertex_levels(&self, p: &DMatrix<f64>) -> Option<Vec<f64>> {
        let chol = p.clone().cholesky()?;
        let l = chol.l();
        let l_inv = l.clone().try_inverse()?;
        let levels: Vec<f64> = self
            .loops
            .par_iter()
            .map(|lp| {
                let he = p * &lp.a.value + lp.a.value.transpose() * p;
                let m = &l_inv * he * l_inv.transpose();
                ((&m + m.transpose()) * 0.25)
                    .symmetric_eigen()
                    .eigenvalues
                    .max()
            })
            .collect();
        levels.iter().all(|v| v.is_finite()).then_some(levels)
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
        let pv = symmetric_values(&sol, &ps);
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
            CertificateKind::Common => Ok(self.common_certificate_at_zero(deadline)?.is_some()),
            CertificateKind::Vertex => self.vertex_stability_at(0.0, deadline),
        }
    }

    /// A verified common-P certificate of stability (level below 0), as the coordinates in which
    /// it is the identity (to recentre the next problem at it); `None` without one.
    pub fn common_certificate_at_zero(
        &self,
        deadline: Option<Instant>,
    ) -> Result<Option<AnalysisCoordinates>, LmiError> {
        Ok(self
            .common_stability_at(0.0, deadline)?
            .filter(|(level, _)| *level < 0.0)
            .map(|(_, p)| {
                self.coordinates
                    .recentred_at(&p)
                    .unwrap_or_else(|| self.coordinates.clone())
            }))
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
        // The common probes are posed in coordinates recentred at the last verified certificate
        // (the next level's certificate is near it).
        let mut recentred: Option<VertexLoops> = None;
        let mut probe = |u: f64, solves: &mut usize| -> Result<Option<f64>, LmiError> {
            *solves += 1;
            let current = recentred.as_ref().unwrap_or(self);
            match kind {
                CertificateKind::Common => {
                    let Some((level, p)) = current.common_stability_at(u, deadline)? else {
                        return Ok(None);
                    };
                    if let Some(next) = current.recentred_at(&p) {
                        recentred = Some(next);
                    }
                    Ok(Some(level))
                }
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
        // The width is relative to the bracket as it shrinks (the free bound of the first top can
        // be orders of magnitude above the worst abscissa). The first probe is at 0 when the
        // bracket holds it: the verdict on stability is decided first. While the bracket is wide
        // against the size of its lower end, the probes bisect the gap `u − lo` geometrically.
        let floor = 1e-6 * self.scale;
        let mut first = lo < 0.0 && top > 0.0;
        while top - lo > tolerance * lo.abs().max(top.abs()).max(floor) {
            if deadline.is_some_and(|d| Instant::now() >= d) {
                break;
            }
            let (gap, base) = (top - lo, lo.abs().max(floor));
            let mid = if std::mem::take(&mut first) {
                0.0
            } else if gap > 16.0 * base {
                lo + (gap * base).sqrt()
            } else {
                0.5 * (lo + top)
            };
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
                let pv = symmetric_values(&sol, &ps);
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
        let et = self.e.transpose();
        let ct = l.c.transpose();
        let s0 = Bounded::blocks(
            &[nw, nz],
            &[nw, nz],
            &[vec![None, Some(&l.d.transpose())], vec![Some(&l.d), None]],
        );
        match slack {
            None => {
                let ep = et.mul(&pb);
                let q = ep.mul(&l.a).plus_transpose();
                let pbm = ep.mul(&l.b);
                let r = Bounded::blocks(&[n], &[nw, nz], &[vec![Some(&pbm), Some(&ct)]]);
                (q, r, s0)
            }
            Some((f, h)) => {
                let (ef, eh) = (et.mul(&Bounded::exact(f)), et.mul(&Bounded::exact(h)));
                let m11 = ef.mul(&l.a).plus_transpose();
                let m12 = self
                    .congruent(&pb.minus(&Bounded::exact(f)))
                    .plus(&eh.mul(&l.a).transpose());
                let m22 = eh.mul(&self.e).plus_transpose().scaled(-1.0);
                let q = Bounded::blocks(
                    &[n, n],
                    &[n, n],
                    &[
                        vec![Some(&m11), Some(&m12)],
                        vec![Some(&m12.transpose()), Some(&m22)],
                    ],
                );
                let fbm = ef.mul(&l.b);
                let hbm = eh.mul(&l.b);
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
            .any(|pi| self.congruent(&Bounded::exact(pi)).lambda_min_bound() <= 0.0)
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

/// The solved values of the per-vertex matrices `P_i`, symmetrised.
fn symmetric_values(
    sol: &crate::lmi::Solution,
    ps: &[crate::lmi::SymmetricVar],
) -> Vec<DMatrix<f64>> {
    ps.iter()
        .map(|p| {
            let m = sol.value(p);
            (&m + m.transpose()) * 0.5
        })
        .collect()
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
