//! LMI regions of the complex plane for the closed-loop poles (Chilali & Gahinet 1996;
//! docs/formulations.md, "Pole regions").
//!
//! A region is `D = {s : L + s M + s̄ Mᵀ ≺ 0}` with real symmetric `L` and real `M` (d × d).
//! `A_cl` has every eigenvalue in D iff some `X ≻ 0` satisfies
//!
//! ```text
//!   L ⊗ X + M ⊗ (A_cl X) + Mᵀ ⊗ (A_cl X)ᵀ ≺ 0,
//! ```
//!
//! whose block (j, l) is `L_jl X + M_jl W + M_lj Wᵀ` with `W = A_cl X`. For state feedback with
//! `Y = F X` (`F = −K`) and the common X of the robust designs, `W_i = A_i X + B2_i Y` is affine
//! in (X, Y) and in the plant data, so the LMI at every vertex proves the region for every δ in
//! the box. The four shapes, with the pole test each LMI stands for (`s = σ + jω`):
//!
//! | shape | L | M | holds for a pole s iff |
//! | --- | --- | --- | --- |
//! | `re<-a` | `2a` | `1` | `σ < −a` |
//! | `disk:q,r` | `[[−r, −q], [−q, −r]]` | `[[0, 0], [1, 0]]` | `|s − q| < r` |
//! | `sector:θ` | `0` | `[[sin θ, −cos θ], [cos θ, sin θ]]` | `σ < 0`, `|ω| < −σ tan θ` (damping `ζ > cos θ`) |
//! | `imag<b` | `−2b I₂` | `[[0, −1], [1, 0]]` | `|ω| < b` |
//!
//! (each checked on the scalar `X = 1, W = s`: `L + sM + s̄Mᵀ` is then the 2 × 2 Hermitian matrix
//! whose negativity is the pole test; the unit tests confirm the tests against the eigenvalues).
//! Several regions mean their intersection: the LMIs are stacked.

use crate::lmi::{AffineMatrix, LmiError};
use nalgebra::DMatrix;
use num_complex::Complex64;
use serde::{Serialize, Serializer};
use std::fmt;

/// The relative tightening of the regions in the SDPs (see [`Region::sdp_shift`]).
pub const REGION_TIGHTENING: f64 = 1e-3;

/// One LMI region for the closed-loop poles.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Region {
    /// `Re s < max_real` (`re<-a`: `max_real = −a ≤ 0`).
    HalfPlane {
        /// The bound on the real parts (≤ 0).
        max_real: f64,
    },
    /// `|s − center| < radius`, a disk inside the closed left half-plane.
    Disk {
        /// The centre on the real axis (< 0).
        center: f64,
        /// The radius (> 0, `center + radius ≤ 0`).
        radius: f64,
    },
    /// The conic sector `|arg(−s)| < half_angle`: damping ratio `ζ > cos(half_angle)`.
    Sector {
        /// Half-angle θ in degrees, in (0, 90).
        half_angle_deg: f64,
    },
    /// The horizontal strip `|Im s| < max_imag`.
    Strip {
        /// The bound on the imaginary parts (> 0).
        max_imag: f64,
    },
}

/// A region string or table that is not one of the four shapes with valid numbers.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum RegionError {
    /// Not of the form `re<-A`, `disk:C,R`, `sector:DEG` or `imag<B`.
    #[error(
        "'{spec}' is not a region: expected re<-A, disk:CENTER,RADIUS, sector:ANGLE_DEG or imag<B"
    )]
    Syntax {
        /// The text given.
        spec: String,
    },
    /// A number of the region out of its range.
    #[error("region {shape}: {field} = {value} must be {expected}")]
    OutOfRange {
        /// `half-plane`, `disk`, `sector` or `strip`.
        shape: &'static str,
        /// The offending number's name.
        field: &'static str,
        /// Its value.
        value: f64,
        /// The range it must lie in.
        expected: &'static str,
    },
}

fn number(spec: &str, s: &str) -> Result<f64, RegionError> {
    s.trim().parse::<f64>().map_err(|_| RegionError::Syntax {
        spec: spec.to_string(),
    })
}

