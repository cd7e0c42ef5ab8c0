#!/usr/bin/env python3
"""Nominal H2 and H-inf synthesis on every small COMPleib plant, against the SciPy reference.

For every plant with n <= NMAX that tests/data/compleib_reference.csv marks `ok`, runs
`target/release/lmisyn synth problems/compleib/<P>.toml --method <m> --nominal --json` and writes one
CSV row: the relative difference of gamma (and, for H-inf, gamma_best) to the reference (H2 optimum
or H-inf gamma*), whether the verified closed-loop norm is <= gamma, ||K||_2 and the run time.
Usage: tools/compleib_nominal_table.py [NMAX] > results/compleib_nominal_small.csv
"""
import csv, json, subprocess, sys, time, datetime

nmax = int(sys.argv[1]) if len(sys.argv) > 1 else 12
ref = [r for r in csv.DictReader(open("tests/data/compleib_reference.csv"))
       if r["status"] == "ok" and int(r["n"]) <= nmax]
print(f"# lmisyn synth --nominal on every COMPleib plant with n <= {nmax} that tests/data/compleib_reference.csv marks ok")
print(f"# gamma_rel/best_rel: relative difference to the SciPy reference (H2 optimum or H-inf gamma*); produced {datetime.date.today()} by tools/compleib_nominal_table.py")
print("plant,method,status,gamma_rel,gamma_best_rel,verified_norm_le_gamma,gain_norm,seconds")
for r in ref:
    for method, key in (("hinf", "hinf_gamma_star"), ("h2", "h2_optimum")):
        t = time.time()
        p = subprocess.run(["target/release/lmisyn", "synth", f"problems/compleib/{r['name']}.toml",
                            "--method", method, "--nominal", "--json", "-q"],
                           capture_output=True, text=True)
        dt = time.time() - t
        try:
            j = json.loads(p.stdout)
        except json.JSONDecodeError:
            print(f"{r['name']},{method},no_json,,,,,{dt:.1f}")
            continue
        want = float(r[key])
        g, gb = j.get("gamma"), j.get("gamma_best")
        rel = lambda v: "" if v is None else f"{(v - want) / want:.3e}"
        v = j.get("verified") or {}
        norm = v.get("hinf_norm") if method == "hinf" else v.get("h2_norm")
        ok = "" if g is None or norm is None else str(norm <= g)
        kn = v.get("gain_norm", "")
        print(f"{r['name']},{method},{j.get('status')},{rel(g)},{rel(gb)},{ok},{kn},{dt:.1f}", flush=True)
