//! Extended (slack-variable) LMIs with one Lyapunov matrix per vertex and a common slack G
//! (vertex-dependent Lyapunov functions; the form of de Oliveira, Bernussou & Geromel and of
//! Apkarian, Tuan & Bernussou), for a fixed scalar ε > 0.
//!
//! The code's sign: `A_cl = A + B2 K̂` with `K̂ = Z G⁻¹` (the contract's `u = −K x` has
//! `K = −Z G⁻¹`). At vertex i, with `M_i = (A_i + αI) G + B2_i Z = (A_cl,i + αI) G` and
//! `N_i = C1_i G + D12_i Z = C_cl,i G`:
//!
//! ```text
//!   stability:  S_i = [[He(M_i),          P_i − Gᵀ + ε M_i],
//!                      [P_i − G + ε M_iᵀ, −ε He(G)        ]]                ≺ 0
//!   H∞:         [[He(M_i),  P_i − Gᵀ + ε M_i,  B1_i,  N_iᵀ ],
//!                [·,        −ε He(G),          0,     ε N_iᵀ],
//!                [·,        ·,                 −γI,   D11ᵀ ],                ≺ 0
//!                [·,        ·,                 ·,     −γI  ]]
//!   H2 (D11 = 0): [[He(M_i), P_i − Gᵀ + ε M_i, B1_i], [·, −ε He(G), 0], [·, ·, −I]] ≺ 0,
//!                 [[Q_i, N_i], [N_iᵀ, He(G) − P_i]] ≻ 0,   trace Q_i ≤ μ
//! ```
//!
//! Pole regions (`src/synth/region.rs`: `D = {s : L + sM + s̄Mᵀ ≺ 0}`, L and M of size d, on
//! the closed loop itself, without the decay rate; `W_i = A_i G + B2_i Z = A_cl,i G`):
//!
//! ```text
//!   region:     R_i = [[L ⊗ P_i + M ⊗ W_i + Mᵀ ⊗ W_iᵀ,   Mᵀ ⊗ (P_i − Gᵀ) + ε I_d ⊗ W_i],
//!                      [·,                               −ε I_d ⊗ He(G)             ]]  ≺ 0
//! ```
//!
//! with the same `P_i` as the norm's LMI (which makes it positive definite). For d = 1, L = 0,
//! M = 1 this is the stability matrix above.
//!
//! **Why they certify** (checked here, by the projection lemma). The stability matrix is
//! `Φ + He(U G V)` with `Φ = [[0, P], [P, 0]]`, `U = [A_cl + αI; −I]`, `V = [I, εI]`. Its
//! restriction to `ker Uᵀ` (vectors `(x, (A_cl + αI)ᵀx)`) is `(A_cl + αI)P + P(A_cl + αI)ᵀ`, and to
//! `ker V` (vectors `(−εy, y)`) it is `−2εP`: the LMI holds for some G iff P ≻ 0 and the Lyapunov
//! inequality hold (for one plant, any ε > 0). The H∞ matrix is the same construction on the
//! dual bounded-real inequality `[[A_cl P + P A_clᵀ, B1, P C_clᵀ], [·, −γI, D11ᵀ], [·, ·, −γI]] ≺ 0`
//! with `U = [A_cl; −I; 0; C_cl]`, `V = [I, εI, 0, 0]`: `ker Uᵀ` gives that inequality, `ker V`
//! the extra condition `[[−2εP, −εB1, 0], [·, −γI, D11ᵀ], [·, ·, −γI]] ≺ 0`, which vanishes as
//! ε → 0 — so the LMI is sufficient for `‖T‖∞ < γ`. The H2 pair gives
//! `A_cl P + P A_clᵀ + B1 B1ᵀ ≺ 0` and, since `Gᵀ P⁻¹ G ⪰ He(G) − P` (expand
//! `(G − P)ᵀ P⁻¹ (G − P) ⪰ 0`), `Q ⪰ N (He(G) − P)⁻¹ Nᵀ ⪰ C_cl P C_clᵀ`: `‖T‖₂² < trace Q ≤ μ`.
//!
//! The region matrix is `Θ + He(Uᵀ (I_d ⊗ Gᵀ) V)` with `Θ = [[L ⊗ P, Mᵀ ⊗ P], [M ⊗ P, 0]]`,
//! `U = [M ⊗ I, εI]`, `V = [I_d ⊗ A_clᵀ, −I]` (so the (1,1) block of the slack term is
//! `Mᵀ ⊗ (A_cl G)ᵀ + M ⊗ A_cl G`, the (1,2) block `−Mᵀ ⊗ Gᵀ + ε I ⊗ A_cl G`, the (2,2) block
//! `−ε I ⊗ He(G)`). On `ker V`, the vectors `(x, (I_d ⊗ A_clᵀ) x)`, the slack term vanishes and
//! `Θ` restricts to `L ⊗ P + Mᵀ ⊗ (P A_clᵀ) + M ⊗ (A_cl P)`: the Chilali–Gahinet region LMI of
//! `A_cl` with `P ≻ 0`, which puts every closed-loop pole in D. So `R_i ≺ 0` is sufficient.
//!
//! **Robust.** For fixed (G, Z) every matrix is affine in `(P_i, Q_i, A_i, B1_i, B2_i, C1_i,
//! D11_i, D12_i)`: the vertex LMIs give the LMIs at every convex combination of the vertex data
//! with `P(λ) = Σ λ_i P_i`, `Q(λ) = Σ λ_i Q_i`. The plant is affine in δ, and the multilinear
//! weights `λ_v(δ) = Π_j (1 ± δ_j)/2` (normalised δ) reproduce affine data, so every *constant* δ
//! in the box is certified with the gain `K̂ = Z G⁻¹` — not time-varying δ(t), for which
//! `dP/dt` would enter (the common-X design covers those).
//!
//! **Contains the common-X design.** With `G = P_i = X`, `Z = Y` the stability matrix is
//! `[[He(M), εM], [εMᵀ, −2εX]]`, whose Schur complement is `He(M) + (ε/2) M X⁻¹ Mᵀ`; likewise
//! for H∞ the bounded-real matrix `L` plus `(ε/2) u X⁻¹ uᵀ`, `u = [M; 0; N]`, and for H2 the
//! Lyapunov block plus `(ε/2)[M; 0] X⁻¹ [Mᵀ, 0]` (the Q block is unchanged, `He(X) − X = X`).
//! A strict common certificate (`L ≺ 0`) therefore satisfies the extended LMIs for
//! `ε < ε* = min_i 2 / λ_max((−L_i)^{-1/2} u_i X⁻¹ u_iᵀ (−L_i)^{-1/2})` ([`epsilon_star`]).
//! For a region, `G = P_i = X` leaves `[[C_i, ε I ⊗ W_i], [·, −2ε I ⊗ X]]` (`C_i` the common
//! region matrix), whose Schur complement is `C_i + (ε/2) I ⊗ W_i X⁻¹ W_iᵀ`: the same threshold
//! with `L_i := C_i`, `u_i := I_d ⊗ W_i` and `I_d ⊗ X⁻¹`.

