//! The `[twip]` problem-file section and its translation into an [`UncertainPlant`]
//! (schema documented in `docs/twip_dynamics.md`).
//!
//! ```text
//!   x' = A(c) x + B1 w + B2(c) u,    z = [diag(q) x; diag(r) u] = C1 x + D12 u
//!   c_i → c_i (1 + δ_i),  δ_i ∈ [−ρ_i, ρ_i]   ⇒   plant(δ) = plant(c) + Σ δ_i · plant_i
//! ```
//! where the direction `plant_i` is the coefficient model with only `c_i` kept ([`A`, `B2`] are
//! linear in `c`). `q` and `r` are the entries of `C1` and `D12` themselves (weights on `x` and
//! `u`, not on `x²`): the cost is `zᵀz = Σ q_j² x_j² + Σ r_k² u_k²`. Each name in `disturbance`
//! adds a unit column `e_j` to `B1`.

use super::error::{non_negative, positive, TwipError};
use super::linear::{TwipCoefficients, COEFFICIENT_NAMES, N_INPUTS, N_STATES, STATE_NAMES};
use super::nonlinear::TwipNonlinear;
use super::physical::TwipPhysical;
use crate::plant::{Plant, PlantDirection, UncertainParameter, UncertainPlant};
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

/// The `[twip]` section: exactly one of `physical` / `coefficients`, a relative uncertainty and
/// the performance weights.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TwipSection {
    /// Physical parameters (`[twip.physical]`), mapped to the coefficients by eqs. (8)–(10).
    /// Exactly one of `physical` and `coefficients` must be given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub physical: Option<TwipPhysical>,
    /// The eight linear-model coefficients given directly (`[twip.coefficients]`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub coefficients: Option<TwipCoefficients>,
    /// Relative ranges ρ of the coefficients (default 0: a certain plant).
    #[serde(default)]
    pub uncertainty: TwipUncertainty,
    /// Performance weights and disturbance inputs (default: [`TwipWeights::default`]).
    #[serde(default)]
    pub weights: TwipWeights,
}

/// Relative range ρ on the coefficients: `uncertainty = 0.05` (all eight) or
/// `uncertainty = { a1 = 0.05, b5 = 0.1 }` (unlisted coefficients are certain).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum TwipUncertainty {
    /// The same ρ for all eight coefficients (`uncertainty = 0.05`).
    Uniform(f64),
    /// One ρ per coefficient (`uncertainty = { a1 = 0.05, b5 = 0.1 }`).
    PerCoefficient(RelativeRanges),
}

impl Default for TwipUncertainty {
    fn default() -> Self {
        TwipUncertainty::Uniform(0.0)
    }
}

/// One relative range per coefficient (default 0: certain).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RelativeRanges {
    /// ρ of `a1`: `a1 → a1 (1 + δ)`, δ ∈ [−ρ, ρ], ρ ∈ [0, 1).
    pub a1: f64,
    /// ρ of `a2`.
    pub a2: f64,
    /// ρ of `b1`.
    pub b1: f64,
    /// ρ of `b2`.
    pub b2: f64,
    /// ρ of `b3`.
    pub b3: f64,
    /// ρ of `b4`.
    pub b4: f64,
    /// ρ of `b5`.
    pub b5: f64,
    /// ρ of `b6`.
    pub b6: f64,
}

/// `[twip.weights]`: `C1 = [diag(q); 0]`, `D12 = [0; diag(r)]`, `B1 = [e_j for j in disturbance]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TwipWeights {
    /// Six state weights (entries of `C1`, ≥ 0), order `[x, ẋ, ψ, ψ̇, φ, φ̇]`.
    pub q: Vec<f64>,
    /// Two input weights (entries of `D12`, > 0 so that `D12ᵀD12 ≻ 0`).
    pub r: Vec<f64>,
    /// State names from [`STATE_NAMES`] whose rows get a unit disturbance column in `B1`.
    pub disturbance: Vec<String>,
}

impl Default for TwipWeights {
    /// docs/twip_model.md: `z = [diag(10, 1, 3.16, 1, 10, 1) x; u]`, disturbance on the ẋ and φ̇ rows.
    fn default() -> Self {
        TwipWeights {
            q: vec![10.0, 1.0, 3.16, 1.0, 10.0, 1.0],
            r: vec![1.0, 1.0],
            disturbance: vec!["xdot".into(), "phidot".into()],
        }
    }
}

