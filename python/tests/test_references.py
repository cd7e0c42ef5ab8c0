"""Known answers from independent sources:

* nominal H2: with D11 = 0 and D12 of full column rank the optimal state-feedback H2 gain is the
  LQR gain of Q = C1'C1, R = D12'D12, N = C1'D12 (docs/formulations.md; src/synth/lqr_lmi.rs),
  computed here by python-control's `lqr`; the optimal H2 norm is sqrt(trace(B1' P B1)) with
  python-control's P, and the SciPy table tests/data/compleib_reference.csv.
* nominal H-infinity: γ* from the tool's Riccati design, the SciPy table and the 50-digit table
  tests/data/compleib_hinf_highprec.csv; the closed loop's norm of the returned gain computed
  independently here (Hamiltonian iteration, conftest.hinf_norm).
* robust designs: the norms the result reports per vertex against the same independent norms at
  every vertex, the vertex plants summed here from the parameters' directions.
"""

from __future__ import annotations

import control
import numpy as np
import pytest

import lmisyn
from conftest import PROBLEMS, closed_loop, h2_norm, hinf_norm, plant_at, reference_table

LQR_PLANTS = [
    "twip_paper.toml",
    "twip_table21.toml",
    "compleib/AC11.toml",  # C1'D12 != 0: the cross term N
    "compleib/AC15.toml",
    "compleib/HE2.toml",
    "compleib/REA1.toml",
    "compleib/DIS2.toml",
    "compleib/NN4.toml",
]


@pytest.mark.parametrize("path", LQR_PLANTS)
def test_nominal_h2_gain_is_the_lqr_gain_of_python_control(path):
    problem = lmisyn.load(PROBLEMS / path)
    p = problem.plant.nominal
    r = lmisyn.synth(problem, "h2", nominal=True)
    Q, R, N = p.C1.T @ p.C1, p.D12.T @ p.D12, p.C1.T @ p.D12
    K_lqr, P, _ = control.lqr(p.A, p.B2, Q, R, N)
    K_lqr = np.asarray(K_lqr)
    # python-control's convention is ours: u = -K x.
    difference = float(np.abs(r.K - K_lqr).max() / np.abs(K_lqr).max())
    assert difference <= 1e-6, f"max |K - K_lqr| / max |K_lqr| = {difference:.2e}"
    optimum = float(np.sqrt(np.trace(p.B1.T @ np.asarray(P) @ p.B1)))
    assert r.gamma == pytest.approx(optimum, rel=1e-6)
    assert r.gamma_lower <= optimum * (1 + 1e-9)
    # The verified norm is the closed loop's: recompute it with SciPy.
    A, B, C, _ = closed_loop(p, r.K)
    assert h2_norm(A, B, C) == pytest.approx(r.gamma, rel=1e-6)
    name = path.split("/")[-1].removesuffix(".toml")
    table = reference_table("compleib_reference.csv")
    if name in table:
        assert r.gamma == pytest.approx(float(table[name]["h2_optimum"]), rel=1e-6)


# (plant, the bracket closes to rtol: status "optimal"). On AC3 and AC15 the verified seed is
# certified by the repaired dual bound just below it (note `certified_at_the_seed`). On both TWIP
# models the bisection's sign levels close it (src/synth/hinf.rs). On the others the bisection
# stalls where Clarabel fails rather than decides (status "feasible", notes `bisection_stalled`);
# on AC5 the margin steps after the stalled bisection close it.
HINF_PLANTS = [
    ("twip_paper.toml", True),
    ("twip_table21.toml", True),
    ("compleib/AC3.toml", True),
    ("compleib/AC15.toml", True),
    ("compleib/HE1.toml", False),
    ("compleib/AC5.toml", True),
    ("compleib/DIS2.toml", True),
    ("compleib/NN4.toml", True),
    ("compleib/REA1.toml", True),
]


