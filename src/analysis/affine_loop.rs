//! The closed loop of a fixed gain over the box, as an affine family in δ.
//!
//! With `u = −K x` and the plant affine in δ (`src/plant/uncertain.rs`:
//! `plant(δ) = nominal + Σ_j δ_j · direction_j`), the closed loop is affine in δ as well:
//!
//! ```text
//!   A(δ) = (A₀ − B2₀ K) + Σ_j δ_j (A_j − B2_j K)        B(δ) = B1₀ + Σ_j δ_j B1_j
//!   C(δ) = (C1₀ − D12₀ K) + Σ_j δ_j (C1_j − D12_j K)    D(δ) = D11₀ + Σ_j δ_j D11_j
//! ```
//! So the image of the box is the convex hull of the vertex systems: every closed loop in the box
//! is a convex combination (with multilinear weights) of the `2^p` vertex closed loops, with the
//! same weights for A, B, C and D. This is what lets LMIs at the vertices cover the whole box.

use super::rounding::Bounded;
use crate::plant::{StateSpace, UncertainPlant};
use nalgebra::DMatrix;

/// One closed-loop matrix: its value at δ = 0 and one direction per parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct AffineMatrixFamily {
    /// The value at δ = 0.
    pub nominal: DMatrix<f64>,
    /// `∂/∂δ_j`, one per parameter.
    pub directions: Vec<DMatrix<f64>>,
}

impl AffineMatrixFamily {
    fn at(&self, delta: &[f64]) -> DMatrix<f64> {
        let mut m = self.nominal.clone();
        for (d, &t) in self.directions.iter().zip(delta) {
            if t != 0.0 {
                m += d * t;
            }
        }
        m
    }
}

/// The closed loop `(A(δ), B(δ), C(δ), D(δ))` over the box `[lo, hi]`.
#[derive(Debug, Clone, PartialEq)]
pub struct AffineLoop {
    /// Lower ends of the parameter intervals.
    pub lo: Vec<f64>,
    /// Upper ends of the parameter intervals.
    pub hi: Vec<f64>,
    /// `A − B2 K`.
    pub a: AffineMatrixFamily,
    /// `B1`.
    pub b: AffineMatrixFamily,
    /// `C1 − D12 K`.
    pub c: AffineMatrixFamily,
    /// `D11`.
    pub d: AffineMatrixFamily,
    /// The plant data and the gain, kept to form the vertex data with rounding bounds.
    plant: UncertainPlant,
    k: DMatrix<f64>,
}

impl AffineLoop {
    /// The closed loop of `k` (shape checked by the caller) over the plant's box.
    pub fn new(plant: &UncertainPlant, k: &DMatrix<f64>) -> Self {
        let n = &plant.nominal;
        let dirs = |f: &dyn Fn(&crate::plant::PlantDirection) -> DMatrix<f64>| {
            plant.parameters.iter().map(|p| f(&p.direction)).collect()
        };
        let or_zero = |m: &Option<DMatrix<f64>>, r: usize, c: usize| {
            m.clone().unwrap_or_else(|| DMatrix::zeros(r, c))
        };
        let (nx, nu, nw, nz) = (
            n.n_states(),
            n.n_inputs(),
            n.n_disturbances(),
            n.n_outputs(),
        );
        AffineLoop {
            lo: plant.parameters.iter().map(|p| p.lo).collect(),
            hi: plant.parameters.iter().map(|p| p.hi).collect(),
            a: AffineMatrixFamily {
                nominal: &n.a - &n.b2 * k,
                directions: dirs(&|d| or_zero(&d.a, nx, nx) - or_zero(&d.b2, nx, nu) * k),
            },
            b: AffineMatrixFamily {
                nominal: n.b1.clone(),
                directions: dirs(&|d| or_zero(&d.b1, nx, nw)),
            },
            c: AffineMatrixFamily {
                nominal: &n.c1 - &n.d12 * k,
                directions: dirs(&|d| or_zero(&d.c1, nz, nx) - or_zero(&d.d12, nz, nu) * k),
            },
            d: AffineMatrixFamily {
                nominal: n.d11.clone(),
                directions: dirs(&|d| or_zero(&d.d11, nz, nw)),
            },
            plant: plant.clone(),
            k: k.clone(),
        }
    }

