//! The CARE residual `X A + Aᵀ X + Q − (X B) R⁻¹ (X B)ᵀ` evaluated in double-double arithmetic
//! (about 32 significant digits), for tests that compare solvers by their residuals.
//!
//! In double precision the evaluation itself can be the largest error: on CAREX 8
//! (cond R ≈ 4e6) two LAPACK builds' `dgesv` give `R⁻¹ (X B)ᵀ` differing in the 10th digit, which
//! moves the computed residual of one and the same X between 1.7e-10 and 1.2e-7. Here every
//! product is exact (`fma`), sums and the solve with R carry a second double, so the residual of
//! the given (double) X is accurate to far below the rounding of X itself.

use nalgebra::DMatrix;

/// An unevaluated sum `hi + lo` with `|lo| ≤ ulp(hi)/2`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct Dd {
    hi: f64,
    lo: f64,
}

fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

fn quick_two_sum(a: f64, b: f64) -> Dd {
    let s = a + b;
    Dd {
        hi: s,
        lo: b - (s - a),
    }
}

impl Dd {
    fn from(v: f64) -> Self {
        Dd { hi: v, lo: 0.0 }
    }

    fn add(self, o: Dd) -> Dd {
        let (s, e) = two_sum(self.hi, o.hi);
        let (t, f) = two_sum(self.lo, o.lo);
        let r = quick_two_sum(s, e + t);
        quick_two_sum(r.hi, r.lo + f)
    }

    fn neg(self) -> Dd {
        Dd {
            hi: -self.hi,
            lo: -self.lo,
        }
    }

    fn mul(self, o: Dd) -> Dd {
        let p = self.hi * o.hi;
        let e = self.hi.mul_add(o.hi, -p) + (self.hi * o.lo + self.lo * o.hi);
        quick_two_sum(p, e)
    }

    /// `self + a · b` for doubles a, b (the product is exact).
    fn add_product(self, a: f64, b: f64) -> Dd {
        let p = a * b;
        self.add(Dd {
            hi: p,
            lo: a.mul_add(b, -p),
        })
    }

    fn div(self, o: Dd) -> Dd {
        let q1 = self.hi / o.hi;
        let r = self.add(o.mul(Dd::from(q1)).neg());
        let q2 = r.hi / o.hi;
        let r = r.add(o.mul(Dd::from(q2)).neg());
        let q3 = r.hi / o.hi;
        quick_two_sum(q1, q2).add(Dd::from(q3))
    }
}

/// A dense row-major matrix of double-doubles.
struct DdMatrix {
    rows: usize,
    cols: usize,
    v: Vec<Dd>,
}

impl DdMatrix {
    fn zeros(rows: usize, cols: usize) -> Self {
        DdMatrix {
            rows,
            cols,
            v: vec![Dd::default(); rows * cols],
        }
    }
    fn at(&self, i: usize, j: usize) -> Dd {
        self.v[i * self.cols + j]
    }
    fn set(&mut self, i: usize, j: usize, x: Dd) {
        self.v[i * self.cols + j] = x;
    }
}

/// `a · b` of doubles, every product exact, sums in double-double.
fn product(a: &DMatrix<f64>, b: &DMatrix<f64>) -> DdMatrix {
    let mut out = DdMatrix::zeros(a.nrows(), b.ncols());
    for i in 0..a.nrows() {
        for j in 0..b.ncols() {
            let mut s = Dd::default();
            for k in 0..a.ncols() {
                let (x, y) = (a[(i, k)], b[(k, j)]);
                if x != 0.0 && y != 0.0 {
                    s = s.add_product(x, y);
                }
            }
            out.set(i, j, s);
        }
    }
    out
}

