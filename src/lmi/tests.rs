//! End-to-end solves of SDPs with known answers.

use super::*;
use nalgebra::DMatrix;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn settings() -> SolverSettings {
    SolverSettings::default()
}

/// min t s.t. [[t, 1], [1, t]] ⪰ 0: eigenvalues t ± 1, so t* = 1.
#[test]
fn two_by_two_hand_solvable_sdp() {
    let mut p = LmiProblem::new();
    let t = p.scalar();
    let ones = AffineMatrix::constant(&DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 1.0, 0.0]));
    let id = p
        .add_positive(
            AffineMatrix::identity_times(2, &t.form())
                .plus(&ones)
                .unwrap(),
            0.0,
        )
        .unwrap();
    p.minimize(t.form()).unwrap();
    let sol = p.solve(&settings()).unwrap();
    assert_eq!(sol.status, SolveStatus::Solved);
    assert!(
        (sol.scalar(&t) - 1.0).abs() < 1e-7,
        "t = {}",
        sol.scalar(&t)
    );
    assert!((sol.objective - 1.0).abs() < 1e-7);
    // Dual: Z ⪰ 0 with trace Z = 1 and ⟨Z, [[0,1],[1,0]]⟩ = −1: Z = ½[[1,−1],[−1,1]].
    let z = sol.dual(id).unwrap();
    let expected = DMatrix::from_row_slice(2, 2, &[0.5, -0.5, -0.5, 0.5]);
    assert!((z - expected).amax() < 1e-6);
    assert!(sol.iterations > 0);
}

/// λ_max(M) = min t s.t. t I − M ⪰ 0, against nalgebra's symmetric eigensolver.
#[test]
fn largest_eigenvalue_of_seeded_symmetric_matrices() {
    let mut rng = ChaCha8Rng::seed_from_u64(42);
    for n in [1, 3, 6, 10] {
        let g = DMatrix::from_fn(n, n, |_, _| rng.gen_range(-1.0..1.0));
        let m = (&g + g.transpose()) * 0.5;
        let mut p = LmiProblem::new();
        let t = p.scalar();
        let e = AffineMatrix::identity_times(n, &t.form())
            .minus(&AffineMatrix::constant(&m))
            .unwrap();
        p.add_positive(e, 0.0).unwrap();
        p.minimize(t.form()).unwrap();
        let sol = p.solve(&settings()).unwrap();
        let lambda_max = m.clone().symmetric_eigen().eigenvalues.max();
        assert_eq!(sol.status, SolveStatus::Solved);
        let tol = 1e-7 * (1.0 + lambda_max.abs()) * n as f64;
        assert!(
            (sol.scalar(&t) - lambda_max).abs() < tol,
            "n = {n}: {} vs {lambda_max}",
            sol.scalar(&t)
        );
    }
}

/// The margin means E − εI ⪰ 0: min t s.t. t − 2 ≻ 0 with ε = 0.5 gives t = 2.5; and an
/// equality constraint is honoured.
#[test]
fn strictness_margin_and_equalities() {
    let mut p = LmiProblem::new();
    let t = p.scalar();
    let u = p.scalar();
    let shifted = AffineMatrix::from_forms(1, 1, vec![t.form().plus(&AffineForm::constant(-2.0))]);
    p.add_positive(shifted, 0.5).unwrap();
    // u = 3 − t, minimise t + 2u = 6 − t ... bounded by u ≥ 0 (i.e. t ≤ 3).
    p.add_equality(AffineForm::combination([
        (1.0, &u.form()),
        (1.0, &t.form()),
        (-3.0, &AffineForm::constant(1.0)),
    ]))
    .unwrap();
    p.add_positive(u.expr(), 0.0).unwrap();
    p.minimize(AffineForm::combination([
        (1.0, &t.form()),
        (2.0, &u.form()),
    ]))
    .unwrap();
    let sol = p.solve(&settings()).unwrap();
    assert_eq!(sol.status, SolveStatus::Solved);
    // min 6 − t over 2.5 ≤ t ≤ 3: t = 3, u = 0, objective 3.
    assert!((sol.scalar(&t) - 3.0).abs() < 1e-6);
    assert!(sol.scalar(&u).abs() < 1e-6);
    assert!((sol.objective - 3.0).abs() < 1e-6);

    let mut p = LmiProblem::new();
    let t = p.scalar();
    let shifted = AffineMatrix::from_forms(1, 1, vec![t.form().plus(&AffineForm::constant(-2.0))]);
    p.add_positive(shifted, 0.5).unwrap();
    p.minimize(t.form()).unwrap();
    let sol = p.solve(&settings()).unwrap();
    assert!((sol.scalar(&t) - 2.5).abs() < 1e-7);
}

/// X ⪰ I and X ⪯ −I is infeasible; the certificate is Z₁ = Z₂ ⪰ 0, nonzero (A'z = 0, b'z < 0).
#[test]
fn contradictory_lmis_are_primal_infeasible_with_certificate() {
    let mut p = LmiProblem::new();
    let x = p.symmetric(3);
    let upper = p.add_positive(x.expr(), 1.0).unwrap();
    let lower = p.add_negative(x.expr(), 1.0).unwrap();
    let sol = p.solve(&settings()).unwrap();
    assert_eq!(sol.status, SolveStatus::PrimalInfeasible);
    let (z1, z2) = (sol.dual(upper).unwrap(), sol.dual(lower).unwrap());
    let scale = z1.amax().max(z2.amax());
    assert!(scale > 0.0);
    assert!((&z1 - &z2).amax() < 1e-6 * scale);
    for z in [z1, z2] {
        assert!(z.symmetric_eigen().eigenvalues.min() > -1e-8 * scale);
    }
}