impl TwipWeights {
    fn validate(&self) -> Result<(), TwipError> {
        if self.q.len() != N_STATES {
            return Err(TwipError::WrongLength {
                field: "twip.weights.q",
                expected: N_STATES,
                found: self.q.len(),
            });
        }
        if self.r.len() != N_INPUTS {
            return Err(TwipError::WrongLength {
                field: "twip.weights.r",
                expected: N_INPUTS,
                found: self.r.len(),
            });
        }
        for (j, &q) in self.q.iter().enumerate() {
            non_negative(&format!("twip.weights.q[{j}]"), q)?;
        }
        for (k, &r) in self.r.iter().enumerate() {
            positive(&format!("twip.weights.r[{k}]"), r)?;
        }
        self.disturbance_rows().map(|_| ())
    }

    /// The state index of every disturbance name, checked.
    fn disturbance_rows(&self) -> Result<Vec<usize>, TwipError> {
        if self.disturbance.is_empty() {
            return Err(TwipError::NoDisturbance);
        }
        let mut rows = Vec::with_capacity(self.disturbance.len());
        for name in &self.disturbance {
            let row = STATE_NAMES.iter().position(|s| s == name).ok_or_else(|| {
                TwipError::UnknownDisturbance {
                    name: name.clone(),
                    expected: STATE_NAMES.join(", "),
                }
            })?;
            if rows.contains(&row) {
                return Err(TwipError::DuplicateDisturbance { name: name.clone() });
            }
            rows.push(row);
        }
        Ok(rows)
    }

    /// `B1` (6 × number of disturbances).
    fn b1(&self) -> Result<DMatrix<f64>, TwipError> {
        let rows = self.disturbance_rows()?;
        let mut b1 = DMatrix::zeros(N_STATES, rows.len());
        for (col, row) in rows.into_iter().enumerate() {
            b1[(row, col)] = 1.0;
        }
        Ok(b1)
    }

    /// `C1 = [diag(q); 0₂ₓ₆]` (8×6).
    fn c1(&self) -> DMatrix<f64> {
        let mut c1 = DMatrix::zeros(N_STATES + N_INPUTS, N_STATES);
        for (j, &q) in self.q.iter().enumerate() {
            c1[(j, j)] = q;
        }
        c1
    }

    /// `D12 = [0₆ₓ₂; diag(r)]` (8×2).
    fn d12(&self) -> DMatrix<f64> {
        let mut d12 = DMatrix::zeros(N_STATES + N_INPUTS, N_INPUTS);
        for (k, &r) in self.r.iter().enumerate() {
            d12[(N_STATES + k, k)] = r;
        }
        d12
    }
}

impl TwipSection {
    /// Checks the whole section; every error names its field.
    pub fn validate(&self) -> Result<(), TwipError> {
        self.nominal_coefficients()?;
        for (name, rho) in COEFFICIENT_NAMES.iter().zip(self.relative_ranges()) {
            if !(rho.is_finite() && (0.0..1.0).contains(&rho)) {
                let field = match self.uncertainty {
                    TwipUncertainty::Uniform(_) => "twip.uncertainty".to_string(),
                    TwipUncertainty::PerCoefficient(_) => format!("twip.uncertainty.{name}"),
                };
                return Err(TwipError::UncertaintyOutOfRange { field, value: rho });
            }
        }
        self.weights.validate()
    }

    /// The nominal coefficients: eqs. (8)–(10) of `physical`, or `coefficients` as given.
    pub fn nominal_coefficients(&self) -> Result<TwipCoefficients, TwipError> {
        match (&self.physical, &self.coefficients) {
            (Some(p), None) => {
                p.validate("twip.physical")?;
                Ok(p.coefficients())
            }
            (None, Some(c)) => {
                c.validate("twip.coefficients")?;
                Ok(*c)
            }
            (Some(_), Some(_)) => Err(TwipError::ModelChoice { found: "both" }),
            (None, None) => Err(TwipError::ModelChoice { found: "neither" }),
        }
    }