use super::options::Method;
use super::region::Region;
use crate::analysis::rounding::Bounded;
use crate::lmi::{
    AffineForm, AffineMatrix, LmiError, LmiProblem, MatrixVar, ScalarVar, SymmetricVar, Variable,
};
use crate::plant::Plant;
use nalgebra::DMatrix;

/// An extended SDP and the variables its callers read: the common slack G, `Z = K̂ G` and the
/// level (γ for H∞, μ ≥ ‖T‖₂² for H2). The per-point `P_i` (and `Q_i`) are variables too; the
/// final certificate takes them from [`point_program`] instead, one accurate small SDP a point.
pub struct ExtendedProgram {
    pub problem: LmiProblem,
    pub g: MatrixVar,
    pub z: MatrixVar,
    pub level: ScalarVar,
}

/// What the second (gain) stage holds: the level at most `level_cap` and `He(G) ⪰ 2 g_floor I`,
/// then `min ν` with `‖Z‖₂² ≤ ν`, so `‖K‖₂ ≤ ‖Z‖₂ ‖G⁻¹‖₂ ≤ √ν / g_floor` (from `xᵀGx ≥ g_floor|x|²`,
/// `‖Gx‖ ≥ g_floor‖x‖`).
#[derive(Debug, Clone, Copy)]
pub struct GainStage {
    pub level_cap: f64,
    pub g_floor: f64,
}

/// The blocks common to all three forms at one plant: `(He(M), P − Gᵀ + εM, −εHe(G), N)`.
fn slack_blocks(
    plant: &Plant,
    g: &AffineMatrix,
    z: &AffineMatrix,
    p: &AffineMatrix,
    eps: f64,
    decay_rate: f64,
) -> Result<[AffineMatrix; 4], LmiError> {
    let n = plant.n_states();
    let a = &plant.a + DMatrix::identity(n, n) * decay_rate;
    let m = g.left_mul(&a)?.plus(&z.left_mul(&plant.b2)?)?;
    let nn = g.left_mul(&plant.c1)?.plus(&z.left_mul(&plant.d12)?)?;
    let he_m = m.plus_transpose()?;
    let m12 = p.minus(&g.transpose())?.plus_scaled(eps, &m)?;
    let m22 = g.plus_transpose()?.scaled(-eps);
    Ok([he_m, m12, m22, nn])
}

/// The extended stability matrix `S = [[He(M), P − Gᵀ + εM], [·, −ε He(G)]]` (module docs).
fn stability_matrix(
    plant: &Plant,
    (g, z, p): (&AffineMatrix, &AffineMatrix, &AffineMatrix),
    eps: f64,
    decay_rate: f64,
) -> Result<AffineMatrix, LmiError> {
    let [he_m, m12, m22, _] = slack_blocks(plant, g, z, p, eps, decay_rate)?;
    let m21 = m12.transpose();
    AffineMatrix::blocks(&[vec![Some(&he_m), Some(&m12)], vec![Some(&m21), Some(&m22)]])
}

/// Adds `‖m‖₂ ≤ bound` as `[[bound·I, m], [mᵀ, bound·I]] ⪰ 0`.
fn add_norm_bound(problem: &mut LmiProblem, m: &AffineMatrix, bound: f64) -> Result<(), LmiError> {
    let (rows, cols) = (m.nrows(), m.ncols());
    let left = AffineMatrix::constant(&(DMatrix::identity(rows, rows) * bound));
    let right = AffineMatrix::constant(&(DMatrix::identity(cols, cols) * bound));
    let mt = m.transpose();
    problem.add_positive(
        AffineMatrix::blocks(&[vec![Some(&left), Some(m)], vec![Some(&mt), Some(&right)]])?,
        0.0,
    )?;
    Ok(())
}

/// The extended H∞ matrix at level `gamma` (module docs).
pub fn hinf_matrix(
    plant: &Plant,
    (g, z, p): (&AffineMatrix, &AffineMatrix, &AffineMatrix),
    gamma: &AffineForm,
    eps: f64,
    decay_rate: f64,
) -> Result<AffineMatrix, LmiError> {
    let [he_m, m12, m22, nn] = slack_blocks(plant, g, z, p, eps, decay_rate)?;
    let b1 = AffineMatrix::constant(&plant.b1);
    let d11 = AffineMatrix::constant(&plant.d11);
    let gw = AffineMatrix::identity_times(plant.n_disturbances(), gamma).scaled(-1.0);
    let gz = AffineMatrix::identity_times(plant.n_outputs(), gamma).scaled(-1.0);
    let (m21, b1t, nt, d11t) = (
        m12.transpose(),
        b1.transpose(),
        nn.transpose(),
        d11.transpose(),
    );
    let (ent, en) = (nt.scaled(eps), nn.scaled(eps));
    AffineMatrix::blocks(&[
        vec![Some(&he_m), Some(&m12), Some(&b1), Some(&nt)],
        vec![Some(&m21), Some(&m22), None, Some(&ent)],
        vec![Some(&b1t), None, Some(&gw), Some(&d11t)],
        vec![Some(&nn), Some(&en), Some(&d11), Some(&gz)],
    ])
}

/// The two extended H2 matrices `(Lyapunov block ≺ 0, [[Q, N], [Nᵀ, He(G) − P]] ≻ 0)`.
pub fn h2_matrices(
    plant: &Plant,
    (g, z, p): (&AffineMatrix, &AffineMatrix, &AffineMatrix),
    q: &AffineMatrix,
    eps: f64,
    decay_rate: f64,
) -> Result<(AffineMatrix, AffineMatrix), LmiError> {
    let [he_m, m12, m22, nn] = slack_blocks(plant, g, z, p, eps, decay_rate)?;
    let b1 = AffineMatrix::constant(&plant.b1);
    let minus_i = AffineMatrix::constant(&-DMatrix::identity(
        plant.n_disturbances(),
        plant.n_disturbances(),
    ));
    let (m21, b1t) = (m12.transpose(), b1.transpose());
    let lyap = AffineMatrix::blocks(&[
        vec![Some(&he_m), Some(&m12), Some(&b1)],
        vec![Some(&m21), Some(&m22), None],
        vec![Some(&b1t), None, Some(&minus_i)],
    ])?;
    let corner = g.plus_transpose()?.minus(p)?;
    let nt = nn.transpose();
    let cost = AffineMatrix::blocks(&[vec![Some(q), Some(&nn)], vec![Some(&nt), Some(&corner)]])?;
    Ok((lyap, cost))
}

