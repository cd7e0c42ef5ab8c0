#!/usr/bin/env python3
"""The robust TWIP controller from Python, beside python-control's LQR.

1. loads the two-wheeled inverted pendulum with its ±5 % box of eight parameters
   (problems/twip_paper.toml, docs/twip_model.md);
2. designs the robust H∞ state feedback u = -K x over all 256 vertices (lmisyn.synth, at the
   paper study's back-off 0.025), verified at every vertex;
3. designs python-control's LQR for the nominal plant with the problem's own weights
   (Q = C1'C1, R = D12'D12: the H2-optimal gain, checked against lmisyn's) and analyses both gains over the box
   (lmisyn.analyze) and by simulation (lmisyn.verify);
4. plots position, yaw, pitch and torques from the paper's initial state, at the nominal point
   and as the envelope over every vertex, for both gains (matplotlib, Agg backend).

    python python/examples/twip.py [--out twip_responses.png] [--samples 100] [--backoff 0.025]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import control  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import lmisyn  # noqa: E402

REPO = Path(__file__).resolve().parents[2]


def responses(plant_matrices, K, x0, t):
    """Closed-loop x(t) and u(t) = -K x(t) from x0 (python-control's initial_response)."""
    A, B2 = plant_matrices
    sys = control.ss(A - B2 @ K, np.zeros((A.shape[0], 1)), np.eye(A.shape[0]), 0)
    x = control.initial_response(sys, T=t, X0=x0).outputs
    return x, -K @ x


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--problem", default=str(REPO / "problems" / "twip_paper.toml"))
    ap.add_argument("--out", default="twip_responses.png")
    ap.add_argument("--samples", type=int, default=100, help="random box samples for lmisyn.verify")
    # The paper study's back-off (src/study/paper.rs): 2.5 % above the best γ buys a smaller
    # gain than the default 1 %.
    ap.add_argument("--backoff", type=float, default=0.025)
    args = ap.parse_args()

    problem = lmisyn.load(args.problem)
    box = problem.plant
    nominal = box.nominal
    print(f"{problem.name}: {nominal.n_states} states, {nominal.n_inputs} inputs, "
          f"{box.n_parameters} parameters ({box.n_vertices} vertices)")

    robust = lmisyn.synth(problem, method="hinf", backoff=args.backoff)  # over every vertex
    print(f"robust H-infinity: status {robust.status}, gamma = {robust.gamma:.4f} over the whole box, "
          f"{robust.stats.sdp_solves} SDPs in {robust.stats.total_seconds:.1f} s")
    print(f"  worst vertex norm {robust.verified.hinf_norms.max():.4f}, "
          f"slowest pole {robust.verified.max_real_eigs.max():.4f}")

    Q, R = nominal.C1.T @ nominal.C1, nominal.D12.T @ nominal.D12
    K_lqr, _, _ = control.lqr(nominal.A, nominal.B2, Q, R, nominal.C1.T @ nominal.D12)
    K_lqr = np.asarray(K_lqr)
    h2 = lmisyn.synth(problem, method="h2", nominal=True)
    print(f"python-control lqr vs lmisyn nominal H2: max |dK| / max |K| = "
          f"{np.abs(K_lqr - h2.K).max() / np.abs(K_lqr).max():.2e}")

    gains = {"robust H∞ (lmisyn)": robust.K, "LQR (python-control)": K_lqr}
    for name, K in gains.items():
        a = lmisyn.analyze(problem, K)
        unstable = int(np.sum(a.closed_loop.max_real_eig >= 0))
        v = lmisyn.verify(problem, K, samples=args.samples)
        print(f"{name}: nominal ‖T‖∞ = {a.nominal.hinf_norm[0]:.4f}, worst over the vertices "
              f"{a.closed_loop.hinf_norm.max():.4f}, unstable vertices {unstable}/{a.vertex_count}; "
              f"simulation: {v.passed}/{v.runs} runs meet the specs, {v.diverged} diverge")

    x0 = np.array(problem.specs["x0"])
    t = np.linspace(0.0, 10.0, 1001)
    rows = [("position x [m]", 0, 1.0), ("yaw ψ [deg]", 2, 180 / np.pi), ("pitch φ [deg]", 4, 180 / np.pi)]
    fig, axes = plt.subplots(len(rows) + 1, 2, figsize=(11, 10), sharex=True)
    vertices = [box.vertex(i)[1] for i in range(box.n_vertices)]
    for col, (name, K) in enumerate(gains.items()):
        runs = [responses((p.A, p.B2), K, x0, t) for p in vertices]
        stable = [r for r, p in zip(runs, vertices) if np.max(np.linalg.eigvals(p.A - p.B2 @ K).real) < 0]
        x_nom, u_nom = responses((nominal.A, nominal.B2), K, x0, t)
        for row, (label, i, scale) in enumerate(rows):
            ax = axes[row, col]
            if stable:
                xs = np.array([r[0][i] for r in stable]) * scale
                ax.fill_between(t, xs.min(axis=0), xs.max(axis=0), color="C0", alpha=0.25,
                                label=f"envelope over {len(stable)} stable vertices")
            ax.plot(t, x_nom[i] * scale, color="C0", label="nominal")
            ax.set_ylabel(label)
            ax.grid(True, alpha=0.3)
        ax = axes[-1, col]
        for j in range(u_nom.shape[0]):
            if stable:
                us = np.array([r[1][j] for r in stable])
                ax.fill_between(t, us.min(axis=0), us.max(axis=0), color=f"C{j}", alpha=0.2)
            ax.plot(t, u_nom[j], color=f"C{j}", label=f"T{j + 1} (nominal; band: vertices)")
        ax.set_ylabel("torque [N m]")
        ax.set_xlabel("t [s]")
        ax.grid(True, alpha=0.3)
        axes[0, col].set_title(f"{name}\n{len(runs) - len(stable)} of {len(runs)} vertices unstable")
        axes[0, col].legend(fontsize=8)
        axes[-1, col].legend(fontsize=8)
    fig.suptitle(f"TWIP ({problem.name}) from x0 = {x0.tolist()}: robust H∞ vs LQR")
    fig.tight_layout()
    fig.savefig(args.out, dpi=110)
    print(f"figure: {Path(args.out).resolve()}")


if __name__ == "__main__":
    main()
