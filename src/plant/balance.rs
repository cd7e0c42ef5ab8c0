//! Diagonal state scaling that balances a plant's data, as LAPACK `dgebal` (scaling only) does for
//! a square matrix, applied to the block matrix
//!
//! ```text
//!   M = [ |A|  |B1 B2| ]
//!       [ |C1|    0    ]
//! ```
//! with only the first n (state) indices scaled. With `x̃ = T x`, `T = diag(t)`:
//! `Ã_ij = t_i A_ij / t_j`, `B̃_i· = t_i B_i·`, `C̃_·i = C_·i / t_i`. The entries of t are powers
//! of two, so the scaling itself is exact. Each sweep multiplies `t_i` by the power of two
//! `f ≈ √(c_i / r_i)` (r_i, c_i: the 2-norms of row i and column i of the scaled M without the
//! diagonal), which makes `‖row‖·f ≈ ‖column‖/f`; a change is kept only when it lowers
//! `r_i + c_i` by at least 5 % (`dgebal`'s rule), so already balanced data stays untouched.
//!
//! Badly scaled state coordinates are common in models assembled from physical units (COMPleib
//! DLR2: |A_ij| up to 1.9e4 with eigenvalues below 140; AC10: 1.6e7 against 1e3), and they are
//! what an interior-point solver sees of the Lyapunov LMIs: a Lyapunov matrix X with entries of
//! wildly different size. The closed-loop norms do not depend on the coordinates.

use super::Plant;
use nalgebra::{DMatrix, DVector};

/// Bound on the scaling exponents (`2^-MAX_EXPONENT ≤ t_i ≤ 2^MAX_EXPONENT`).
const MAX_EXPONENT: i32 = 100;
/// Most sweeps over the states.
const MAX_SWEEPS: usize = 100;

/// The entrywise magnitudes `|A|`, `|[B1 B2]|`, `|C1|` that the scaling balances.
#[derive(Debug, Clone, PartialEq)]
pub struct ScalingPattern {
    pub a: DMatrix<f64>,
    pub b: DMatrix<f64>,
    pub c: DMatrix<f64>,
}

impl ScalingPattern {
    /// The magnitudes of one plant.
    pub fn of(plant: &Plant) -> Self {
        ScalingPattern {
            a: plant.a.abs(),
            b: nalgebra::stack![plant.b1, plant.b2].abs(),
            c: plant.c1.abs(),
        }
    }

    /// Adds `weight · |other|` entrywise (for a box: the nominal plant plus each direction
    /// weighted by the larger end of its interval).
    pub fn add(
        &mut self,
        weight: f64,
        a: Option<&DMatrix<f64>>,
        b: Option<DMatrix<f64>>,
        c: Option<&DMatrix<f64>>,
    ) {
        if let Some(a) = a {
            self.a += a.abs() * weight;
        }
        if let Some(b) = b {
            self.b += b.abs() * weight;
        }
        if let Some(c) = c {
            self.c += c.abs() * weight;
        }
    }

    /// `‖[A B; C 0]‖_F` of the magnitudes after the state scaling t (`Ã_ij = t_i A_ij / t_j`,
    /// `B̃_i· = t_i B_i·`, `C̃_·i = C_·i / t_i`).
    pub fn scaled_norm(&self, t: &DVector<f64>) -> f64 {
        let n = self.a.nrows();
        let mut sum = 0.0;
        for j in 0..n {
            for i in 0..n {
                sum += (t[i] * self.a[(i, j)] / t[j]).powi(2);
            }
            sum += self
                .c
                .column(j)
                .iter()
                .map(|v| (v / t[j]).powi(2))
                .sum::<f64>();
        }
        for i in 0..n {
            sum += self
                .b
                .row(i)
                .iter()
                .map(|v| (t[i] * v).powi(2))
                .sum::<f64>();
        }
        sum.sqrt()
    }
}