/// The extended region matrix `R` of `region` at one plant (module docs), with `L` replaced by
/// `L + shift·I` (a slightly smaller region, `Region::sdp_shift`; 0 for the region itself).
pub fn region_matrix(
    plant: &Plant,
    region: &Region,
    (g, z, p): (&AffineMatrix, &AffineMatrix, &AffineMatrix),
    eps: f64,
    shift: f64,
) -> Result<AffineMatrix, LmiError> {
    let n = plant.n_states();
    let w = g.left_mul(&plant.a)?.plus(&z.left_mul(&plant.b2)?)?;
    let top_left = region.lmi_shifted(p, &w, shift)?;
    let (_, m) = region.characteristic();
    let d = m.nrows();
    let p_minus_gt = p.minus(&g.transpose())?;
    let minus_he_g = g.plus_transpose()?.scaled(-eps);
    let zero = AffineMatrix::zeros(n, n);
    let mut upper: Vec<Vec<AffineMatrix>> = Vec::with_capacity(d);
    let mut lower: Vec<Vec<AffineMatrix>> = Vec::with_capacity(d);
    for j in 0..d {
        let mut row = Vec::with_capacity(d);
        let mut corner = Vec::with_capacity(d);
        for k in 0..d {
            // (Mᵀ ⊗ (P − Gᵀ))_{jk} = M_kj (P − Gᵀ), plus ε W on the diagonal.
            let mut block = p_minus_gt.scaled(m[(k, j)]);
            if j == k {
                block = block.plus_scaled(eps, &w)?;
            }
            row.push(block);
            corner.push(if j == k {
                minus_he_g.clone()
            } else {
                zero.clone()
            });
        }
        upper.push(row);
        lower.push(corner);
    }
    let grid = |cells: &[Vec<AffineMatrix>]| -> Result<AffineMatrix, LmiError> {
        let refs: Vec<Vec<Option<&AffineMatrix>>> = cells
            .iter()
            .map(|row| row.iter().map(Some).collect())
            .collect();
        AffineMatrix::blocks(&refs)
    };
    let (top_right, bottom_right) = (grid(&upper)?, grid(&lower)?);
    let bottom_left = top_right.transpose();
    AffineMatrix::blocks(&[
        vec![Some(&top_left), Some(&top_right)],
        vec![Some(&bottom_left), Some(&bottom_right)],
    ])
}

/// What every point of an extended SDP imposes: the norm's LMIs (H∞, or the H2 pair with its
/// `Q` and `trace Q ≤ level`) and each region's, strict by `margin`, at a fixed ε.
struct PointLmis<'a> {
    method: Method,
    eps: f64,
    decay_rate: f64,
    margin: f64,
    regions: &'a [Region],
}

impl PointLmis<'_> {
    /// Adds one point's LMIs in `(G, Z, P)` with the level variable `level` to `problem`.
    fn add(
        &self,
        problem: &mut LmiProblem,
        plant: &Plant,
        (g, z, p): (&AffineMatrix, &AffineMatrix, &AffineMatrix),
        level: ScalarVar,
    ) -> Result<(), LmiError> {
        let (eps, decay_rate, margin) = (self.eps, self.decay_rate, self.margin);
        match self.method {
            Method::Hinf => {
                let m = hinf_matrix(plant, (g, z, p), &level.form(), eps, decay_rate)?;
                problem.add_negative(m, margin)?;
            }
            Method::H2 => {
                let q = problem.symmetric(plant.n_outputs());
                let (lyap, cost) = h2_matrices(plant, (g, z, p), &q.expr(), eps, decay_rate)?;
                problem.add_negative(lyap, margin)?;
                problem.add_positive(cost, margin)?;
                let slack =
                    AffineForm::combination([(1.0, &level.form()), (-1.0, &q.expr().trace())]);
                problem.add_positive(AffineMatrix::from_forms(1, 1, vec![slack]), 0.0)?;
            }
        }
        for region in self.regions {
            let r = region_matrix(plant, region, (g, z, p), eps, region.sdp_shift())?;
            problem.add_negative(r, margin)?;
        }
        Ok(())
    }
}

/// The extended SDP over `plants` (in the SDP's coordinates) at a fixed ε: `min γ` (H∞) or
/// `min μ` (H2), every LMI strict by `margin`; with `stage`, the gain stage instead
/// ([`GainStage`]). The slack and the gain part are kept bounded, `He(G) ⪯ 2 g_max I` and
/// `‖Z‖₂ ≤ z_max`, so that the feasible set is bounded and the SDP has an optimum (the LMIs
/// then bound every `P_i` too: the 2×2 leading block forces `P_i ≺ He(G)`-sized entries).
#[allow(clippy::too_many_arguments)]
pub fn extended_program(
    plants: &[&Plant],
    method: Method,
    eps: f64,
    decay_rate: f64,
    margin: f64,
    (g_max, z_max): (f64, f64),
    stage: Option<GainStage>,
    regions: &[Region],
) -> Result<ExtendedProgram, LmiError> {
    let first = plants[0];
    let (n, nu) = (first.n_states(), first.n_inputs());
    let mut problem = LmiProblem::new();
    let g = problem.matrix(n, n);
    let z = problem.matrix(nu, n);
    let level = problem.scalar();
    let (ge, ze) = (g.expr(), z.expr());
    let form = PointLmis {
        method,
        eps,
        decay_rate,
        margin,
        regions,
    };
    for plant in plants {
        let pi = problem.symmetric(n);
        form.add(&mut problem, plant, (&ge, &ze, &pi.expr()), level)?;
    }
    let he_g = ge.plus_transpose()?;
    let cap = AffineMatrix::identity_times(n, &AffineForm::constant(2.0 * g_max)).minus(&he_g)?;
    problem.add_positive(cap, 0.0)?;
    add_norm_bound(&mut problem, &ze, z_max)?;
    match stage {
        None => problem.minimize(level.form())?,
        Some(s) => {
            let nu_var = problem.scalar();
            let cap = AffineForm::constant(s.level_cap).plus(&level.form().scaled(-1.0));
            problem.add_positive(AffineMatrix::from_forms(1, 1, vec![cap]), 0.0)?;
            let floor = he_g.minus(&AffineMatrix::identity_times(
                n,
                &AffineForm::constant(2.0 * s.g_floor),
            ))?;
            problem.add_positive(floor, 0.0)?;
            let top = AffineMatrix::identity_times(nu, &nu_var.form());
            let zt = ze.transpose();
            let id = AffineMatrix::constant(&DMatrix::identity(n, n));
            problem.add_positive(
                AffineMatrix::blocks(&[vec![Some(&top), Some(&ze)], vec![Some(&zt), Some(&id)]])?,
                0.0,
            )?;
            problem.minimize(nu_var.form())?;
        }
    }
    Ok(ExtendedProgram {
        problem,
        g,
        z,
        level,
    })
}

