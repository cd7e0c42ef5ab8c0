//! The synthesis SDPs for state feedback `u = F x = −K x` with a common `X ≻ 0` and `Y = F X`
//! over a list of vertex plants (Boyd et al. 1994; docs/formulations.md). Builders only — no bisection.
//!
//! With `L(X, Y) = A X + X A' + 2α X + B2 Y + Y' B2'` (α ≥ 0 a decay rate: closed-loop poles
//! left of `−α`) and `Z(X, Y) = C1 X + D12 Y`:
//!
//! ```text
//!   H∞ (bounded real lemma, γ not γ²):
//!     [[ L,   B1,   Z'  ],
//!      [ B1', −γI,  D11'],   ≺ 0 at every vertex   ⇔   ‖T_zw‖∞ < γ  for F = Y X⁻¹
//!      [ Z,   D11,  −γI ]]
//!   H2 (D11 = 0), with R = (D12' D12)^{1/2}, Π = D12 D12⁺, C⊥ = (I − Π) C1, V = Y + D12⁺ C1 X:
//!     minimise t  s.t.  L + B1 B1' ≺ 0,   [[W, R V], [V' R, X]] ≻ 0,   t ≥ ⟨C⊥'C⊥, X⟩ + trace W,
//!     ‖T_zw‖₂² ≤ trace(Z X⁻¹ Z') ≤ t
//! ```
//! The H2 output constraint is the textbook `[[W, Z], [Z', X]] ≻ 0` (W of size nz) with its
//! affine part taken out. Splitting `Z = C⊥ X + D12 V` into the part of the output that u cannot
//! reach and the part it can (`C⊥' D12 = 0`), `trace(Z X⁻¹ Z') = ⟨C⊥'C⊥, X⟩ + trace(R V X⁻¹ V' R)`:
//! two nonnegative terms, so no cancellation where X is huge (COMPleib FS: X up to 1e8 with a
//! cross term `D12'C1 ≠ 0`), and only the second needs a Schur complement, of size `n + nu`
//! instead of `n + nz` (COMPleib DLR2: 42 rows, not 82). Vertices that share `(C1, D12)` share
//! one W and one output constraint — the same constraint written once (the robust TWIP boxes
//! move only A and B: an H2 design with 26 active vertices had 26 identical output cones and took
//! 4.3 s; with one it takes 0.3 s and ends "solved" rather than "almost solved").
//!
//! Always `X ⪰ max(x_min, ε) I`; optionally `X ⪯ x_max I`. A gain bound κ is imposed as
//! `[[κ x_min I, Y'], [Y, κ x_min I]] ⪰ 0` (i.e. `‖Y‖₂ ≤ κ x_min`), which with `X ⪰ x_min I`
//! gives `‖K‖₂ = ‖Y X⁻¹‖₂ ≤ ‖Y‖₂ ‖X⁻¹‖₂ ≤ κ` — sufficient, hence somewhat conservative; it needs
//! `x_min`, which also fixes the otherwise free scale of X in the H2 problem.
//!
//! The same affine builders produce the numerical LMI matrices for [`hinf_residual`], so the
//! a-posteriori vertex check tests exactly the matrix that the SDP constrained.

use crate::lmi::{
    AffineForm, AffineMatrix, LmiError, LmiId, LmiProblem, MatrixVar, ScalarVar, Solution,
    SymmetricVar, Variable,
};
use crate::plant::Plant;
use nalgebra::DMatrix;

/// Options shared by the H∞ and H2 builders.
#[derive(Debug, Clone, PartialEq)]
pub struct FormulationOptions {
    /// Strictness margin ε of every strict LMI (`E ⪯ −εI`, `X ⪰ εI`). Default
    /// [`super::options::DEFAULT_MARGIN`].
    pub margin: f64,
    /// Decay rate α ≥ 0 (`A X + X A'` becomes `A X + X A' + 2αX`). Default 0.
    pub decay_rate: f64,
    /// Lower bound `X ⪰ x_min I`. Default none (then `X ⪰ εI`).
    pub x_min: Option<f64>,
    /// Upper bound `X ⪯ x_max I`. Default none.
    pub x_max: Option<f64>,
    /// Bound κ on `‖K‖₂`, via `‖Y‖₂ ≤ κ x_min` (requires `x_min`). Default none.
    pub gain_bound: Option<f64>,
    /// At a fixed γ, constrain [`reduced_bounded_real_matrix`] (disturbance block eliminated)
    /// instead of the full [`bounded_real_matrix`]: the same feasible set, a smaller cone.
    /// Default true. (With γ a variable the full matrix is always used.)
    pub eliminate_disturbance: bool,
    /// How the H2 output constraint is posed. Default [`H2Output::Split`].
    pub h2_output: H2Output,
}

/// The H2 output constraint `trace(Z X⁻¹ Z') ≤ t` as an LMI (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum H2Output {
    /// `⟨C⊥'C⊥, X⟩ + trace W` with `[[W, R V], [V' R, X]] ≻ 0`: a cone of `n + nu` rows.
    #[default]
    Split,
    /// The textbook `trace W` with `[[W, Z], [Z', X]] ≻ 0`: `n + nz` rows. The remedy when the
    /// split form fails (COMPleib FS: recentred at an X with eigenvalues 9 … 1e8, every split
    /// solve ended "almost infeasible" while the textbook one solves).
    Textbook,
    /// The split without the shift: `⟨C1'C1, X⟩ + 2⟨D12'C1, Y⟩ + trace W` with
    /// `[[W, R Y], [Y' R, X]] ≻ 0` (the same identity, with the cross term kept linear). The
    /// last resort: on COMPleib AC14 (`|D12'C1|` up to 3.5e3) both other forms fail and this
    /// one solves; on FS it is the other way round. It is always posed with the epigraph
    /// variable `t ≥ f` as the objective (with f itself the objective, AC14 fails here too).
    CrossTerm,
}

impl H2Output {
    /// The form to try first: [`H2Output::Split`] when it removes at least `n/2` rows from the
    /// output cone (`2 (nz − nu) ≥ n`), else [`H2Output::Textbook`]. Both are equivalent; the
    /// split form pays off where its cone is much smaller (COMPleib DLR2: 42 rows instead of 82,
    /// CSE2 62 instead of 92), while on COMPleib JE1
    /// (38 → 33 rows, cond X 7e8) its first solve is "solved" 1 % above the optimum, which the
    /// textbook path reaches.
    pub fn preferred(n: usize, nz: usize, nu: usize) -> Self {
        if 2 * nz.saturating_sub(nu) >= n {
            H2Output::Split
        } else {
            H2Output::Textbook
        }
    }