    /// ρ for `[a1, a2, b1, b2, b3, b4, b5, b6]`.
    pub fn relative_ranges(&self) -> [f64; 8] {
        match self.uncertainty {
            TwipUncertainty::Uniform(rho) => [rho; 8],
            TwipUncertainty::PerCoefficient(r) => [r.a1, r.a2, r.b1, r.b2, r.b3, r.b4, r.b5, r.b6],
        }
    }

    /// Indices (into [`COEFFICIENT_NAMES`]) of the coefficients with ρ > 0, in the order of the
    /// parameters of [`TwipSection::to_uncertain_plant`].
    pub fn uncertain_coefficients(&self) -> Vec<usize> {
        let rho = self.relative_ranges();
        (0..8).filter(|&i| rho[i] > 0.0).collect()
    }

    /// The body whose inertias shape the nonlinear model: `physical`, or Table 2.1 when the
    /// section gives coefficients (see [`TwipNonlinear::from_coefficients`]).
    pub fn reference_body(&self) -> TwipPhysical {
        self.physical.unwrap_or(TwipPhysical::TABLE_2_1)
    }

    /// The uncertain plant: one parameter per coefficient with ρ > 0, named as in
    /// [`COEFFICIENT_NAMES`], δ ∈ [−ρ, ρ], direction = the nominal coefficient in its own entry.
    pub fn to_uncertain_plant(&self) -> Result<UncertainPlant, TwipError> {
        self.validate()?;
        let c = self.nominal_coefficients()?;
        let w = &self.weights;
        let nominal = Plant::new(c.a_matrix(), w.b1()?, c.b_matrix(), w.c1(), None, w.d12())?;
        let rho = self.relative_ranges();
        let parameters = self
            .uncertain_coefficients()
            .into_iter()
            .map(|i| {
                let only = c.only(i);
                let direction = if i < 2 {
                    PlantDirection {
                        a: Some(only.a_gravity_only()),
                        ..Default::default()
                    }
                } else {
                    PlantDirection {
                        b2: Some(only.b_matrix()),
                        ..Default::default()
                    }
                };
                UncertainParameter {
                    name: COEFFICIENT_NAMES[i].to_string(),
                    lo: -rho[i],
                    hi: rho[i],
                    direction,
                }
            })
            .collect();
        Ok(UncertainPlant::new(nominal, parameters)?)
    }

    /// The coefficients `c_i (1 + δ_i)` at a box point, `delta` ordered as the parameters of
    /// [`TwipSection::to_uncertain_plant`] (e.g. a [`crate::plant::BoxPoint::delta`]).
    pub fn coefficients_at(&self, delta: &[f64]) -> Result<TwipCoefficients, TwipError> {
        self.validate()?;
        let idx = self.uncertain_coefficients();
        if delta.len() != idx.len() {
            return Err(TwipError::DeltaLength {
                expected: idx.len(),
                found: delta.len(),
            });
        }
        let mut full = [0.0; 8];
        for (&i, &d) in idx.iter().zip(delta) {
            full[i] = d;
        }
        Ok(self.nominal_coefficients()?.scaled(&full))
    }

