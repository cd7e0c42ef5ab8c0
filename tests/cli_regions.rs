//! Pole regions, mixed H2/H∞ and placement through the binary (`src/synth/multi_objective.rs`):
//! the poles of every returned gain checked at every vertex independently of the LMIs
//! (nalgebra's eigenvalues of `A_i − B2_i K`), bad regions and flags as exit 2.

mod common;
use common::lmisyn;
use lmisyn::problem::Problem;
use nalgebra::DMatrix;

fn gain(v: &serde_json::Value) -> DMatrix<f64> {
    let rows: Vec<Vec<f64>> = v["K"]
        .as_array()
        .expect("K")
        .iter()
        .map(|r| {
            r.as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect()
        })
        .collect();
    DMatrix::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
}

/// The closed-loop eigenvalues at the nominal point and every vertex of the file's box.
fn poles_everywhere(problem: &str, k: &DMatrix<f64>) -> Vec<nalgebra::Complex<f64>> {
    let p = Problem::from_file(problem.as_ref()).unwrap();
    let mut plants = vec![p.plant.nominal.clone()];
    plants.extend(p.plant.vertices().map(|v| v.plant));
    plants
        .iter()
        .flat_map(|q| {
            (&q.a - &q.b2 * k)
                .complex_eigenvalues()
                .iter()
                .copied()
                .collect::<Vec<_>>()
        })
        .collect()
}

fn synth_json(args: &[&str]) -> serde_json::Value {
    let mut all = vec!["synth"];
    all.extend_from_slice(args);
    all.extend_from_slice(&["--json", "--quiet"]);
    let (code, out, err) = lmisyn(&all);
    assert_eq!(code, 0, "{args:?}: {err}\n{out}");
    serde_json::from_str(&out).unwrap()
}

/// `synth PROBLEM --method mixed --nominal --hinf-weight A --h2-weight B EXTRA...`.
fn nominal_mixed_json(problem: &str, (a, b): (&str, &str), extra: &[&str]) -> serde_json::Value {
    let mut args = vec![
        problem,
        "--method",
        "mixed",
        "--nominal",
        "--hinf-weight",
        a,
        "--h2-weight",
        b,
    ];
    args.extend_from_slice(extra);
    synth_json(&args)
}

#[test]
fn robust_twip_hinf_with_a_disk_has_no_pole_outside_it_at_any_vertex() {
    let problem = "problems/twip_paper.toml";
    let v = synth_json(&[problem, "--method", "hinf", "--region", "disk:-100,99.99"]);
    let k = gain(&v);
    let poles = poles_everywhere(problem, &k);
    assert_eq!(poles.len(), 257 * 6);
    for p in &poles {
        assert!(
            (p - nalgebra::Complex::new(-100.0, 0.0)).norm() < 99.99,
            "pole {p} outside the disk"
        );
    }
    // Fastest pole below 200 rad/s (the disk's far edge), against ~4e6 for the unconstrained
    // robust design of this box.
    assert!(v["verified"]["fastest_pole"].as_f64().unwrap() < 199.99);
    let m = &v["multi_objective"];
    assert_eq!(m["regions"][0], "disk:-100,99.99");
    assert!(m["region_excess"].as_f64().unwrap() < 0.0);
    // γ is verified: the analysed worst norm is below it.
    let gamma = v["gamma"].as_f64().unwrap();
    assert!(v["verified"]["hinf_norm"].as_f64().unwrap() <= gamma);
}

#[test]
fn the_mixed_designs_norms_sit_between_the_pure_designs_on_the_twip() {
    let problem = "problems/twip_paper.toml";
    let norms = |method: &str| {
        let v = synth_json(&[problem, "--method", method, "--nominal", "--backoff", "0"]);
        let ver = &v["verified"];
        (
            ver["hinf_norm"].as_f64().unwrap(),
            ver["h2_norm"].as_f64().unwrap(),
        )
    };
    let (hinf_of_hinf, h2_of_hinf) = norms("hinf");
    let (hinf_of_h2, h2_of_h2) = norms("h2");
    let (hinf_mixed, h2_mixed) = norms("mixed");
    let tol = 1e-6;
    assert!(
        hinf_of_hinf * (1.0 - tol) <= hinf_mixed && hinf_mixed <= hinf_of_h2 * (1.0 + tol),
        "H∞ norms: {hinf_of_hinf} (H∞ design) {hinf_mixed} (mixed) {hinf_of_h2} (H2 design)"
    );
    assert!(
        h2_of_h2 * (1.0 - tol) <= h2_mixed && h2_mixed <= h2_of_hinf * (1.0 + tol),
        "H2 norms: {h2_of_h2} (H2 design) {h2_mixed} (mixed) {h2_of_hinf} (H∞ design)"
    );
}