    /// The other of [`H2Output::Split`] and [`H2Output::Textbook`].
    pub fn other(self) -> Self {
        match self {
            H2Output::Split | H2Output::CrossTerm => H2Output::Textbook,
            H2Output::Textbook => H2Output::Split,
        }
    }
}

impl Default for FormulationOptions {
    fn default() -> Self {
        FormulationOptions {
            margin: super::options::DEFAULT_MARGIN,
            decay_rate: 0.0,
            x_min: None,
            x_max: None,
            gain_bound: None,
            eliminate_disturbance: true,
            h2_output: H2Output::Split,
        }
    }
}

/// How γ enters the H∞ problem.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GammaSpec {
    /// Feasibility SDP at this γ.
    Fixed(f64),
    /// γ is a variable and the objective is `min γ` ("direct" minimisation).
    Minimize,
}

/// γ as it sits in a built problem.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GammaLevel {
    Fixed(f64),
    Variable(ScalarVar),
}

impl GammaLevel {
    fn form(&self) -> AffineForm {
        match self {
            GammaLevel::Fixed(g) => AffineForm::constant(*g),
            GammaLevel::Variable(v) => v.form(),
        }
    }
    /// The value of γ in a solution.
    pub fn value(&self, solution: &Solution) -> f64 {
        match self {
            GammaLevel::Fixed(g) => *g,
            GammaLevel::Variable(v) => solution.scalar(v),
        }
    }
}

/// Malformed inputs to the builders and residuals.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum FormulationError {
    /// The list of vertex plants is empty.
    #[error("no vertex plants given")]
    NoVertices,
    /// A vertex's dimensions differ from the first vertex's.
    #[error("vertex {vertex}: dimensions (n, nw, nu, nz) = {found:?}, expected {expected:?}")]
    VertexDimensions {
        /// Index of the vertex in the list.
        vertex: usize,
        /// `(n, nw, nu, nz)` of the first vertex.
        expected: (usize, usize, usize, usize),
        /// `(n, nw, nu, nz)` of this one.
        found: (usize, usize, usize, usize),
    },
    /// A vertex's matrices contain NaN or ±∞.
    #[error("vertex {vertex}: plant contains NaN or infinite entries")]
    NonFiniteVertex {
        /// Index of the vertex in the list.
        vertex: usize,
    },
    /// An H2 program was asked for a vertex with `D11 ≠ 0` (its H2 norm is infinite).
    #[error("vertex {vertex}: H2 synthesis needs D11 = 0, found max |D11| = {max_abs}")]
    NonzeroD11 {
        /// Index of the vertex in the list.
        vertex: usize,
        /// The largest `|D11|` entry.
        max_abs: f64,
    },
    /// A builder option is out of range.
    #[error("option {field} = {value}: expected {expected}")]
    InvalidOption {
        /// The option's name.
        field: &'static str,
        /// The value given.
        value: f64,
        /// The accepted range, in words.
        expected: &'static str,
    },
    /// A matrix argument has the wrong shape.
    #[error("{what} must be {expected_rows}x{expected_cols}, found {found_rows}x{found_cols}")]
    Shape {
        /// Which argument.
        what: &'static str,
        /// Rows expected.
        expected_rows: usize,
        /// Columns expected.
        expected_cols: usize,
        /// Rows found.
        found_rows: usize,
        /// Columns found.
        found_cols: usize,
    },
    /// The LMI layer refused an expression (a shape or symmetry error).
    #[error(transparent)]
    Lmi(#[from] LmiError),
}

/// Why no gain could be read from a solution.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GainError {
    #[error("X is not numerically positive definite (smallest eigenvalue {min_eigenvalue:e})")]
    XNotPositiveDefinite { min_eigenvalue: f64 },
    #[error("the gain K = -Y X^-1 has NaN or infinite entries")]
    NonFiniteGain,
}

/// A built H∞ synthesis SDP with handles to extend or read it.
#[derive(Debug, Clone)]
pub struct HinfLmis {
    pub problem: LmiProblem,
    pub x: SymmetricVar,
    pub y: MatrixVar,
    pub gamma: GammaLevel,
    /// One bounded-real LMI per vertex added so far, in order.
    pub vertex_lmis: Vec<LmiId>,
    pub options: FormulationOptions,
    dims: Dims,
}

/// A built H2 synthesis SDP with handles to extend or read it.
#[derive(Debug, Clone)]
pub struct H2Lmis {
    pub problem: LmiProblem,
    pub x: SymmetricVar,
    pub y: MatrixVar,
    /// Per vertex: its Lyapunov LMI.
    pub lyapunov_lmis: Vec<LmiId>,
    /// One per distinct `(C1, D12)` among the vertices added.
    outputs: Vec<OutputGroup>,
    /// With two or more output groups, the epigraph variable t of `max_j f_j` (the objective).
    epigraph: Option<ScalarVar>,
    pub options: FormulationOptions,
    dims: Dims,
}

/// The H2 output constraint shared by the vertices with this `(C1, D12)`.
#[derive(Debug, Clone)]
struct OutputGroup {
    c1: DMatrix<f64>,
    d12: DMatrix<f64>,
    /// `f = ⟨C⊥'C⊥, X⟩ + trace W ≥ trace(Z X⁻¹ Z')`.
    cost: AffineForm,
}

/// (n, nw, nu, nz).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Dims {
    n: usize,
    nw: usize,
    nu: usize,
    nz: usize,
}

impl Dims {
    fn of(p: &Plant) -> Self {
        Dims {
            n: p.n_states(),
            nw: p.n_disturbances(),
            nu: p.n_inputs(),
            nz: p.n_outputs(),
        }
    }
    fn tuple(&self) -> (usize, usize, usize, usize) {
        (self.n, self.nw, self.nu, self.nz)
    }
    fn check(&self, vertex: usize, p: &Plant) -> Result<(), FormulationError> {
        let found = Dims::of(p);
        if found != *self {
            return Err(FormulationError::VertexDimensions {
                vertex,
                expected: self.tuple(),
                found: found.tuple(),
            });
        }
        if !p.is_finite() {
            return Err(FormulationError::NonFiniteVertex { vertex });
        }
        Ok(())
    }
}

fn non_negative(field: &'static str, value: f64) -> Result<(), FormulationError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(FormulationError::InvalidOption {
            field,
            value,
            expected: "a finite number >= 0",
        })
    }
}

fn positive(field: &'static str, value: f64) -> Result<(), FormulationError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(FormulationError::InvalidOption {
            field,
            value,
            expected: "a finite number > 0",
        })
    }
}

