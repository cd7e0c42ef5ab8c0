//! Plants affine in a box of independent real parameters, with lazily enumerated vertices.

use super::{DimensionError, Plant};
use nalgebra::DMatrix;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Vertices are indexed by a `u64` bit mask, so at most 63 parameters.
pub const MAX_PARAMETERS: usize = 63;

/// Most parameters of a box whose vertices a command enumerates (analysis, robust synthesis,
/// verification): 2^20 = 1,048,576 vertices. Above it every stage that visits all vertices would
/// take unbounded time and memory, so those commands refuse the box as bad input.
pub const MAX_ENUMERATED_PARAMETERS: usize = 20;

/// The direction matrices of one parameter: `plant(δ) = nominal + δ · direction`.
/// A missing matrix is a zero direction.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PlantDirection {
    /// Direction of `A`, the shape of the nominal `A` (`n × n`).
    pub a: Option<DMatrix<f64>>,
    /// Direction of `B1`, the shape of the nominal `B1` (`n × nw`).
    pub b1: Option<DMatrix<f64>>,
    /// Direction of `B2`, the shape of the nominal `B2` (`n × nu`).
    pub b2: Option<DMatrix<f64>>,
    /// Direction of `C1`, the shape of the nominal `C1` (`nz × n`).
    pub c1: Option<DMatrix<f64>>,
    /// Direction of `D11`, the shape of the nominal `D11` (`nz × nw`).
    pub d11: Option<DMatrix<f64>>,
    /// Direction of `D12`, the shape of the nominal `D12` (`nz × nu`).
    pub d12: Option<DMatrix<f64>>,
}

/// One uncertain real parameter δ in `[lo, hi]`.
#[derive(Debug, Clone, PartialEq)]
pub struct UncertainParameter {
    /// Name used in messages and reports (e.g. `a1` in `a1=+0.05`).
    pub name: String,
    /// Lower end of the interval (the value of δ at vertices whose bit is clear).
    pub lo: f64,
    /// Upper end of the interval (the value of δ at vertices whose bit is set).
    pub hi: f64,
    /// How the plant moves with δ: `plant(δ) = nominal + δ · direction`.
    pub direction: PlantDirection,
}

/// A point of the parameter box with the plant there.
#[derive(Debug, Clone, PartialEq)]
pub struct BoxPoint {
    /// Vertex index (bit i set ⇔ δ_i = hi_i); `None` for the nominal point and samples.
    pub vertex: Option<u64>,
    /// The parameter values δ, in the order of [`UncertainPlant::parameters`].
    pub delta: Vec<f64>,
    /// The plant at `delta`.
    pub plant: Plant,
}

/// `plant(δ) = nominal + Σ δ_i · direction_i`, δ in a box.
#[derive(Debug, Clone, PartialEq)]
pub struct UncertainPlant {
    /// The plant at δ = 0.
    pub nominal: Plant,
    /// The uncertain parameters δ_i with their intervals and directions; parameter i is bit i
    /// of a vertex index.
    pub parameters: Vec<UncertainParameter>,
}

fn add_scaled(target: &mut DMatrix<f64>, scale: f64, direction: &Option<DMatrix<f64>>) {
    if let Some(d) = direction {
        *target += d * scale;
    }
}

impl UncertainPlant {
    /// A plant without uncertainty.
    pub fn certain(nominal: Plant) -> Self {
        UncertainPlant {
            nominal,
            parameters: Vec::new(),
        }
    }

    /// Builds an uncertain plant, checking the direction shapes against the nominal plant.
    pub fn new(
        nominal: Plant,
        parameters: Vec<UncertainParameter>,
    ) -> Result<Self, DimensionError> {
        for p in &parameters {
            let d = &p.direction;
            let n = &nominal;
            let pairs = [
                ("A", &d.a, &n.a),
                ("B1", &d.b1, &n.b1),
                ("B2", &d.b2, &n.b2),
                ("C1", &d.c1, &n.c1),
                ("D11", &d.d11, &n.d11),
                ("D12", &d.d12, &n.d12),
            ];
            for (name, dir, nom) in pairs {
                if let Some(m) = dir {
                    super::check_shape(name, m, nom.nrows(), nom.ncols())?;
                }
            }
        }
        Ok(UncertainPlant {
            nominal,
            parameters,
        })
    }

