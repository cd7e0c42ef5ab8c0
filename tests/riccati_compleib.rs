//! The Riccati baseline on every COMPleib plant against an independent SciPy reference
//! (`tests/data/compleib_reference.csv`, made by `tools/compleib_reference.py` with
//! `scipy.linalg.solve_continuous_are`, bisection to 1e-10 relative):
//!
//! * rows `ok`: γ* within 1e-5 relative, the LQR H2 optimum within 1e-8 relative, and the H∞
//!   gain verified by the analysis code (closed loop stable, ‖T‖∞ ≤ reported γ);
//! * rows `skip` (D11 ≠ 0, D12 rank deficient, or SciPy found no stabilising solution): an
//!   error, or a result that the analysis code verifies — never an unverified number.

use lmisyn::analysis::{h2_norm, hinf_norm, Spectrum};
use lmisyn::plant::Plant;
use lmisyn::problem::Problem;
use lmisyn::riccati::{riccati_baseline, BaselineOptions, RiccatiResult};
use lmisyn::Method;
use std::path::Path;

/// Plants where SciPy's γ* (or H2 optimum) is wrong, settled by the 50-digit mpmath reference
/// `tests/data/compleib_hinf_highprec.csv` (`tools/hinf_gamma_highprec.py`: the game Hamiltonian's
/// stable subspace and P ⪰ 0 tested in 50-digit arithmetic, bisection to 1e-12):
/// AC5, NN6: SciPy 5.4e-5 / 1.6e-5 above the true γ*; LAH: SciPy 1.3e-5 below it; DLR1: the true
/// γ* is 0 (D12 = I makes C1ᵀC1 − S R⁻¹ Sᵀ vanish and A − B2 C1 is stable, so the gain −C1 gives
/// z ≡ 0), SciPy says 3.3e-7. The SciPy comparison skips them; [`gamma_star_matches_the_50_digit_reference`]
/// checks our γ* on them instead.
const SCIPY_WRONG: &[&str] = &["AC5", "NN6", "LAH", "DLR1"];

struct Row {
    name: String,
    status: String,
    h2: Option<f64>,
    gamma_star: Option<f64>,
}

fn reference() -> Vec<Row> {
    let text = std::fs::read_to_string("tests/data/compleib_reference.csv").unwrap();
    text.lines()
        .skip(1)
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            Row {
                name: f[0].into(),
                status: f[2].into(),
                h2: f[3].parse().ok(),
                gamma_star: f[4].parse().ok(),
            }
        })
        .collect()
}

fn plant(name: &str) -> Plant {
    Problem::from_file(Path::new(&format!("problems/compleib/{name}.toml")))
        .unwrap()
        .plant
        .nominal
}

/// Stability and the norms recomputed here with the analysis functions; returns an error text
/// when the result does not hold up.
fn check_verified(p: &Plant, r: &RiccatiResult) -> Result<(), String> {
    let sys = p.closed_loop(&r.k);
    let spectrum = Spectrum::of(&sys.a).map_err(|e| e.to_string())?;
    if !spectrum.is_stable() {
        return Err(format!(
            "closed loop not stable: max Re = {:e}",
            spectrum.abscissa
        ));
    }
    match r.objective {
        Method::Hinf => {
            let h = hinf_norm(&sys);
            let upper = h.upper_bound.ok_or("H∞ norm not finite")?;
            if upper > r.gamma {
                return Err(format!("‖T‖∞ ≤ {upper:e} > γ = {:e}", r.gamma));
            }
        }
        Method::H2 => {
            let h = h2_norm(&sys).value().ok_or("H2 norm not finite")?;
            if h > r.gamma * (1.0 + 1e-12) {
                return Err(format!("‖T‖₂ = {h:e} > γ = {:e}", r.gamma));
            }
        }
    }
    Ok(())
}

