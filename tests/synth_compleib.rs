//! Nominal LMI synthesis on the small COMPleib plants against two independent references: the
//! tool's own Riccati baseline (game Riccati γ*, LQR) and SciPy's
//! (`tests/data/compleib_reference.csv`, made by `tools/compleib_reference.py`).
//!
//! For every plant with n ≤ 12 that the reference marks `ok` (D11 = 0, D12 of full column rank,
//! (A, B2) stabilisable, SciPy found the stabilising solutions):
//!
//! * H∞: the reported γ within 1e-3 relative of the Riccati γ*, never below it by more than the
//!   Riccati bisection tolerance, and the returned gain's closed-loop ‖T‖∞, recomputed here with
//!   the analysis code, ≤ γ with a stable closed loop;
//! * H2: the reported bound within 1e-4 relative of the LQR optimum √trace(B1ᵀPB1), and the
//!   gain's closed-loop H2 norm, recomputed here, ≤ the bound; a reported certified lower
//!   bound (`gamma_lower`, from the LQR LMI) at or below that optimum. The gain, by the default
//!   route (the LQR LMI first), within 1e-4 (Frobenius over all entries, relative) of the LQR
//!   gain; by the (X, Y) SDP alone (`lqr_lmi: false`, the route of robust designs) within 1e-4
//!   on the states the disturbance excites (see [`weighted_gain_gap`]).

use lmisyn::analysis::{h2_norm, hinf_norm, Spectrum};
use lmisyn::linalg::solve_lyapunov;
use lmisyn::plant::Plant;
use lmisyn::problem::Problem;
use lmisyn::riccati::{riccati_baseline, BaselineOptions};
use lmisyn::synth::{synthesize, Method, Note, Silent, SynthOptions, SynthStatus, DEFAULT_BACKOFF};
use nalgebra::DMatrix;
use rayon::prelude::*;
use std::path::Path;

/// Plants left out of the agreement checks, each with its reason; for these only "a verified
/// result or a clear status" is enforced (and the numbers are printed).
/// - DLR1: norms of order 1e-8 and entries spanning 1e-8…1e4; the Riccati γ* reaches its 1e-12
///   floor and SciPy's γ* is contradicted by a gain we verify at a γ 70 % below it
///   (`tests/riccati_compleib.rs` lists it as an open disagreement).
const OPEN: &[(&str, &str)] = &[("DLR1", "hinf"), ("DLR1", "h2")];

fn reference() -> Vec<(String, usize)> {
    let text = std::fs::read_to_string("tests/data/compleib_reference.csv").unwrap();
    text.lines()
        .skip(1)
        .filter_map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            let n: usize = f[1].parse().ok()?;
            (f[2] == "ok" && n <= 12).then(|| (f[0].to_string(), n))
        })
        .collect()
}

fn plant(name: &str) -> Problem {
    Problem::from_file(Path::new(&format!("problems/compleib/{name}.toml"))).unwrap()
}

fn closed_loop_checks(p: &Plant, k: &DMatrix<f64>) -> (bool, Option<f64>, Option<f64>) {
    let sys = p.closed_loop(k);
    let stable = Spectrum::of(&sys.a).map(|s| s.is_stable()).unwrap_or(false);
    (stable, hinf_norm(&sys).upper_bound, h2_norm(&sys).value())
}

/// `‖(K − K_lqr) G^{1/2}‖_F / ‖K_lqr G^{1/2}‖_F` with `G` the controllability Gramian of the LQR
/// closed loop from w (`A_cl G + G A_clᵀ + B1 B1ᵀ = 0`). The H2 cost depends on the gain only
/// through the directions that w excites: when `B1 B1ᵀ` is singular the H2-optimal gain is not
/// unique (COMPleib DIS1 differs from LQR by 11 % in raw entries at an H2 norm equal to 6e-11),
/// and `G` weights exactly the part of K that is determined.
fn weighted_gain_gap(p: &Plant, k: &DMatrix<f64>, k_lqr: &DMatrix<f64>) -> Result<f64, String> {
    let a_cl = &p.a - &p.b2 * k_lqr;
    let q = &p.b1 * p.b1.transpose();
    let g = solve_lyapunov(&a_cl, &q).map_err(|e| e.to_string())?;
    let g = (&g + g.transpose()) * 0.5;
    let eig = g.symmetric_eigen();
    let root = eig.eigenvalues.map(|l| l.max(0.0).sqrt());
    let half = &eig.eigenvectors * DMatrix::from_diagonal(&root) * eig.eigenvectors.transpose();
    Ok(((k - k_lqr) * &half).norm() / (k_lqr * &half).norm().max(f64::MIN_POSITIVE))
}