    /// Number of uncertain parameters k.
    pub fn n_parameters(&self) -> usize {
        self.parameters.len()
    }

    /// Number of vertices 2^k (1 for a certain plant).
    pub fn vertex_count(&self) -> u64 {
        1u64 << self.parameters.len().min(MAX_PARAMETERS)
    }

    /// The plant at parameter values δ (one value per parameter).
    pub fn at(&self, delta: &[f64]) -> Plant {
        assert_eq!(delta.len(), self.parameters.len(), "delta length");
        let mut p = self.nominal.clone();
        for (param, &d) in self.parameters.iter().zip(delta) {
            if d == 0.0 {
                continue;
            }
            let dir = &param.direction;
            add_scaled(&mut p.a, d, &dir.a);
            add_scaled(&mut p.b1, d, &dir.b1);
            add_scaled(&mut p.b2, d, &dir.b2);
            add_scaled(&mut p.c1, d, &dir.c1);
            add_scaled(&mut p.d11, d, &dir.d11);
            add_scaled(&mut p.d12, d, &dir.d12);
        }
        p
    }

    /// δ at vertex `index`: bit i of `index` set ⇔ δ_i = hi_i, else lo_i.
    pub fn vertex_delta(&self, index: u64) -> Vec<f64> {
        self.parameters
            .iter()
            .enumerate()
            .map(|(i, p)| if (index >> i) & 1 == 1 { p.hi } else { p.lo })
            .collect()
    }

    /// Vertex number `index` (0 ≤ index < 2^k).
    pub fn vertex(&self, index: u64) -> BoxPoint {
        assert!(index < self.vertex_count(), "vertex index out of range");
        let delta = self.vertex_delta(index);
        let plant = self.at(&delta);
        BoxPoint {
            vertex: Some(index),
            delta,
            plant,
        }
    }

    /// All vertices, built one at a time.
    pub fn vertices(&self) -> VertexIter<'_> {
        VertexIter {
            plant: self,
            next: 0,
        }
    }

    /// The nominal point δ = 0.
    pub fn nominal_point(&self) -> BoxPoint {
        BoxPoint {
            vertex: None,
            delta: vec![0.0; self.parameters.len()],
            plant: self.nominal.clone(),
        }
    }

    /// `count` points drawn uniformly from the box with a seeded generator (ChaCha8), lazily.
    pub fn samples(&self, count: usize, seed: u64) -> SampleIter<'_> {
        SampleIter {
            plant: self,
            rng: ChaCha8Rng::seed_from_u64(seed),
            left: count,
        }
    }

    /// `name=value` pairs describing δ, for messages: `a1=+0.05, b1=-0.05`.
    pub fn describe_delta(&self, delta: &[f64]) -> String {
        self.parameters
            .iter()
            .zip(delta)
            .map(|(p, d)| format!("{}={:+}", p.name, d))
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// The same plant with every range multiplied by `scale` (about zero).
    pub fn scaled_box(&self, scale: f64) -> UncertainPlant {
        let mut out = self.clone();
        for p in &mut out.parameters {
            p.lo *= scale;
            p.hi *= scale;
        }
        out
    }
}

/// Iterator over the vertices of the box.
pub struct VertexIter<'a> {
    plant: &'a UncertainPlant,
    next: u64,
}