@pytest.mark.parametrize("path,closes", HINF_PLANTS)
def test_nominal_hinf_gamma_against_riccati_gamma_star_and_an_independent_norm(path, closes):
    problem = lmisyn.load(PROBLEMS / path)
    p = problem.plant.nominal
    r = lmisyn.synth(problem, "hinf", nominal=True)
    gamma_star = lmisyn.riccati(problem, "hinf").gamma_star
    # No gain beats γ* (the Riccati γ* is accurate to about 1e-6, docs of RiccatiResult).
    assert r.gamma >= gamma_star * (1 - 2e-6)
    assert r.gamma_best >= gamma_star * (1 - 2e-6)
    if closes:
        # "optimal" (docs/contracts.md#synth): the bracket closed to rtol above γ*, and the gain
        # sits at the back-off above the best level.
        assert r.status == "optimal"
        assert r.gamma_best <= gamma_star * (1 + lmisyn.DEFAULT_RTOL) * (1 + 1e-6)
        assert r.gamma <= gamma_star * (1 + lmisyn.DEFAULT_RTOL) * (1 + lmisyn.DEFAULT_BACKOFF) * (1 + 1e-6)
    else:
        # "feasible": optimality is not established to rtol; the best level stays within the
        # 1e-3 of γ* that the Rust suite requires of such runs (tests/cli_synth.rs).
        assert r.status == "feasible"
        assert r.gamma_best <= gamma_star * (1 + 1e-3)
    name = path.split("/")[-1].removesuffix(".toml")
    # The 50-digit γ* (mpmath) where it was computed, else SciPy's bisection (relative 1e-9 on
    # its own existence test, which is less reliable: on AC5 it is 5e-5 above the 50-digit value).
    highprec, scipy_table = reference_table("compleib_hinf_highprec.csv"), reference_table("compleib_reference.csv")
    if name in highprec:
        reference = float(highprec[name]["gamma_star"])
        assert gamma_star == pytest.approx(reference, rel=2e-6)
        assert r.gamma >= reference * (1 - 1e-12)
    elif name in scipy_table:
        assert gamma_star == pytest.approx(float(scipy_table[name]["hinf_gamma_star"]), rel=2e-6)
    # The returned gain's closed-loop norm, computed independently, is below the reported γ and
    # equals the tool's own verified norm.
    lower, upper, omega = hinf_norm(*closed_loop(p, r.K))
    assert upper <= r.gamma * (1 + 1e-9)
    assert r.verified.hinf_norm == pytest.approx(lower, rel=1e-6)
    assert r.verified.hinf_norms.shape == (1,)
    assert r.verified.hinf_norms[0] == pytest.approx(lower, rel=1e-6)
    # python-control's frequency response: below the bound on a grid, the peak at its frequency.
    sys = control.ss(*closed_loop(p, r.K))
    w = np.concatenate([np.logspace(-3, 4, 2000), [omega]])
    sigma = np.linalg.svd(np.moveaxis(np.asarray(sys(1j * w)).reshape(sys.noutputs, sys.ninputs, -1), -1, 0), compute_uv=False)[:, 0]
    assert float(sigma.max()) <= upper * (1 + 1e-9)
    assert float(sigma[-1]) == pytest.approx(lower, rel=1e-9)


@pytest.fixture(scope="module")
def robust_twip():
    problem = lmisyn.load(PROBLEMS / "twip_paper.toml")
    return problem, lmisyn.synth(problem, "hinf")


def test_robust_twip_per_vertex_norms_and_eigenvalues_are_independent_ones(robust_twip):
    problem, r = robust_twip
    v = r.verified
    assert v.points_checked == 257 and v.all_stable
    points = v.points
    assert points.vertices[0] == -1 and list(points.vertices[1:]) == list(range(256))
    worst = 0.0
    for i, delta in enumerate(points.deltas):
        m = plant_at(problem.plant, delta)
        A = m["A"] - m["B2"] @ r.K
        B, C, D = m["B1"], m["C1"] - m["D12"] @ r.K, m["D11"]
        eig = np.sort_complex(np.linalg.eigvals(A))
        assert np.sort_complex(v.eigenvalues[i]) == pytest.approx(eig, rel=1e-8, abs=1e-8)
        lower, upper, _ = hinf_norm(A, B, C, D)
        assert v.hinf_norms[i] == pytest.approx(lower, rel=1e-6), f"point {i}"
        assert v.h2_norms[i] == pytest.approx(h2_norm(A, B, C), rel=1e-6), f"point {i}"
        worst = max(worst, upper)
    # γ bounds the norm over the whole box (the vertices and the nominal point at least).
    assert worst <= r.gamma * (1 + 1e-9)
    assert v.hinf_norm == pytest.approx(max(v.hinf_norms), rel=1e-12)