/// The balancing scaling t (powers of two) of [`ScalingPattern`]; all ones when the data is
/// balanced already. Zero rows or columns leave their state unscaled.
pub fn balancing_scaling(pattern: &ScalingPattern) -> DVector<f64> {
    let n = pattern.a.nrows();
    let mut exponent = vec![0i32; n];
    let t_of = |e: &[i32], i: usize| 2f64.powi(e[i]);
    for _ in 0..MAX_SWEEPS {
        let mut changed = false;
        for i in 0..n {
            let ti = t_of(&exponent, i);
            let mut r2 = 0.0;
            let mut c2 = 0.0;
            for j in 0..n {
                if j == i {
                    continue;
                }
                let tj = t_of(&exponent, j);
                r2 += (ti * pattern.a[(i, j)] / tj).powi(2);
                c2 += (tj * pattern.a[(j, i)] / ti).powi(2);
            }
            r2 += pattern
                .b
                .row(i)
                .iter()
                .map(|v| (ti * v).powi(2))
                .sum::<f64>();
            c2 += pattern
                .c
                .column(i)
                .iter()
                .map(|v| (v / ti).powi(2))
                .sum::<f64>();
            let (r, c) = (r2.sqrt(), c2.sqrt());
            if r == 0.0 || c == 0.0 || !r.is_finite() || !c.is_finite() {
                continue;
            }
            // t_i · f scales row i by f and column i by 1/f.
            let k = (0.5 * (c / r).log2()).round() as i32;
            let k = (exponent[i] + k).clamp(-MAX_EXPONENT, MAX_EXPONENT) - exponent[i];
            if k == 0 {
                continue;
            }
            let f = 2f64.powi(k);
            if r * f + c / f < 0.95 * (r + c) {
                exponent[i] += k;
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
    DVector::from_iterator(n, (0..n).map(|i| t_of(&exponent, i)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    fn random_plant(rng: &mut impl Rng, n: usize) -> Plant {
        let mut r = |rows, cols| DMatrix::from_fn(rows, cols, |_, _| rng.gen_range(-1.0..1.0));
        Plant {
            a: r(n, n),
            b1: r(n, 2),
            b2: r(n, 1),
            c1: r(2, n),
            d11: DMatrix::zeros(2, 2),
            d12: DMatrix::from_element(2, 1, 1.0),
        }
    }

    #[test]
    fn recovers_a_diagonal_scaling_up_to_a_common_factor() {
        // Balanced data, scaled by D = diag(2^k): balancing must undo D (up to one common power
        // of two), which brings the spread of |A| back to that of the original data.
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(31);
        let n = 8;
        let p = random_plant(&mut rng, n);
        let exps: Vec<i32> = (0..n).map(|_| rng.gen_range(-12..=12)).collect();
        let d = DMatrix::from_diagonal(&DVector::from_iterator(
            n,
            exps.iter().map(|&e| 2f64.powi(e)),
        ));
        let d_inv = d.clone().try_inverse().unwrap();
        let scaled = p.in_coordinates(&d, &d_inv);
        let t = balancing_scaling(&ScalingPattern::of(&scaled));
        let t_mat = DMatrix::from_diagonal(&t);
        let t_inv = DMatrix::from_diagonal(&t.map(|v| 1.0 / v));
        let back = scaled.in_coordinates(&t_mat, &t_inv);
        let spread = |m: &DMatrix<f64>| {
            m.abs().max()
                / m.iter()
                    .filter(|v| **v != 0.0)
                    .map(|v| v.abs())
                    .fold(f64::MAX, f64::min)
        };
        assert!(
            spread(&back.a) <= 16.0 * spread(&p.a),
            "spread {} against {} of the unscaled data",
            spread(&back.a),
            spread(&p.a)
        );
        assert!(spread(&scaled.a) > 1e5 * spread(&p.a));
        // The scaling is a similarity: eigenvalues unchanged (exactly, up to rounding).
        let abscissa = |a: &DMatrix<f64>| {
            crate::analysis::eigen::spectral_abscissa(
                &crate::analysis::eigen::eigenvalues(a).unwrap(),
            )
        };
        let (e0, e1) = (abscissa(&scaled.a), abscissa(&back.a));
        assert!((e0 - e1).abs() <= 1e-10 * (1.0 + e0.abs()));
    }

    #[test]
    fn balanced_data_is_left_alone() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let n = 6;
        let p = random_plant(&mut rng, n);
        // A symmetric pattern with matching B rows and C columns is balanced already.
        let b = ScalingPattern::of(&p).b;
        let pattern = ScalingPattern {
            a: (&p.a + p.a.transpose()).abs(),
            c: b.transpose(),
            b,
        };
        let t = balancing_scaling(&pattern);
        assert_eq!(t, DVector::from_element(n, 1.0));
    }
}
