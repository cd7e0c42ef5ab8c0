//! CAREX benchmarks (Benner, Laub, Mehrmann, "A collection of benchmark examples for the numerical
//! solution of algebraic Riccati equations I: continuous-time case", TU Chemnitz SPC 95_22, 1995),
//! default parameters, as SciPy's `test_solve_continuous_are` lists them. For each case SciPy
//! documents the number of decimals to which its own solution's residual
//! `Aᵀ X + X A − X B R⁻¹ Bᵀ X + Q` (absolute, entrywise) vanishes; `None` marks the cases SciPy
//! fails. We demand at least SciPy's accuracy, and for SciPy's failures either that accuracy
//! at 1e-5 or a clear error — never a wrong answer. (Cases 6, 15, 18, 19 and 20 come from data
//! files and are not reproduced here.)

use super::care::{solve_care, CareOptions};
use nalgebra::DMatrix;

struct Carex {
    number: usize,
    a: DMatrix<f64>,
    b: DMatrix<f64>,
    q: DMatrix<f64>,
    r: DMatrix<f64>,
    /// SciPy's `min_decimal` (max |res_ij| < 1.5·10^-d), `None` for its known failures.
    scipy_decimals: Option<i32>,
}

fn m(rows: usize, cols: usize, data: &[f64]) -> DMatrix<f64> {
    DMatrix::from_row_slice(rows, cols, data)
}