impl Region {
    /// Parses `re<-A` (also `re<A` with A ≤ 0), `disk:CENTER,RADIUS`, `sector:ANGLE_DEG`,
    /// `imag<B`, and validates the numbers ([`Region::validate`]).
    pub fn parse(spec: &str) -> Result<Region, RegionError> {
        let s = spec.trim();
        let syntax = || RegionError::Syntax {
            spec: spec.to_string(),
        };
        let region = if let Some(rest) = s.strip_prefix("re<") {
            Region::HalfPlane {
                max_real: number(spec, rest)?,
            }
        } else if let Some(rest) = s.strip_prefix("imag<") {
            Region::Strip {
                max_imag: number(spec, rest)?,
            }
        } else if let Some(rest) = s.strip_prefix("disk:") {
            let (c, r) = rest.split_once(',').ok_or_else(syntax)?;
            Region::Disk {
                center: number(spec, c)?,
                radius: number(spec, r)?,
            }
        } else if let Some(rest) = s.strip_prefix("sector:") {
            Region::Sector {
                half_angle_deg: number(spec, rest)?,
            }
        } else {
            return Err(syntax());
        };
        region.validate()?;
        Ok(region)
    }

    /// Checks the numbers: finite; a half-plane bound ≤ 0, a disk of positive radius inside the
    /// closed left half-plane, a sector half-angle in (0°, 90°), a strip half-width > 0. (Every
    /// design also requires stability, so a region reaching into the right half-plane would only
    /// hide that its right part is never used.)
    pub fn validate(&self) -> Result<(), RegionError> {
        let bad = |shape, field, value, expected| {
            Err(RegionError::OutOfRange {
                shape,
                field,
                value,
                expected,
            })
        };
        match *self {
            Region::HalfPlane { max_real } if !(max_real.is_finite() && max_real <= 0.0) => bad(
                "half-plane",
                "max_real",
                max_real,
                "finite and <= 0 (re<-A with A >= 0)",
            ),
            Region::Disk { radius, .. } if !(radius.is_finite() && radius > 0.0) => {
                bad("disk", "radius", radius, "finite and > 0")
            }
            Region::Disk { center, radius } if !(center.is_finite() && center + radius <= 0.0) => {
                bad(
                    "disk",
                    "center",
                    center,
                    "finite with center + radius <= 0 (the disk inside the left half-plane)",
                )
            }
            Region::Sector { half_angle_deg }
                if !(half_angle_deg.is_finite()
                    && half_angle_deg > 0.0
                    && half_angle_deg < 90.0) =>
            {
                bad("sector", "angle_deg", half_angle_deg, "in (0, 90) degrees")
            }
            Region::Strip { max_imag } if !(max_imag.is_finite() && max_imag > 0.0) => {
                bad("strip", "max_imag", max_imag, "finite and > 0")
            }
            _ => Ok(()),
        }
    }

    /// The characteristic matrices `(L, M)` of the region (see the module docs).
    pub fn characteristic(&self) -> (DMatrix<f64>, DMatrix<f64>) {
        match *self {
            Region::HalfPlane { max_real } => (
                DMatrix::from_element(1, 1, -2.0 * max_real),
                DMatrix::from_element(1, 1, 1.0),
            ),
            Region::Disk { center, radius } => (
                DMatrix::from_row_slice(2, 2, &[-radius, -center, -center, -radius]),
                DMatrix::from_row_slice(2, 2, &[0.0, 0.0, 1.0, 0.0]),
            ),
            Region::Sector { half_angle_deg } => {
                let (s, c) = half_angle_deg.to_radians().sin_cos();
                (
                    DMatrix::zeros(2, 2),
                    DMatrix::from_row_slice(2, 2, &[s, -c, c, s]),
                )
            }
            Region::Strip { max_imag } => (
                DMatrix::identity(2, 2) * (-2.0 * max_imag),
                DMatrix::from_row_slice(2, 2, &[0.0, -1.0, 1.0, 0.0]),
            ),
        }
    }

    /// `L ⊗ X + M ⊗ W + Mᵀ ⊗ Wᵀ` (must be ≺ 0), with `W = A_cl X`.
    pub fn lmi(&self, x: &AffineMatrix, w: &AffineMatrix) -> Result<AffineMatrix, LmiError> {
        self.lmi_shifted(x, w, 0.0)
    }

    /// The shift τ of the tightened region `L + τI` that the SDPs impose: [`REGION_TIGHTENING`]
    /// × max(1, ‖L‖₂), in the units of the region (rad/s). The LMI of the region itself then
    /// holds with `τ (I ⊗ X)` to spare, a margin relative to X, so that a solution accurate to the
    /// solver's tolerance still passes the a-posteriori check of the region as the user gave it.
    pub fn sdp_shift(&self) -> f64 {
        let (l, _) = self.characteristic();
        REGION_TIGHTENING * l.norm().max(1.0)
    }