/// One point's SDP with the slack and the gain fixed (`G`, `Z` constants): `min γ` over `P`
/// (H∞), or `min trace Q` over `(P, Q)` (H2) — the check of a point the main SDP did not carry.
/// Returns the problem and the variables `(P, Q?, level)`.
pub fn point_program(
    plant: &Plant,
    method: Method,
    (g, z): (&DMatrix<f64>, &DMatrix<f64>),
    eps: f64,
    decay_rate: f64,
    margin: f64,
    regions: &[Region],
) -> Result<(LmiProblem, SymmetricVar, ScalarVar), LmiError> {
    let n = plant.n_states();
    let mut problem = LmiProblem::new();
    let p = problem.symmetric(n);
    let level = problem.scalar();
    let (ge, ze, pe) = (
        AffineMatrix::constant(g),
        AffineMatrix::constant(z),
        p.expr(),
    );
    let form = PointLmis {
        method,
        eps,
        decay_rate,
        margin,
        regions,
    };
    form.add(&mut problem, plant, (&ge, &ze, &pe), level)?;
    problem.minimize(level.form())?;
    Ok((problem, p, level))
}

/// `t·diag(I_k, ε I_k)`: the weight of a margin on a `[[·, ·], [·, −ε He(G)]]`-shaped matrix
/// whose halves are of size k.
fn split_weight(k: usize, t: &AffineForm, eps: f64) -> Result<AffineMatrix, LmiError> {
    let top = AffineMatrix::identity_times(k, t);
    let bottom = AffineMatrix::identity_times(k, &t.scaled(eps));
    AffineMatrix::blocks(&[vec![Some(&top), None], vec![None, Some(&bottom)]])
}

/// What every point of a stabilisability margin SDP imposes, at a fixed ε, with the margin
/// variable t (see [`stabilizability_margin_program`]).
struct MarginLmis<'a> {
    method: Method,
    eps: f64,
    decay_rate: f64,
    regions: &'a [Region],
}

impl MarginLmis<'_> {
    fn add(
        &self,
        problem: &mut LmiProblem,
        plant: &Plant,
        (g, z, p): (&AffineMatrix, &AffineMatrix, &AffineMatrix),
        t: &AffineForm,
    ) -> Result<(), LmiError> {
        let n = plant.n_states();
        let eps = self.eps;
        let s = stability_matrix(plant, (g, z, p), eps, self.decay_rate)?;
        problem.add_negative(s.plus(&split_weight(n, t, eps)?)?, 0.0)?;
        if self.method == Method::H2 {
            // The H2 cost block needs He(G) − P ≻ 0 (module docs).
            let corner = g.plus_transpose()?.minus(p)?;
            problem.add_positive(corner.minus(&AffineMatrix::identity_times(n, t))?, 0.0)?;
        }
        for region in self.regions {
            let r = region_matrix(plant, region, (g, z, p), eps, region.sdp_shift())?;
            let k = r.nrows() / 2;
            problem.add_negative(r.plus(&split_weight(k, t, eps)?)?, 0.0)?;
        }
        Ok(())
    }
}

/// A vertex-dependent stabilisability margin SDP and its handles.
pub struct MarginProgram {
    pub problem: LmiProblem,
    pub g: MatrixVar,
    pub z: MatrixVar,
    pub t: ScalarVar,
}

/// The vertex-dependent stabilisability margin at a fixed ε over `plants` (in the SDP's
/// coordinates), in the spirit of LMI Lab's `feasp`:
///
/// ```text
///   max t  s.t.  S_i(P_i, G, Z) ⪯ −t diag(I, εI)          (every point i)
///                He(G) − P_i ⪰ t I                          (H2 only: the cost block's corner)
///                R_i(P_i, G, Z) ⪯ −t diag(I, εI)           (every region)
///                tr G = n,  ‖G‖₂ ≤ g_max,  ‖Z‖₂ ≤ z_max
/// ```
///
/// The LMIs are homogeneous in `(P_i, G, Z)`, so `tr G = n` only fixes the scale (the reference
/// certificate's `G = I` in centred coordinates has it). The SDP is strictly feasible (`G = I`,
/// `Z = 0`, `P_i = 0` and t very negative) and bounded (`−ε He(G) ⪯ −tεI` gives
/// `t ≤ λ_min(He(G)) ≤ 2`; for fixed t the off-diagonal blocks, hence the `P_i`, are bounded by
/// the diagonal ones). Its optimum `t* > 0` means a vertex-dependent certificate of stability
/// (and, for H2, of a finite H2 level: scale `(P_i, G, Z)` up until the `B1` terms fit, module
/// docs) on the points, with the gain `K̂ = Z G⁻¹`; `t* ≤ 0` that there is none at this ε
/// within the bounds — the decision is the sign, not a solver status.
pub fn stabilizability_margin_program(
    plants: &[&Plant],
    method: Method,
    eps: f64,
    decay_rate: f64,
    (g_max, z_max): (f64, f64),
    regions: &[Region],
) -> Result<MarginProgram, LmiError> {
    let first = plants[0];
    let (n, nu) = (first.n_states(), first.n_inputs());
    let mut problem = LmiProblem::new();
    let g = problem.matrix(n, n);
    let z = problem.matrix(nu, n);
    let t = problem.scalar();
    let (ge, ze, te) = (g.expr(), z.expr(), t.form());
    let form = MarginLmis {
        method,
        eps,
        decay_rate,
        regions,
    };
    for plant in plants {
        let pi = problem.symmetric(n);
        form.add(&mut problem, plant, (&ge, &ze, &pi.expr()), &te)?;
    }
    problem.add_equality(ge.trace().plus(&AffineForm::constant(-(n as f64))))?;
    add_norm_bound(&mut problem, &ge, g_max)?;
    add_norm_bound(&mut problem, &ze, z_max)?;
    problem.minimize(te.scaled(-1.0))?;
    Ok(MarginProgram { problem, g, z, t })
}

/// One point's margin SDP with the slack and the gain fixed: `max t` over `P` subject to the
/// point's LMIs of [`stabilizability_margin_program`] (bounded by `t ≤ λ_min(He(G))`). Returns
/// the problem and `(P, t)`.
pub fn point_stabilizability_margin(
    plant: &Plant,
    method: Method,
    (g, z): (&DMatrix<f64>, &DMatrix<f64>),
    eps: f64,
    decay_rate: f64,
    regions: &[Region],
) -> Result<(LmiProblem, SymmetricVar, ScalarVar), LmiError> {
    let n = plant.n_states();
    let mut problem = LmiProblem::new();
    let p = problem.symmetric(n);
    let t = problem.scalar();
    let (ge, ze) = (AffineMatrix::constant(g), AffineMatrix::constant(z));
    let form = MarginLmis {
        method,
        eps,
        decay_rate,
        regions,
    };
    form.add(&mut problem, plant, (&ge, &ze, &p.expr()), &t.form())?;
    problem.minimize(t.form().scaled(-1.0))?;
    Ok((problem, p, t))
}

