//! End-to-end checks of the simulator against independent answers: the matrix exponential,
//! closed-form settling / overshoot / saturation times, closed-loop eigenvalues, the stationary
//! variance of held noise, and the TWIP figures recorded in docs/twip_model.md.

use super::*;
use crate::plant::Plant;
use nalgebra::{DMatrix, DVector};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const RK4: IntegratorConfig = IntegratorConfig::Rk4 { step: 1e-3 };

fn dp() -> IntegratorConfig {
    IntegratorConfig::default()
}

fn random_matrix(rows: usize, cols: usize, rng: &mut ChaCha8Rng) -> DMatrix<f64> {
    DMatrix::from_fn(rows, cols, |_, _| rng.gen_range(-1.0..1.0))
}

fn spectral_abscissa(a: &DMatrix<f64>) -> f64 {
    a.clone()
        .complex_eigenvalues()
        .iter()
        .map(|l| l.re)
        .fold(f64::NEG_INFINITY, f64::max)
}

/// A seeded plant and gain whose closed loop `A − B2 K` has spectral abscissa exactly `alpha`
/// (the open-loop A is shifted by a multiple of the identity).
fn plant_with_abscissa(n: usize, nu: usize, alpha: f64, seed: u64) -> (Plant, DMatrix<f64>) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let a0 = random_matrix(n, n, &mut rng);
    let b1 = random_matrix(n, 2, &mut rng);
    let b2 = random_matrix(n, nu, &mut rng);
    let k = random_matrix(nu, n, &mut rng);
    let shift = spectral_abscissa(&(&a0 - &b2 * &k)) - alpha;
    let a = a0 - DMatrix::identity(n, n) * shift;
    let c1 = DMatrix::identity(n, n);
    let plant = Plant::new(a, b1, b2, c1, None, DMatrix::zeros(n, nu)).unwrap();
    (plant, k)
}

/// A seeded plant and gain whose closed loop `A − B2 K = T J T⁻¹` has a dominant real eigenvalue
/// (even seeds) or complex pair (odd seeds) with real part `alpha`, the other modes in
/// `[−4, −1]`.
fn plant_with_dominant_mode(alpha: f64, seed: u64) -> (Plant, DMatrix<f64>) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let n = 6;
    let mut j = DMatrix::zeros(n, n);
    let first = if seed.is_multiple_of(2) {
        j[(0, 0)] = alpha;
        1
    } else {
        let omega = rng.gen_range(0.5..2.0);
        j[(0, 0)] = alpha;
        j[(1, 1)] = alpha;
        j[(0, 1)] = omega;
        j[(1, 0)] = -omega;
        2
    };
    for i in first..n {
        j[(i, i)] = rng.gen_range(-4.0..-1.0);
    }
    let t = random_matrix(n, n, &mut rng) + DMatrix::identity(n, n) * 2.0;
    let a_cl = &t * j * t.clone().try_inverse().unwrap();
    let b1 = random_matrix(n, 2, &mut rng);
    let b2 = random_matrix(n, 2, &mut rng);
    let k = random_matrix(2, n, &mut rng);
    let a = a_cl + &b2 * &k;
    let plant = Plant::new(
        a,
        b1,
        b2,
        DMatrix::identity(n, n),
        None,
        DMatrix::zeros(n, 2),
    )
    .unwrap();
    (plant, k)
}

/// The TWIP linearisation of docs/twip_model.md: state `[x, ẋ, ψ, ψ̇, φ, φ̇]`,
/// `ẍ = −a1 φ + b1 T1 + b2 T2`, `ψ̈ = b3 T1 − b4 T2`, `φ̈ = a2 φ − b5 T1 − b6 T2`,
/// disturbance on the ẋ and φ̇ rows. `c = [a1, a2, b1, b2, b3, b4, b5, b6]`.
fn twip(c: [f64; 8]) -> Plant {
    let [a1, a2, b1, b2, b3, b4, b5, b6] = c;
    let mut a = DMatrix::zeros(6, 6);
    a[(0, 1)] = 1.0;
    a[(2, 3)] = 1.0;
    a[(4, 5)] = 1.0;
    a[(1, 4)] = -a1;
    a[(5, 4)] = a2;
    let b2 = DMatrix::from_row_slice(
        6,
        2,
        &[0.0, 0.0, b1, b2, 0.0, 0.0, b3, -b4, 0.0, 0.0, -b5, -b6],
    );
    let mut b1m = DMatrix::zeros(6, 2);
    b1m[(1, 0)] = 1.0;
    b1m[(5, 1)] = 1.0;
    Plant::new(
        a,
        b1m,
        b2,
        DMatrix::identity(6, 6),
        None,
        DMatrix::zeros(6, 2),
    )
    .unwrap()
}

