#!/usr/bin/env python3
"""Overhead of the Python binding: N `lmisyn.synth` calls on a 4-state nominal plant from Python
against the same N calls made by the Rust library itself (`lmisyn._lmisyn._bench_rust_synth`
times `lmisyn::synthesize` inside Rust: no Python, no conversion of the result), in one run. The
calls alternate one by one (Python then Rust, then Rust then Python, ...) so that a change of
machine load — the machine may be shared — hits both alike.

    python python/bench/bench_overhead.py [--calls 1000] [--method hinf|h2] [--plant PATH]

Prints the total and median seconds of each and their ratios Python / Rust (1.00 = no overhead).
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

import lmisyn  # noqa: E402
from lmisyn import _lmisyn  # noqa: E402

REPO = Path(__file__).resolve().parents[2]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--calls", type=int, default=1000)
    ap.add_argument("--method", default="hinf", choices=["hinf", "h2"])
    ap.add_argument("--plant", default=str(REPO / "problems" / "compleib" / "REA1.toml"))
    args = ap.parse_args()
    problem = lmisyn.load(args.plant)
    assert problem.plant.nominal.n_states == 4, "the bench is specified on a 4-state plant"
    python_s, rust_s = [], []
    # Warm-up (page faults, first-call costs) for both.
    lmisyn.synth(problem, args.method, nominal=True)
    _lmisyn._bench_rust_synth(problem, 1, args.method, True)
    for i in range(args.calls):
        for side in ((0, 1) if i % 2 == 0 else (1, 0)):
            if side == 0:
                t = time.perf_counter()
                r = lmisyn.synth(problem, args.method, nominal=True)
                python_s.append(time.perf_counter() - t)
            else:
                rust_s.extend(_lmisyn._bench_rust_synth(problem, 1, args.method, True))
    p, q = np.array(python_s), np.array(rust_s)
    print(f"plant {problem.name} (n = 4), nominal {args.method}, {args.calls} calls each; gamma = {r.gamma:.9g}")
    print(f"python lmisyn.synth:      total {p.sum():8.3f} s, median {1e3 * np.median(p):.4f} ms/call")
    print(f"rust lmisyn::synthesize:  total {q.sum():8.3f} s, median {1e3 * np.median(q):.4f} ms/call")
    print(f"ratio python / rust: total {p.sum() / q.sum():.4f}, median {np.median(p) / np.median(q):.4f}")


if __name__ == "__main__":
    main()