impl FormulationOptions {
    /// Checks ranges: ε, α ≥ 0; `x_min, x_max, κ > 0`; `x_min ≤ x_max`; κ needs `x_min`.
    pub fn validate(&self) -> Result<(), FormulationError> {
        non_negative("margin", self.margin)?;
        non_negative("decay_rate", self.decay_rate)?;
        if let Some(v) = self.x_min {
            positive("x_min", v)?;
        }
        if let Some(v) = self.x_max {
            positive("x_max", v)?;
            if v < self.x_min.unwrap_or(0.0).max(self.margin) {
                return Err(FormulationError::InvalidOption {
                    field: "x_max",
                    value: v,
                    expected: "at least max(x_min, margin)",
                });
            }
        }
        if let Some(k) = self.gain_bound {
            positive("gain_bound", k)?;
            if self.x_min.is_none() {
                return Err(FormulationError::InvalidOption {
                    field: "gain_bound",
                    value: k,
                    expected: "x_min to be set as well",
                });
            }
        }
        Ok(())
    }
}

/// `L(X, Y) = A X + X A' + 2α X + B2 Y + Y' B2'`.
pub fn closed_loop_lyapunov(
    plant: &Plant,
    x: &AffineMatrix,
    y: &AffineMatrix,
    decay_rate: f64,
) -> Result<AffineMatrix, LmiError> {
    let ax = x.left_mul(&plant.a)?;
    let b2y = y.left_mul(&plant.b2)?;
    ax.plus_transpose()?
        .plus_scaled(2.0 * decay_rate, x)?
        .plus(&b2y.plus_transpose()?)
}

/// `Z(X, Y) = C1 X + D12 Y`.
pub fn performance_output(
    plant: &Plant,
    x: &AffineMatrix,
    y: &AffineMatrix,
) -> Result<AffineMatrix, LmiError> {
    x.left_mul(&plant.c1)?.plus(&y.left_mul(&plant.d12)?)
}

/// The bounded-real-lemma matrix `[[L, B1, Z'], [B1', −γI, D11'], [Z, D11, −γI]]`.
pub fn bounded_real_matrix(
    plant: &Plant,
    x: &AffineMatrix,
    y: &AffineMatrix,
    gamma: &AffineForm,
    decay_rate: f64,
) -> Result<AffineMatrix, LmiError> {
    bounded_real_matrix_with(plant, x, y, gamma, gamma, decay_rate)
}

/// `[[L, B1, Z'], [B1', −s_w I, D11'], [Z, D11, −s_z I]]`: the bounded-real matrix with its own
/// scalars on the disturbance and output blocks (`s_w = s_z = γ`: [`bounded_real_matrix`];
/// `s_w = 1, s_z = γ²`: the form of the mixed designs, `src/synth/multi_objective.rs`).
pub fn bounded_real_matrix_with(
    plant: &Plant,
    x: &AffineMatrix,
    y: &AffineMatrix,
    s_w: &AffineForm,
    s_z: &AffineForm,
    decay_rate: f64,
) -> Result<AffineMatrix, LmiError> {
    let l = closed_loop_lyapunov(plant, x, y, decay_rate)?;
    let z = performance_output(plant, x, y)?;
    let b1 = AffineMatrix::constant(&plant.b1);
    let d11 = AffineMatrix::constant(&plant.d11);
    let gw = AffineMatrix::identity_times(plant.n_disturbances(), s_w).scaled(-1.0);
    let gz = AffineMatrix::identity_times(plant.n_outputs(), s_z).scaled(-1.0);
    let (b1t, zt, d11t) = (b1.transpose(), z.transpose(), d11.transpose());
    AffineMatrix::blocks(&[
        vec![Some(&l), Some(&b1), Some(&zt)],
        vec![Some(&b1t), Some(&gw), Some(&d11t)],
        vec![Some(&z), Some(&d11), Some(&gz)],
    ])
}

/// The bounded-real matrix at a *fixed* γ with the disturbance block eliminated by its Schur
/// complement (`−γI ≺ 0` always holds):
///
/// ```text
///   [[ L + B1 B1'/γ,         Z' + B1 D11'/γ       ],
///    [ Z + D11 B1'/γ,        −γI + D11 D11'/γ     ]]  ≺ 0   ⇔   bounded_real_matrix ≺ 0
/// ```
///
/// Still affine in (X, Y) because `B1` and `D11` are data. The SDP cone shrinks from
/// `n + nw + nz` to `n + nz` rows, which is what an interior-point iteration pays for (the KKT
/// system holds a dense block of size `svec` of the cone): COMPleib AC13 (n = nw = nz = 28) goes
/// from 84 to 56 rows.
pub fn reduced_bounded_real_matrix(
    plant: &Plant,
    x: &AffineMatrix,
    y: &AffineMatrix,
    gamma: f64,
    decay_rate: f64,
) -> Result<AffineMatrix, LmiError> {
    let nz = plant.n_outputs();
    let b1 = &plant.b1;
    let d11 = &plant.d11;
    let l = closed_loop_lyapunov(plant, x, y, decay_rate)?
        .plus(&AffineMatrix::constant(&(b1 * b1.transpose() / gamma)))?;
    let z = performance_output(plant, x, y)?
        .plus(&AffineMatrix::constant(&(d11 * b1.transpose() / gamma)))?;
    let corner = d11 * d11.transpose() / gamma - DMatrix::identity(nz, nz) * gamma;
    let corner = AffineMatrix::constant(&corner);
    let zt = z.transpose();
    AffineMatrix::blocks(&[vec![Some(&l), Some(&zt)], vec![Some(&z), Some(&corner)]])
}

/// The H2 Lyapunov matrix `L + B1 B1'` (must be ≺ 0).
pub fn h2_lyapunov_matrix(
    plant: &Plant,
    x: &AffineMatrix,
    y: &AffineMatrix,
    decay_rate: f64,
) -> Result<AffineMatrix, LmiError> {
    let b1b1 = AffineMatrix::constant(&(&plant.b1 * plant.b1.transpose()));
    closed_loop_lyapunov(plant, x, y, decay_rate)?.plus(&b1b1)
}

/// The split of the H2 output `Z = C1 X + D12 Y = C⊥ X + D12 V` (see the module docs).
#[derive(Debug, Clone)]
pub struct OutputSplit {
    /// `C⊥ = (I − D12 D12⁺) C1`: the output directions the input cannot reach.
    pub c_perp: DMatrix<f64>,
    /// `D12⁺ C1`, so that `V = Y + D12⁺ C1 X`.
    pub shift: DMatrix<f64>,
    /// `R = (D12' D12)^{1/2}` (symmetric).
    pub root: DMatrix<f64>,
    /// `‖C1‖_F²`, the scale of rounding in `C⊥'C⊥`.
    scale: f64,
}

