"""Shared fixtures and independent reference computations for the lmisyn Python tests.

The references here do not use lmisyn: closed-loop norms come from NumPy/SciPy (a
Hamiltonian-eigenvalue H-infinity norm, a Lyapunov-equation H2 norm), LQR gains from
python-control, and the optimal values from the SciPy / 50-digit mpmath tables in
tests/data/ (tools/compleib_reference.py, tools/hinf_gamma_highprec.py).
"""

from __future__ import annotations

import csv
import json
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg as sl

REPO = Path(__file__).resolve().parents[2]
PROBLEMS = REPO / "problems"


def lmisyn_binary() -> Path:
    """The release binary: $LMISYN_BIN, else $CARGO_TARGET_DIR/release/lmisyn, else
    target/release/lmisyn (scripts/test builds it before running pytest)."""
    if os.environ.get("LMISYN_BIN"):
        return Path(os.environ["LMISYN_BIN"])
    target = Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
    return target / "release" / "lmisyn"


@pytest.fixture(scope="session")
def cli():
    """Runs `lmisyn ARGS --json` and returns (exit code, parsed JSON)."""
    binary = lmisyn_binary()
    if not binary.exists():
        pytest.fail(
            f"the lmisyn binary {binary} does not exist: run `cargo build --release` "
            "(scripts/test does) or set LMISYN_BIN"
        )

    def run(*args: str):
        env = dict(os.environ, OPENBLAS_NUM_THREADS="1")
        p = subprocess.run(
            [str(binary), *args, "--json"], capture_output=True, text=True, env=env, check=False
        )
        return p.returncode, json.loads(p.stdout)

    return run


def reference_table(name: str) -> dict:
    with open(REPO / "tests" / "data" / name, newline="") as f:
        return {row["name"]: row for row in csv.DictReader(f)}


def sigma_max(A, B, C, D, omegas):
    """Largest singular value of C (jωI − A)⁻¹ B + D for each ω (vectorised)."""
    n = A.shape[0]
    M = 1j * omegas[:, None, None] * np.eye(n)[None] - A[None]
    G = C[None] @ np.linalg.solve(M, np.broadcast_to(B, (len(omegas),) + B.shape)) + D[None]
    return np.linalg.svd(G, compute_uv=False)[:, 0]


def _imaginary_frequencies(A, B, C, D, gamma):
    """Frequencies ω (both signs) where the Hamiltonian of level γ has eigenvalues jω: where
    σ_max(G(jω)) = γ."""
    R = gamma**2 * np.eye(D.shape[1]) - D.T @ D
    Ri = np.linalg.inv(R)
    Ah = A + B @ Ri @ D.T @ C
    H = np.block(
        [
            [Ah, B @ Ri @ B.T],
            [-C.T @ (np.eye(D.shape[0]) + D @ Ri @ D.T) @ C, -Ah.T],
        ]
    )
    ev = np.linalg.eigvals(H)
    scale = max(1.0, float(np.abs(ev).max()))
    # Near the norm the imaginary eigenvalues come in close pairs, which rounding moves off the
    # axis by about sqrt(eps) * scale: take the nearly imaginary ones, and keep those where some
    # singular value of G(jω) really equals γ.
    w = np.array([e.imag for e in ev if abs(e.real) < 1e-5 * scale])
    if len(w) == 0:
        return w
    n = A.shape[0]
    M = 1j * w[:, None, None] * np.eye(n)[None] - A[None]
    G = C[None] @ np.linalg.solve(M, np.broadcast_to(B, (len(w),) + B.shape)) + D[None]
    sv = np.linalg.svd(G, compute_uv=False)
    on_axis = np.min(np.abs(sv - gamma), axis=1) <= 1e-6 * gamma
    return np.sort(w[on_axis])


def hinf_norm(A, B, C, D, rtol=1e-10):
    """‖C (sI − A)⁻¹ B + D‖∞ of a stable system, independently of lmisyn: a frequency-grid lower
    bound refined by the imaginary-axis eigenvalues of the Hamiltonian (Boyd–Balakrishnan,
    midpoints of the intervals where σ_max exceeds the level). Returns (lower, upper, omega):
    lower is attained at frequency omega, upper is a level whose Hamiltonian has no imaginary
    eigenvalues (upper = lower (1 + 2 rtol) unless rounding stops the refinement earlier)."""
    assert np.max(np.linalg.eigvals(A).real) < 0, "hinf_norm needs a stable A"
    omegas = np.concatenate([[0.0], np.logspace(-5, 7, 600)])
    s = sigma_max(A, B, C, D, omegas)
    lower, peak = float(s.max()), float(omegas[int(np.argmax(s))])
    for _ in range(100):
        gamma = lower * (1 + 2 * rtol)
        w = _imaginary_frequencies(A, B, C, D, gamma)
        if len(w) == 0:
            return lower, gamma, peak
        candidates = np.abs(np.concatenate([w, (w[:-1] + w[1:]) / 2]))
        values = sigma_max(A, B, C, D, candidates)
        if float(values.max()) <= lower * (1 + 1e-14):
            # Rounding stops the refinement: raise the level until the Hamiltonian certifies it.
            gap = 2 * rtol
            while len(_imaginary_frequencies(A, B, C, D, lower * (1 + gap))):
                gap *= 2
            return lower, lower * (1 + gap), peak
        lower, peak = float(values.max()), float(candidates[int(np.argmax(values))])
    raise AssertionError("the Hamiltonian iteration did not converge")


def h2_norm(A, B, C):
    """‖C (sI − A)⁻¹ B‖₂ from the controllability Gramian (SciPy's Lyapunov solver)."""
    W = sl.solve_continuous_lyapunov(A, -B @ B.T)
    return float(np.sqrt(np.trace(C @ W @ C.T)))


def closed_loop(plant, K):
    """(A − B2 K, B1, C1 − D12 K, D11) from the plant's matrices (u = −K x)."""
    return plant.A - plant.B2 @ K, plant.B1, plant.C1 - plant.D12 @ K, plant.D11


def plant_at(uncertain, delta):
    """The plant matrices at δ, summed here from the parameters' direction matrices."""
    nominal = uncertain.nominal
    m = {k: getattr(nominal, k).copy() for k in ("A", "B1", "B2", "C1", "D11", "D12")}
    for d, p in zip(delta, uncertain.parameters):
        for k, v in p.directions.items():
            m[k] += d * v
    return m