fn cases() -> Vec<Carex> {
    let mut v = vec![
        Carex {
            number: 1,
            a: m(2, 2, &[0., 1., 0., 0.]),
            b: m(2, 1, &[0., 1.]),
            q: m(2, 2, &[1., 0., 0., 2.]),
            r: m(1, 1, &[1.]),
            scipy_decimals: Some(14),
        },
        Carex {
            number: 2,
            a: m(2, 2, &[4., 3., -4.5, -3.5]),
            b: m(2, 1, &[1., -1.]),
            q: m(2, 2, &[9., 6., 6., 4.]),
            r: m(1, 1, &[1.]),
            scipy_decimals: Some(12),
        },
        Carex {
            number: 3,
            a: m(
                4,
                4,
                &[
                    0., 1., 0., 0., //
                    0., -1.89, 0.39, -5.53, //
                    0., -0.034, -2.98, 2.43, //
                    0.034, -0.0011, -0.99, -0.21,
                ],
            ),
            b: m(4, 2, &[0., 0., 0.36, -1.6, -0.95, -0.032, 0.03, 0.]),
            q: m(
                4,
                4,
                &[
                    2.313, 2.727, 0.688, 0.023, //
                    2.727, 4.271, 1.148, 0.323, //
                    0.688, 1.148, 0.313, 0.102, //
                    0.023, 0.323, 0.102, 0.083,
                ],
            ),
            r: DMatrix::identity(2, 2),
            scipy_decimals: Some(13),
        },
        Carex {
            number: 4,
            a: m(
                8,
                8,
                &[
                    -0.991, 0.529, 0., 0., 0., 0., 0., 0., //
                    0.522, -1.051, 0.596, 0., 0., 0., 0., 0., //
                    0., 0.522, -1.118, 0.596, 0., 0., 0., 0., //
                    0., 0., 0.522, -1.548, 0.718, 0., 0., 0., //
                    0., 0., 0., 0.922, -1.64, 0.799, 0., 0., //
                    0., 0., 0., 0., 0.922, -1.721, 0.901, 0., //
                    0., 0., 0., 0., 0., 0.922, -1.823, 1.021, //
                    0., 0., 0., 0., 0., 0., 0.922, -1.943,
                ],
            ),
            b: m(
                2,
                8,
                &[
                    3.84, 4.00, 37.60, 3.08, 2.36, 2.88, 3.08, 3.00, //
                    -2.88, -3.04, -2.80, -2.32, -3.32, -3.82, -4.12, -3.96,
                ],
            )
            .transpose()
                * 0.001,
            q: m(
                8,
                8,
                &[
                    1.0, 0.0, 0.0, 0.0, 0.5, 0.0, 0.0, 0.1, //
                    0.0, 1.0, 0.0, 0.0, 0.1, 0.0, 0.0, 0.0, //
                    0.0, 0.0, 1.0, 0.0, 0.0, 0.5, 0.0, 0.0, //
                    0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, //
                    0.5, 0.1, 0.0, 0.0, 0.1, 0.0, 0.0, 0.0, //
                    0.0, 0.0, 0.5, 0.0, 0.0, 0.1, 0.0, 0.0, //
                    0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.1, 0.0, //
                    0.1, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.1,
                ],
            ),
            r: DMatrix::identity(2, 2),
            scipy_decimals: Some(14),
        },
        Carex {
            number: 5,
            a: m(
                9,
                9,
                &[
                    -4.019, 5.120, 0., 0., -2.082, 0., 0., 0., 0.870, //
                    -0.346, 0.986, 0., 0., -2.340, 0., 0., 0., 0.970, //
                    -7.909, 15.407, -4.069, 0., -6.450, 0., 0., 0., 2.680, //
                    -21.816, 35.606, -0.339, -3.870, -17.800, 0., 0., 0., 7.390, //
                    -60.196, 98.188, -7.907, 0.340, -53.008, 0., 0., 0., 20.400, //
                    0., 0., 0., 0., 94.000, -147.200, 0., 53.200, 0., //
                    0., 0., 0., 0., 0., 94.000, -147.200, 0., 0., //
                    0., 0., 0., 0., 0., 12.800, 0.000, -31.600, 0., //
                    0., 0., 0., 0., 12.800, 0.000, 0.000, 18.800, -31.600,
                ],
            ),
            b: m(
                9,
                3,
                &[
                    0.010, -0.011, -0.151, //
                    0.003, -0.021, 0.000, //
                    0.009, -0.059, 0.000, //
                    0.024, -0.162, 0.000, //
                    0.068, -0.445, 0.000, //
                    0., 0., 0., 0., 0., 0., 0., 0., 0., 0., 0., 0.,
                ],
            ),
            q: DMatrix::identity(9, 9),
            r: DMatrix::identity(3, 3),
            scipy_decimals: Some(11),
        },
        Carex {
            number: 7,
            a: m(2, 2, &[1., 0., 0., -2.]),
            b: m(2, 1, &[1e-6, 0.]),
            q: DMatrix::from_element(2, 2, 1.0),
            r: m(1, 1, &[1.]),
            scipy_decimals: None,
        },
        Carex {
            number: 8,
            a: m(2, 2, &[-0.1, 0., 0., -0.02]),
            b: m(2, 2, &[0.100, 0.000, 0.001, 0.010]),
            q: m(2, 2, &[100., 1000., 1000., 10000.]),
            r: m(2, 2, &[1. + 1e-6, 1., 1., 1.]),
            scipy_decimals: Some(5),
        },
        Carex {
            number: 9,
            a: m(2, 2, &[0., 1e6, 0., 0.]),
            b: m(2, 1, &[0., 1.]),
            q: DMatrix::identity(2, 2),
            r: m(1, 1, &[1.]),
            scipy_decimals: Some(7),
        },
        Carex {
            number: 10,
            a: m(2, 2, &[1.0000001, 1., 1., 1.0000001]),
            b: DMatrix::identity(2, 2),
            q: DMatrix::identity(2, 2),
            r: DMatrix::identity(2, 2),
            scipy_decimals: Some(14),
        },
        Carex {
            number: 11,
            a: m(2, 2, &[3., 1., 4., 2.]),
            b: m(2, 1, &[1., 1.]),
            q: m(2, 2, &[-11., -5., -5., -2.]),
            r: m(1, 1, &[1.]),
            scipy_decimals: Some(14),
        },
    ];
    let t = m(3, 3, &[1., -2., -2., -2., 1., -2., -2., -2., 1.]);
    v.push(Carex {
        number: 12,
        a: m(3, 3, &[7e6, 2e6, 0., 2e6, 6e6, -2e6, 0., -2e6, 5e6]) / 3.0,
        b: DMatrix::identity(3, 3),
        q: &t * DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![1e-6, 1., 1e6])) * &t
            / 9.0,
        r: DMatrix::identity(3, 3) * 1e6,
        scipy_decimals: None,
    });
    v.push(Carex {
        number: 13,
        a: m(
            4,
            4,
            &[
                0., 0.4, 0., 0., //
                0., 0., 0.345, 0., //
                0., -0.524e6, -0.465e6, 0.262e6, //
                0., 0., 0., -1e6,
            ],
        ),
        b: m(4, 1, &[0., 0., 0., 1e6]),
        q: DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![1., 0., 1., 0.])),
        r: m(1, 1, &[1.]),
        scipy_decimals: Some(9),
    });
    v.push(Carex {
        number: 14,
        a: m(
            4,
            4,
            &[
                -1e-6, 1., 0., 0., //
                -1., -1e-6, 0., 0., //
                0., 0., 1e-6, 1., //
                0., 0., -1., 1e-6,
            ],
        ),
        b: DMatrix::from_element(4, 1, 1.0),
        q: DMatrix::from_element(4, 4, 1.0),
        r: m(1, 1, &[1.]),
        scipy_decimals: Some(14),
    });
    // #16: 64×64, A = tridiag(1, −2, 1) plus ones in the corners (periodic), B = Q = R = I.
    let n16 = 64;
    let a16 = DMatrix::from_fn(n16, n16, |i, j| {
        if i == j {
            -2.0
        } else if i.abs_diff(j) == 1 || i.abs_diff(j) == n16 - 1 {
            1.0
        } else {
            0.0
        }
    });
    v.push(Carex {
        number: 16,
        a: a16,
        b: DMatrix::identity(n16, n16),
        q: DMatrix::identity(n16, n16),
        r: DMatrix::identity(n16, n16),
        scipy_decimals: Some(14),
    });
    // #17: 21×21 shift (Jordan block at 0), B = e_21, Q = e_1 e_1ᵀ, R = 1.
    let n17 = 21;
    v.push(Carex {
        number: 17,
        a: DMatrix::from_fn(n17, n17, |i, j| if j == i + 1 { 1.0 } else { 0.0 }),
        b: DMatrix::from_fn(n17, 1, |i, _| if i == n17 - 1 { 1.0 } else { 0.0 }),
        q: DMatrix::from_fn(n17, n17, |i, j| if i == 0 && j == 0 { 1.0 } else { 0.0 }),
        r: m(1, 1, &[1.]),
        scipy_decimals: None,
    });
    v
}