impl OutputSplit {
    pub fn of(plant: &Plant) -> Self {
        let d12 = &plant.d12;
        let (rows, cols) = d12.shape();
        let svd = d12.clone().svd(true, true);
        let sigma_max = svd.singular_values.iter().fold(0.0f64, |m, v| m.max(*v));
        let tol = rows.max(cols) as f64 * f64::EPSILON * sigma_max;
        let pinv = svd
            .pseudo_inverse(tol.max(f64::MIN_POSITIVE))
            .unwrap_or_else(|_| DMatrix::zeros(cols, rows));
        let shift = &pinv * &plant.c1;
        let c_perp = &plant.c1 - d12 * &shift;
        let g = d12.transpose() * d12;
        let eig = ((&g + g.transpose()) * 0.5).symmetric_eigen();
        let root = eig.eigenvalues.map(|l| l.max(0.0).sqrt());
        let root = &eig.eigenvectors * DMatrix::from_diagonal(&root) * eig.eigenvectors.transpose();
        OutputSplit {
            c_perp,
            shift,
            root,
            scale: plant.c1.norm_squared(),
        }
    }

    /// `⟨C⊥'C⊥, X⟩ = trace(C⊥ X C⊥')`, the part of `trace(Z X⁻¹ Z')` that is affine in X
    /// (entries of `C⊥'C⊥` at rounding level of `‖C1‖²` dropped).
    pub fn affine_cost(&self, x: &AffineMatrix) -> Result<AffineForm, LmiError> {
        let mut q = self.c_perp.transpose() * &self.c_perp;
        let floor = f64::EPSILON * q.amax().max(self.scale);
        q.iter_mut()
            .filter(|v| v.abs() <= floor)
            .for_each(|v| *v = 0.0);
        x.inner(&q)
    }

    /// `R V = R (Y + D12⁺ C1 X)`.
    pub fn reachable(&self, x: &AffineMatrix, y: &AffineMatrix) -> Result<AffineMatrix, LmiError> {
        y.plus(&x.left_mul(&self.shift)?)?.left_mul(&self.root)
    }
}

/// `trace(Z X⁻¹ Z')` with `Z = C1 X + D12 Y`: the squared H2 bound that X certifies at a vertex
/// whose Lyapunov LMI holds. `None` unless X is positive definite (by Cholesky).
pub fn h2_output_cost(plant: &Plant, x: &DMatrix<f64>, y: &DMatrix<f64>) -> Option<f64> {
    let chol = ((x + x.transpose()) * 0.5).cholesky()?;
    let z = &plant.c1 * x + &plant.d12 * y;
    let v = (&z * chol.solve(&z.transpose())).trace();
    v.is_finite().then_some(v)
}

/// Adds `X ⪰ max(x_min, ε) I`, `X ⪯ x_max I` and the gain bound.
fn add_common_constraints(
    problem: &mut LmiProblem,
    x: &SymmetricVar,
    y: &MatrixVar,
    options: &FormulationOptions,
) -> Result<(), LmiError> {
    let n = x.size();
    let xe = x.expr();
    problem.add_positive(xe.clone(), options.x_min.unwrap_or(0.0).max(options.margin))?;
    if let Some(x_max) = options.x_max {
        let upper = AffineMatrix::constant(&DMatrix::identity(n, n))
            .scaled(x_max)
            .minus(&xe)?;
        problem.add_positive(upper, 0.0)?;
    }
    if let (Some(kappa), Some(x_min)) = (options.gain_bound, options.x_min) {
        let mu = AffineForm::constant(kappa * x_min);
        let (ye, yt) = (y.expr(), y.expr().transpose());
        let top = AffineMatrix::identity_times(n, &mu);
        let bottom = AffineMatrix::identity_times(y.rows(), &mu);
        let block =
            AffineMatrix::blocks(&[vec![Some(&top), Some(&yt)], vec![Some(&ye), Some(&bottom)]])?;
        problem.add_positive(block, 0.0)?;
    }
    Ok(())
}

fn first_dims(vertices: &[&Plant]) -> Result<Dims, FormulationError> {
    let first = vertices.first().ok_or(FormulationError::NoVertices)?;
    Ok(Dims::of(first))
}

/// H∞ synthesis SDP over `vertices` with a common `X, Y` (see the module docs).
pub fn hinf_lmis(
    vertices: &[&Plant],
    gamma: GammaSpec,
    options: &FormulationOptions,
) -> Result<HinfLmis, FormulationError> {
    options.validate()?;
    let dims = first_dims(vertices)?;
    let mut problem = LmiProblem::new();
    let x = problem.symmetric(dims.n);
    let y = problem.matrix(dims.nu, dims.n);
    let gamma = match gamma {
        GammaSpec::Fixed(g) => {
            positive("gamma", g)?;
            GammaLevel::Fixed(g)
        }
        GammaSpec::Minimize => {
            let g = problem.scalar();
            problem.minimize(g.form())?;
            GammaLevel::Variable(g)
        }
    };
    add_common_constraints(&mut problem, &x, &y, options)?;
    let mut lmis = HinfLmis {
        problem,
        x,
        y,
        gamma,
        vertex_lmis: Vec::new(),
        options: options.clone(),
        dims,
    };
    for v in vertices {
        lmis.add_vertex(v)?;
    }
    Ok(lmis)
}

impl HinfLmis {
    /// Adds the bounded-real LMI of one more vertex (e.g. a violated one found by
    /// [`hinf_residual`]).
    pub fn add_vertex(&mut self, plant: &Plant) -> Result<LmiId, FormulationError> {
        self.dims.check(self.vertex_lmis.len(), plant)?;
        let (x, y) = (self.x.expr(), self.y.expr());
        let alpha = self.options.decay_rate;
        let m = match self.gamma {
            GammaLevel::Fixed(g) if self.options.eliminate_disturbance => {
                reduced_bounded_real_matrix(plant, &x, &y, g, alpha)?
            }
            _ => bounded_real_matrix(plant, &x, &y, &self.gamma.form(), alpha)?,
        };
        let id = self.problem.add_negative(m, self.options.margin)?;
        self.vertex_lmis.push(id);
        Ok(id)
    }

    /// `K = −Y X⁻¹` from a solution (tests; the drivers read X and Y themselves).
    #[cfg(test)]
    pub fn gain(&self, solution: &Solution) -> Result<DMatrix<f64>, GainError> {
        gain_from_solution(solution, &self.x, &self.y)
    }
}