const TWIP_PAPER: [f64; 8] = [
    28.09, 120.11, 197.74, 197.74, 464.02, 464.02, 646.94, 646.94,
];

/// The paper's printed H2 and H-infinity gains (eq. 21 convention u = −K x).
fn paper_gains() -> (DMatrix<f64>, DMatrix<f64>) {
    let h2 = DMatrix::from_row_slice(
        2,
        6,
        &[
            -1.1181, -1.4113, 0.7906, 0.7916, -5.3592, -1.2632, //
            -1.1181, -1.4113, -0.7906, -0.7916, -5.3592, -1.2632,
        ],
    );
    let hinf = DMatrix::from_row_slice(
        2,
        6,
        &[
            -0.0123, -0.0246, 0.0138, 0.0148, -0.2374, -0.0314, //
            -0.0123, -0.0246, -0.0138, -0.0148, -0.2374, -0.0314,
        ],
    );
    (h2, hinf)
}

/// Largest `‖x_sim(t) − e^{A_cl t} x0‖ / ‖e^{A_cl t} x0‖` over the samples nearest `checks`.
fn worst_relative_error(traj: &Trajectory, a_cl: &DMatrix<f64>, x0: &[f64], checks: &[f64]) -> f64 {
    let x0 = DVector::from_column_slice(x0);
    checks
        .iter()
        .map(|&t| {
            let k = traj
                .times
                .iter()
                .position(|&s| (s - t).abs() < 1e-12)
                .unwrap();
            let exact = (a_cl * traj.times[k]).exp() * &x0;
            let sim = DVector::from_column_slice(traj.state(k));
            (sim - &exact).norm() / exact.norm()
        })
        .fold(0.0, f64::max)
}

#[test]
fn linear_runs_match_the_matrix_exponential() {
    let checks = [0.37, 1.0, 2.5, 6.13, 10.0];
    for seed in 0..4 {
        let (plant, k) = plant_with_abscissa(6, 2, -0.3, seed);
        let a_cl = plant.closed_loop(&k).a;
        let dynamics = LinearDynamics::new(&plant);
        let mut rng = ChaCha8Rng::seed_from_u64(100 + seed);
        let x0: Vec<f64> = (0..6).map(|_| rng.gen_range(-1.0..1.0)).collect();
        let scenario = Scenario::regulation(x0.clone(), 10.0, 0.01);
        for config in [RK4, dp()] {
            let traj = simulate(&dynamics, &k, &scenario, &config).unwrap();
            assert_eq!(traj.status, RunStatus::Completed);
            let err = worst_relative_error(&traj, &a_cl, &x0, &checks);
            assert!(err < 1e-6, "seed {seed} {config:?}: relative error {err:e}");
        }
    }
}

#[test]
fn stiff_twip_loop_matches_the_matrix_exponential_and_the_recorded_figures() {
    // The paper's H2 gain puts closed-loop poles at −1070 and −734 (stiff for explicit methods).
    let plant = twip(TWIP_PAPER);
    let (h2, _) = paper_gains();
    let a_cl = plant.closed_loop(&h2).a;
    let spec = SimSpec::default();
    let scenario = spec.scenario(2);
    for config in [RK4, dp()] {
        let traj = simulate(&LinearDynamics::new(&plant), &h2, &scenario, &config).unwrap();
        let err = worst_relative_error(&traj, &a_cl, &spec.x0, &[0.05, 0.5, 2.0, 5.0, 10.0]);
        assert!(err < 1e-6, "{config:?}: relative error {err:e}");
        // docs/twip_model.md: pitch minimum −0.920° (paper −0.92°).
        let m = RunMetrics::from_trajectory(&traj, &scenario, &spec.metric_settings());
        let pitch_min = m.channel(4).unwrap().min.to_degrees();
        assert!((pitch_min + 0.920).abs() < 5e-4, "pitch min {pitch_min}");
    }
}