/// SciPy's check: `Aᵀ X + X A − X B R⁻¹ Bᵀ X + Q`, computed independently of the solver.
fn scipy_residual(c: &Carex, x: &DMatrix<f64>) -> DMatrix<f64> {
    let xb = x * &c.b;
    let rinv_btx = c.r.clone().lu().solve(&xb.transpose()).unwrap();
    x * &c.a + c.a.transpose() * x + &c.q - xb * rinv_btx
}

#[test]
fn carex_at_least_as_accurate_as_scipy_or_a_clear_error() {
    let options = CareOptions::default();
    for case in cases() {
        let result = solve_care(&case.a, &case.b, &case.q, &case.r, None, &options);
        match (case.scipy_decimals, result) {
            (Some(dec), Ok(sol)) => {
                let res = scipy_residual(&case, &sol.p).abs().max();
                let bound = 1.5 * 10f64.powi(-dec);
                eprintln!(
                    "CAREX {}: max|res| = {res:e} (SciPy bound {bound:e}), rel {:e}",
                    case.number, sol.residual
                );
                assert!(
                    res < bound,
                    "CAREX {}: max|res| = {res:e} ≥ {bound:e}",
                    case.number
                );
                let max_re = sol
                    .closed_loop_eigenvalues
                    .iter()
                    .map(|e| e.re)
                    .fold(f64::MIN, f64::max);
                assert!(
                    max_re < 0.0,
                    "CAREX {}: closed loop not stable",
                    case.number
                );
            }
            (Some(_), Err(e)) => panic!("CAREX {}: SciPy solves it, we failed: {e}", case.number),
            (None, Ok(sol)) => {
                // SciPy fails here; ours must be right if it answers at all.
                let res = scipy_residual(&case, &sol.p).abs().max();
                eprintln!(
                    "CAREX {} (SciPy fails): max|res| = {res:e}, rel {:e}",
                    case.number, sol.residual
                );
                let scale = sol.p.norm() * case.a.norm() + case.q.norm();
                assert!(
                    res < 1e-10 * scale,
                    "CAREX {}: answered with max|res| = {res:e}",
                    case.number
                );
            }
            (None, Err(e)) => eprintln!("CAREX {} (SciPy fails): error: {e}", case.number),
        }
    }
}

#[test]
fn carex_1_and_2_match_their_closed_form_solutions() {
    let cs = cases();
    // #1: X = [[2, 1], [1, 2]].
    let x1 = solve_care(
        &cs[0].a,
        &cs[0].b,
        &cs[0].q,
        &cs[0].r,
        None,
        &CareOptions::default(),
    )
    .unwrap();
    assert!((x1.p - m(2, 2, &[2., 1., 1., 2.])).norm() < 1e-14 * 4.0);
    // #2: X = (1 + √2) [[9, 6], [6, 4]].
    let x2 = solve_care(
        &cs[1].a,
        &cs[1].b,
        &cs[1].q,
        &cs[1].r,
        None,
        &CareOptions::default(),
    )
    .unwrap();
    let exact = m(2, 2, &[9., 6., 6., 4.]) * (1.0 + 2f64.sqrt());
    assert!((&x2.p - &exact).norm() < 1e-13 * exact.norm(), "{}", x2.p);
}