/// H2 synthesis SDP over `vertices` with common `X, Y`; objective `min t` (see the module docs).
pub fn h2_lmis(
    vertices: &[&Plant],
    options: &FormulationOptions,
) -> Result<H2Lmis, FormulationError> {
    options.validate()?;
    let dims = first_dims(vertices)?;
    let mut problem = LmiProblem::new();
    let x = problem.symmetric(dims.n);
    let y = problem.matrix(dims.nu, dims.n);
    add_common_constraints(&mut problem, &x, &y, options)?;
    let mut lmis = H2Lmis {
        problem,
        x,
        y,
        lyapunov_lmis: Vec::new(),
        outputs: Vec::new(),
        epigraph: None,
        options: options.clone(),
        dims,
    };
    for v in vertices {
        lmis.add_vertex(v)?;
    }
    Ok(lmis)
}

impl H2Lmis {
    /// Adds the Lyapunov LMI of one more vertex and, if its `(C1, D12)` is new, its output
    /// constraint ([`H2Output`]) with its cost f (`⟨C⊥'C⊥, X⟩ + trace W` or `trace W`). The
    /// objective is `f` itself while all vertices share one `(C1, D12)` (nominal designs, and
    /// boxes that do not move C1 and D12); from a second group on (and always for
    /// [`H2Output::CrossTerm`]) it is an epigraph variable `t ≥ f_j` for every group j.
    pub fn add_vertex(&mut self, plant: &Plant) -> Result<LmiId, FormulationError> {
        let vertex = self.lyapunov_lmis.len();
        self.dims.check(vertex, plant)?;
        let max_abs = plant.d11.amax();
        if max_abs != 0.0 {
            return Err(FormulationError::NonzeroD11 { vertex, max_abs });
        }
        let (x, y) = (self.x.expr(), self.y.expr());
        let lyap = h2_lyapunov_matrix(plant, &x, &y, self.options.decay_rate)?;
        let id = self.problem.add_negative(lyap, self.options.margin)?;
        self.lyapunov_lmis.push(id);
        let known = self
            .outputs
            .iter()
            .any(|g| g.c1 == plant.c1 && g.d12 == plant.d12);
        if known {
            return Ok(id);
        }
        let cost = match self.options.h2_output {
            H2Output::Split => self.add_split_output(plant, &x, &y, false)?,
            H2Output::CrossTerm => self.add_split_output(plant, &x, &y, true)?,
            H2Output::Textbook => {
                let z = performance_output(plant, &x, &y)?;
                self.add_trace_bound(&z, &x)?
            }
        };
        self.outputs.push(OutputGroup {
            c1: plant.c1.clone(),
            d12: plant.d12.clone(),
            cost: cost.clone(),
        });
        match (self.outputs.len(), self.epigraph) {
            (1, _) if self.options.h2_output != H2Output::CrossTerm => {
                self.problem.minimize(cost)?
            }
            (_, Some(t)) => self.add_epigraph_row(t, &cost)?,
            (_, None) => {
                let t = self.problem.scalar();
                self.problem.minimize(t.form())?;
                self.epigraph = Some(t);
                let costs: Vec<AffineForm> = self.outputs.iter().map(|g| g.cost.clone()).collect();
                for f in &costs {
                    self.add_epigraph_row(t, f)?;
                }
            }
        }
        Ok(id)
    }

    /// The [`H2Output::Split`] or [`H2Output::CrossTerm`] constraint of one output group;
    /// returns its cost `f`.
    fn add_split_output(
        &mut self,
        plant: &Plant,
        x: &AffineMatrix,
        y: &AffineMatrix,
        keep_cross_term: bool,
    ) -> Result<AffineForm, LmiError> {
        let split = OutputSplit::of(plant);
        let mut cost = if keep_cross_term {
            let q = plant.c1.transpose() * &plant.c1;
            let cross = plant.d12.transpose() * &plant.c1;
            x.inner(&q)?.plus(&y.inner(&cross)?.scaled(2.0))
        } else {
            split.affine_cost(x)?
        };
        if split.root.amax() > 0.0 {
            let reachable = if keep_cross_term {
                y.left_mul(&split.root)?
            } else {
                split.reachable(x, y)?
            };
            cost = cost.plus(&self.add_trace_bound(&reachable, x)?);
        }
        Ok(cost)
    }

    /// A new symmetric W with `[[W, M], [M', X]] ≻ 0` (so `W ⪰ M X⁻¹ M'`); returns `trace W`.
    fn add_trace_bound(
        &mut self,
        m: &AffineMatrix,
        x: &AffineMatrix,
    ) -> Result<AffineForm, LmiError> {
        let k = m.nrows();
        let w = self.problem.symmetric(k).expr();
        let mt = m.transpose();
        let block = AffineMatrix::blocks(&[vec![Some(&w), Some(m)], vec![Some(&mt), Some(x)]])?;
        self.problem.add_positive(block, self.options.margin)?;
        Ok(w.trace())
    }

    /// `t − f ≥ 0`.
    fn add_epigraph_row(&mut self, t: ScalarVar, f: &AffineForm) -> Result<(), LmiError> {
        let row = t.form().plus(&f.scaled(-1.0));
        self.problem
            .add_positive(AffineMatrix::from_forms(1, 1, vec![row]), 0.0)?;
        Ok(())
    }

    /// The squared bound the solution claims: the objective, `max_j f_j`.
    pub fn cost(&self, solution: &Solution) -> f64 {
        self.problem.objective().evaluate(&solution.x)
    }

    /// The bound `√cost` on the H2 norm that the solution claims (NaN if negative).
    #[cfg(test)]
    pub fn bound(&self, solution: &Solution) -> f64 {
        self.cost(solution).sqrt()
    }

    /// `K = −Y X⁻¹` from a solution (tests; the drivers read X and Y themselves).
    #[cfg(test)]
    pub fn gain(&self, solution: &Solution) -> Result<DMatrix<f64>, GainError> {
        gain_from_solution(solution, &self.x, &self.y)
    }
}

/// `K = −Y X⁻¹` from a solution, X checked by Cholesky (a solution without a solution status
/// is the caller's to reject first).
#[cfg(test)]
pub fn gain_from_solution(
    solution: &Solution,
    x: &SymmetricVar,
    y: &MatrixVar,
) -> Result<DMatrix<f64>, GainError> {
    gain_from_xy(&solution.value(x), &solution.value(y))
}

/// `K = −Y X⁻¹ = −(X⁻¹ Y')'` for symmetric `X ≻ 0` (Cholesky; failure is an error value).
pub fn gain_from_xy(x: &DMatrix<f64>, y: &DMatrix<f64>) -> Result<DMatrix<f64>, GainError> {
    let sym = (x + x.transpose()) * 0.5;
    let Some(chol) = sym.clone().cholesky() else {
        let min_eigenvalue = sym.symmetric_eigen().eigenvalues.min();
        return Err(GainError::XNotPositiveDefinite { min_eigenvalue });
    };
    let k = -chol.solve(&y.transpose()).transpose();
    if k.iter().all(|v| v.is_finite()) {
        Ok(k)
    } else {
        Err(GainError::NonFiniteGain)
    }
}