#[test]
fn rk4_and_dormand_prince_agree_with_switching_saturation_and_disturbances() {
    let (plant, k) = plant_with_abscissa(6, 2, -0.8, 7);
    let dynamics = LinearDynamics::new(&plant);
    let mut scenario = Scenario::regulation(vec![2.5, -1.5, 1.0, 0.0, 0.5, -2.0], 8.0, 0.01);
    scenario.references = vec![
        Reference {
            state: 0,
            shape: ReferenceShape::Step {
                at: 1.234,
                value: 0.2,
            },
        },
        Reference {
            state: 2,
            shape: ReferenceShape::Step {
                at: 2.0,
                value: -0.1,
            },
        },
    ];
    scenario.disturbances = vec![
        Disturbance::Impulse {
            w0: vec![0.3, -0.2],
        },
        Disturbance::Step {
            at: 4.5,
            w: vec![0.05, 0.02],
        },
    ];
    scenario.feedforward = Some(vec![0.05, -0.02]);
    // Limits that clip the early peaks but not the steady state (from an unsaturated run), so
    // the loop recovers: 0.6 of each input's peak demand.
    let free = simulate(&dynamics, &k, &scenario, &dp()).unwrap();
    let limits: Vec<f64> = (0..2)
        .map(|j| {
            let peak = free.demand_series(j).map(f64::abs).fold(0.0, f64::max);
            let last = free.demand_series(j).last().unwrap().abs();
            assert!(
                0.6 * peak > 1.5 * last,
                "input {j}: peak {peak}, final {last}"
            );
            0.6 * peak
        })
        .collect();
    scenario.input_limits = Some(limits);
    let fine = simulate(
        &dynamics,
        &k,
        &scenario,
        &IntegratorConfig::Rk4 { step: 2e-4 },
    )
    .unwrap();
    let adaptive = simulate(&dynamics, &k, &scenario, &dp()).unwrap();
    assert_eq!(fine.status, RunStatus::Completed);
    assert_eq!(adaptive.status, RunStatus::Completed);
    assert_eq!(fine.len(), adaptive.len());
    let size = fine.states.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let diff = fine
        .states
        .iter()
        .zip(&adaptive.states)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(diff < 1e-6 * size, "max difference {diff:e} (size {size})");
    let m = RunMetrics::from_trajectory(&adaptive, &scenario, &MetricSettings::default());
    assert!(
        m.inputs.iter().any(|i| i.time_saturated > 0.0),
        "scenario should saturate"
    );
}

/// A nonlinear pendulum on a cart-like base, `θ'' = sin θ − 0.1 θ' + u + w`: the trait with a
/// non-linear right-hand side.
struct Pendulum;

impl Dynamics for Pendulum {
    fn n_states(&self) -> usize {
        2
    }
    fn n_inputs(&self) -> usize {
        1
    }
    fn n_disturbances(&self) -> usize {
        1
    }
    fn derivative(&self, _t: f64, x: &[f64], u: &[f64], w: &[f64], dx: &mut [f64]) {
        dx[0] = x[1];
        dx[1] = x[0].sin() - 0.1 * x[1] + u[0] + w[0];
    }
}

#[test]
fn rk4_and_dormand_prince_agree_on_nonlinear_dynamics() {
    let k = DMatrix::from_row_slice(1, 2, &[4.0, 2.0]);
    let mut scenario = Scenario::regulation(vec![1.2, 0.0], 10.0, 0.01);
    scenario.input_limits = Some(vec![2.5]);
    scenario.disturbances = vec![Disturbance::Impulse { w0: vec![0.5] }];
    let a = simulate(
        &Pendulum,
        &k,
        &scenario,
        &IntegratorConfig::Rk4 { step: 1e-3 },
    )
    .unwrap();
    let b = simulate(&Pendulum, &k, &scenario, &dp()).unwrap();
    // The generic impulse rule gives θ'(0+) = 0.5.
    assert!((a.state(0)[1] - 0.5).abs() < 1e-15);
    let diff = a
        .states
        .iter()
        .zip(&b.states)
        .fold(0.0f64, |m, (p, q)| m.max((p - q).abs()));
    assert!(diff < 1e-7 * 1.2, "difference {diff:e}");
    assert!(a.status.is_stable() && b.status.is_stable());
}

