#!/usr/bin/env python3
"""Overhead of the Python binding: N `lmisyn.synth` calls on a 4-state nominal plant from Python
against the same N calls made by the Rust library itself, for H2 and H∞ in one run.

The Rust side is `lmisyn._lmisyn._bench_rust_synth`: `lmisyn::synthesize` on the same plant with
the same options (the defaults of both `synth` and the command: bisection, active vertices,
rtol, back-off, margin, LQR LMI), the same single-threaded OpenBLAS (set once when the module is
imported, as the binary does), the same a-posteriori verification (part of `synthesize`), timed
inside Rust around the call alone: no Python, no conversion of the result. The Python side is
the whole public call, timed from Python: argument handling, the plant and options, the signal
poll, the solve without the GIL, the result object, and reading `K` and `gamma` from it.

Fairness: both sides run in this one process on the same loaded plant; both are warmed up first;
the calls alternate one by one (Python then Rust, then Rust then Python, ...) so that a change of
load on a shared machine hits both alike. Each call is timed on two clocks: wall-clock, and the
process's CPU time (`time.process_time`; in Rust the same `CLOCK_PROCESS_CPUTIME_ID`), which
leaves out the time other processes hold the cores (on a loaded machine the wall-clock medians
wander by several per cent). The ratios are Python / Rust of the total and of the median time per
call (1.00 = no overhead).

    python python/bench/bench_overhead.py [--calls 1000] [--methods h2,hinf] [--plant PATH]
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path
from typing import Tuple

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

import lmisyn  # noqa: E402
from lmisyn import _lmisyn  # noqa: E402

REPO = Path(__file__).resolve().parents[2]


def bench(problem: lmisyn.Problem, method: str, calls: int) -> None:
    def python_call() -> Tuple[float, float]:
        c = time.process_time()
        t = time.perf_counter()
        r = lmisyn.synth(problem, method, nominal=True)
        r.K, r.gamma
        return time.perf_counter() - t, time.process_time() - c

    def rust_call() -> Tuple[float, float]:
        (seconds,) = _lmisyn._bench_rust_synth(problem, 1, method, True)
        return seconds

    # Warm-up (page faults, first-call costs, the rayon pool) for both.
    for _ in range(3):
        python_call()
        rust_call()
    python_s, rust_s = [], []
    for i in range(calls):
        if i % 2 == 0:
            python_s.append(python_call())
            rust_s.append(rust_call())
        else:
            rust_s.append(rust_call())
            python_s.append(python_call())
    p, q = np.array(python_s), np.array(rust_s)
    gamma = lmisyn.synth(problem, method, nominal=True).gamma
    print(f"{method}: plant {problem.name} (n = 4), nominal, {calls} calls each; gamma = {gamma:.9g}")
    for j, clock in ((0, "wall"), (1, "cpu ")):
        a, b = p[:, j], q[:, j]
        print(
            f"  {clock}  python lmisyn.synth     total {a.sum():8.3f} s, median {1e3 * np.median(a):8.4f} ms/call\n"
            f"        rust lmisyn::synthesize total {b.sum():8.3f} s, median {1e3 * np.median(b):8.4f} ms/call\n"
            f"        ratio python / rust: total {a.sum() / b.sum():.4f}, median {np.median(a) / np.median(b):.4f}"
        )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--calls", type=int, default=1000)
    ap.add_argument("--methods", default="h2,hinf", help="comma-separated: h2, hinf")
    ap.add_argument("--plant", default=str(REPO / "problems" / "compleib" / "REA1.toml"))
    args = ap.parse_args()
    methods = [m.strip() for m in args.methods.split(",") if m.strip()]
    for m in methods:
        if m not in ("h2", "hinf"):
            ap.error(f"--methods: expected h2 and/or hinf, found {m!r}")
    problem = lmisyn.load(args.plant)
    assert problem.plant.nominal.n_states == 4, "the bench is specified on a 4-state plant"
    for m in methods:
        bench(problem, m, args.calls)


if __name__ == "__main__":
    main()