/// How a stability certificate `(P, G, Z)` of one point (`S ≺ 0`,
/// [`stabilizability_margin_program`]) becomes an H2 one by scaling all three by `c`:
///
/// * `floor`: the Lyapunov block `[[c S, b], [bᵀ, −I]] ≺ 0` (`b = [B1; 0]`) holds exactly for
///   `c > λ_max(bᵀ (−S)⁻¹ b)` (Schur complement of `c S + b bᵀ ≺ 0`);
/// * `cost`: the cost block then needs `Q ≻ c N (He(G) − P)⁻¹ Nᵀ`, so the level is
///   `trace Q ≈ c · cost`, `cost = tr(N (He(G) − P)⁻¹ Nᵀ)`.
///
/// Both are invariant under a change of coordinates (each matrix moves by a congruence).
/// `None` unless `S ≺ 0` and `He(G) − P ≻ 0`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct H2Scale {
    pub floor: f64,
    pub cost: f64,
}

pub fn h2_scale(
    plant: &Plant,
    (g, z, p): (&DMatrix<f64>, &DMatrix<f64>, &DMatrix<f64>),
    eps: f64,
    decay_rate: f64,
) -> Option<H2Scale> {
    let (n, nw) = (plant.n_states(), plant.n_disturbances());
    let (ge, ze, pe) = (
        AffineMatrix::constant(g),
        AffineMatrix::constant(z),
        AffineMatrix::constant(p),
    );
    let s = stability_matrix(plant, (&ge, &ze, &pe), eps, decay_rate)
        .ok()?
        .constant_part();
    let mut b = DMatrix::zeros(2 * n, nw);
    b.view_mut((0, 0), (n, nw)).copy_from(&plant.b1);
    let floor = super::certificate::schur_scale(&s, &b)?;
    let corner = g + g.transpose() - p;
    let corner_chol = ((&corner + corner.transpose()) * 0.5).cholesky()?;
    let nn = ge
        .left_mul(&plant.c1)
        .ok()?
        .plus(&ze.left_mul(&plant.d12).ok()?)
        .ok()?
        .constant_part();
    let v = corner_chol.l().solve_lower_triangular(&nn.transpose())?;
    let cost = (v.transpose() * &v).trace();
    cost.is_finite().then_some(H2Scale {
        floor,
        cost: cost.max(0.0),
    })
}

/// `ε*` of the module docs for a common certificate `(X, Y)` at level `gamma` over `plants`:
/// the extended LMIs hold with `G = P_i = X`, `Z = Y` for every `ε < ε*`. `None` when the common
/// certificate is not strict at some point (or the data are not finite). With `regions`, their
/// extended matrices (tightened by `Region::sdp_shift`, as the SDPs pose them) too.
pub fn epsilon_star(
    plants: &[&Plant],
    method: Method,
    (x, y): (&DMatrix<f64>, &DMatrix<f64>),
    gamma: f64,
    decay_rate: f64,
    regions: &[Region],
) -> Option<f64> {
    let x_inv = x.clone().try_inverse()?;
    let mut star = f64::INFINITY;
    for plant in plants {
        let n = plant.n_states();
        let a = &plant.a + DMatrix::identity(n, n) * decay_rate;
        let m = &a * x + &plant.b2 * y;
        let nn = &plant.c1 * x + &plant.d12 * y;
        let (nw, nz) = (plant.n_disturbances(), plant.n_outputs());
        let (l, u) = match method {
            Method::Hinf => {
                let size = n + nw + nz;
                let mut l = DMatrix::zeros(size, size);
                l.view_mut((0, 0), (n, n)).copy_from(&(&m + m.transpose()));
                l.view_mut((0, n), (n, nw)).copy_from(&plant.b1);
                l.view_mut((n, 0), (nw, n)).copy_from(&plant.b1.transpose());
                l.view_mut((0, n + nw), (n, nz)).copy_from(&nn.transpose());
                l.view_mut((n + nw, 0), (nz, n)).copy_from(&nn);
                l.view_mut((n, n + nw), (nw, nz))
                    .copy_from(&plant.d11.transpose());
                l.view_mut((n + nw, n), (nz, nw)).copy_from(&plant.d11);
                for i in n..size {
                    l[(i, i)] = -gamma;
                }
                let mut u = DMatrix::zeros(size, n);
                u.view_mut((0, 0), (n, n)).copy_from(&m);
                u.view_mut((n + nw, 0), (nz, n)).copy_from(&nn);
                (l, u)
            }
            Method::H2 => {
                let size = n + nw;
                let mut l = DMatrix::zeros(size, size);
                l.view_mut((0, 0), (n, n)).copy_from(&(&m + m.transpose()));
                l.view_mut((0, n), (n, nw)).copy_from(&plant.b1);
                l.view_mut((n, 0), (nw, n)).copy_from(&plant.b1.transpose());
                for i in n..size {
                    l[(i, i)] = -1.0;
                }
                let mut u = DMatrix::zeros(size, n);
                u.view_mut((0, 0), (n, n)).copy_from(&m);
                (l, u)
            }
        };
        star = star.min(threshold(&l, &u, &x_inv)?);
        for region in regions {
            let d = region.characteristic().0.nrows();
            let w = &plant.a * x + &plant.b2 * y;
            let c = region
                .lmi_shifted(
                    &AffineMatrix::constant(x),
                    &AffineMatrix::constant(&w),
                    region.sdp_shift(),
                )
                .ok()?
                .constant_part();
            let id = DMatrix::<f64>::identity(d, d);
            star = star.min(threshold(&c, &id.kronecker(&w), &id.kronecker(&x_inv))?);
        }
    }
    Some(star)
}

/// `2 / λ_max((−L)^{-1/2} u X⁻¹ uᵀ (−L)^{-1/2})` (∞ when that is ≤ 0); `None` unless `L ≺ 0`.
fn threshold(l: &DMatrix<f64>, u: &DMatrix<f64>, x_inv: &DMatrix<f64>) -> Option<f64> {
    let neg = (l + l.transpose()) * -0.5;
    let chol = neg.cholesky()?;
    // λ_max((−L)^{-1/2} u X⁻¹ uᵀ (−L)^{-1/2}) = λ_max(W X⁻¹ Wᵀ), W = L_c⁻¹ u, −L = L_c L_cᵀ.
    let w = chol.l().solve_lower_triangular(u)?;
    let s = &w * x_inv * w.transpose();
    let top = ((&s + s.transpose()) * 0.5)
        .symmetric_eigen()
        .eigenvalues
        .max();
    if !top.is_finite() {
        return None;
    }
    Some(if top > 0.0 { 2.0 / top } else { f64::INFINITY })
}