#[test]
fn divergence_matches_the_sign_of_the_spectral_abscissa() {
    let alphas = [-0.5, -0.05, -0.01, 0.01, 0.05, 0.5, 3.0];
    let mut rng = ChaCha8Rng::seed_from_u64(77);
    for seed in 0..6u64 {
        for &alpha in &alphas {
            let (plant, k) = plant_with_dominant_mode(alpha, 1000 + seed);
            let abscissa = spectral_abscissa(&plant.closed_loop(&k).a);
            assert!((abscissa - alpha).abs() < 1e-8);
            let x0: Vec<f64> = (0..6).map(|_| rng.gen_range(-1.0..1.0)).collect();
            let scenario = Scenario::regulation(x0, 10.0, 0.01);
            for config in [RK4, dp()] {
                let traj = simulate(&LinearDynamics::new(&plant), &k, &scenario, &config).unwrap();
                let diverged = matches!(traj.status, RunStatus::Diverged { .. });
                assert_eq!(
                    diverged,
                    abscissa > 0.0,
                    "seed {seed} abscissa {abscissa}: {:?}",
                    traj.status
                );
            }
        }
    }
}

#[test]
fn twip_box_vertices_diverge_exactly_where_unstable() {
    // docs/twip_model.md: the paper's gains are unstable at some ±10 % vertex of the eight coefficients.
    let (h2, hinf) = paper_gains();
    let spec = SimSpec::default();
    let scenario = spec.scenario(2);
    let mut unstable = 0;
    for gain in [&h2, &hinf] {
        for vertex in 0..256u32 {
            let mut c = TWIP_PAPER;
            for (i, ci) in c.iter_mut().enumerate() {
                *ci *= if (vertex >> i) & 1 == 1 { 1.1 } else { 0.9 };
            }
            let plant = twip(c);
            let abscissa = spectral_abscissa(&plant.closed_loop(gain).a);
            let traj = simulate(&LinearDynamics::new(&plant), gain, &scenario, &dp()).unwrap();
            let diverged = matches!(traj.status, RunStatus::Diverged { .. });
            unstable += usize::from(abscissa > 0.0);
            assert_eq!(
                diverged,
                abscissa > 0.0,
                "vertex {vertex} abscissa {abscissa:e}: {:?}",
                traj.status
            );
        }
    }
    assert!(
        unstable > 0,
        "docs/twip_model.md says some vertex is unstable"
    );
}

#[test]
fn first_order_settling_time_is_tau_ln_one_over_band() {
    // x' = u, u = −x/τ: x = x0 e^{−t/τ} enters the band β x0 at t = τ ln(1/β).
    let tau = 0.7;
    let plant = Plant::new(
        DMatrix::zeros(1, 1),
        DMatrix::zeros(1, 1),
        DMatrix::from_element(1, 1, 1.0),
        DMatrix::from_element(1, 1, 1.0),
        None,
        DMatrix::zeros(1, 1),
    )
    .unwrap();
    let k = DMatrix::from_element(1, 1, 1.0 / tau);
    let scenario = Scenario::regulation(vec![2.0], 10.0, 0.01);
    for band in [0.02, 0.05, 0.1] {
        let settings = MetricSettings {
            band_fraction: band,
            band_floor: 1e-12,
        };
        for config in [RK4, dp()] {
            let traj = simulate(&LinearDynamics::new(&plant), &k, &scenario, &config).unwrap();
            let m = RunMetrics::from_trajectory(&traj, &scenario, &settings);
            let c = m.channel(0).unwrap();
            let exact = tau * (1.0 / band).ln();
            let ts = c.settling_time.unwrap();
            // Linear interpolation of a convex exponential: error ≈ dt²/(8τ) = 1.8e-5 s.
            assert!((ts - exact).abs() < 5e-5, "band {band}: {ts} vs {exact}");
            assert_eq!(c.overshoot, Some(0.0));
            assert!((c.final_error - 2.0 * (-10.0 / tau).exp()).abs() < 1e-9);
        }
    }
}