fn check_shape(
    what: &'static str,
    m: &DMatrix<f64>,
    rows: usize,
    cols: usize,
) -> Result<(), FormulationError> {
    if (m.nrows(), m.ncols()) == (rows, cols) {
        Ok(())
    } else {
        Err(FormulationError::Shape {
            what,
            expected_rows: rows,
            expected_cols: cols,
            found_rows: m.nrows(),
            found_cols: m.ncols(),
        })
    }
}

fn largest_eigenvalue(m: &DMatrix<f64>) -> f64 {
    ((m + m.transpose()) * 0.5)
        .symmetric_eigen()
        .eigenvalues
        .max()
}

/// Largest eigenvalue of the H∞ (bounded-real) LMI matrix at a vertex for given `X, Y, γ, α`:
/// `< 0` means the LMI holds there; `≤ −ε` means it holds with margin ε.
pub fn hinf_residual(
    vertex: &Plant,
    x: &DMatrix<f64>,
    y: &DMatrix<f64>,
    gamma: f64,
    decay_rate: f64,
) -> Result<f64, FormulationError> {
    let n = vertex.n_states();
    check_shape("X", x, n, n)?;
    check_shape("Y", y, vertex.n_inputs(), n)?;
    let m = bounded_real_matrix(
        vertex,
        &AffineMatrix::constant(x),
        &AffineMatrix::constant(y),
        &AffineForm::constant(gamma),
        decay_rate,
    )?;
    Ok(largest_eigenvalue(&m.constant_part()))
}

/// The H2 counterpart: `max(λ_max(L + B1B1'), trace(Z X⁻¹ Z') − t)`; `< 0` means the Lyapunov
/// LMI holds and X certifies the bound √t (infinite if X is not positive definite).
#[cfg(test)]
pub fn h2_residual(
    vertex: &Plant,
    x: &DMatrix<f64>,
    y: &DMatrix<f64>,
    cost: f64,
    decay_rate: f64,
) -> Result<f64, FormulationError> {
    let n = vertex.n_states();
    check_shape("X", x, n, n)?;
    check_shape("Y", y, vertex.n_inputs(), n)?;
    let c = AffineMatrix::constant;
    let lyap = h2_lyapunov_matrix(vertex, &c(x), &c(y), decay_rate)?;
    let output = h2_output_cost(vertex, x, y).map_or(f64::INFINITY, |v| v - cost);
    Ok(largest_eigenvalue(&lyap.constant_part()).max(output))
}

#[cfg(test)]
mod tests {
    //! Closed forms for the scalar plant `x' = a x + w + b u`, `z = [x; u]`, `u = −k x`:
    //! closed loop `x' = (a − bk) x + w`, `z = [1; −k] x`, so for `bk > a`
    //! `‖T‖∞ = √(1+k²)/(bk − a)` (peak at ω = 0) and `‖T‖₂² = (1+k²)/(2(bk − a))`.
    //! Minimising over k: H∞ `k* = −b/a`, `γ* = 1/√(a²+b²)` for a < 0; for a ≥ 0 the
    //! infimum is `1/b` (k → ∞, not attained). H2: the LQR `P = (a + √(a²+b²))/b²`, `k = bP`,
    //! `‖T‖₂ = √P` (from `2aP − b²P² + 1 = 0`).
    use super::*;
    use crate::lmi::SolveStatus;
    use crate::lmi::SolverSettings;

    use crate::plant::examples::scalar_plant;

    fn hinf_norm(a: f64, b: f64, k: f64) -> f64 {
        assert!(b * k > a, "closed loop unstable");
        (1.0 + k * k).sqrt() / (b * k - a)
    }

    fn solve(problem: &LmiProblem) -> Solution {
        problem.solve(&SolverSettings::default()).unwrap()
    }

    #[test]
    fn h2_scalar_matches_lqr_closed_form() {
        let (a, b) = (1.0f64, 1.0f64);
        let p_lqr = a + (a * a + b * b).sqrt(); // positive root of 2aP − P² + 1 = 0
        let lmis = h2_lmis(&[&scalar_plant(a, b)], &FormulationOptions::default()).unwrap();
        let sol = solve(&lmis.problem);
        assert_eq!(sol.status, SolveStatus::Solved);
        let bound = lmis.bound(&sol);
        assert!(
            (bound - p_lqr.sqrt()).abs() < 1e-5,
            "bound {bound} vs {}",
            p_lqr.sqrt()
        );
        let k = lmis.gain(&sol).unwrap()[(0, 0)];
        assert!((k - b * p_lqr).abs() < 1e-3 * p_lqr, "k = {k}");
        // The bound is a true bound on the achieved closed-loop H2 norm.
        let h2 = ((1.0 + k * k) / (2.0 * (b * k - a))).sqrt();
        assert!(h2 <= bound * (1.0 + 1e-7) && h2 >= p_lqr.sqrt() * (1.0 - 1e-9));
        let (xv, yv) = (sol.value(&lmis.x), sol.value(&lmis.y));
        let t = lmis.cost(&sol);
        let r = h2_residual(&scalar_plant(a, b), &xv, &yv, t, 0.0).unwrap();
        // The margin ε = 1e-7 absorbs the solver tolerance (1e-8): the Lyapunov LMI holds
        // strictly, and t covers trace(Z X⁻¹ Z') to the solver's tolerance.
        assert!(r <= 1e-8 * t, "residual {r}");
        let lyap = h2_lyapunov_matrix(
            &scalar_plant(a, b),
            &AffineMatrix::constant(&xv),
            &AffineMatrix::constant(&yv),
            0.0,
        )
        .unwrap();
        assert!(
            largest_eigenvalue(&lyap.constant_part())
                <= -0.5 * FormulationOptions::default().margin
        );
    }

