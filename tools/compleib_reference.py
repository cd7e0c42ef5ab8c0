#!/usr/bin/env python3
"""Independent reference values for the COMPleib plants, computed with SciPy (not with lmisyn).

For every plant with D11 = 0 and D12 of full column rank it computes
  * the LQR/H2 optimum  sqrt(trace(B1' P B1)),  P from scipy.linalg.solve_continuous_are with
    Q = C1'C1, S = C1'D12, R = D12'D12;
  * the state-feedback H-infinity optimum gamma*: the infimum of gamma for which the game Riccati
        A'P + PA + C1'C1 - (P B2 + S) R^-1 (B2'P + S') + gamma^-2 P B1 B1' P = 0
    has a stabilising solution P >= 0, found by bisection (relative 1e-9). The indefinite quadratic
    term is passed to SciPy as B = [B2 B1], R = diag(D12'D12, -gamma^2 I), S = [C1'D12 0].
Plants where no stabilising solution exists even for a huge gamma are listed with status "skip".

Usage: python3 tools/compleib_reference.py problems/compleib/*.toml > tests/data/compleib_reference.csv
"""
import sys, tomllib
import numpy as np
import scipy.linalg as sl


def load(path):
    with open(path, "rb") as f:
        d = tomllib.load(f)["plant"]
    m = {k: np.array(v, dtype=float) for k, v in d.items()}
    if "D11" not in m:
        m["D11"] = np.zeros((m["C1"].shape[0], m["B1"].shape[1]))
    return m


def stabilising(A, B, P, R, S, tol=1e-9):
    K = np.linalg.solve(R, B.T @ P + S.T)
    return np.max(np.linalg.eigvals(A - B @ K).real) < -tol


def game(p, gamma):
    A, B1, B2, C1, D12 = p["A"], p["B1"], p["B2"], p["C1"], p["D12"]
    nw = B1.shape[1]
    B = np.hstack([B2, B1])
    R = sl.block_diag(D12.T @ D12, -gamma**2 * np.eye(nw))
    S = np.hstack([C1.T @ D12, np.zeros((A.shape[0], nw))])
    try:
        P = sl.solve_continuous_are(A, B, C1.T @ C1, R, s=S)
    except Exception:
        return None
    if not np.all(np.isfinite(P)):
        return None
    P = (P + P.T) / 2
    res = A.T @ P + P @ A + C1.T @ C1 - (P @ B + S) @ np.linalg.solve(R, B.T @ P + S.T)
    scale = np.linalg.norm(A.T @ P) * 2 + np.linalg.norm(C1.T @ C1) + 1e-300
    if np.linalg.norm(res) > 1e-6 * scale:
        return None
    if np.min(np.linalg.eigvalsh(P)) < -1e-9 * max(1.0, np.linalg.norm(P)):
        return None
    if not stabilising(A, B, P, R, S):
        return None
    return P


def main(paths):
    print("name,n,status,h2_optimum,hinf_gamma_star")
    for path in paths:
        name = path.rsplit("/", 1)[-1].removesuffix(".toml")
        p = load(path)
        A, B1, B2, C1, D11, D12 = (p[k] for k in ("A", "B1", "B2", "C1", "D11", "D12"))
        n = A.shape[0]
        if np.any(D11 != 0) or np.linalg.matrix_rank(D12) < D12.shape[1]:
            print(f"{name},{n},skip,,")
            continue
        R = D12.T @ D12
        try:
            P = sl.solve_continuous_are(A, B2, C1.T @ C1, R, s=C1.T @ D12)
            ok = np.all(np.isfinite(P)) and stabilising(A, B2, P, R, C1.T @ D12)
        except Exception:
            ok = False
        if not ok:
            print(f"{name},{n},skip,,")
            continue
        h2 = float(np.sqrt(np.trace(B1.T @ P @ B1)))
        hi = 1.0
        while game(p, hi) is None and hi < 1e12:
            hi *= 4.0
        if hi >= 1e12:
            print(f"{name},{n},h2_only,{h2:.12e},")
            continue
        lo = hi / 4.0
        while game(p, lo) is not None and lo > 1e-8:
            hi, lo = lo, lo / 4.0
        if lo <= 1e-8:
            print(f"{name},{n},gamma_below_1e-8,{h2:.12e},")
            continue
        while (hi - lo) > 1e-10 * hi:
            mid = 0.5 * (lo + hi)
            if game(p, mid) is None:
                lo = mid
            else:
                hi = mid
        print(f"{name},{n},ok,{h2:.12e},{hi:.12e}")


if __name__ == "__main__":
    main(sys.argv[1:])