    /// `(L + τI) ⊗ X + M ⊗ W + Mᵀ ⊗ Wᵀ`: the LMI of a slightly smaller region (τ ≥ 0).
    pub fn lmi_shifted(
        &self,
        x: &AffineMatrix,
        w: &AffineMatrix,
        shift: f64,
    ) -> Result<AffineMatrix, LmiError> {
        let (mut l, m) = self.characteristic();
        for k in 0..l.nrows() {
            l[(k, k)] += shift;
        }
        let d = l.nrows();
        let wt = w.transpose();
        let mut cells: Vec<Vec<AffineMatrix>> = Vec::with_capacity(d);
        for j in 0..d {
            let mut row = Vec::with_capacity(d);
            for k in 0..d {
                let block = x
                    .scaled(l[(j, k)])
                    .plus_scaled(m[(j, k)], w)?
                    .plus_scaled(m[(k, j)], &wt)?;
                row.push(block);
            }
            cells.push(row);
        }
        let grid: Vec<Vec<Option<&AffineMatrix>>> = cells
            .iter()
            .map(|row| row.iter().map(Some).collect())
            .collect();
        AffineMatrix::blocks(&grid)
    }

    /// How far the pole `s` lies outside the region (> 0) or inside it (< 0), in the units of
    /// the region's own test: `σ + a`; `|s − q| − r`; `|ω| cos θ + σ sin θ` (the signed distance to
    /// the sector's boundary rays); `|ω| − b`.
    pub fn excess(&self, s: Complex64) -> f64 {
        match *self {
            Region::HalfPlane { max_real } => s.re - max_real,
            Region::Disk { center, radius } => (s - center).norm() - radius,
            Region::Sector { half_angle_deg } => {
                let (sn, c) = half_angle_deg.to_radians().sin_cos();
                s.im.abs() * c + s.re * sn
            }
            Region::Strip { max_imag } => s.im.abs() - max_imag,
        }
    }

    /// True when `s` lies strictly inside the region.
    pub fn contains(&self, s: Complex64) -> bool {
        self.excess(s) < 0.0
    }
}

impl fmt::Display for Region {
    /// The command-line form, which [`Region::parse`] reads back.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Region::HalfPlane { max_real } => write!(f, "re<{max_real}"),
            Region::Disk { center, radius } => write!(f, "disk:{center},{radius}"),
            Region::Sector { half_angle_deg } => write!(f, "sector:{half_angle_deg}"),
            Region::Strip { max_imag } => write!(f, "imag<{max_imag}"),
        }
    }
}