    /// The split of the H2 output: `⟨C⊥'C⊥, X⟩ + trace(R V X⁻¹ V' R) = trace(Z X⁻¹ Z')` for
    /// seeded random X ≻ 0, Y, C1 and D12 of full column rank, rank-deficient and zero (so with
    /// cross terms `D12'C1 ≠ 0`), and `C⊥' D12 = 0`.
    #[test]
    fn split_output_cost_equals_trace_z_xinv_zt() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let mut random =
            |r: usize, c: usize| DMatrix::from_fn(r, c, |_, _| rng.gen_range(-1.0..1.0));
        for (n, nz, nu, rank) in [(4, 5, 2, 2), (6, 3, 3, 2), (5, 4, 2, 0), (7, 7, 1, 1)] {
            let g = random(n, n);
            let x = &g * g.transpose() + DMatrix::identity(n, n) * 0.1;
            let y = random(nu, n);
            let c1 = random(nz, n);
            let d12 = if rank == 0 {
                DMatrix::zeros(nz, nu)
            } else {
                random(nz, rank) * random(rank, nu)
            };
            let plant = Plant::new(
                DMatrix::zeros(n, n),
                DMatrix::identity(n, 1),
                DMatrix::zeros(n, nu),
                c1.clone(),
                None,
                d12.clone(),
            )
            .unwrap();
            let split = OutputSplit::of(&plant);
            let scale = c1.norm_squared() * x.norm() * (1.0 + y.norm().powi(2));
            assert!(
                (split.c_perp.transpose() * &d12).amax() < 1e-12 * (1.0 + c1.norm() * d12.norm())
            );
            let c = AffineMatrix::constant;
            let linear = split.affine_cost(&c(&x)).unwrap().constant_part();
            let rv = split.reachable(&c(&x), &c(&y)).unwrap().constant_part();
            let quadratic = (&rv * x.clone().cholesky().unwrap().solve(&rv.transpose())).trace();
            let direct = h2_output_cost(&plant, &x, &y).unwrap();
            assert!(
                (linear + quadratic - direct).abs() <= 1e-11 * scale,
                "n={n} nz={nz} nu={nu} rank={rank}: {linear} + {quadratic} vs {direct}"
            );
        }
    }

    /// Schur complement identity: with `−γI ≺ 0`, the full bounded-real matrix is negative
    /// definite exactly when the reduced one is — checked on seeded random data with D11 ≠ 0 at
    /// γ levels on both sides of the smallest feasible one (found on the full matrix).
    #[test]
    fn reduced_bounded_real_matrix_has_the_same_sign_as_the_full_one() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let mut random =
            |r: usize, c: usize| DMatrix::from_fn(r, c, |_, _| rng.gen_range(-1.0..1.0));
        let mut checked = 0;
        for _ in 0..20 {
            let (n, nw, nu, nz) = (4, 2, 2, 3);
            let a = random(n, n) - DMatrix::identity(n, n) * 3.0;
            let plant = Plant::new(
                a,
                random(n, nw),
                random(n, nu),
                random(nz, n),
                Some(random(nz, nw) * 0.3),
                random(nz, nu),
            )
            .unwrap();
            let r = random(n, n);
            let x = &r * r.transpose() + DMatrix::identity(n, n);
            let y = random(nu, n) * 0.2;
            let c = AffineMatrix::constant;
            let full = |g: f64| {
                largest_eigenvalue(
                    &bounded_real_matrix(&plant, &c(&x), &c(&y), &AffineForm::constant(g), 0.0)
                        .unwrap()
                        .constant_part(),
                )
            };
            let reduced = |g: f64| {
                largest_eigenvalue(
                    &reduced_bounded_real_matrix(&plant, &c(&x), &c(&y), g, 0.0)
                        .unwrap()
                        .constant_part(),
                )
            };
            // The Lyapunov block alone must be stable for any γ to work; skip draws where it is not.
            if full(1e6) >= 0.0 {
                continue;
            }
            let (mut lo, mut hi) = (1e-6f64, 1e6f64);
            while hi / lo - 1.0 > 1e-12 {
                let mid = (lo * hi).sqrt();
                if full(mid) < 0.0 {
                    hi = mid
                } else {
                    lo = mid
                }
            }
            for g in [hi * 1.001, hi * 1.1, hi * 10.0] {
                assert!(
                    reduced(g) < 0.0,
                    "reduced fails at {g} above the full matrix's threshold {hi}"
                );
            }
            for g in [lo * 0.999, lo * 0.9, lo * 0.1] {
                assert!(
                    reduced(g) >= 0.0,
                    "reduced holds at {g} below the full matrix's threshold {lo}"
                );
            }
            checked += 1;
        }
        assert!(
            checked >= 10,
            "only {checked} of 20 draws had a stabilising (X, Y)"
        );
    }

    #[test]
    fn hinf_direct_minimization_matches_closed_form() {
        let (a, b) = (-1.0f64, 1.0f64);
        let gamma_star = 1.0 / (a * a + b * b).sqrt(); // 1/√2 at k* = 1
        let plant = scalar_plant(a, b);
        let lmis = hinf_lmis(
            &[&plant],
            GammaSpec::Minimize,
            &FormulationOptions::default(),
        )
        .unwrap();
        let sol = solve(&lmis.problem);
        assert_eq!(sol.status, SolveStatus::Solved);
        let gamma = lmis.gamma.value(&sol);
        assert!(
            (gamma - gamma_star).abs() < 1e-5,
            "gamma {gamma} vs {gamma_star}"
        );
        let k = lmis.gain(&sol).unwrap()[(0, 0)];
        assert!((k - 1.0).abs() < 1e-2, "k = {k}");
        assert!(hinf_norm(a, b, k) <= gamma * (1.0 + 1e-7));
        let r =
            hinf_residual(&plant, &sol.value(&lmis.x), &sol.value(&lmis.y), gamma, 0.0).unwrap();
        // The margin ε = 1e-7 absorbs the solver tolerance (1e-8): the LMI holds strictly.
        assert!(
            r <= -0.5 * FormulationOptions::default().margin,
            "residual {r}"
        );
    }

    #[test]
    fn hinf_feasibility_just_above_and_below_the_optimum() {
        for (a, b, gamma_star) in [(-1.0, 1.0, 0.5f64.sqrt()), (1.0, 1.0, 1.0)] {
            let plant = scalar_plant(a, b);
            let above = hinf_lmis(
                &[&plant],
                GammaSpec::Fixed(gamma_star * 1.01),
                &FormulationOptions::default(),
            )
            .unwrap();
            let sol = solve(&above.problem);
            assert_eq!(sol.status, SolveStatus::Solved, "a = {a}");
            let k = above.gain(&sol).unwrap()[(0, 0)];
            assert!(hinf_norm(a, b, k) < gamma_star * 1.01, "a = {a}, k = {k}");
            let below = hinf_lmis(
                &[&plant],
                GammaSpec::Fixed(gamma_star * 0.99),
                &FormulationOptions::default(),
            )
            .unwrap();
            let sol = solve(&below.problem);
            assert!(sol.status.is_infeasible(), "a = {a}: {:?}", sol.status);
            assert!(!sol.status.has_solution(), "a = {a}: {:?}", sol.status);
        }
    }

    /// Two vertices (a, b) = (−1, 1) and (1, 2). For a scalar plant the feasible x-intervals of
    /// the vertices are nested (root product 1/(1+k²)), so the common-X LMI is exact and
    /// γ*² = min_k max_i (1+k²)/(b_i k − a_i)². Vertex 1 dominates for k > 2 where its cost
    /// increases, vertex 2 for k < 2 where its cost decreases: optimum at the crossing k = 2,
    /// γ* = √5/3 — above both single-vertex optima 1/√2 and 1/2.
    #[test]
    fn two_vertex_robust_hinf_matches_minimax_closed_form() {
        let (v1, v2) = (scalar_plant(-1.0, 1.0), scalar_plant(1.0, 2.0));
        let gamma_star = 5f64.sqrt() / 3.0;
        let lmis = hinf_lmis(
            &[&v1, &v2],
            GammaSpec::Minimize,
            &FormulationOptions::default(),
        )
        .unwrap();
        let sol = solve(&lmis.problem);
        assert_eq!(sol.status, SolveStatus::Solved);
        let gamma = lmis.gamma.value(&sol);
        assert!(
            (gamma - gamma_star).abs() < 1e-5,
            "gamma {gamma} vs {gamma_star}"
        );
        let k = lmis.gain(&sol).unwrap()[(0, 0)];
        assert!((k - 2.0).abs() < 1e-3, "k = {k}");
        let (xv, yv) = (sol.value(&lmis.x), sol.value(&lmis.y));
        for v in [&v1, &v2] {
            let r = hinf_residual(v, &xv, &yv, gamma, 0.0).unwrap();
            // The margin ε = 1e-7 absorbs the solver tolerance (1e-8): the LMI holds strictly.
            assert!(
                r <= -0.5 * FormulationOptions::default().margin,
                "residual {r}"
            );
        }
        // Each vertex alone is easier: the robust problem is not a single-vertex problem.
        let single = hinf_lmis(
            &[&v1],
            GammaSpec::Fixed(0.72),
            &FormulationOptions::default(),
        )
        .unwrap();
        assert_eq!(solve(&single.problem).status, SolveStatus::Solved);
        let both = hinf_lmis(
            &[&v1, &v2],
            GammaSpec::Fixed(0.72),
            &FormulationOptions::default(),
        )
        .unwrap();
        assert!(solve(&both.problem).status.is_infeasible());
    }

    /// Hand-computed residual: a = −1, X = 1, Y = 0, γ = 2 gives the matrix
    /// [[−2,1,1,0],[1,−2,0,0],[1,0,−2,0],[0,0,0,−2]], largest eigenvalue √2 − 2.
    #[test]
    fn residual_matches_hand_computed_eigenvalue() {
        let plant = scalar_plant(-1.0, 1.0);
        let one = DMatrix::from_element(1, 1, 1.0);
        let r = hinf_residual(&plant, &one, &DMatrix::zeros(1, 1), 2.0, 0.0).unwrap();
        assert!((r - (2f64.sqrt() - 2.0)).abs() < 1e-14);
        // α = 1 adds 2αX = 2 to the (1,1) entry: [[0,1,1],[1,−2,0],[1,0,−2]] ⊕ [−2],
        // characteristic (λ+2)(λ² + 2λ − 2) = 0 ⇒ λ_max = −1 + √3.
        let r = hinf_residual(&plant, &one, &DMatrix::zeros(1, 1), 2.0, 1.0).unwrap();
        assert!((r - (3f64.sqrt() - 1.0)).abs() < 1e-14);
        assert!(matches!(
            hinf_residual(&plant, &DMatrix::zeros(2, 2), &one, 1.0, 0.0),
            Err(FormulationError::Shape { what: "X", .. })
        ));
    }

    #[test]
    fn decay_rate_bounds_and_gain_bound_are_honoured() {
        // Unstable a = 1: with α = 2 the pole a − k must be ≤ −2.
        let plant = scalar_plant(1.0, 1.0);
        let opts = FormulationOptions {
            decay_rate: 2.0,
            x_min: Some(0.1),
            x_max: Some(10.0),
            ..Default::default()
        };
        let lmis = hinf_lmis(&[&plant], GammaSpec::Minimize, &opts).unwrap();
        let sol = solve(&lmis.problem);
        assert!(sol.status.has_solution());
        let k = lmis.gain(&sol).unwrap()[(0, 0)];
        assert!(1.0 - k <= -2.0 + 1e-6, "pole {}", 1.0 - k);
        let x = sol.value(&lmis.x)[(0, 0)];
        assert!((0.1 - 1e-7..=10.0 + 1e-7).contains(&x), "x = {x}");

        // ‖K‖ ≤ 5: the closed form says γ ≥ √26/4 for k ≤ 5 (cost decreasing in k).
        let opts = FormulationOptions {
            x_min: Some(0.01),
            gain_bound: Some(5.0),
            ..Default::default()
        };
        let lmis = hinf_lmis(&[&plant], GammaSpec::Minimize, &opts).unwrap();
        let sol = solve(&lmis.problem);
        assert_eq!(sol.status, SolveStatus::Solved);
        let k = lmis.gain(&sol).unwrap()[(0, 0)];
        let gamma = lmis.gamma.value(&sol);
        assert!(k.abs() <= 5.0 * (1.0 + 1e-6), "k = {k}");
        assert!(
            gamma >= 26f64.sqrt() / 4.0 - 1e-6 && hinf_norm(1.0, 1.0, k) <= gamma * (1.0 + 1e-7)
        );

        let bad = FormulationOptions {
            gain_bound: Some(5.0),
            ..Default::default()
        };
        assert!(matches!(
            hinf_lmis(&[&plant], GammaSpec::Minimize, &bad),
            Err(FormulationError::InvalidOption {
                field: "gain_bound",
                ..
            })
        ));
    }

    #[test]
    fn malformed_vertex_lists_are_errors() {
        assert!(matches!(
            hinf_lmis(&[], GammaSpec::Minimize, &FormulationOptions::default()),
            Err(FormulationError::NoVertices)
        ));
        let mut with_d11 = scalar_plant(-1.0, 1.0);
        with_d11.d11[(0, 0)] = 0.5;
        assert!(matches!(
            h2_lmis(&[&with_d11], &FormulationOptions::default()),
            Err(FormulationError::NonzeroD11 { vertex: 0, .. })
        ));
        let m = |v: f64| DMatrix::from_element(1, 1, v);
        let other = Plant::new(m(1.0), m(1.0), m(1.0), m(1.0), None, m(1.0)).unwrap();
        let err = hinf_lmis(
            &[&scalar_plant(1.0, 1.0), &other],
            GammaSpec::Fixed(2.0),
            &FormulationOptions::default(),
        )
        .unwrap_err();
        assert!(matches!(
            err,
            FormulationError::VertexDimensions { vertex: 1, .. }
        ));
        assert!(matches!(
            gain_from_xy(&m(-1.0), &m(1.0)),
            Err(GainError::XNotPositiveDefinite { .. })
        ));
    }
}
