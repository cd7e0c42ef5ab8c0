#!/usr/bin/env python3
"""Export the CAREX benchmark cases that SciPy's test suite stores as binary data, and SciPy's own
accuracy on every CAREX case, for lmisyn's Riccati tests.

CAREX: P. Benner, A. J. Laub, V. Mehrmann, "A collection of benchmark examples for the numerical
solution of algebraic Riccati equations I: continuous-time case", TU Chemnitz SPC 95_22, 1995.
SciPy's `TestSolveContinuousAre` (scipy/linalg/tests/test_solvers.py) lists 20 of them with default
parameters; cases 6, 15, 18, 19 and 20 come from `scipy/linalg/tests/data/carex_<k>_data.npz`.

Writes, into the directory given (default tests/data/carex):
  carex_<k>.txt     the matrices A, B, Q, R of case k as sparse triplets (0-based row, column,
                    value with 17 significant digits), one block per matrix:
                        matrix A <rows> <cols> <nonzeros>
                        <i> <j> <value>
                        ...
  scipy_x_<k>.txt   SciPy's solution X of case k, same format, for the cases SciPy passes, so
                    that lmisyn's test measures SciPy's residual and its own with one evaluator
  scipy.csv         for every one of SciPy's 20 cases: the CAREX number, SciPy's documented
                    `min_decimal` (empty for its known failures), and the residual SciPy's
                    `solve_continuous_are` actually reaches on this machine,
                    max |X A + Aᵀ X − X B R⁻¹ Bᵀ X + Q| (entrywise, as SciPy's test computes it),
                    or "error" when it raises.

Needs SciPy with its tests installed (the PyPI wheels ship them) and pytest, which they import:
`pip install scipy pytest`.
Usage: tools/carex_export.py [OUTDIR]
"""
import os
import sys

import numpy as np
import scipy
from scipy.linalg import solve, solve_continuous_are
from scipy.linalg.tests import test_solvers

# SciPy's list, in order, names CAREX examples 1..20 (its test case j is CAREX j + 1).
DATA_CASES = {6: "mat6", 15: "mat15", 18: "mat18", 19: "mat19", 20: "mat20"}


def write_matrices(path, header, mats):
    with open(path, "w") as f:
        f.write(f"# {header} (tools/carex_export.py)\n")
        for name, m in mats.items():
            m = np.atleast_2d(np.asarray(m, dtype=float))
            rows, cols = np.nonzero(m)
            f.write(f"matrix {name} {m.shape[0]} {m.shape[1]} {len(rows)}\n")
            for i, j in zip(rows, cols):
                f.write(f"{i} {j} {m[i, j]:.17g}\n")


def scipy_residual(x, a, b, q, r):
    res = x @ a + a.conj().T @ x + q
    out = x @ b
    res -= out @ solve(np.atleast_2d(r), out.conj().T)
    return float(np.max(np.abs(res)))


def main():
    outdir = sys.argv[1] if len(sys.argv) > 1 else os.path.join("tests", "data", "carex")
    os.makedirs(outdir, exist_ok=True)
    t = test_solvers.TestSolveContinuousAre
    for number, attr in DATA_CASES.items():
        mats = getattr(t, attr)
        write_matrices(os.path.join(outdir, f"carex_{number}.txt"),
                       f"CAREX {number}, default parameters, from SciPy {scipy.__version__} "
                       f"scipy/linalg/tests/data/carex_{number}_data.npz",
                       {k: mats[k] for k in ("A", "B", "Q", "R")})
    with open(os.path.join(outdir, "scipy.csv"), "w") as f:
        f.write(f"# SciPy {scipy.__version__}, numpy {np.__version__}: solve_continuous_are on "
                "the CAREX cases of scipy/linalg/tests/test_solvers.py (tools/carex_export.py)\n")
        f.write("carex,scipy_min_decimal,scipy_max_abs_residual\n")
        for j, case in enumerate(t.cases):
            a, b, q, r, _known_failure = case
            dec = t.min_decimal[j]

            a, b, q = np.atleast_2d(a), np.atleast_2d(b), np.atleast_2d(q)
            try:
                x = solve_continuous_are(a, b, q, r)
                res = f"{scipy_residual(x, a, b, q, r):.6e}"
                if dec is not None:
                    write_matrices(os.path.join(outdir, f"scipy_x_{j + 1}.txt"),
                                   f"CAREX {j + 1}: X from SciPy {scipy.__version__} "
                                   "solve_continuous_are", {"X": x})
            except Exception as e:  # noqa: BLE001 — SciPy's failure is the datum here
                res = "error"
                print(f"CAREX {j + 1}: SciPy raised {type(e).__name__}: {e}", file=sys.stderr)
            f.write(f"{j + 1},{'' if dec is None else dec},{res}\n")


if __name__ == "__main__":
    main()