#[test]
fn second_order_step_overshoot_matches_the_closed_form() {
    // x1'' = ω²(r − x1) − 2ζω x1': overshoot exp(−ζπ/√(1−ζ²)), peak at π/(ω√(1−ζ²)).
    let (omega, zeta): (f64, f64) = (2.0, 0.3);
    let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]);
    let b2 = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
    let plant = Plant::new(
        a,
        DMatrix::zeros(2, 1),
        b2,
        DMatrix::identity(2, 2),
        None,
        DMatrix::zeros(2, 1),
    )
    .unwrap();
    let k = DMatrix::from_row_slice(1, 2, &[omega * omega, 2.0 * zeta * omega]);
    let mut scenario = Scenario::regulation(vec![0.0, 0.0], 12.0, 0.001);
    scenario.references = vec![Reference {
        state: 0,
        shape: ReferenceShape::Step {
            at: 0.0,
            value: 0.5,
        },
    }];
    let traj = simulate(&LinearDynamics::new(&plant), &k, &scenario, &dp()).unwrap();
    let m = RunMetrics::from_trajectory(&traj, &scenario, &MetricSettings::default());
    let c = m.channel(0).unwrap();
    let exact = (-zeta * std::f64::consts::PI / (1.0 - zeta * zeta).sqrt()).exp();
    assert!(
        (c.overshoot.unwrap() - exact).abs() < 1e-5,
        "{:?} vs {exact}",
        c.overshoot
    );
    assert!((c.max - 0.5 * (1.0 + exact)).abs() < 1e-5);
}

#[test]
fn saturation_clips_and_counts_the_time_at_the_limit() {
    // x' = u, u = sat(−k x), |u| ≤ L, x0 = X: x = X − L t until k x = L, i.e. for
    // t_sat = (X − L/k)/L; then x = (L/k) e^{−k (t − t_sat)}.
    let (k_gain, limit, x0) = (5.0, 1.0, 3.0);
    let plant = Plant::new(
        DMatrix::zeros(1, 1),
        DMatrix::zeros(1, 1),
        DMatrix::from_element(1, 1, 1.0),
        DMatrix::from_element(1, 1, 1.0),
        None,
        DMatrix::zeros(1, 1),
    )
    .unwrap();
    let k = DMatrix::from_element(1, 1, k_gain);
    let mut scenario = Scenario::regulation(vec![x0], 5.0, 0.01);
    scenario.input_limits = Some(vec![limit]);
    let t_sat = (x0 - limit / k_gain) / limit;
    for config in [RK4, dp()] {
        let traj = simulate(&LinearDynamics::new(&plant), &k, &scenario, &config).unwrap();
        let m = RunMetrics::from_trajectory(&traj, &scenario, &MetricSettings::default());
        let input = &m.inputs[0];
        assert!(
            (input.time_saturated - t_sat).abs() < 2e-4,
            "{} vs {t_sat}",
            input.time_saturated
        );
        assert_eq!(input.peak_abs, limit);
        assert!((input.peak_demand - k_gain * x0).abs() < 1e-12);
        let at = |t: f64| {
            traj.state(
                traj.times
                    .iter()
                    .position(|&s| (s - t).abs() < 1e-9)
                    .unwrap(),
            )[0]
        };
        assert!((at(1.0) - (x0 - limit)).abs() < 1e-9);
        let after = (limit / k_gain) * (-k_gain * (4.0 - t_sat)).exp();
        assert!(
            (at(4.0) - after).abs() < 1e-6 * after,
            "{} vs {after}",
            at(4.0)
        );
    }
}

#[test]
fn held_noise_gives_the_exact_stationary_variance() {
    // x' = −a x + w, w held at σ n_j on [jT, (j+1)T): x_{j+1} = ρ x_j + (1−ρ)/a σ n_j, ρ = e^{−aT},
    // so Var x = ((1−ρ)/a)² σ² / (1 − ρ²) at the hold boundaries.
    let (a, hold, sigma) = (1.0, 0.1, 0.5);
    let plant = Plant::new(
        DMatrix::from_element(1, 1, -a),
        DMatrix::from_element(1, 1, 1.0),
        DMatrix::zeros(1, 1),
        DMatrix::from_element(1, 1, 1.0),
        None,
        DMatrix::zeros(1, 1),
    )
    .unwrap();
    let mut scenario = Scenario::regulation(vec![0.0], 2000.0, hold);
    scenario.disturbances = vec![Disturbance::Noise {
        hold,
        std_dev: vec![sigma],
        seed: 5,
    }];
    let k = DMatrix::zeros(1, 1);
    let traj = simulate(&LinearDynamics::new(&plant), &k, &scenario, &dp()).unwrap();
    let again = simulate(&LinearDynamics::new(&plant), &k, &scenario, &dp()).unwrap();
    assert_eq!(traj.states, again.states, "seeded noise must repeat");
    let xs: Vec<f64> = traj.state_series(0).skip(100).collect();
    let var = xs.iter().map(|v| v * v).sum::<f64>() / xs.len() as f64;
    let rho = (-a * hold).exp();
    let exact = ((1.0 - rho) / a).powi(2) * sigma * sigma / (1.0 - rho * rho);
    // Effective sample count N (1−ρ²)/(1+ρ²) ≈ 1800: relative standard error ≈ 3.3 %.
    assert!(
        (var / exact - 1.0).abs() < 0.12,
        "variance {var} vs {exact}"
    );
}