/// `R⁻¹ M` by Gaussian elimination with partial pivoting in double-double.
fn solve(r: &DMatrix<f64>, m: &DdMatrix) -> DdMatrix {
    let n = r.nrows();
    let mut a = DdMatrix::zeros(n, n);
    for i in 0..n {
        for j in 0..n {
            a.set(i, j, Dd::from(r[(i, j)]));
        }
    }
    let mut x = DdMatrix {
        rows: m.rows,
        cols: m.cols,
        v: m.v.clone(),
    };
    for k in 0..n {
        let p = (k..n)
            .max_by(|&i, &j| a.at(i, k).hi.abs().total_cmp(&a.at(j, k).hi.abs()))
            .unwrap();
        if p != k {
            for j in 0..n {
                let t = a.at(k, j);
                a.set(k, j, a.at(p, j));
                a.set(p, j, t);
            }
            for j in 0..x.cols {
                let t = x.at(k, j);
                x.set(k, j, x.at(p, j));
                x.set(p, j, t);
            }
        }
        let pivot = a.at(k, k);
        for i in (k + 1)..n {
            if a.at(i, k).hi == 0.0 {
                continue;
            }
            let f = a.at(i, k).div(pivot);
            for j in k..n {
                a.set(i, j, a.at(i, j).add(f.mul(a.at(k, j)).neg()));
            }
            for j in 0..x.cols {
                x.set(i, j, x.at(i, j).add(f.mul(x.at(k, j)).neg()));
            }
        }
    }
    for k in (0..n).rev() {
        for j in 0..x.cols {
            let mut s = x.at(k, j);
            for l in (k + 1)..n {
                s = s.add(a.at(k, l).mul(x.at(l, j)).neg());
            }
            x.set(k, j, s.div(a.at(k, k)));
        }
    }
    x
}

/// `max |X A + Aᵀ X + Q − (X B) R⁻¹ (X B)ᵀ|` (entrywise), evaluated in double-double.
pub fn care_residual_max(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    x: &DMatrix<f64>,
) -> f64 {
    let n = a.nrows();
    let xa = product(x, a);
    let xb = product(x, b);
    let mut xb_t = DdMatrix::zeros(xb.cols, xb.rows);
    for i in 0..xb.rows {
        for j in 0..xb.cols {
            xb_t.set(j, i, xb.at(i, j));
        }
    }
    let z = solve(r, &xb_t);
    let mut worst = 0.0f64;
    for i in 0..n {
        for j in 0..n {
            let mut s = xa.at(i, j).add(xa.at(j, i)).add(Dd::from(q[(i, j)]));
            for k in 0..b.ncols() {
                s = s.add(xb.at(i, k).mul(z.at(k, j)).neg());
            }
            worst = worst.max((s.hi + s.lo).abs());
        }
    }
    worst
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn double_double_resolves_what_double_cannot() {
        // (1 + 2⁻⁴⁰)² − 1 − 2⁻³⁹ = 2⁻⁸⁰ exactly; in doubles it is 0.
        let e = 2f64.powi(-40);
        let x = Dd::from(1.0 + e);
        let v = x.mul(x).add(Dd::from(-1.0)).add(Dd::from(-2.0 * e));
        assert_eq!(v.hi + v.lo, 2f64.powi(-80));
        // 1/3 to about 32 digits: 3 · (1/3) − 1 vanishes far below double rounding.
        let third = Dd::from(1.0).div(Dd::from(3.0));
        let r = third.mul(Dd::from(3.0)).add(Dd::from(-1.0));
        assert!((r.hi + r.lo).abs() < 1e-30);
    }

    #[test]
    fn residual_of_a_closed_form_solution_is_zero() {
        // CAREX 1: A = [[0, 1], [0, 0]], B = e2, Q = diag(1, 2), R = 1 → X = [[2, 1], [1, 2]].
        let m = |d: &[f64], r, c| DMatrix::from_row_slice(r, c, d);
        let a = m(&[0., 1., 0., 0.], 2, 2);
        let b = m(&[0., 1.], 2, 1);
        let q = m(&[1., 0., 0., 2.], 2, 2);
        let r = m(&[1.], 1, 1);
        let x = m(&[2., 1., 1., 2.], 2, 2);
        assert_eq!(care_residual_max(&a, &b, &q, &r, &x), 0.0);
        // X + δ e1 e1ᵀ: only the (1,2) entry x11 − x12 x22 moves, by exactly the stored δ.
        let xp = m(&[2. + 1e-13, 1., 1., 2.], 2, 2);
        let d = xp[(0, 0)] - 2.0;
        let res = care_residual_max(&a, &b, &q, &r, &xp);
        assert_eq!(res, d);
    }
}