/// One plant and method (`lqr_lmi`: H2 by the default route, else by the (X, Y) SDP alone):
/// `Ok(line)` or `Err(failure)`.
fn check(name: &str, method: Method, lqr_lmi: bool) -> Result<String, String> {
    let problem = plant(name);
    let nominal = &problem.plant.nominal;
    let (label, route) = match (method, lqr_lmi) {
        (Method::Hinf, _) => ("hinf", ""),
        (Method::H2, true) => ("h2", ""),
        (Method::H2, false) => ("h2", " (X, Y) SDP only"),
    };
    let open = OPEN.contains(&(name, label));
    let options = SynthOptions {
        method,
        nominal: true,
        lqr_lmi,
        ..SynthOptions::default()
    };
    let r =
        synthesize(&problem.plant, &options, &mut Silent).map_err(|e| format!("{name}: {e}"))?;
    let solved = matches!(r.status, SynthStatus::Optimal | SynthStatus::Feasible);
    if !solved {
        // Only an open case may end without a gain, and then with a message.
        return if open && !r.message.is_empty() {
            Ok(format!(
                "open {name} {label}{route}: {:?}: {}",
                r.status, r.message
            ))
        } else {
            Err(format!(
                "{name} {label}{route}: {:?}: {}",
                r.status, r.message
            ))
        };
    }
    let gamma = r.gamma.ok_or(format!("{name}: no gamma"))?;
    let k = r.k.as_ref().ok_or(format!("{name}: no gain"))?;
    let (stable, hinf, h2) = closed_loop_checks(nominal, k);
    if !stable {
        return Err(format!("{name} {label}{route}: closed loop not stable"));
    }
    let baseline = BaselineOptions::default();
    let mut gain_gap = None;
    let (reference, tolerance, norm) = match method {
        Method::Hinf => {
            let ric = riccati_baseline(nominal, Method::Hinf, &baseline)
                .map_err(|e| format!("{name}: riccati: {e}"))?;
            (ric.gamma_star.unwrap(), 1e-3, hinf)
        }
        Method::H2 => {
            let ric = riccati_baseline(nominal, Method::H2, &baseline)
                .map_err(|e| format!("{name}: lqr: {e}"))?;
            gain_gap = Some(if lqr_lmi {
                (k - &ric.k).norm() / ric.k.norm().max(f64::MIN_POSITIVE)
            } else {
                weighted_gain_gap(nominal, k, &ric.k)?
            });
            (ric.h2_optimum.unwrap(), 1e-4, h2)
        }
    };
    // A certified lower bound must not exceed the optimum (to the Riccati solution's accuracy).
    if let Some(lower) = r.gamma_lower.filter(|_| method == Method::H2) {
        if lower > reference * (1.0 + 1e-9) && !open {
            return Err(format!(
                "{name} {label}{route}: gamma_lower {lower:.12e} above the LQR optimum {reference:.12e}"
            ));
        }
    }
    let norm = norm.ok_or(format!(
        "{name} {label}{route}: closed-loop norm not finite"
    ))?;
    // The analysis code's norm is an upper bound to its own tolerance (1e-8 relative).
    if norm > gamma * (1.0 + 1e-8) {
        return Err(format!(
            "{name} {label}{route}: verified norm {norm:e} > gamma {gamma:e}"
        ));
    }
    // H∞: the optimum is judged by the best verified level, `gamma_best` or the returned gain's
    // own verified γ when the back-off's certificate happens to prove a lower one (AC7 with one
    // BLAS thread: 1.96957e-2 against gamma_best 1.97129e-2); the returned gain sits at most the
    // default back-off above `gamma_best` (to rounding).
    let best = match method {
        Method::Hinf => r.gamma_best.map_or(gamma, |b| b.min(gamma)),
        Method::H2 => gamma,
    };
    if gamma > best * (1.0 + DEFAULT_BACKOFF) * (1.0 + 1e-6) {
        return Err(format!(
            "{name} {label}{route}: gamma {gamma:e} more than the back-off above gamma_best {best:e}"
        ));
    }
    let rel = (best - reference) / reference;
    let line = format!("{name} {label}{route}: gamma_best {best:.9e}, gamma {gamma:.9e} (lower {:?}) vs reference {reference:.9e} (rel {rel:+.2e}), norm {norm:.6e}, gain gap {gain_gap:?}", r.gamma_lower);
    if open {
        return Ok(format!("open {line}"));
    }
    // Below the reference only by the Riccati bisection's own resolution (1e-8 relative).
    if rel > tolerance || rel < -1e-7 {
        return Err(line);
    }
    if let Some(gap) = gain_gap {
        if gap > 1e-4 {
            return Err(format!("{line}: H2 gain differs from LQR by {gap:e}"));
        }
    }
    Ok(line)
}