/// The common part of a fixed vertex-dependent certificate: the gain K of `u = −K x` (original
/// coordinates), the slack `G̃` in the SDP's coordinates `x̃ = T x` (`T`, and the computed
/// `T_inv ≈ T⁻¹`), and ε; each point adds its own `P̃_i`.
///
/// The certificate it stands for is `G = T_inv G̃ T_invᵀ`, `P_i = T_inv P̃_i T_invᵀ` in the
/// original coordinates (exact real matrices, never formed). The check assembles the extended
/// matrix congruent to the original one by `S = diag(T, T, I, I)` from the stored data, K, T and
/// `T_inv` with rounding bounds (`src/analysis/rounding.rs`): with `E = T T_inv`,
/// `Â = T (A + αI − B2 K) T_inv`, `Ĉ = (C1 − D12 K) T_inv`,
///
/// ```text
///   T (A_cl G) Tᵀ = Â G̃ Eᵀ,   T P Tᵀ = E P̃ Eᵀ,   T G Tᵀ = E G̃ Eᵀ,   T Gᵀ C_clᵀ = E G̃ᵀ Ĉᵀ,
/// ```
/// so `S M Sᵀ` is assembled without forming G or P. A strictly negative `S M Sᵀ` forces S (and
/// T) to be nonsingular and proves `M ≺ 0` for the exact data, gain and certificate — whether or
/// not `T_inv` is an exact inverse. In these coordinates the certificate is well conditioned
/// (the TWIP: eigenvalues of `P̃_i` in [0.1, 6] against [2e-4, 60] for `P_i`), which is what lets
/// the rounding-aware check pass at a level within 1e-6 of the computed one.
#[derive(Debug, Clone)]
pub struct VertexCertificate {
    pub k: DMatrix<f64>,
    pub g: DMatrix<f64>,
    pub t: DMatrix<f64>,
    pub t_inv: DMatrix<f64>,
    pub eps: f64,
}

/// A point's certified level and the rounding-aware bound on the largest eigenvalue of its LMIs
/// there (negative; for the H2 pair, of the Lyapunov block and of minus the cost block).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Certified {
    pub level: f64,
    pub residual: f64,
}

/// Relative steps by which a computed level is raised until its rounding-aware check passes.
const LEVEL_STEPS: [f64; 9] = [1e-12, 1e-10, 1e-9, 1e-8, 1e-7, 1e-6, 1e-5, 1e-4, 1e-3];

/// The blocks of one point with rounding bounds (see [`VertexCertificate`]): the stability block
/// `Q = [[He(Â G̃ Eᵀ), E P̃ Eᵀ − E G̃ᵀ Eᵀ + ε Â G̃ Eᵀ], [·, −ε He(E G̃ Eᵀ)]]`, `T B1` and
/// `N̂ᵀ = T Gᵀ C_clᵀ = E G̃ᵀ Ĉᵀ`.
fn bounded_blocks(
    plant: &Plant,
    c: &VertexCertificate,
    p: &DMatrix<f64>,
    decay_rate: f64,
) -> (Bounded, Bounded, Bounded) {
    let n = plant.n_states();
    let kb = Bounded::exact(&c.k);
    let (t, t_inv) = (Bounded::exact(&c.t), Bounded::exact(&c.t_inv));
    let a = Bounded::exact(&plant.a).plus(&Bounded::exact(&(DMatrix::identity(n, n) * decay_rate)));
    let a_cl = a.minus(&Bounded::exact(&plant.b2).mul(&kb));
    let c_cl = Bounded::exact(&plant.c1).minus(&Bounded::exact(&plant.d12).mul(&kb));
    let a_hat = t.mul(&a_cl).mul(&t_inv);
    let c_hat = c_cl.mul(&t_inv);
    let e = t.mul(&t_inv);
    let et = e.transpose();
    let g = Bounded::exact(&c.g);
    let g_e = g.mul(&et);
    let m = a_hat.mul(&g_e);
    let e_g_e = e.mul(&g_e);
    let e_p_e = e.mul(&Bounded::exact(p)).mul(&et);
    let m12 = e_p_e.minus(&e_g_e.transpose()).plus(&m.scaled(c.eps));
    let m22 = e_g_e.plus_transpose().scaled(-c.eps);
    let q = Bounded::blocks(
        &[n, n],
        &[n, n],
        &[
            vec![Some(&m.plus_transpose()), Some(&m12)],
            vec![Some(&m12.transpose()), Some(&m22)],
        ],
    );
    let n_t = e.mul(&g.transpose().mul(&c_hat.transpose()));
    (q, t.mul(&Bounded::exact(&plant.b1)), n_t)
}

/// The certified H∞ level of the certificate at one point (`p` = `P̃_i`): the smallest γ (the
/// computed level raised by the [`LEVEL_STEPS`]) at which the rounding-aware `λ_max` of the
/// extended H∞ matrix is negative; `None`: no level (the stability block fails, or no step
/// passes). The computed level is the Schur complement `λ_max(S₀ + Rᵀ(−Q)⁻¹R)` of the `−γI`
/// blocks (`S₀ = [[0, D11ᵀ], [D11, 0]]`, `R = [[T B1, N̂ᵀ], [0, εN̂ᵀ]]`).
pub fn certified_hinf_level(
    plant: &Plant,
    c: &VertexCertificate,
    p: &DMatrix<f64>,
    decay_rate: f64,
) -> Option<Certified> {
    let (n, nw, nz) = (plant.n_states(), plant.n_disturbances(), plant.n_outputs());
    let (q, tb1, n_t) = bounded_blocks(plant, c, p, decay_rate);
    let r = Bounded::blocks(
        &[n, n],
        &[nw, nz],
        &[
            vec![Some(&tb1), Some(&n_t)],
            vec![None, Some(&n_t.scaled(c.eps))],
        ],
    );
    let d11 = Bounded::exact(&plant.d11);
    let s0 = Bounded::blocks(
        &[nw, nz],
        &[nw, nz],
        &[vec![None, Some(&d11.transpose())], vec![Some(&d11), None]],
    );
    let neg_q = (&q.value + q.value.transpose()) * -0.5;
    let chol = neg_q.cholesky()?;
    let s = r.value.transpose() * chol.solve(&r.value) + &s0.value;
    let level = ((&s + s.transpose()) * 0.5)
        .symmetric_eigen()
        .eigenvalues
        .max()
        .max(0.0);
    if !level.is_finite() {
        return None;
    }
    LEVEL_STEPS.iter().find_map(|&step| {
        let gamma = level + step * level.max(1e-12);
        let minus_g = s0.minus(&Bounded::exact(
            &(DMatrix::identity(nw + nz, nw + nz) * gamma),
        ));
        let m = Bounded::blocks(
            &[2 * n, nw + nz],
            &[2 * n, nw + nz],
            &[
                vec![Some(&q), Some(&r)],
                vec![Some(&r.transpose()), Some(&minus_g)],
            ],
        );
        let bound = m.lambda_max_bound();
        (bound < 0.0).then_some(Certified {
            level: gamma,
            residual: bound,
        })
    })
}

