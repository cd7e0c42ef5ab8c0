"""The package and the command run the same library: `lmisyn.synth` / `riccati` / `analyze`
must give the results `target/release/lmisyn ... --json` prints for the same problem and options
(known answer: the CLI's own output; both run with one OpenBLAS thread, so they agree to
rounding — here to 1e-9 relative)."""

from __future__ import annotations

import numpy as np
import pytest

import lmisyn
from conftest import PROBLEMS

RTOL = 1e-9

CASES = [
    # (problem file, method, nominal)
    ("twip_paper.toml", "hinf", False),  # the robust TWIP design, 256 vertices
    ("twip_table21.toml", "h2", False),
    ("twip_paper.toml", "h2", True),
    ("twip_table21.toml", "hinf", True),
    ("compleib/AC15.toml", "hinf", True),
    ("compleib/HE2.toml", "h2", True),
    ("compleib/REA1.toml", "hinf", True),
    ("compleib/DIS2.toml", "h2", True),
]

_python_results = {}


def python_synth(path: str, method: str, nominal: bool) -> lmisyn.SynthResult:
    key = (path, method, nominal)
    if key not in _python_results:
        _python_results[key] = lmisyn.synth(lmisyn.load(PROBLEMS / path), method, nominal)
    return _python_results[key]


def assert_close(a, b, what):
    if a is None or b is None:
        assert a is None and b is None, what
        return
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    scale = max(float(np.abs(b).max()), 1e-300)
    assert a.shape == b.shape, what
    assert float(np.abs(a - b).max()) <= RTOL * scale, f"{what}: {a} vs {b}"


@pytest.mark.parametrize("path,method,nominal", CASES)
def test_synth_equals_the_cli(cli, path, method, nominal):
    args = ["synth", str(PROBLEMS / path), "--method", method] + (["--nominal"] if nominal else [])
    code, expected = cli(*args)
    assert code == 0, expected
    r = python_synth(path, method, nominal)
    assert r.status == expected["status"]
    assert r.robust == expected["robust"] == (not nominal)
    assert_close(r.K, expected["K"], "K")
    assert_close(r.gamma, expected["gamma"], "gamma")
    assert_close(r.gamma_lower, expected["gamma_lower"], "gamma_lower")
    assert_close(r.gamma_best, expected["gamma_best"], "gamma_best")
    for key in ("hinf_norm", "h2_norm", "max_real_eig", "gain_norm"):
        assert_close(getattr(r.verified, key), expected["verified"][key], f"verified.{key}")
    assert r.verified.points_checked == expected["verified"]["points_checked"]
    assert [n.code for n in r.notes] == [n["code"] for n in expected["notes"]]
    assert r.stats.sdp_solves == expected["stats"]["sdp_solves"]
    assert r.stats.bisection_steps == expected["stats"]["bisection_steps"]
    # The raw object has the CLI's keys (docs/contracts.md#synth).
    assert set(r.to_dict()) == set(expected)


@pytest.mark.parametrize("path", ["twip_paper.toml", "compleib/AC15.toml"])
@pytest.mark.parametrize("method", ["h2", "hinf"])
def test_riccati_equals_the_cli(cli, path, method):
    code, expected = cli("riccati", str(PROBLEMS / path), "--method", method)
    assert code == 0, expected
    r = lmisyn.riccati(lmisyn.load(PROBLEMS / path), method)
    assert_close(r.K, expected["K"], "K")
    assert_close(r.P, expected["P"], "P")
    assert_close(r.gamma, expected["gamma"], "gamma")
    assert_close(r.gamma_star, expected["gamma_star"], "gamma_star")
    assert r.nominal_only == expected["nominal_only"]
    assert set(r.to_dict()) == set(expected)


def test_analyze_equals_the_cli(cli, tmp_path):
    path = PROBLEMS / "twip_paper.toml"
    K = python_synth("twip_paper.toml", "h2", True).K
    gain = tmp_path / "K.csv"
    # repr() writes the shortest digits that read back exactly (as the gain-file contract does).
    gain.write_text("\n".join(",".join(repr(float(v)) for v in row) for row in K) + "\n")
    code, expected = cli("analyze", str(path), "--gain", str(gain))
    assert code == 0, expected
    a = lmisyn.analyze(lmisyn.load(path), K)
    assert a.vertex_count == expected["vertex_count"] == 256
    got_points = [a.raw["nominal"]] + a.raw["closed_loop"]
    want_points = [expected["nominal"]] + expected["closed_loop"]
    assert len(got_points) == len(want_points) == 257
    for got, want in zip(got_points, want_points):
        assert got["vertex"] == want["vertex"] and got["delta"] == want["delta"]
        for key in ("max_real_eig", "h2_norm", "hinf_norm", "hinf_upper_bound"):
            assert_close(got[key], want[key], f"vertex {want['vertex']}: {key}")
        assert got["h2_norm_reason"] == want["h2_norm_reason"]
        assert got["hinf_norm_reason"] == want["hinf_norm_reason"]
        assert_close(np.array(got["eigenvalues"]), np.array(want["eigenvalues"]), "eigenvalues")
    for key in ("max_real_eig", "h2_norm", "hinf_norm"):
        assert a.worst[key]["vertex"] == expected["worst"][key]["vertex"], key
