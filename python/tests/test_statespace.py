"""`from_statespace` splits a python-control StateSpace into the generalized plant: the last
`ncon` inputs are controls, the outputs are the performance outputs."""

from __future__ import annotations

import control
import numpy as np
import pytest

import lmisyn
from conftest import PROBLEMS


def test_from_statespace_gives_the_same_plant_and_design():
    problem = lmisyn.load(PROBLEMS / "compleib" / "HE2.toml")
    p = problem.plant.nominal
    sys = control.ss(p.A, np.hstack([p.B1, p.B2]), p.C1, np.hstack([p.D11, p.D12]))
    q = lmisyn.from_statespace(sys, ncon=p.n_inputs)
    for name in ("A", "B1", "B2", "C1", "D11", "D12"):
        assert np.array_equal(getattr(q, name), getattr(p, name)), name
    a = lmisyn.synth(q, "hinf", nominal=True)
    b = lmisyn.synth(problem, "hinf", nominal=True)
    assert np.array_equal(a.K, b.K) and a.gamma == b.gamma


def test_from_statespace_refuses_bad_splits_and_discrete_systems():
    sys = control.ss([[-1.0]], [[1.0, 1.0]], [[1.0]], [[0.0, 0.0]])
    for ncon in (0, 2, 1.5, True):
        with pytest.raises(ValueError, match="ncon"):
            lmisyn.from_statespace(sys, ncon)
    with pytest.raises(ValueError, match="dt"):
        lmisyn.from_statespace(control.ss([[0.5]], [[1.0, 1.0]], [[1.0]], [[0.0, 0.0]], 0.1), 1)
    with pytest.raises(TypeError):
        lmisyn.from_statespace("sys", 1)