impl Iterator for VertexIter<'_> {
    type Item = BoxPoint;
    fn next(&mut self) -> Option<BoxPoint> {
        if self.next >= self.plant.vertex_count() {
            return None;
        }
        let v = self.plant.vertex(self.next);
        self.next += 1;
        Some(v)
    }
    fn size_hint(&self) -> (usize, Option<usize>) {
        let left = (self.plant.vertex_count() - self.next) as usize;
        (left, Some(left))
    }
}

/// Iterator over seeded uniform samples of the box.
pub struct SampleIter<'a> {
    plant: &'a UncertainPlant,
    rng: ChaCha8Rng,
    left: usize,
}

impl Iterator for SampleIter<'_> {
    type Item = BoxPoint;
    fn next(&mut self) -> Option<BoxPoint> {
        if self.left == 0 {
            return None;
        }
        self.left -= 1;
        let delta: Vec<f64> = self
            .plant
            .parameters
            .iter()
            .map(|p| {
                if p.hi > p.lo {
                    self.rng.gen_range(p.lo..=p.hi)
                } else {
                    p.lo
                }
            })
            .collect();
        let plant = self.plant.at(&delta);
        Some(BoxPoint {
            vertex: None,
            delta,
            plant,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scalar_plant(a: f64) -> Plant {
        let m = |v: f64| DMatrix::from_element(1, 1, v);
        Plant::new(m(a), m(1.0), m(1.0), m(1.0), None, m(0.0)).unwrap()
    }

    fn box_plant(k: usize) -> UncertainPlant {
        let params = (0..k)
            .map(|i| UncertainParameter {
                name: format!("d{i}"),
                lo: -1.0,
                hi: 2.0,
                direction: PlantDirection {
                    a: Some(DMatrix::from_element(1, 1, 10f64.powi(i as i32))),
                    ..Default::default()
                },
            })
            .collect();
        UncertainPlant::new(scalar_plant(0.5), params).unwrap()
    }

    #[test]
    fn vertices_enumerate_every_corner_once() {
        let p = box_plant(3);
        let values: Vec<f64> = p.vertices().map(|v| v.plant.a[(0, 0)]).collect();
        assert_eq!(values.len(), 8);
        // a = 0.5 + Σ δ_i 10^i with δ_i ∈ {-1, 2}: all eight sums are distinct.
        let mut sorted = values.clone();
        sorted.sort_by(|a, b| a.partial_cmp(b).unwrap());
        sorted.dedup();
        assert_eq!(sorted.len(), 8);
        assert_eq!(values[0], 0.5 - 111.0);
        assert_eq!(values[7], 0.5 + 222.0);
        assert_eq!(p.vertex(0b101).delta, vec![2.0, -1.0, 2.0]);
    }

    #[test]
    fn sixteen_parameters_are_enumerated_lazily() {
        let p = box_plant(16);
        assert_eq!(p.vertex_count(), 65_536);
        let last = p.vertices().nth(65_535).unwrap();
        assert_eq!(last.delta, vec![2.0; 16]);
    }

    #[test]
    fn samples_are_seeded_and_inside_the_box() {
        let p = box_plant(4);
        let a: Vec<_> = p.samples(50, 7).map(|s| s.delta).collect();
        let b: Vec<_> = p.samples(50, 7).map(|s| s.delta).collect();
        assert_eq!(a, b);
        assert!(a.iter().flatten().all(|&d| (-1.0..=2.0).contains(&d)));
        let c: Vec<_> = p.samples(50, 8).map(|s| s.delta).collect();
        assert_ne!(a, c);
    }

    #[test]
    fn direction_shapes_are_checked() {
        let params = vec![UncertainParameter {
            name: "x".into(),
            lo: 0.0,
            hi: 1.0,
            direction: PlantDirection {
                b2: Some(DMatrix::zeros(2, 1)),
                ..Default::default()
            },
        }];
        let err = UncertainPlant::new(scalar_plant(1.0), params).unwrap_err();
        assert!(matches!(
            err,
            DimensionError::WrongShape { matrix: "B2", .. }
        ));
    }
}
