"""`lmisyn.synth(..., lyapunov="vertex")`: the vertex-dependent design of `lmisyn synth
--lyapunov vertex` through the package. Known answers: the command's own JSON for the same file
(same library, one OpenBLAS thread), the closed-loop norms at every vertex computed here with
NumPy/SciPy (conftest.py), the worst case over the whole box by `analyze --worst-case`, and the
contract that the vertex design is never worse than the common one."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

import lmisyn
from conftest import h2_norm, hinf_norm, plant_at

# x1' = x2, x2' = (1 + k) x1 − 0.5 x2 + w + (1 + b) u, z = [x1; u]: k in ±0.8, b in ±0.6.
TWO_STATE_BOX = """
name = "two_state_box"
[plant]
A = [[0.0, 1.0], [1.0, -0.5]]
B1 = [[0.0], [1.0]]
B2 = [[0.0], [1.0]]
C1 = [[1.0, 0.0], [0.0, 0.0]]
D12 = [[0.0], [1.0]]
[[uncertainty]]
name = "k"
range = [-0.8, 0.8]
A = [[0.0, 0.0], [1.0, 0.0]]
[[uncertainty]]
name = "b"
range = [-0.6, 0.6]
B2 = [[0.0], [1.0]]
"""


@pytest.fixture(scope="module")
def box_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("vertex") / "two_state_box.toml"
    path.write_text(TWO_STATE_BOX)
    return path


@pytest.mark.parametrize("method", ["hinf", "h2"])
def test_vertex_design_equals_the_cli_and_holds_at_every_vertex(cli, box_file, method):
    problem = lmisyn.load(box_file)
    r = lmisyn.synth(problem, method, lyapunov="vertex")
    code, expected = cli("synth", str(box_file), "--method", method, "--lyapunov", "vertex")
    assert code == 0, expected
    assert r.lyapunov == expected["lyapunov"]
    assert r.vertex_lyapunov == expected["vertex_lyapunov"]
    np.testing.assert_allclose(r.gamma, expected["gamma"], rtol=1e-9)
    np.testing.assert_allclose(r.K, np.asarray(expected["K"]), rtol=1e-9, atol=1e-12)
    # Never worse than the common design on the same box.
    common = lmisyn.synth(problem, method)
    assert common.lyapunov == "common"
    assert r.gamma <= common.gamma * (1 + 1e-12)
    # The level bounds the closed-loop norm at every vertex, computed independently here.
    plant = problem.plant
    for delta in itertools.product(*[(p.lo, p.hi) for p in plant.parameters]):
        m = plant_at(plant, delta)
        a, b1, c1, d11 = m["A"] - m["B2"] @ r.K, m["B1"], m["C1"] - m["D12"] @ r.K, m["D11"]
        assert np.max(np.linalg.eigvals(a).real) < 0, delta
        norm = hinf_norm(a, b1, c1, d11)[1] if method == "hinf" else h2_norm(a, b1, c1)
        assert norm <= r.gamma * (1 + 1e-9), f"{method} at {delta}: {norm} > {r.gamma}"
    # The worst case over the whole box (`analyze --worst-case`, from K alone) is stable and,
    # for H∞, finds no norm above γ.
    gain = box_file.parent / f"K_{method}.csv"
    np.savetxt(gain, r.K, delimiter=",", fmt="%.17e")
    code, a = cli("analyze", str(box_file), "--gain", str(gain), "--worst-case", "--starts", "16")
    assert code == 0, a
    wc = a["worst_case"]
    assert wc["spectral_abscissa"]["lower"] < 0, wc
    if method == "hinf":
        assert wc["hinf_norm"]["lower"] <= r.gamma * (1 + 1e-9), wc


def test_bad_lyapunov_values_are_value_errors(box_file):
    problem = lmisyn.load(box_file)
    with pytest.raises(ValueError, match="lyapunov"):
        lmisyn.synth(problem, "hinf", lyapunov="per_vertex")
    # The vertex-dependent design bounds its gain itself: max_gain is an incompatible option.
    with pytest.raises(ValueError, match="lyapunov"):
        lmisyn.synth(problem, "hinf", lyapunov="vertex", max_gain=10.0, search="dual")
