//! CAREX benchmarks (Benner, Laub, Mehrmann, "A collection of benchmark examples for the numerical
//! solution of algebraic Riccati equations I: continuous-time case", TU Chemnitz SPC 95_22, 1995),
//! default parameters: the 20 cases SciPy's `TestSolveContinuousAre` lists. Fifteen are built
//! here from their definitions; cases 6, 15, 18, 19 and 20 are read from `tests/data/carex/`,
//! exported from SciPy's own data files by `tools/carex_export.py`. The same tool measured the
//! residual `max |X A + Aᵀ X − X B R⁻¹ Bᵀ X + Q|` (entrywise, SciPy's check) that SciPy 1.17.1's
//! `solve_continuous_are` reaches on each case (`tests/data/carex/scipy.csv`), together with the
//! `min_decimal` SciPy's test documents (none for its known failures: 7, 12, 17, 19, 20).
//!
//! Where SciPy passes we must solve the case with a residual at most that of SciPy's solution
//! (stored beside the data), both measured by one evaluator in double-double arithmetic
//! ([`super::exact_residual`]; in doubles the evaluation's own rounding can exceed both), or at
//! the rounding floor of X itself; where SciPy fails we must either solve it well
//! (residual ≤ 1e-10 of the terms) or say why not — never return a wrong answer.

use super::care::{solve_care, CareOptions};
use nalgebra::DMatrix;

struct Carex {
    number: usize,
    a: DMatrix<f64>,
    b: DMatrix<f64>,
    q: DMatrix<f64>,
    r: DMatrix<f64>,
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
        },
        Carex {
            number: 2,
            a: m(2, 2, &[4., 3., -4.5, -3.5]),
            b: m(2, 1, &[1., -1.]),
            q: m(2, 2, &[9., 6., 6., 4.]),
            r: m(1, 1, &[1.]),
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
        },
        Carex {
            number: 7,
            a: m(2, 2, &[1., 0., 0., -2.]),
            b: m(2, 1, &[1e-6, 0.]),
            q: DMatrix::from_element(2, 2, 1.0),
            r: m(1, 1, &[1.]),
        },
        Carex {
            number: 8,
            a: m(2, 2, &[-0.1, 0., 0., -0.02]),
            b: m(2, 2, &[0.100, 0.000, 0.001, 0.010]),
            q: m(2, 2, &[100., 1000., 1000., 10000.]),
            r: m(2, 2, &[1. + 1e-6, 1., 1., 1.]),
        },
        Carex {
            number: 9,
            a: m(2, 2, &[0., 1e6, 0., 0.]),
            b: m(2, 1, &[0., 1.]),
            q: DMatrix::identity(2, 2),
            r: m(1, 1, &[1.]),
        },
        Carex {
            number: 10,
            a: m(2, 2, &[1.0000001, 1., 1., 1.0000001]),
            b: DMatrix::identity(2, 2),
            q: DMatrix::identity(2, 2),
            r: DMatrix::identity(2, 2),
        },
        Carex {
            number: 11,
            a: m(2, 2, &[3., 1., 4., 2.]),
            b: m(2, 1, &[1., 1.]),
            q: m(2, 2, &[-11., -5., -5., -2.]),
            r: m(1, 1, &[1.]),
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
    });
    // #17: 21×21 shift (Jordan block at 0), B = e_21, Q = e_1 e_1ᵀ, R = 1.
    let n17 = 21;
    v.push(Carex {
        number: 17,
        a: DMatrix::from_fn(n17, n17, |i, j| if j == i + 1 { 1.0 } else { 0.0 }),
        b: DMatrix::from_fn(n17, 1, |i, _| if i == n17 - 1 { 1.0 } else { 0.0 }),
        q: DMatrix::from_fn(n17, n17, |i, j| if i == 0 && j == 0 { 1.0 } else { 0.0 }),
        r: m(1, 1, &[1.]),
    });
    v
}