#[test]
fn twip_paper_gains_against_the_default_spec() {
    // docs/twip_model.md: position settles (2 %) in 3.4 s (H2) and 5.2 s (H∞), yaw in 3.9 s and 4.0 s;
    // pitch minima −0.920° and −0.469°.
    let plant = twip(TWIP_PAPER);
    let (h2, hinf) = paper_gains();
    let spec = SimSpec::default();
    spec.validate(6).unwrap();
    let scenario = spec.scenario(2);
    let run = |k: &DMatrix<f64>| {
        let traj = simulate(&LinearDynamics::new(&plant), k, &scenario, &spec.integrator).unwrap();
        RunMetrics::from_trajectory(&traj, &scenario, &spec.metric_settings())
    };
    let m2 = run(&h2);
    let mi = run(&hinf);
    let ts = |m: &RunMetrics, i| m.channel(i).unwrap().settling_time.unwrap();
    for (got, paper) in [
        (ts(&m2, 0), 3.4),
        (ts(&mi, 0), 5.2),
        (ts(&m2, 2), 3.9),
        (ts(&mi, 2), 4.0),
    ] {
        assert!(
            (got - paper).abs() <= 0.05,
            "settling {got} vs docs/twip_model.md {paper}"
        );
    }
    assert!((mi.channel(4).unwrap().min.to_degrees() + 0.469).abs() < 5e-4);
    assert!(spec
        .check(&m2)
        .iter()
        .all(|v| !matches!(v, SpecViolation::SettledLate { state: 0 | 2, .. })));
    let late = spec.check(&mi);
    assert!(
        late.iter()
            .any(|v| matches!(v, SpecViolation::SettledLate { state: 0, .. })),
        "{late:?}"
    );
}

#[test]
fn spec_parses_with_defaults_and_rejects_unknown_fields() {
    let spec: SimSpec = toml::from_str("horizon = 12.0\ntorque_limit = 0.3").unwrap();
    assert_eq!(spec.horizon, 12.0);
    assert_eq!(spec.channels, vec![0, 2, 4]);
    assert!(toml::from_str::<SimSpec>("horizn = 12.0").is_err());
    let bad = SimSpec {
        channels: vec![0, 7],
        ..SimSpec::default()
    };
    assert!(matches!(
        bad.validate(6),
        Err(SpecError::StateIndex { index: 7, .. })
    ));
    let bad = SimSpec {
        settle_band: 1.5,
        ..SimSpec::default()
    };
    assert!(matches!(
        bad.validate(6),
        Err(SpecError::OutOfRange {
            field: "settle_band",
            ..
        })
    ));
}

#[test]
fn bad_inputs_are_errors_and_metrics_serialise() {
    let (plant, k) = plant_with_abscissa(3, 1, -1.0, 3);
    let dynamics = LinearDynamics::new(&plant);
    let short = Scenario::regulation(vec![1.0, 0.0], 1.0, 0.1);
    assert!(matches!(
        simulate(&dynamics, &k, &short, &dp()),
        Err(SimError::Scenario(ScenarioError::WrongLength {
            field: "x0",
            ..
        }))
    ));
    let ok = Scenario::regulation(vec![1.0, 0.0, 0.0], 1.0, 0.1);
    let wrong_gain = DMatrix::zeros(2, 3);
    assert!(matches!(
        simulate(&dynamics, &wrong_gain, &ok, &dp()),
        Err(SimError::GainShape { .. })
    ));
    let zero_step = IntegratorConfig::Rk4 { step: 0.0 };
    assert!(matches!(
        simulate(&dynamics, &k, &ok, &zero_step),
        Err(SimError::Integrator(_))
    ));
    let traj = simulate(&dynamics, &k, &ok, &dp()).unwrap();
    let m = RunMetrics::from_trajectory(&traj, &ok, &MetricSettings::default());
    let json = serde_json::to_string(&m).unwrap();
    let back: RunMetrics = serde_json::from_str(&json).unwrap();
    assert_eq!(back, m);
}