impl Serialize for Region {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

/// The largest [`Region::excess`] of `poles` over `regions` (< 0: every pole inside every
/// region), with the pole that attains it; `None` without poles or regions.
pub fn worst_excess(regions: &[Region], poles: &[Complex64]) -> Option<(f64, Complex64)> {
    regions
        .iter()
        .flat_map(|r| poles.iter().map(move |p| (r.excess(*p), *p)))
        .max_by(|a, b| a.0.total_cmp(&b.0))
}

/// The worst [`worst_excess`] of the closed loop `A − B2 K` over the nominal plant and every
/// vertex of `points` (in parallel), with the pole and where it is; `None` without regions.
pub(crate) fn worst_over_points(
    points: &crate::synth::DesignPoints,
    k: &DMatrix<f64>,
    regions: &[Region],
) -> Option<(f64, Complex64, String)> {
    use rayon::prelude::*;
    if regions.is_empty() {
        return None;
    }
    let at = |i: Option<u64>| -> Option<(f64, Complex64, String)> {
        let (plant, label) = match i {
            None => (
                points.uncertain_plant().nominal.clone(),
                "the nominal plant".to_string(),
            ),
            Some(i) => (points.plant(i), points.describe(i)),
        };
        let a = &plant.a - &plant.b2 * k;
        // Poles that cannot be computed count as outside every region.
        let poles = crate::analysis::Spectrum::of(&a)
            .map(|s| s.eigenvalues)
            .unwrap_or_else(|_| vec![Complex64::new(f64::INFINITY, 0.0)]);
        worst_excess(regions, &poles).map(|(e, p)| (e, p, label))
    };
    let vertices: Vec<u64> = if points.is_nominal() {
        Vec::new()
    } else {
        (0..points.len()).collect()
    };
    std::iter::once(at(None))
        .chain(
            vertices
                .into_par_iter()
                .map(|i| at(Some(i)))
                .collect::<Vec<_>>(),
        )
        .flatten()
        .max_by(|a, b| a.0.total_cmp(&b.0))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lmi::AffineMatrix;
    use rand::{Rng, SeedableRng};

    /// The region LMI with `X = I` and `W = A` for a real 2 × 2 block with eigenvalues
    /// `σ ± jω` is negative definite exactly when the poles pass the region's own test
    /// (the LMI is then the Kronecker form of `L + sM + s̄Mᵀ ≺ 0` for a normal A).
    fn lmi_holds(region: &Region, a: &DMatrix<f64>) -> bool {
        let n = a.nrows();
        let x = AffineMatrix::constant(&DMatrix::identity(n, n));
        let w = AffineMatrix::constant(a);
        let m = region.lmi(&x, &w).unwrap().constant_part();
        let m = (&m + m.transpose()) * 0.5;
        m.symmetric_eigen().eigenvalues.max() < 0.0
    }

    /// A normal real matrix with eigenvalues `σ ± jω`: `[[σ, ω], [−ω, σ]]`.
    fn rotation(sigma: f64, omega: f64) -> DMatrix<f64> {
        DMatrix::from_row_slice(2, 2, &[sigma, omega, -omega, sigma])
    }

    #[test]
    fn each_lmi_is_its_pole_test_on_normal_matrices() {
        let regions = [
            Region::HalfPlane { max_real: -0.5 },
            Region::Disk {
                center: -3.0,
                radius: 2.0,
            },
            Region::Sector {
                half_angle_deg: 40.0,
            },
            Region::Strip { max_imag: 1.5 },
        ];
        let mut rng = rand::rngs::StdRng::seed_from_u64(16);
        for region in &regions {
            let mut agree = 0;
            for _ in 0..400 {
                let sigma = rng.gen_range(-6.0..1.0);
                let omega = rng.gen_range(0.0..4.0);
                let s = Complex64::new(sigma, omega);
                // Skip points within 1e-6 of the boundary (either answer is right there).
                if region.excess(s).abs() < 1e-6 {
                    continue;
                }
                assert_eq!(
                    lmi_holds(region, &rotation(sigma, omega)),
                    region.contains(s),
                    "{region} at s = {s}"
                );
                agree += 1;
            }
            assert!(agree > 350);
        }
    }

    #[test]
    fn closed_form_boundaries() {
        // Disk centred at −3 of radius 2: −1.01 inside, −0.99 outside; −2 + 1.99j inside.
        let d = Region::parse("disk:-3,2").unwrap();
        assert!(d.contains(Complex64::new(-1.01, 0.0)));
        assert!(!d.contains(Complex64::new(-0.99, 0.0)));
        assert!(d.contains(Complex64::new(-3.0, 1.99)));
        // Sector of half-angle 45°: −1 ± 0.99j inside (ζ > cos 45°), −1 ± 1.01j outside.
        let s = Region::parse("sector:45").unwrap();
        assert!(s.contains(Complex64::new(-1.0, 0.99)));
        assert!(!s.contains(Complex64::new(-1.0, 1.01)));
        assert!(!s.contains(Complex64::new(0.1, 0.0)));
        // Strip |Im| < 2.
        let t = Region::parse("imag<2").unwrap();
        assert!(t.contains(Complex64::new(5.0, 1.99)) && !t.contains(Complex64::new(-5.0, 2.01)));
        let h = Region::parse("re<-1").unwrap();
        assert!(h.contains(Complex64::new(-1.01, 7.0)) && !h.contains(Complex64::new(-0.99, 0.0)));
    }

    #[test]
    fn strings_round_trip_and_bad_ones_name_the_problem() {
        for spec in ["re<-0.5", "disk:-10,4", "sector:30", "imag<2.5"] {
            let r = Region::parse(spec).unwrap();
            assert_eq!(Region::parse(&r.to_string()).unwrap(), r);
        }
        for (spec, field) in [
            ("disk:-1,2", "center"),
            ("disk:-5,0", "radius"),
            ("sector:90", "angle_deg"),
            ("sector:0", "angle_deg"),
            ("imag<0", "max_imag"),
            ("re<1", "max_real"),
            ("re<nan", "max_real"),
        ] {
            match Region::parse(spec) {
                Err(RegionError::OutOfRange { field: f, .. }) => assert_eq!(f, field, "{spec}"),
                other => panic!("{spec}: {other:?}"),
            }
        }
        for spec in ["", "disk:-1", "circle:-1,1", "re>-1", "sector:x"] {
            assert!(
                matches!(Region::parse(spec), Err(RegionError::Syntax { .. })),
                "{spec}"
            );
        }
    }
}