/// The matrices in one file of `tests/data/carex/` (sparse triplets, see `tools/carex_export.py`).
fn read_matrices(file: &str) -> std::collections::HashMap<String, DMatrix<f64>> {
    let path = format!("{}/tests/data/carex/{file}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let mut mats = std::collections::HashMap::new();
    let mut current: Option<(String, DMatrix<f64>)> = None;
    for line in text.lines().filter(|l| !l.starts_with('#')) {
        let f: Vec<&str> = line.split_whitespace().collect();
        if f[0] == "matrix" {
            if let Some((name, mat)) = current.take() {
                mats.insert(name, mat);
            }
            let (rows, cols) = (f[2].parse().unwrap(), f[3].parse().unwrap());
            current = Some((f[1].to_string(), DMatrix::zeros(rows, cols)));
        } else {
            let mat = &mut current.as_mut().expect("an entry before its matrix").1;
            let (i, j): (usize, usize) = (f[0].parse().unwrap(), f[1].parse().unwrap());
            mat[(i, j)] = f[2].parse().unwrap();
        }
    }
    if let Some((name, mat)) = current {
        mats.insert(name, mat);
    }
    mats
}

/// A case exported from SciPy's data files.
fn data_case(number: usize) -> Carex {
    let mut mats = read_matrices(&format!("carex_{number}.txt"));
    let mut take = |k: &str| {
        mats.remove(k)
            .unwrap_or_else(|| panic!("CAREX {number}: no matrix {k}"))
    };
    Carex {
        number,
        a: take("A"),
        b: take("B"),
        q: take("Q"),
        r: take("R"),
    }
}

/// SciPy's solution of a case it passes.
fn scipy_solution(number: usize) -> DMatrix<f64> {
    read_matrices(&format!("scipy_x_{number}.txt"))
        .remove("X")
        .unwrap_or_else(|| panic!("CAREX {number}: no SciPy X"))
}

/// `max |X A + Aᵀ X + Q − (X B) R⁻¹ (X B)ᵀ|`, SciPy's check, evaluated in double-double.
fn residual(c: &Carex, x: &DMatrix<f64>) -> f64 {
    super::exact_residual::care_residual_max(&c.a, &c.b, &c.q, &c.r, x)
}

/// What SciPy reaches on a case (`tests/data/carex/scipy.csv`).
struct ScipyAccuracy {
    /// SciPy's documented `min_decimal`; `None` for its known failures.
    min_decimal: Option<i32>,
    /// The residual SciPy's solver reached here; `None` where it raised an error.
    reached: Option<f64>,
}

fn scipy_accuracy() -> std::collections::BTreeMap<usize, ScipyAccuracy> {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/carex/scipy.csv");
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("carex"))
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (
                f[0].parse().unwrap(),
                ScipyAccuracy {
                    min_decimal: f[1].parse().ok(),
                    reached: f[2].parse().ok(),
                },
            )
        })
        .collect()
}

fn all_cases() -> Vec<Carex> {
    let mut v = cases();
    v.extend([6, 15, 18, 19, 20].map(data_case));
    v.sort_by_key(|c| c.number);
    v
}

#[test]
fn all_twenty_of_scipys_cases_are_here() {
    let numbers: Vec<usize> = all_cases().iter().map(|c| c.number).collect();
    assert_eq!(numbers, (1..=20).collect::<Vec<_>>());
    assert_eq!(scipy_accuracy().len(), 20);
    // The exported data are the published sizes (CAREX 20: 421 states, 211 inputs).
    let c20 = data_case(20);
    assert_eq!((c20.a.nrows(), c20.b.ncols()), (421, 211));
}

#[test]
fn carex_at_least_as_accurate_as_scipy_or_a_clear_error() {
    let options = CareOptions::default();
    let scipy = scipy_accuracy();
    for case in all_cases() {
        let sp = &scipy[&case.number];
        let result = solve_care(&case.a, &case.b, &case.q, &case.r, None, &options);
        // The size of the equation's terms: the residual of X rounded to doubles is of order
        // ε times this even when X is exact.
        let terms = |x: &DMatrix<f64>| {
            2.0 * x.abs().max() * case.a.abs().max() * case.a.nrows() as f64 + case.q.abs().max()
        };
        match (sp.min_decimal, result) {
            (Some(_), Ok(sol)) => {
                let ours = residual(&case, &sol.p);
                let theirs = residual(&case, &scipy_solution(case.number));
                let floor = 2.0 * f64::EPSILON * terms(&sol.p);
                eprintln!(
                    "CAREX {:2}: max|res| = {ours:.2e}, SciPy's X {theirs:.2e} (double-double; SciPy measured {:.2e} in doubles; rounding floor {floor:.1e})",
                    case.number,
                    sp.reached.unwrap_or(f64::NAN)
                );
                assert!(
                    ours <= theirs.max(floor),
                    "CAREX {}: max|res| = {ours:e} > SciPy's {theirs:e}",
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
                let ours = residual(&case, &sol.p);
                eprintln!(
                    "CAREX {:2} (SciPy fails, reaching {:?}): max|res| = {ours:.2e}, rel {:.1e}",
                    case.number, sp.reached, sol.residual
                );
                assert!(
                    ours < 1e-10 * terms(&sol.p),
                    "CAREX {}: answered with max|res| = {ours:e}",
                    case.number
                );
            }
            (None, Err(e)) => eprintln!(
                "CAREX {:2} (SciPy fails, reaching {:?}): error: {e}",
                case.number, sp.reached
            ),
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