#[test]
fn compleib_matches_scipy_and_every_gain_verifies() {
    let o = BaselineOptions::default();
    let mut failures = Vec::new();
    let (mut ok_rows, mut skip_answered, mut skip_refused) = (0, 0, 0);
    for row in reference() {
        let p = plant(&row.name);
        let open = SCIPY_WRONG.contains(&row.name.as_str());
        if row.status == "ok" {
            ok_rows += 1;
            let (want_h2, want_g) = (row.h2.unwrap(), row.gamma_star.unwrap());
            match riccati_baseline(&p, Method::H2, &o) {
                Ok(r) => {
                    let got = r.h2_optimum.unwrap();
                    let err = (got - want_h2).abs() / want_h2;
                    if err > 1e-8 {
                        if open {
                            eprintln!(
                                "SciPy wrong here: {}: H2 {got:e} vs SciPy {want_h2:e}",
                                row.name
                            );
                        } else {
                            failures.push(format!(
                                "{}: H2 {got:e} vs SciPy {want_h2:e} (rel {err:e})",
                                row.name
                            ));
                        }
                    }
                    if let Err(e) = check_verified(&p, &r) {
                        failures.push(format!("{}: H2 gain: {e}", row.name));
                    }
                }
                Err(e) => failures.push(format!("{}: H2 failed: {e}", row.name)),
            }
            match riccati_baseline(&p, Method::Hinf, &o) {
                Ok(r) => {
                    let got = r.gamma_star.unwrap();
                    let err = (got - want_g).abs() / want_g;
                    if err > 1e-5 && open {
                        eprintln!(
                            "SciPy wrong here: {}: γ* {got:e} vs SciPy {want_g:e} (rel {err:e})",
                            row.name
                        );
                    } else if err > 1e-5 {
                        failures.push(format!(
                            "{}: γ* {got:e} vs SciPy {want_g:e} (rel {err:e}; refuted {:?})",
                            row.name, r.gamma_lower
                        ));
                    }
                    if let Err(e) = check_verified(&p, &r) {
                        failures.push(format!("{}: H∞ gain: {e}", row.name));
                    }
                }
                Err(e) => failures.push(format!("{}: H∞ failed: {e}", row.name)),
            }
        } else {
            for obj in [Method::H2, Method::Hinf] {
                match riccati_baseline(&p, obj, &o) {
                    Ok(r) => {
                        skip_answered += 1;
                        if let Err(e) = check_verified(&p, &r) {
                            failures.push(format!(
                                "{} ({}, {obj:?}): unverified answer: {e}",
                                row.name, row.status
                            ));
                        }
                    }
                    Err(_) => skip_refused += 1,
                }
            }
        }
    }
    eprintln!(
        "{ok_rows} ok rows; skip rows: {skip_answered} verified answers, {skip_refused} errors"
    );
    assert!(ok_rows >= 60, "only {ok_rows} reference rows marked ok");
    assert!(
        failures.is_empty(),
        "{} failures:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

/// γ* against the 50-digit reference (an independent method in another arithmetic): within 1e-5
/// relative on every plant it lists, including the four where SciPy is wrong; on DLR1, whose γ*
/// is exactly 0, our bisection must end at its floor.
#[test]
fn gamma_star_matches_the_50_digit_reference() {
    let text = std::fs::read_to_string("tests/data/compleib_hinf_highprec.csv").unwrap();
    let o = BaselineOptions::default();
    let mut failures = Vec::new();
    let mut rows = 0;
    for line in text.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let want: f64 = f[2].parse().unwrap();
        let r = riccati_baseline(&plant(f[0]), Method::Hinf, &o).unwrap();
        let got = r.gamma_star.unwrap();
        rows += 1;
        if want == 0.0 {
            if got > 100.0 * o.hinf.gamma_floor {
                failures.push(format!("{}: γ* {got:e}, exact 0", f[0]));
            }
            continue;
        }
        let err = (got - want).abs() / want;
        eprintln!(
            "{}: γ* {got:.12e} vs 50-digit {want:.12e} (rel {err:.1e})",
            f[0]
        );
        if err > 1e-5 {
            failures.push(format!(
                "{}: γ* {got:e} vs 50-digit {want:e} (rel {err:e})",
                f[0]
            ));
        }
    }
    assert_eq!(rows, 7);
    assert!(failures.is_empty(), "{failures:#?}");
}