/// An unbounded objective is reported as dual infeasible, not as a solution.
#[test]
fn unbounded_problem_is_dual_infeasible() {
    let mut p = LmiProblem::new();
    let t = p.scalar();
    p.add_positive(t.expr(), 0.0).unwrap();
    p.minimize(t.form().scaled(-1.0)).unwrap();
    let sol = p.solve(&settings()).unwrap();
    assert_eq!(sol.status, SolveStatus::DualInfeasible);
}

/// The recorded JSON is Clarabel's own format: reloading it and solving gives the same answer.
#[test]
fn recorded_sdp_replays_in_clarabel() {
    use clarabel::solver::{DefaultSolver, IPSolver, SolverJSONReadWrite};
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let n = 4;
    let g = DMatrix::from_fn(n, n, |_, _| rng.gen_range(-1.0..1.0));
    let m = (&g + g.transpose()) * 0.5;
    let mut p = LmiProblem::new();
    let t = p.scalar();
    let e = AffineMatrix::identity_times(n, &t.form())
        .minus(&AffineMatrix::constant(&m))
        .unwrap();
    p.add_positive(e, 0.0).unwrap();
    p.minimize(t.form()).unwrap();
    let mut file = tempfile::NamedTempFile::new().unwrap();
    let sol = p.solve_recording(&settings(), file.as_file_mut()).unwrap();
    let mut reopened = file.reopen().unwrap();
    let mut replay = DefaultSolver::<f64>::load_from_file(&mut reopened, None).unwrap();
    replay.solve();
    assert_eq!(SolveStatus::from(replay.solution.status), sol.status);
    assert!((replay.solution.obj_val - sol.objective).abs() < 1e-12 * (1.0 + sol.objective.abs()));
}

/// The compiled `A`, `b` agree with an independent dense construction: for each unknown k,
/// column k of `A` over an LMI's rows is `−σ svec(E(e_k) − E(0))`, and `b = σ svec(E(0)) − ε svec(I)`.
#[test]
fn compiled_rows_match_dense_svec_of_coefficient_matrices() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let (n, m) = (3, 2);
    let mut p = LmiProblem::new();
    let x = p.symmetric(n);
    let y = p.matrix(m, n);
    let t = p.scalar();
    let a = DMatrix::from_fn(n, n, |_, _| rng.gen_range(-1.0..1.0));
    let b = DMatrix::from_fn(n, m, |_, _| rng.gen_range(-1.0..1.0));
    let c = DMatrix::from_fn(n, n, |_, _| rng.gen_range(-1.0..1.0));
    let by = y.expr().left_mul(&b).unwrap();
    let e1 = x
        .expr()
        .left_mul(&a)
        .unwrap()
        .plus_transpose()
        .unwrap()
        .plus(&by.plus_transpose().unwrap())
        .unwrap();
    let e1 = e1
        .plus(&AffineMatrix::constant(&(&c + c.transpose())))
        .unwrap();
    let e2 = AffineMatrix::blocks(&[
        vec![Some(&x.expr()), Some(&y.expr().transpose())],
        vec![
            Some(&y.expr()),
            Some(&AffineMatrix::identity_times(m, &t.form())),
        ],
    ])
    .unwrap();
    p.add_negative(e1.clone(), 0.25).unwrap();
    p.add_positive(e2.clone(), 0.5).unwrap();
    p.minimize(t.form().plus(&AffineForm::constant(3.0)))
        .unwrap();
    let prog = p.compile();

    let unknowns = p.unknowns();
    let rows = prog.b.len();
    let mut dense = DMatrix::<f64>::zeros(rows, unknowns);
    for col in 0..unknowns {
        for idx in prog.a.colptr[col]..prog.a.colptr[col + 1] {
            dense[(prog.a.rowval[idx], col)] += prog.a.nzval[idx];
        }
    }
    let zero = vec![0.0; unknowns];
    for (lmi, (sigma, eps), range) in [(&e1, (-1.0f64, 0.25f64)), (&e2, (1.0, 0.5))]
        .into_iter()
        .zip(prog.lmi_rows.iter())
        .map(|((e, s), r)| (e, s, r))
    {
        let e0 = lmi.evaluate(&zero);
        let size = e0.nrows();
        let expected_b: Vec<f64> = svec::svec(&(&e0 * sigma - DMatrix::identity(size, size) * eps));
        for (row, want) in range.clone().zip(expected_b) {
            assert!((prog.b[row] - want).abs() < 1e-14);
        }
        for k in 0..unknowns {
            let mut unit = zero.clone();
            unit[k] = 1.0;
            let ek = lmi.evaluate(&unit) - &e0;
            for (row, want) in range.clone().zip(svec::svec(&ek)) {
                assert!(
                    (dense[(row, k)] + sigma * want).abs() < 1e-14,
                    "row {row} unknown {k}"
                );
            }
        }
    }
    assert_eq!(prog.q.iter().filter(|&&v| v != 0.0).count(), 1);
    assert_eq!(prog.objective_constant, 3.0);
    assert_eq!(prog.cones.len(), 2);
}