    /// The same loop over the box scaled by `scale` about δ = 0 (as
    /// [`UncertainPlant::scaled_box`]).
    pub fn scaled(&self, scale: f64) -> Self {
        let mut out = self.clone();
        out.lo.iter_mut().for_each(|v| *v *= scale);
        out.hi.iter_mut().for_each(|v| *v *= scale);
        out.plant = self.plant.scaled_box(scale);
        out
    }

    /// Number of parameters.
    pub fn n_parameters(&self) -> usize {
        self.lo.len()
    }

    /// Number of states.
    pub fn n_states(&self) -> usize {
        self.a.nominal.nrows()
    }

    /// `A(δ)`.
    pub fn a_at(&self, delta: &[f64]) -> DMatrix<f64> {
        self.a.at(delta)
    }

    /// The closed loop at δ.
    pub fn at(&self, delta: &[f64]) -> StateSpace {
        StateSpace {
            a: self.a.at(delta),
            b: self.b.at(delta),
            c: self.c.at(delta),
            d: self.d.at(delta),
        }
    }

    /// δ at vertex `index` (bit j set ⇔ δ_j = hi_j).
    pub fn vertex_delta(&self, index: u64) -> Vec<f64> {
        (0..self.n_parameters())
            .map(|j| {
                if (index >> j) & 1 == 1 {
                    self.hi[j]
                } else {
                    self.lo[j]
                }
            })
            .collect()
    }

    /// The centre of the box.
    pub fn centre(&self) -> Vec<f64> {
        self.lo
            .iter()
            .zip(&self.hi)
            .map(|(l, h)| 0.5 * (l + h))
            .collect()
    }

    /// The closed loop at vertex `index` with rounding bounds against the exact closed loop of
    /// the stored plant data, gain and δ: `A₀ + Σ δ_j A_j − (B2₀ + Σ δ_j B2_j) K`, etc.
    pub fn vertex_bounded(&self, index: u64) -> BoundedLoop {
        let delta = self.vertex_delta(index);
        let n = &self.plant.nominal;
        let sum = |nominal: &DMatrix<f64>, pick: &dyn Fn(usize) -> Option<DMatrix<f64>>| {
            let mut acc = Bounded::exact(nominal);
            for (j, &t) in delta.iter().enumerate() {
                if let Some(d) = pick(j) {
                    if t != 0.0 {
                        acc = acc.plus_scaled(t, &Bounded::exact(&d));
                    }
                }
            }
            acc
        };
        let dir = |j: usize| &self.plant.parameters[j].direction;
        let a = sum(&n.a, &|j| dir(j).a.clone());
        let b2 = sum(&n.b2, &|j| dir(j).b2.clone());
        let b1 = sum(&n.b1, &|j| dir(j).b1.clone());
        let c1 = sum(&n.c1, &|j| dir(j).c1.clone());
        let d12 = sum(&n.d12, &|j| dir(j).d12.clone());
        let d11 = sum(&n.d11, &|j| dir(j).d11.clone());
        let k = Bounded::exact(&self.k);
        BoundedLoop {
            a: a.minus(&b2.mul(&k)),
            b: b1,
            c: c1.minus(&d12.mul(&k)),
            d: d11,
        }
    }
}

/// A closed loop `(A, B, C, D)` with rounding bounds.
#[derive(Debug, Clone, PartialEq)]
pub struct BoundedLoop {
    /// `A − B2 K`.
    pub a: Bounded,
    /// `B1`.
    pub b: Bounded,
    /// `C1 − D12 K`.
    pub c: Bounded,
    /// `D11`.
    pub d: Bounded,
}
