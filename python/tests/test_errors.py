"""Bad input raises the documented exceptions (ValueError naming the field, TypeError for a
wrong type), and outcomes without a verified gain raise lmisyn.Infeasible / NumericalFailure
with the result attached (or come back as a status with check=False)."""

from __future__ import annotations

import numpy as np
import pytest

import lmisyn
from conftest import PROBLEMS


def scalar_plant(a=1.0, b=1.0, **kw):
    # x' = a x + w + b u, z = [x; u]
    return lmisyn.Plant([[a]], [[1.0]], [[b]], [[1.0], [0.0]], [[0.0], [1.0]], **kw)


@pytest.mark.parametrize(
    "change,field",
    [
        (dict(B1=[[1.0], [2.0]]), "B1"),
        (dict(A=[[1.0, 2.0]]), "A"),
        (dict(A=[[np.nan]]), "A"),
        (dict(C1=[[1.0 + 1j], [0.0]]), "C1"),
        (dict(B2=[1.0]), "B2"),
        (dict(D12=[["x"], ["y"]]), "D12"),
        (dict(D12=np.zeros((0, 1))), "D12"),
        (dict(D11=[[1.0, 2.0]]), "D11"),
    ],
)
def test_bad_plant_matrices_raise_value_error_naming_the_field(change, field):
    m = dict(A=[[1.0]], B1=[[1.0]], B2=[[1.0]], C1=[[1.0], [0.0]], D12=[[0.0], [1.0]])
    m.update(change)
    with pytest.raises(ValueError, match=field):
        lmisyn.Plant(**m)


def test_bad_parameters_raise_value_error_naming_the_parameter():
    p = scalar_plant()
    with pytest.raises(ValueError, match=r'"d".*range'):
        lmisyn.Parameter("d", 1.0, -1.0, A=[[1.0]])
    with pytest.raises(ValueError, match=r'"d".*hi'):
        lmisyn.Parameter("d", 0.0, np.inf)
    with pytest.raises(ValueError, match=r'"e".*A'):
        lmisyn.UncertainPlant(p, [lmisyn.Parameter("d", -1, 1), lmisyn.Parameter("e", -1, 1, A=np.eye(2))])
    with pytest.raises(ValueError, match="twice"):
        lmisyn.UncertainPlant(p, [lmisyn.Parameter("d", -1, 1), lmisyn.Parameter("d", -2, 2)])
    with pytest.raises(TypeError):
        lmisyn.UncertainPlant(p, ["d"])


@pytest.mark.parametrize(
    "kwargs,field",
    [
        (dict(method="h3"), "method"),
        (dict(rtol=2.0), "rtol"),
        (dict(backoff=-1.0), "backoff"),
        (dict(alpha=-1.0), "alpha"),
        (dict(search="golden"), "search"),
        (dict(vertices="some"), "vertices"),
        (dict(max_gain=10.0), "max_gain"),
        (dict(time_limit=0.0), "time_limit"),
    ],
)
def test_bad_synth_options_raise_value_error_naming_the_option(kwargs, field):
    with pytest.raises(ValueError, match=field):
        lmisyn.synth(scalar_plant(), **kwargs)


def test_h2_with_feedthrough_is_a_value_error_naming_d11():
    with pytest.raises(ValueError, match="D11"):
        lmisyn.synth(scalar_plant(D11=[[1.0], [0.0]]), "h2", nominal=True)


def test_wrong_plant_type_is_a_type_error():
    with pytest.raises(TypeError, match="plant"):
        lmisyn.synth("problems/twip_paper.toml")


def test_problem_files(tmp_path):
    with pytest.raises(FileNotFoundError):
        lmisyn.load(tmp_path / "missing.toml")
    bad = tmp_path / "bad.toml"
    text = (PROBLEMS / "compleib" / "HE2.toml").read_text()
    bad.write_text(text.replace("[plant]", "[plant]\nB3 = [[1.0]]", 1))
    with pytest.raises(ValueError, match=r"plant\.B3"):
        lmisyn.load(bad)
    with pytest.raises(ValueError, match="malformed TOML"):
        lmisyn.loads("[plant\n")


def test_bad_gains_raise_value_error_naming_k():
    problem = lmisyn.load(PROBLEMS / "twip_paper.toml")
    with pytest.raises(ValueError, match="K"):
        lmisyn.analyze(problem, np.zeros((2, 5)))
    with pytest.raises(ValueError, match="K"):
        lmisyn.analyze(problem, np.full((2, 6), np.inf))
    with pytest.raises(ValueError, match="K"):
        lmisyn.verify(problem, np.zeros((6, 2)), samples=1)
    with pytest.raises(ValueError, match="samples"):
        lmisyn.verify(problem, np.zeros((2, 6)), samples=-1)


def test_verify_of_a_plant_without_specs_needs_them():
    p = scalar_plant(a=-1.0)
    with pytest.raises(ValueError, match="specs"):
        lmisyn.verify(p, [[1.0]], samples=0)
    with pytest.raises(ValueError, match="specs"):
        lmisyn.verify(p, [[1.0]], samples=0, specs={"x0": [1.0], "no_such_key": 1})
    # With specs: x' = -2x from x0 = 1 settles (2 % band) at ln(50)/2 = 1.956 s.
    report = lmisyn.verify(p, [[1.0]], samples=0, specs={"x0": [1.0], "channels": [0], "pitch_state": 0, "pitch_limit_deg": 90.0, "torque_limit": 10.0})
    # Two runs: the nominal point and the box's single vertex (a plant without parameters).
    assert report.runs == 2 and report.vertices == 1 and report.passed_all
    settle = report.nominal["channels"][0]["settling_time"]
    assert settle == pytest.approx(np.log(50) / 2, abs=0.02)


def test_no_stabilising_controller_raises_infeasible_with_the_result():
    # x' = x + w + 0 u: the unstable mode cannot be moved (PBH test fails).
    p = scalar_plant(a=1.0, b=0.0)
    with pytest.raises(lmisyn.Infeasible) as e:
        lmisyn.synth(p, "hinf", nominal=True)
    assert isinstance(e.value, lmisyn.LmisynError)
    assert e.value.result.status == "infeasible" and e.value.result.K is None
    r = lmisyn.synth(p, "h2", nominal=True, check=False)
    assert r.status == "infeasible" and not r.ok and r.infeasibility["reason"]
    with pytest.raises(lmisyn.Infeasible):
        lmisyn.riccati(p, "h2")


def test_no_verified_gain_in_time_raises_numerical_failure():
    # A budget that has passed before the first SDP: status time_limit, nothing claimed.
    with pytest.raises(lmisyn.NumericalFailure) as e:
        lmisyn.synth(scalar_plant(), time_limit=1e-9)
    assert e.value.result.status == "time_limit" and e.value.result.gamma is None