/// The certified H2 level (a bound on `‖T‖₂²`) of the certificate at one point (`p` = `P̃_i`):
/// the Lyapunov block checked negative, and `trace Q` for `Q = N̂ (He(E G̃ Eᵀ) − E P̃ Eᵀ)⁻¹ N̂ᵀ + τI`
/// (the smallest Q the second LMI allows, in the congruent form; Q is not transformed, since
/// the congruence acts on the state blocks only), raised by τ until its rounding-aware check
/// passes. `None`: no level.
pub fn certified_h2_level(
    plant: &Plant,
    c: &VertexCertificate,
    p: &DMatrix<f64>,
    decay_rate: f64,
) -> Option<Certified> {
    let (n, nw, nz) = (plant.n_states(), plant.n_disturbances(), plant.n_outputs());
    let (q, tb1, n_t) = bounded_blocks(plant, c, p, decay_rate);
    let minus_i = Bounded::exact(&-DMatrix::identity(nw, nw));
    let r = Bounded::blocks(&[n, n], &[nw], &[vec![Some(&tb1)], vec![None]]);
    let lyap = Bounded::blocks(
        &[2 * n, nw],
        &[2 * n, nw],
        &[
            vec![Some(&q), Some(&r)],
            vec![Some(&r.transpose()), Some(&minus_i)],
        ],
    );
    let lyap_bound = lyap.lambda_max_bound();
    if lyap_bound >= 0.0 {
        return None;
    }
    let (t, t_inv) = (Bounded::exact(&c.t), Bounded::exact(&c.t_inv));
    let e = t.mul(&t_inv);
    let et = e.transpose();
    let e_g_e = e.mul(&Bounded::exact(&c.g)).mul(&et);
    let corner = e_g_e
        .plus_transpose()
        .minus(&e.mul(&Bounded::exact(p)).mul(&et));
    let nn = n_t.transpose();
    let cv = (&corner.value + corner.value.transpose()) * 0.5;
    let chol = cv.cholesky()?;
    let q0 = &nn.value * chol.solve(&n_t.value);
    let q0 = (&q0 + q0.transpose()) * 0.5;
    let base = q0.trace().max(1e-300);
    LEVEL_STEPS.iter().find_map(|&step| {
        let tau = step * base / nz.max(1) as f64;
        let qm = Bounded::exact(&(&q0 + DMatrix::identity(nz, nz) * tau));
        let m = Bounded::blocks(
            &[nz, n],
            &[nz, n],
            &[vec![Some(&qm), Some(&nn)], vec![Some(&n_t), Some(&corner)]],
        );
        let bound = m.scaled(-1.0).lambda_max_bound();
        (bound < 0.0).then(|| Certified {
            level: qm.value.trace() * (1.0 + 4.0 * nz as f64 * f64::EPSILON),
            residual: bound.max(lyap_bound),
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lmi::SolverSettings;
    use crate::plant::examples::scalar_plant;

    fn solve(p: &LmiProblem) -> crate::lmi::Solution {
        p.solve(&SolverSettings::default()).unwrap()
    }

    /// The margin SDP decides by its sign, with the closed form where there is one: for
    /// `x' = a x` (b = 0) and `tr G = 1` the best certificate is `G = 1`, `P = 1 − εa` (the
    /// off-diagonal block vanishes), so `t* = min(−2a, 2)` — positive exactly when a < 0 — for
    /// every ε; with b ≠ 0 an unstable a is stabilisable and `t* > 0`. Decay α shifts a.
    #[test]
    fn stabilizability_margin_has_the_closed_form_and_decides_by_its_sign() {
        for (a, alpha) in [
            (-0.5, 0.0),
            (0.3, 0.0),
            (-2.0, 0.0),
            (-0.5, 1.0),
            (-3.0, 0.5),
        ] {
            for eps in [0.1, 1.0] {
                let plant = scalar_plant(a, 0.0);
                let prog = stabilizability_margin_program(
                    &[&plant],
                    Method::Hinf,
                    eps,
                    alpha,
                    (1e3, 1e3),
                    &[],
                )
                .unwrap();
                let sol = solve(&prog.problem);
                assert_eq!(sol.status, crate::lmi::SolveStatus::Solved, "a={a} ε={eps}");
                let t = sol.scalar(&prog.t);
                let expected = (-2.0 * (a + alpha)).min(2.0);
                assert!(
                    (t - expected).abs() < 1e-6,
                    "a={a} α={alpha} ε={eps}: t* = {t}, closed form {expected}"
                );
            }
        }
        for method in [Method::Hinf, Method::H2] {
            let plant = scalar_plant(2.0, 1.0);
            let prog = stabilizability_margin_program(&[&plant], method, 0.1, 0.0, (1e3, 1e3), &[])
                .unwrap();
            let sol = solve(&prog.problem);
            assert_eq!(sol.status, crate::lmi::SolveStatus::Solved);
            let t = sol.scalar(&prog.t);
            assert!(t > 0.0, "{method:?}: t* = {t}");
            // The certificate is one: K̂ = Z G⁻¹ stabilises, and the point SDP with (G, Z) fixed
            // has a positive margin too.
            let (g, z) = (sol.value(&prog.g), sol.value(&prog.z));
            assert!(2.0 + plant.b2[(0, 0)] * z[(0, 0)] / g[(0, 0)] < 0.0);
            let (point, _, tp) =
                point_stabilizability_margin(&plant, method, (&g, &z), 0.1, 0.0, &[]).unwrap();
            let ps = solve(&point);
            assert!(ps.scalar(&tp) > 0.0);
        }
    }

    /// `h2_scale` against its closed form on `x' = a x + w`, `z = [x; u]` (a < 0, Z = 0) with the
    /// certificate `G = 1`, `P = 1 − εa`: `S = diag(2a, −2ε)`, so the floor is
    /// `B1² / (2|a|) = 1/(2|a|)` and the cost `C1² / (2G − P) = 1/(1 + εa)`; at the floor the
    /// level `c·cost` tends to the H2 norm² `1/(2|a|)` as ε → 0.
    #[test]
    fn h2_scale_has_the_closed_form() {
        for (a, eps) in [(-0.5, 0.1), (-2.0, 0.01), (-1.0, 0.3)] {
            let plant = scalar_plant(a, 1.0);
            let one = DMatrix::from_element(1, 1, 1.0);
            let z = DMatrix::zeros(1, 1);
            let p = DMatrix::from_element(1, 1, 1.0 - eps * a);
            let s = h2_scale(&plant, (&one, &z, &p), eps, 0.0).unwrap();
            assert!((s.floor - 1.0 / (2.0 * a.abs())).abs() < 1e-12, "{s:?}");
            assert!((s.cost - 1.0 / (1.0 + eps * a)).abs() < 1e-12, "{s:?}");
        }
        // Not a stability certificate (a > 0): no scale.
        let plant = scalar_plant(0.5, 1.0);
        let one = DMatrix::from_element(1, 1, 1.0);
        assert!(h2_scale(&plant, (&one, &DMatrix::zeros(1, 1), &one), 0.1, 0.0).is_none());
    }

    /// For one plant the extended H∞ LMI at small ε reaches the common optimum: on the scalar
    /// plant `x' = −x + w + u`, `z = [x; u]`, γ* = 1/√2 (the closed form of `src/synth/mod.rs`).
    #[test]
    fn scalar_hinf_reaches_the_closed_form() {
        let plant = scalar_plant(-1.0, 1.0);
        let prog = extended_program(
            &[&plant],
            Method::Hinf,
            1e-3,
            0.0,
            1e-9,
            (1e4, 1e4),
            None,
            &[],
        )
        .unwrap();
        let sol = solve(&prog.problem);
        assert!(sol.status.has_solution(), "{:?}", sol.status);
        let gamma = sol.scalar(&prog.level);
        let star = 0.5f64.sqrt();
        assert!(
            gamma >= star * (1.0 - 1e-6) && gamma <= star * (1.0 + 1e-2),
            "γ = {gamma}"
        );
        // The certificate re-checked in rounding-aware arithmetic proves a level ≥ γ*.
        let g = sol.value(&prog.g);
        let z = sol.value(&prog.z);
        // The point SDP with (G, Z) fixed reaches the same level, and its P certifies it.
        let (point, p, point_level) =
            point_program(&plant, Method::Hinf, (&g, &z), 1e-3, 0.0, 1e-9, &[]).unwrap();
        let psol = solve(&point);
        assert!((psol.scalar(&point_level) - gamma).abs() < 1e-5 * gamma);
        let k = -&z * g.clone().try_inverse().unwrap();
        let id = DMatrix::identity(1, 1);
        let c = VertexCertificate {
            k,
            g,
            t: id.clone(),
            t_inv: id,
            eps: 1e-3,
        };
        let level = certified_hinf_level(&plant, &c, &psol.value(&p), 0.0)
            .unwrap()
            .level;
        assert!(
            level >= star * (1.0 - 1e-9) && level <= gamma * (1.0 + 1e-6),
            "{level}"
        );
    }

    /// A seeded random plant (3 states, 2 inputs) in random coordinates `x̃ = T x`: the
    /// rounding-aware level of the certificate, assembled in the congruent form from the
    /// original data, K, T and T⁻¹ (a second computation), equals the level the point SDP found
    /// for the same (G̃, Z̃) in the transformed data (a non-symmetric G̃ exercises the transposes).
    #[test]
    fn congruent_certificate_matches_the_sdp_level() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(17);
        let mut m = |r: usize, c: usize| DMatrix::from_fn(r, c, |_, _| rng.gen_range(-1.0..1.0));
        let (a, b1, b2, c1, d12) = (m(3, 3), m(3, 2), m(3, 2), m(4, 3), m(4, 2));
        let t = m(3, 3) + DMatrix::identity(3, 3) * 2.0;
        let t_inv = t.clone().try_inverse().unwrap();
        for method in [Method::Hinf, Method::H2] {
            let plant = Plant::new(
                a.clone(),
                b1.clone(),
                b2.clone(),
                c1.clone(),
                None,
                d12.clone(),
            )
            .unwrap();
            let sdp_plant = plant.in_coordinates(&t, &t_inv);
            let eps = 0.1;
            let prog =
                extended_program(&[&sdp_plant], method, eps, 0.0, 1e-8, (1e3, 1e3), None, &[])
                    .unwrap();
            let sol = solve(&prog.problem);
            assert!(sol.status.has_solution(), "{method:?}: {:?}", sol.status);
            let (g, z) = (sol.value(&prog.g), sol.value(&prog.z));
            assert!(
                (&g - g.transpose()).norm() > 1e-6 * g.norm(),
                "G̃ is symmetric"
            );
            let (point, p, level) =
                point_program(&sdp_plant, method, (&g, &z), eps, 0.0, 1e-8, &[]).unwrap();
            let psol = solve(&point);
            assert!(psol.status.has_solution(), "{method:?}: {:?}", psol.status);
            let sdp_level = psol.scalar(&level);
            let k = -(&z * g.clone().try_inverse().unwrap()) * &t;
            let c = VertexCertificate {
                k,
                g,
                t: t.clone(),
                t_inv: t_inv.clone(),
                eps,
            };
            let pt = psol.value(&p);
            let pt = (&pt + pt.transpose()) * 0.5;
            let certified = match method {
                Method::Hinf => certified_hinf_level(&plant, &c, &pt, 0.0),
                Method::H2 => certified_h2_level(&plant, &c, &pt, 0.0),
            }
            .unwrap();
            assert!(certified.residual < 0.0);
            let rel = (certified.level - sdp_level) / sdp_level;
            assert!(
                rel > -1e-6 && rel < 1e-4,
                "{method:?}: {} vs {sdp_level}",
                certified.level
            );
        }
    }

    /// ε* is where the common certificate stops satisfying the extended LMI: just below it the
    /// extended matrix at `G = P = X`, `Z = Y` is negative definite, just above it not.
    #[test]
    fn epsilon_star_is_the_exact_threshold() {
        let plant = scalar_plant(-1.0, 1.0);
        // X = 1, Y = −1 (K = 1): A_cl = −2; the common bounded-real matrix at γ = 1 holds.
        let (x, y) = (
            DMatrix::from_element(1, 1, 1.0),
            DMatrix::from_element(1, 1, -1.0),
        );
        let star = epsilon_star(&[&plant], Method::Hinf, (&x, &y), 1.0, 0.0, &[]).unwrap();
        assert!(star.is_finite() && star > 0.0);
        let lmax = |eps: f64| {
            let (xe, ye) = (AffineMatrix::constant(&x), AffineMatrix::constant(&y));
            let m = hinf_matrix(
                &plant,
                (&xe, &ye, &xe),
                &AffineForm::constant(1.0),
                eps,
                0.0,
            )
            .unwrap()
            .constant_part();
            ((&m + m.transpose()) * 0.5)
                .symmetric_eigen()
                .eigenvalues
                .max()
        };
        assert!(lmax(star * (1.0 - 1e-6)) < 0.0);
        assert!(lmax(star * (1.0 + 1e-6)) > 0.0);
    }
}