#[test]
fn nominal_lmi_gamma_agrees_with_riccati_and_every_gain_verifies() {
    let rows = reference();
    assert!(rows.len() >= 45, "reference lost rows: {}", rows.len());
    let outcomes: Vec<Result<String, String>> = rows
        .par_iter()
        .flat_map(|(name, _)| {
            [
                (Method::Hinf, true),
                (Method::H2, true),
                (Method::H2, false),
            ]
            .into_par_iter()
            .map(move |(m, lqr_lmi)| check(name, m, lqr_lmi))
        })
        .collect();
    let mut failures = Vec::new();
    for o in &outcomes {
        match o {
            Ok(line) => eprintln!("{line}"),
            Err(e) => failures.push(e.clone()),
        }
    }
    assert!(
        failures.is_empty(),
        "{} failures:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

/// The LQR LMI's certified lower bound: present on nearly every small plant, never above the
/// LQR optimum of the tool's Riccati baseline (a second method), and the result `optimal`
/// without the (X, Y) SDP exactly when it proves the gain within `LQR_OPTIMALITY_GAP`.
#[test]
fn nominal_h2_lower_bound_is_certified_and_proves_optimality_on_most_plants() {
    use lmisyn::synth::LQR_OPTIMALITY_GAP;
    let rows: Vec<(String, usize)> = reference()
        .into_iter()
        .filter(|(name, _)| !OPEN.iter().any(|(n, _)| n == name))
        .collect();
    let outcomes: Vec<Result<(String, f64), String>> = rows
        .par_iter()
        .map(|(name, _)| {
            let problem = plant(name);
            let nominal = &problem.plant.nominal;
            let options = SynthOptions {
                method: Method::H2,
                nominal: true,
                ..SynthOptions::default()
            };
            let r = synthesize(&problem.plant, &options, &mut Silent).map_err(|e| e.to_string())?;
            let optimum = riccati_baseline(nominal, Method::H2, &BaselineOptions::default())
                .map_err(|e| e.to_string())?
                .h2_optimum
                .ok_or("no LQR optimum")?;
            let (Some(gamma), Some(lower)) = (r.gamma, r.gamma_lower) else {
                return Ok((name.clone(), f64::NAN));
            };
            if lower > optimum * (1.0 + 1e-9) || lower > gamma {
                return Err(format!(
                    "{name}: lower {lower:e}, optimum {optimum:e}, gamma {gamma:e}"
                ));
            }
            let gap = (gamma - lower) / gamma;
            let skipped_sdp = r.notes.iter().any(|n| matches!(n, Note::XySdpSkipped));
            if skipped_sdp != (gap <= LQR_OPTIMALITY_GAP)
                || (skipped_sdp && r.status != SynthStatus::Optimal)
            {
                return Err(format!(
                    "{name}: gap {gap:e}, SDP skipped {skipped_sdp}, status {:?}",
                    r.status
                ));
            }
            Ok((name.clone(), gap))
        })
        .collect();
    let mut proven = 0;
    for o in &outcomes {
        match o {
            Ok((name, gap)) => {
                eprintln!("{name}: proven gap {gap:e}");
                proven += usize::from(*gap <= LQR_OPTIMALITY_GAP);
            }
            Err(e) => panic!("{e}"),
        }
    }
    assert!(
        proven + 5 >= rows.len(),
        "only {proven} of {} proven within {LQR_OPTIMALITY_GAP:e}",
        rows.len()
    );
}

/// AC5, one of the γ* disagreements with SciPy that `tests/riccati_compleib.rs` lists as open:
/// an LMI gain (no back-off, tight bisection), whose closed-loop ‖T‖∞ the analysis code
/// computes independently, achieves a norm *below* SciPy's γ* — so SciPy's γ* is too high there
/// — while the tool's Riccati γ* stays below that norm, as an infimum must, to 1e-7: the
/// Riccati bisection's existence test is not reliable closer than that to γ* (since the LMI
/// bisection blends near-miss levels, its AC5 gain has ‖T‖∞ = 650.5240997, 2.0e-8 *below*
/// the largest γ the Riccati test refuted, 650.5241127 — a false refutation at that distance).
#[test]
fn ac5_scipy_gamma_star_is_contradicted_by_a_verified_lmi_gain() {
    let scipy: f64 = std::fs::read_to_string("tests/data/compleib_reference.csv")
        .unwrap()
        .lines()
        .find(|l| l.starts_with("AC5,"))
        .and_then(|l| l.split(',').nth(4)?.parse().ok())
        .unwrap();
    let problem = plant("AC5");
    let options = SynthOptions {
        method: Method::Hinf,
        nominal: true,
        backoff: 0.0,
        rtol: 1e-6,
        ..SynthOptions::default()
    };
    let r = synthesize(&problem.plant, &options, &mut Silent).unwrap();
    let k = r.k.expect("a verified gain");
    let (stable, hinf, _) = closed_loop_checks(&problem.plant.nominal, &k);
    assert!(stable);
    let norm = hinf.unwrap();
    assert!(norm < scipy * (1.0 - 1e-5), "norm {norm} vs SciPy {scipy}");
    let ric = riccati_baseline(
        &problem.plant.nominal,
        Method::Hinf,
        &BaselineOptions::default(),
    )
    .unwrap();
    let gamma_star = ric.gamma_star.unwrap();
    assert!(
        gamma_star <= norm * (1.0 + 1e-7),
        "γ* {gamma_star} vs norm {norm}"
    );
}

/// COMPleib JE2 (21 states, |A_ij| up to 9.2e5 against eigenvalues below 330): in the plant's own
/// coordinates every SDP fails, so only the retry in balanced coordinates gives a γ. It must be
/// within 1e-3 of the Riccati γ* (an independent method), with the returned gain's norm,
/// recomputed here, at most γ. (Before the balanced retry this was a numerical failure.)
#[test]
fn badly_scaled_je2_is_solved_in_balanced_coordinates() {
    let problem = plant("JE2");
    let nominal = &problem.plant.nominal;
    let options = SynthOptions {
        method: Method::Hinf,
        nominal: true,
        ..SynthOptions::default()
    };
    let r = synthesize(&problem.plant, &options, &mut Silent).unwrap();
    assert!(
        matches!(r.status, SynthStatus::Optimal | SynthStatus::Feasible),
        "{:?}: {}",
        r.status,
        r.message
    );
    assert!(
        r.notes
            .iter()
            .any(|n| matches!(n, Note::BalancedCoordinates { .. })),
        "{:?}",
        r.notes
    );
    let gamma = r.gamma.unwrap();
    let (stable, hinf, _) = closed_loop_checks(nominal, r.k.as_ref().unwrap());
    assert!(stable);
    assert!(hinf.unwrap() <= gamma * (1.0 + 1e-8));
    // The optimum: the best verified level; the gain at the back-off above it.
    let best = r.gamma_best.unwrap();
    assert!(gamma <= best * (1.0 + DEFAULT_BACKOFF) * (1.0 + 1e-6));
    let ric = riccati_baseline(nominal, Method::Hinf, &BaselineOptions::default()).unwrap();
    let gamma_star = ric.gamma_star.unwrap();
    let rel = best / gamma_star - 1.0;
    assert!(
        (-1e-7..=1e-3).contains(&rel),
        "gamma_best {best} vs Riccati {gamma_star}: {rel:e}"
    );
}