/// With the H∞ weight 0 the mixed design is the H2 design (AC3: its H2 optimum, which the
/// classic H2 driver certifies by the LQR LMI's lower bound, to 1e-5).
#[test]
fn mixed_with_zero_hinf_weight_is_the_h2_design_on_compleib_ac3() {
    let problem = "problems/compleib/AC3.toml";
    let h2 = synth_json(&[problem, "--method", "h2", "--nominal"]);
    let mixed = nominal_mixed_json(problem, ("0", "1"), &["--backoff", "0"]);
    let nu = mixed["multi_objective"]["h2_bound"].as_f64().unwrap();
    let star = h2["gamma"].as_f64().unwrap();
    assert!(
        (nu / star - 1.0).abs() < 1e-5,
        "mixed ν = {nu}, H2 design {star}"
    );
}

#[test]
fn file_regions_and_the_second_channel_are_used() {
    let dir = std::env::temp_dir().join(format!("lmisyn-regions-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let base = std::fs::read_to_string("problems/compleib/AC3.toml").unwrap();
    // z2 = the first two states only: a smaller H2 bound than on all of z.
    let with_channel = base.replace(
        "[plant]\n",
        "[plant]\nC2 = [[1.0, 0.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0, 0.0]]\n",
    ) + "\n[[region]]\nshape = \"disk\"\ncenter = -5.0\nradius = 4.9\n";
    let path = dir.join("ac3_channel.toml");
    std::fs::write(&path, &with_channel).unwrap();
    let p = path.to_str().unwrap();
    let v = synth_json(&[p, "--method", "mixed", "--nominal", "--region", "sector:45"]);
    let m = &v["multi_objective"];
    assert_eq!(
        m["regions"],
        serde_json::json!(["disk:-5,4.9", "sector:45"])
    );
    let k = gain(&v);
    for pole in poles_everywhere(p, &k) {
        assert!((pole + 5.0).norm() < 4.9, "{pole}");
        assert!(pole.im.abs() < -pole.re, "{pole} outside sector:45");
    }
    let on_z = synth_json(&[
        "problems/compleib/AC3.toml",
        "--method",
        "mixed",
        "--nominal",
        "--region",
        "disk:-5,4.9",
        "--region",
        "sector:45",
    ]);
    let (nu2, nu_z) = (
        m["h2_bound"].as_f64().unwrap(),
        on_z["multi_objective"]["h2_bound"].as_f64().unwrap(),
    );
    assert!(
        nu2 < nu_z,
        "H2 bound on z2 {nu2} should be below the one on z {nu_z}"
    );
    // The channel's H2 norms were analysed at the point checked.
    assert_eq!(m["per_point_h2_norm"].as_array().unwrap().len(), 1);
}

#[test]
fn bad_regions_and_flags_exit_2_naming_the_field() {
    let synth = |extra: &[&str]| {
        let mut args = vec!["synth", "problems/compleib/AC3.toml", "--nominal"];
        args.extend_from_slice(extra);
        lmisyn(&args)
    };
    for (extra, needle) in [
        (
            &["--method", "hinf", "--region", "disk:-1,2"][..],
            "--region disk:-1,2",
        ),
        (
            &["--method", "hinf", "--region", "circle:1"][..],
            "not a region",
        ),
        (
            &["--method", "hinf", "--region", "sector:95"][..],
            "angle_deg",
        ),
        (
            &["--method", "hinf", "--hinf-weight", "2"][..],
            "--hinf-weight",
        ),
        (
            &["--method", "mixed", "--hinf-bound", "3", "--h2-weight", "1"][..],
            "--hinf-bound",
        ),
        (
            &[
                "--method",
                "mixed",
                "--hinf-weight",
                "0",
                "--h2-weight",
                "0",
            ][..],
            "--h2-weight 0",
        ),
    ] {
        let (code, _, err) = synth(extra);
        assert_eq!(code, 2, "{extra:?}: {err}");
        assert!(err.contains(needle), "{extra:?}: {err}");
    }
    let dir = std::env::temp_dir().join(format!("lmisyn-badregion-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let base = std::fs::read_to_string("problems/compleib/AC3.toml").unwrap();
    for (table, needle) in [
        (
            "shape = \"disk\"\ncenter = -5.0\nradius = -1.0\n",
            "region[1].radius",
        ),
        ("shape = \"oval\"\n", "region[1].shape"),
        ("shape = \"disk\"\ncenter = -5.0\n", "region[1].radius"),
        (
            "shape = \"strip\"\nmax_imag = 1.0\nradius = 2.0\n",
            "radius",
        ),
        (
            "shape = \"half-plane\"\nmax_real = 0.5\n",
            "region[1].max_real",
        ),
    ] {
        let path = dir.join("bad.toml");
        std::fs::write(&path, format!("{base}\n[[region]]\n{table}")).unwrap();
        let (code, _, err) = lmisyn(&["synth", path.to_str().unwrap(), "--method", "hinf"]);
        assert_eq!(code, 2, "{table}: {err}");
        assert!(err.contains(needle), "{table}: {err}");
    }
    // C2 with the wrong number of columns names the field.
    let path = dir.join("bad_c2.toml");
    std::fs::write(
        &path,
        base.replace("[plant]\n", "[plant]\nC2 = [[1.0, 0.0]]\n"),
    )
    .unwrap();
    let (code, _, err) = lmisyn(&["synth", path.to_str().unwrap(), "--method", "mixed"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("plant.C2"), "{err}");
}

/// A disk that excludes the uncontrollable mode −1 of `x1' = −x1` cannot be met: exit 1 with
/// the reason.
#[test]
fn a_disk_without_the_uncontrollable_mode_exits_1() {
    let dir = std::env::temp_dir().join(format!("lmisyn-uncontrollable-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("p.toml");
    std::fs::write(
        &path,
        "[plant]\nA = [[-1.0, 0.0], [0.0, 2.0]]\nB1 = [[1.0], [1.0]]\nB2 = [[0.0], [1.0]]\n\
         C1 = [[1.0, 0.0], [0.0, 1.0], [0.0, 0.0]]\nD12 = [[0.0], [0.0], [1.0]]\n",
    )
    .unwrap();
    let p = path.to_str().unwrap();
    let (code, out, err) = lmisyn(&["synth", p, "--method", "place", "--region", "disk:-10,5"]);
    assert_eq!(code, 1, "{out}{err}");
    assert!(out.contains("uncontrollable mode"), "{out}");
    let (code, _, err) = lmisyn(&["synth", p, "--method", "h2", "--region", "disk:-3,2.5"]);
    assert_eq!(code, 0, "{err}");
}

/// Each region alone on two COMPleib plants (nominal), H∞ and H2: every returned gain's poles
/// pass the region's own test, written out here (not lmisyn's `Region`), and a region never
/// buys a better bound than the unconstrained design's best level.
#[test]
fn each_region_alone_holds_on_compleib_plants() {
    type Inside = fn(nalgebra::Complex<f64>) -> bool;
    let regions: [(&str, Inside); 4] = [
        ("re<-0.3", |s| s.re < -0.3),
        ("disk:-5,4.9", |s| (s.re + 5.0).hypot(s.im) < 4.9),
        // Damping above cos 45°: |Im s| < −Re s.
        ("sector:45", |s| s.im.abs() < -s.re),
        ("imag<2", |s| s.im.abs() < 2.0),
    ];
    for plant in ["AC3", "HE2"] {
        let file = format!("problems/compleib/{plant}.toml");
        for method in ["hinf", "h2"] {
            let free = synth_json(&[&file, "--method", method, "--nominal"]);
            let best = free["gamma_best"]
                .as_f64()
                .or(free["gamma"].as_f64())
                .unwrap();
            for (spec, inside) in regions {
                let v = synth_json(&[&file, "--method", method, "--nominal", "--region", spec]);
                let label = format!("{plant} {method} {spec}");
                assert_eq!(v["multi_objective"]["regions"], serde_json::json!([spec]));
                for pole in poles_everywhere(&file, &gain(&v)) {
                    assert!(inside(pole), "{label}: pole {pole} outside");
                }
                let bound = v["gamma"].as_f64().unwrap();
                assert!(
                    bound >= best * (1.0 - 1e-6),
                    "{label}: {bound} below the unconstrained best {best}"
                );
            }
        }
    }
}

/// With the H2 weight 0 the mixed design is the H∞ design (AC3): its best H∞ bound equals
/// `--method hinf`'s best verified level to the γ search's tolerance (rtol 1e-4), and both are
/// within it of the SciPy γ* of `tests/data/compleib_reference.csv` (2.588070975).
#[test]
fn mixed_with_zero_h2_weight_is_the_hinf_design_on_compleib_ac3() {
    let problem = "problems/compleib/AC3.toml";
    let hinf = synth_json(&[problem, "--method", "hinf", "--nominal"]);
    let mixed = nominal_mixed_json(problem, ("1", "0"), &[]);
    let g_mixed = mixed["multi_objective"]["hinf_bound_best"]
        .as_f64()
        .unwrap();
    let g_hinf = hinf["gamma_best"].as_f64().unwrap();
    assert!(
        (g_mixed / g_hinf - 1.0).abs() < 1e-4,
        "mixed {g_mixed} against hinf {g_hinf}"
    );
    let star = 2.588070975442;
    for g in [g_mixed, g_hinf] {
        assert!(
            g >= star * (1.0 - 1e-7) && g <= star * (1.0 + 1e-4),
            "{g} vs γ* {star}"
        );
    }
}