    /// The nonlinear model simulation uses at a box point: the coefficient-matched model
    /// [`TwipNonlinear::from_coefficients`] of [`TwipSection::coefficients_at`] with
    /// [`TwipSection::reference_body`]. At δ = 0 of a `physical` section it equals
    /// [`TwipNonlinear::from_physical`].
    pub fn nonlinear_at(&self, delta: &[f64]) -> Result<TwipNonlinear, TwipError> {
        let c = self.coefficients_at(delta)?;
        TwipNonlinear::from_coefficients(&c, &self.reference_body())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Deserialize)]
    #[serde(deny_unknown_fields)]
    struct File {
        name: String,
        description: String,
        twip: TwipSection,
    }

    fn parse(text: &str) -> TwipSection {
        toml::from_str::<File>(text).unwrap().twip
    }

    fn section(extra: &str) -> Result<TwipSection, toml::de::Error> {
        toml::from_str::<File>(&format!(
            "name = \"t\"\ndescription = \"d\"\n[twip]\n{extra}"
        ))
        .map(|f| f.twip)
    }

    #[test]
    fn shipped_files_parse_and_build() {
        let cases = [
            (
                include_str!("../../problems/twip_table21.toml"),
                0.03,
                148.03,
            ),
            (include_str!("../../problems/twip_paper.toml"), 0.05, 120.11),
            (
                include_str!("../../problems/twip_paper_10pct.toml"),
                0.10,
                120.11,
            ),
            (
                include_str!("../../problems/twip_paper_physical.toml"),
                0.05,
                120.38,
            ),
        ];
        for (text, rho, a2) in cases {
            let file: File = toml::from_str(text).unwrap();
            assert!(!file.name.is_empty() && !file.description.is_empty());
            let up = file.twip.to_uncertain_plant().unwrap();
            assert_eq!(up.n_parameters(), 8);
            assert_eq!(up.vertex_count(), 256);
            assert!(up.parameters.iter().all(|p| p.lo == -rho && p.hi == rho));
            assert!(
                (up.nominal.a[(5, 4)] - a2).abs() < 5e-3,
                "{}",
                up.nominal.a[(5, 4)]
            );
        }
    }

    #[test]
    fn defaults_are_the_documented_weights() {
        let s = parse(include_str!("../../problems/twip_paper.toml"));
        let p = s.to_uncertain_plant().unwrap().nominal;
        assert_eq!(
            (
                p.n_states(),
                p.n_inputs(),
                p.n_disturbances(),
                p.n_outputs()
            ),
            (6, 2, 2, 8)
        );
        // B1: unit columns on the ẋ and φ̇ rows.
        assert_eq!(p.b1[(1, 0)], 1.0);
        assert_eq!(p.b1[(5, 1)], 1.0);
        assert_eq!(p.b1.sum(), 2.0);
        // C1ᵀC1 = diag(q²), D12ᵀD12 = I, C1ᵀD12 = 0.
        let q2 = [100.0, 1.0, 3.16 * 3.16, 1.0, 100.0, 1.0];
        let ctc = p.c1.transpose() * &p.c1;
        assert_eq!(
            ctc,
            DMatrix::from_diagonal(&nalgebra::DVector::from_row_slice(&q2))
        );
        assert_eq!(p.d12.transpose() * &p.d12, DMatrix::identity(2, 2));
        assert_eq!(p.c1.transpose() * &p.d12, DMatrix::zeros(6, 2));
    }

    #[test]
    fn vertex_plant_is_the_perturbed_coefficient_model() {
        let s = parse(include_str!("../../problems/twip_paper.toml"));
        let up = s.to_uncertain_plant().unwrap();
        let c = s.nominal_coefficients().unwrap();
        for index in [0u64, 0b1010_0110, 255] {
            let v = up.vertex(index);
            let direct = c.scaled(&v.delta.clone().try_into().unwrap());
            assert!((v.plant.a.clone() - direct.a_matrix()).amax() < 1e-12 * c.a2);
            assert!((v.plant.b2.clone() - direct.b_matrix()).amax() < 1e-12 * c.b5);
            assert_eq!(s.coefficients_at(&v.delta).unwrap(), direct);
        }
        // Parameter names follow the paper's δa1 … δb6.
        let names: Vec<_> = up.parameters.iter().map(|p| p.name.as_str()).collect();
        assert_eq!(names, COEFFICIENT_NAMES);
    }

    #[test]
    fn per_coefficient_uncertainty_and_integer_numbers() {
        let s = section(
            "coefficients = { a1 = 28, a2 = 120, b1 = 197, b2 = 197, b3 = 464, b4 = 464, b5 = 646, b6 = 646 }\n\
             uncertainty = { b1 = 0.1, b5 = 0.02 }\n\
             [twip.weights]\nq = [1, 0, 1, 0, 1, 0]\nr = [2, 3]\ndisturbance = [\"phi\"]\n",
        )
        .unwrap();
        let up = s.to_uncertain_plant().unwrap();
        let names: Vec<_> = up.parameters.iter().map(|p| p.name.as_str()).collect();
        assert_eq!(names, ["b1", "b5"]);
        assert_eq!(up.parameters[0].hi, 0.1);
        assert_eq!(up.nominal.d12[(7, 1)], 3.0);
        assert_eq!(up.nominal.b1.ncols(), 1);
        assert_eq!(up.nominal.b1[(4, 0)], 1.0);
        let v = up.vertex(0b01);
        assert!((v.plant.b2[(1, 0)] - 197.0 * 1.1).abs() < 1e-12);
        assert!((v.plant.b2[(5, 0)] + 646.0 * 0.98).abs() < 1e-12);
    }

    #[test]
    fn validation_errors_name_the_field() {
        let coeffs = "coefficients = { a1 = 28.09, a2 = 120.11, b1 = 197.74, b2 = 197.74, b3 = 464.02, b4 = 464.02, b5 = 646.94, b6 = 646.94 }\n";
        let phys = "physical = { mb = -0.502, mw = 0.054, h = 0.31, r = 0.065, l = 0.18, ix = 9.1196e-4, iz = 6.693e-3, ia = 2.851585e-5, g = 9.81 }\n";
        let err = |extra: &str| section(extra).unwrap().to_uncertain_plant().unwrap_err();
        assert_eq!(
            err(phys),
            TwipError::NotPositive {
                field: "twip.physical.mb".into(),
                value: -0.502
            }
        );
        assert_eq!(
            err(&format!("{phys}{coeffs}")),
            TwipError::ModelChoice { found: "both" }
        );
        assert_eq!(
            err("uncertainty = 0.1\n"),
            TwipError::ModelChoice { found: "neither" }
        );
        assert_eq!(
            err(&format!("{coeffs}uncertainty = 1.0\n")),
            TwipError::UncertaintyOutOfRange {
                field: "twip.uncertainty".into(),
                value: 1.0
            }
        );
        assert_eq!(
            err(&format!("{coeffs}uncertainty = {{ b3 = -0.01 }}\n")),
            TwipError::UncertaintyOutOfRange {
                field: "twip.uncertainty.b3".into(),
                value: -0.01
            }
        );
        assert_eq!(
            err(&format!("{coeffs}[twip.weights]\nq = [1, 2, 3]\n")),
            TwipError::WrongLength {
                field: "twip.weights.q",
                expected: 6,
                found: 3
            }
        );
        assert_eq!(
            err(&format!("{coeffs}[twip.weights]\nr = [1]\n")),
            TwipError::WrongLength {
                field: "twip.weights.r",
                expected: 2,
                found: 1
            }
        );
        assert!(matches!(
            err(&format!("{coeffs}[twip.weights]\ndisturbance = [\"theta\"]\n")),
            TwipError::UnknownDisturbance { name, .. } if name == "theta"
        ));
        assert!(matches!(
            err(&format!(
                "{coeffs}[twip.weights]\ndisturbance = [\"phi\", \"phi\"]\n"
            )),
            TwipError::DuplicateDisturbance { .. }
        ));
        assert!(matches!(
            err(&format!("{coeffs}[twip.weights]\nr = [1, 0]\n")),
            TwipError::NotPositive { field, .. } if field == "twip.weights.r[1]"
        ));
        // Unknown keys are rejected by the parser (field named in the TOML error).
        let unknown = section(&format!("{coeffs}uncertanity = 0.1\n")).unwrap_err();
        assert!(unknown.to_string().contains("uncertanity"), "{unknown}");
        assert!(section("coefficients = { a1 = 1.0 }\n").is_err());
    }

    #[test]
    fn nonlinear_at_matches_the_vertex_linearization() {
        let s = parse(include_str!("../../problems/twip_table21.toml"));
        let up = s.to_uncertain_plant().unwrap();
        let nominal = s.nonlinear_at(&[0.0; 8]).unwrap();
        let direct = TwipNonlinear::from_physical(&TwipPhysical::TABLE_2_1).unwrap();
        assert!((nominal.mass - direct.mass).abs() < 1e-12 * direct.mass);
        let v = up.vertex(0b1100_0011);
        let m = s.nonlinear_at(&v.delta).unwrap();
        // ∂φ̈/∂T1 of the nonlinear model equals the vertex B2[5,0] = −b5 (1 + δ_b5).
        let h = 1e-6;
        let f = |t: f64| m.derivative(&[0.0; 6], &[t, 0.0]).unwrap()[5];
        let slope = (f(h) - f(-h)) / (2.0 * h);
        assert!((slope - v.plant.b2[(5, 0)]).abs() < 1e-6 * v.plant.b2[(5, 0)].abs());
        assert!(matches!(
            s.nonlinear_at(&[0.0; 3]),
            Err(TwipError::DeltaLength { .. })
        ));
    }
}