#[test]
fn twip_box_samples_diverge_exactly_where_unstable() {
    // Seeded samples of a ±15 % box, so some loops sit close to the stability boundary.
    let (h2, hinf) = paper_gains();
    let scenario = SimSpec::default().scenario(2);
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let (mut unstable, mut closest) = (0, f64::INFINITY);
    for gain in [&h2, &hinf] {
        for _ in 0..400 {
            let mut c = TWIP_PAPER;
            for ci in c.iter_mut() {
                *ci *= 1.0 + rng.gen_range(-0.15..0.15);
            }
            let plant = twip(c);
            let abscissa = spectral_abscissa(&plant.closed_loop(gain).a);
            let traj = simulate(&LinearDynamics::new(&plant), gain, &scenario, &dp()).unwrap();
            let diverged = matches!(traj.status, RunStatus::Diverged { .. });
            unstable += usize::from(abscissa > 0.0);
            closest = closest.min(abscissa.abs());
            assert_eq!(
                diverged,
                abscissa > 0.0,
                "abscissa {abscissa:e}: {:?}",
                traj.status
            );
        }
    }
    assert!(
        unstable > 10 && closest < 0.02,
        "unstable {unstable}, closest |α| {closest}"
    );
}

#[test]
fn twip_ramp_tracking_error_follows_the_matrix_exponential() {
    // x_ref = [v t, v, 0, 0, 0, 0]: A x_ref = x_ref', so e = x − x_ref obeys e' = A_cl e exactly.
    let plant = twip(TWIP_PAPER);
    let (_, hinf) = paper_gains();
    let v = 0.2;
    let spec = SimSpec::default();
    let mut scenario = spec.scenario(2);
    scenario.references = vec![
        Reference {
            state: 0,
            shape: ReferenceShape::Ramp {
                start: 0.0,
                rate: v,
            },
        },
        Reference {
            state: 1,
            shape: ReferenceShape::Step { at: 0.0, value: v },
        },
    ];
    let a_cl = plant.closed_loop(&hinf).a;
    let mut e0 = DVector::from_column_slice(&spec.x0);
    e0[1] -= v;
    for config in [RK4, dp()] {
        let traj = simulate(&LinearDynamics::new(&plant), &hinf, &scenario, &config).unwrap();
        assert!(traj.status.is_stable());
        for t in [0.5, 3.0, 7.0, 10.0] {
            let k = traj
                .times
                .iter()
                .position(|&s| (s - t).abs() < 1e-12)
                .unwrap();
            let exact = (&a_cl * t).exp() * &e0;
            let e = DVector::from_fn(6, |i, _| traj.state(k)[i] - traj.reference(k)[i]);
            let rel = (e - &exact).norm() / exact.norm();
            assert!(rel < 1e-6, "{config:?} t = {t}: relative error {rel:e}");
        }
    }
}

/// Cost of one 10 s TWIP run (`cargo test --lib sim_timing -- --ignored --nocapture`).
#[test]
#[ignore = "timing report, not a check"]
fn sim_timing() {
    let plant = twip(TWIP_PAPER);
    let (h2, hinf) = paper_gains();
    let spec = SimSpec::default();
    let scenario = spec.scenario(2);
    let dynamics = LinearDynamics::new(&plant);
    for (name, gain) in [("H2 (stiff, pole -1070)", &h2), ("Hinf", &hinf)] {
        for config in [IntegratorConfig::Rk4 { step: 2e-3 }, dp()] {
            let runs = 200;
            let start = std::time::Instant::now();
            let mut steps = 0;
            for _ in 0..runs {
                let traj = simulate(&dynamics, gain, &scenario, &config).unwrap();
                let m = RunMetrics::from_trajectory(&traj, &scenario, &spec.metric_settings());
                steps = traj.steps;
                assert!(m.stable);
            }
            let per = start.elapsed().as_secs_f64() / runs as f64;
            let traj = simulate(&dynamics, gain, &scenario, &config).unwrap();
            let start = std::time::Instant::now();
            for _ in 0..runs {
                std::hint::black_box(tail_growth_rate(&traj, 5.0));
            }
            let dmd = start.elapsed().as_secs_f64() / runs as f64;
            println!(
                "{name} {config:?}: {:.3} ms per run (tail DMD {:.3} ms), {steps} steps",
                per * 1e3,
                dmd * 1e3
            );
        }
    }
}
