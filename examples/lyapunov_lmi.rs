//! An LMI written directly with the LMI layer: the smallest-trace Lyapunov matrix of a stable
//! A, `min tr P` s.t. `AᵀP + PA + I ⪯ 0`, whose minimiser is the solution of the Lyapunov
//! equation `AᵀP + PA + I = 0` (every feasible P lies above it), checked against that equation.
//!
//! `cargo run --release --example lyapunov_lmi`

use lmisyn::lmi::{AffineMatrix, LmiProblem, SolveStatus, SolverSettings, Variable};
use nalgebra::DMatrix;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    lmisyn::lmi::single_threaded_blas(); // reproducible solves
    let a = DMatrix::from_row_slice(3, 3, &[-1.0, 2.0, 0.0, -2.0, -1.0, 1.0, 0.0, 0.0, -3.0]);
    let n = a.nrows();

    let mut sdp = LmiProblem::new();
    let p = sdp.symmetric(n);
    // AᵀP + PA + I ⪯ 0 (margin 0: the optimum sits on the boundary).
    let lyapunov = p
        .expr()
        .left_mul(&a.transpose())?
        .plus_transpose()?
        .plus(&AffineMatrix::constant(&DMatrix::identity(n, n)))?;
    sdp.add_negative(lyapunov, 0.0)?;
    sdp.minimize(p.expr().trace())?;
    let solution = sdp.solve(&SolverSettings::default())?;
    assert_eq!(
        solution.status,
        SolveStatus::Solved,
        "{:?}",
        solution.status
    );
    let p_lmi = solution.value(&p);

    // The Lyapunov equation A X + X Aᵀ + Q = 0 with A → Aᵀ.
    let p_eq = lmisyn::linalg::solve_lyapunov(&a.transpose(), &DMatrix::identity(n, n))?;
    let difference = (&p_lmi - &p_eq).norm() / p_eq.norm();
    println!(
        "P from the SDP ({} iterations):{p_lmi:.6}",
        solution.iterations
    );
    println!("P from the Lyapunov equation:{p_eq:.6}");
    println!("relative difference {difference:.2e}");
    assert!(difference < 1e-6, "the SDP and the equation disagree");
    Ok(())
}
