#!/usr/bin/env python3
"""High-precision reference for the state-feedback H-infinity optimum gamma* (mpmath, 50 digits).

Independent of both lmisyn and SciPy's CARE solver. For a plant
    xdot = A x + B1 w + B2 u,   z = C1 x + D12 u   (D11 = 0, D12 full column rank)
gamma* is the infimum of gamma > 0 for which the game Riccati equation
    A'P + PA + C1'C1 - (P B2 + S) R^-1 (B2'P + S') + gamma^-2 P B1 B1' P = 0,
    S = C1'D12,  R = D12'D12,
has a stabilising solution P >= 0.

Method
------
All arithmetic is mpmath at mp.dps = 50 (about 166 bits). The plant matrices are the IEEE doubles
that tomllib reads from the TOML file, converted exactly (the same numbers lmisyn and SciPy see);
`--decimal` instead uses the decimal strings of the file, rounded to 50 digits.

A gamma is tested on the Hamiltonian
    H = [[At, G], [-Qt, -At']],  At = A - B2 R^-1 S',  Qt = C1'C1 - S R^-1 S',
                                 G  = gamma^-2 B1 B1' - B2 R^-1 B2',
after the exact-in-theory similarity diag(I, a I) (a = sqrt(||G||/||Qt||), or ||G||/||At|| when
Qt = 0), which equalises the off-diagonal blocks so that ||H_a|| is not dominated by gamma^-2 B1B1'
for small gamma; eigenvalues are unchanged and P = P_a / a.
  1. mp.eig(H_a): gamma fails ("imag") unless every eigenvalue has |Re| > TOL_IMAG * ||H_a||_F and
     exactly n of them have Re < 0. TOL_IMAG = 1e-20: a backward-stable eigensolver at 50 digits
     makes errors ~1e-50 ||H|| on simple eigenvalues and, at worst, ~sqrt(1e-50) = 1e-25 ||H|| on
     the double (Jordan) eigenvalue that forms when a +-lambda pair meets on the imaginary axis, so
     genuine axis eigenvalues are always caught; conversely, since |Re lambda| grows like
     c sqrt(|gamma - gamma_cross|) there, the threshold moves the crossing by only
     ~(1e-20/c)^2 relative, far below the 1e-12 bisection tolerance.
  2. The stable invariant subspace [U1; U2] is spanned by the n stable eigenvectors (complex pairs
     give a real P). Fails ("U1sing") if cond_1(U1) > 1e40, i.e. P = U2 U1^-1 does not exist to
     10 digits.
  3. P is checked to be real and symmetric (imag and skew parts < 1e-20 ||P||) and to satisfy the
     Riccati equation to relative residual 1e-20 (a violation is a numerical failure, "numerics",
     and is reported, never silently treated as infeasible).
  4. P >= 0: fails ("Pindef") if lambda_min(P) < -1e-20 max(||P||_F, ||C1'C1||_F/||A||_F) (the
     second term is the natural scale of P, needed when P = 0 exactly). Since the stabilising
     solution P(gamma) is nonincreasing in gamma and equals the LQR solution (>= 0) at gamma = inf,
     P can only become indefinite by passing through infinity (U1 singular), so this check never
     decides on a marginal eigenvalue: lambda_min(P) is either a genuine 0 (unobservable modes) or
     hugely negative.
The test is monotone in gamma (feasible for every gamma > gamma*). A double-precision pre-stage
(numpy eig of the same Hamiltonian; only a guide) locates gamma* to ~1e-7; the bracket ends are
then re-established with the mp test (widening until lo fails and hi passes) and bisected in mp to
(hi - lo) <= RTOL * hi, RTOL = 1e-12. gamma* lies in [lo, hi]; it is reported as hi.

Reported for each plant: gamma*, the bracket, at both ends the smallest |Re lambda(H)| / ||H_a||,
lambda_min(P), ||P||, cond(U1), and which condition fails at lo ("loses_first": "imag" = H gets
imaginary-axis eigenvalues while P is still finite, "Pindef" = P blows up and turns indefinite
while H still has no axis eigenvalues).

Cross-check (--check): at gamma_c = gamma*(1 + 1e-7) form the central gain K = -R^-1(B2'P + S')
and compute ||T_zw||_inf of (A + B2 K, B1, C1 + D12 K) by a numpy log-frequency sweep followed by a
golden-section refinement of the best peaks in mpmath; it must satisfy gamma* <= ||T||_inf < gamma_c
(a value below lo would refute lo, a value >= gamma_c would refute the test).

Special case: if Qt = 0 and At is Hurwitz, P = 0 is a stabilising solution for every gamma > 0, so
gamma* = 0 exactly (u = -R^-1 S' x makes z = 0); the script still runs the mp test at a range of
small gammas down to --floor and reports bracket [0, floor].

Usage
-----
  python3 tools/hinf_gamma_highprec.py [--dps 50] [--rtol 1e-12] [--check] [--decimal]
        [--csv tests/data/compleib_hinf_highprec.csv] problems/compleib/NN6.toml ...
The CSV (name,n,gamma_star,bracket_lo,bracket_hi,loses_first,digits) gets one row per plant,
replacing an existing row of the same name (digits = floor(-log10((hi - lo)/hi))). A
human-readable report goes to stdout (-v: every mp test).
Needs mpmath and numpy; mpmath is several times faster with gmpy2 installed. Run time with gmpy2,
one core: 1-25 s per plant for n <= 10 (27 mp tests each); LAH (n = 48, a 96x96 mp.eig of ~70 s
per test) 36 min. --dps 80 and --decimal reproduce the same brackets on the small plants.
"""
import argparse, math, os, sys, time, tomllib
from decimal import Decimal

import mpmath
from mpmath import mp
import numpy as np

TOL_IMAG = None  # set in main from dps
TOL_REL = None
COND_MAX = None


# ----------------------------------------------------------------------------- plant

def load(path, decimal=False):
    with open(path, "rb") as f:
        if decimal:
            d = tomllib.load(f, parse_float=str)["plant"]
        else:
            d = tomllib.load(f)["plant"]
    m = {}
    for k, v in d.items():
        m[k] = mp.matrix([[mp.mpf(x) for x in row] for row in v])
    return m


def fro(M):
    return mp.mnorm(M, "f")


def T(M):
    return M.T


class Plant:
    def __init__(self, p):
        self.A, self.B1, self.B2, self.C1, self.D12 = (p[k] for k in ("A", "B1", "B2", "C1", "D12"))
        if "D11" in p and fro(p["D11"]) != 0:
            raise ValueError("D11 != 0 not supported")
        self.n = self.A.rows
        self.R = T(self.D12) * self.D12
        self.Ri = mp.inverse(self.R)
        self.S = T(self.C1) * self.D12
        self.At = self.A - self.B2 * self.Ri * T(self.S)
        self.Qt = T(self.C1) * self.C1 - self.S * self.Ri * T(self.S)
        self.Qt = (self.Qt + T(self.Qt)) / 2
        self.BB1 = self.B1 * T(self.B1)
        self.BRB2 = self.B2 * self.Ri * T(self.B2)
        self.Pscale = fro(T(self.C1) * self.C1) / fro(self.A)

    def G(self, gamma):
        return self.BB1 / gamma**2 - self.BRB2


# ----------------------------------------------------------------------------- mp test

def hamiltonian(pl, gamma):
    n = pl.n
    G = pl.G(gamma)
    nG, nQ, nA = fro(G), fro(pl.Qt), fro(pl.At)
    if nQ > 0 and nG > 0:
        a = mp.sqrt(nG / nQ)
    elif nG > 0:
        a = nG / nA
    else:
        a = mp.mpf(1)
    H = mp.matrix(2 * n, 2 * n)
    for i in range(n):
        for j in range(n):
            H[i, j] = pl.At[i, j]
            H[i, n + j] = G[i, j] / a
            H[n + i, j] = -a * pl.Qt[i, j]
            H[n + i, n + j] = -pl.At[j, i]
    return H, a, G


def test(pl, gamma, full=False):
    """mp test of one gamma. Returns a dict with ok and diagnostics."""
    n = pl.n
    gamma = mp.mpf(gamma)
    H, a, G = hamiltonian(pl, gamma)
    nH = fro(H)
    E, ER = mp.eig(H)
    re = [mp.re(e) for e in E]
    minre = min(abs(r) for r in re) / nH
    nstab = sum(1 for r in re if r < 0)
    out = dict(gamma=gamma, minre=minre, nstab=nstab, minP=None, normP=None, condU1=None,
               resid=None, reason=None, ok=False)
    if minre <= TOL_IMAG or nstab != n:
        out["reason"] = "imag"
        return out
    idx = [k for k in range(2 * n) if re[k] < 0]
    U1 = mp.matrix(n, n)
    U2 = mp.matrix(n, n)
    for c, k in enumerate(idx):
        col = ER[:, k]
        s = mp.sqrt(sum(abs(col[i]) ** 2 for i in range(2 * n)))
        for i in range(n):
            U1[i, c] = col[i] / s
            U2[i, c] = col[n + i] / s
    try:
        U1i = mp.inverse(U1)
        cond = mp.mnorm(U1, 1) * mp.mnorm(U1i, 1)
    except ZeroDivisionError:
        cond = mp.inf
    out["condU1"] = cond
    if not (cond < COND_MAX):
        out["reason"] = "U1sing"
        return out
    Pc = U2 * U1i / a
    P = mp.matrix(n, n)
    imag = mp.mpf(0)
    for i in range(n):
        for j in range(n):
            P[i, j] = mp.re(Pc[i, j])
            imag = max(imag, abs(mp.im(Pc[i, j])))
    nP = fro(P)
    skew = fro(P - T(P))
    P = (P + T(P)) / 2
    Res = T(pl.At) * P + P * pl.At + pl.Qt + P * G * P
    rscale = 2 * fro(pl.At) * nP + fro(pl.Qt) + fro(G) * nP**2
    resid = fro(Res) / rscale if rscale > 0 else mp.mpf(0)
    out["resid"] = resid
    out["normP"] = nP
    pscale = max(nP, pl.Pscale)
    if imag > TOL_REL * pscale or skew > TOL_REL * pscale or resid > TOL_REL:
        out["reason"] = "numerics"
        out["P"] = P
        return out
    ev = mp.eigsy(P, eigvals_only=True)
    minP = min(ev)
    out["minP"] = minP
    out["P"] = P
    if minP < -TOL_REL * pscale:
        out["reason"] = "Pindef"
        return out
    if full:
        # closed loop of the game (At + G P) must be Hurwitz: its eigenvalues are the stable ones of H
        Ecl = mp.eig(pl.At + G * P, left=False, right=False)
        out["maxre_game_cl"] = max(mp.re(e) for e in Ecl)
    out["ok"] = True
    return out


# ----------------------------------------------------------------------------- double pre-stage

def np_test(pn, gamma):
    A, B1, B2, C1, D12 = pn
    n = A.shape[0]
    R = D12.T @ D12
    S = C1.T @ D12
    At = A - B2 @ np.linalg.solve(R, S.T)
    Qt = C1.T @ C1 - S @ np.linalg.solve(R, S.T)
    G = B1 @ B1.T / gamma**2 - B2 @ np.linalg.solve(R, B2.T)
    nG, nQ, nA = (np.linalg.norm(X) for X in (G, Qt, At))
    a = math.sqrt(nG / nQ) if nQ > 0 and nG > 0 else (nG / nA if nG > 0 else 1.0)
    H = np.block([[At, G / a], [-a * Qt, -At.T]])
    try:
        E, V = np.linalg.eig(H)
    except np.linalg.LinAlgError:
        return False
    if np.min(np.abs(E.real)) <= 1e-9 * np.linalg.norm(H) or np.sum(E.real < 0) != n:
        return False
    U = V[:, E.real < 0]
    U1, U2 = U[:n], U[n:]
    if np.linalg.cond(U1) > 1e13:
        return False
    P = np.real(U2 @ np.linalg.inv(U1)) / a
    P = (P + P.T) / 2
    return np.min(np.linalg.eigvalsh(P)) >= -1e-9 * max(np.linalg.norm(P), 1e-300)


def np_bracket(pn, floor):
    g = 1.0
    if np_test(pn, g):
        while np_test(pn, g / 2):
            g /= 2
            if g < floor:
                return None
        lo, hi = g / 2, g
    else:
        while not np_test(pn, g):
            g *= 2
            if g > 1e15:
                raise RuntimeError("no feasible gamma up to 1e15 (double pre-stage)")
        lo, hi = g / 2, g
    while hi - lo > 1e-7 * hi:
        mid = 0.5 * (lo + hi)
        if np_test(pn, mid):
            hi = mid
        else:
            lo = mid
    return hi


# ----------------------------------------------------------------------------- H-inf norm check

def sigma_max_mp(Acl, B, C, w):
    n = Acl.rows
    M = mp.matrix(n, n)
    for i in range(n):
        for j in range(n):
            M[i, j] = -Acl[i, j]
        M[i, i] += mp.mpc(0, w)
    X = mp.matrix(n, B.cols)  # (jwI - A)^-1 B, column by column (the LU of M is cached)
    for j in range(B.cols):
        x = mp.lu_solve(M, B[:, j])
        for i in range(n):
            X[i, j] = x[i]
    Tm = C * X
    if Tm.rows >= Tm.cols:
        Gm = Tm.H * Tm
    else:
        Gm = Tm * Tm.H
    ev = mp.eighe(Gm, eigvals_only=True)
    return mp.sqrt(max(mp.re(e) for e in ev))


def hinf_norm(Acl, B, C):
    An = np.array(Acl.tolist(), dtype=float)
    Bn = np.array(B.tolist(), dtype=float)
    Cn = np.array(C.tolist(), dtype=float)
    ev = np.linalg.eigvals(An)
    mags = np.abs(ev)
    wlo = max(np.min(mags[mags > 0]) if np.any(mags > 0) else 1.0, 1e-300) * 1e-5
    whi = np.max(mags) * 1e5
    ws = np.logspace(math.log10(wlo), math.log10(whi), int(60 * math.log10(whi / wlo)) + 1)
    n = An.shape[0]
    vals = []
    for w in ws:
        Tm = Cn @ np.linalg.solve(1j * w * np.eye(n) - An, Bn)
        vals.append(np.linalg.norm(Tm, 2))
    vals = np.array(vals)
    # candidate peaks: interior local maxima, top 3
    cand = [k for k in range(1, len(ws) - 1) if vals[k] >= vals[k - 1] and vals[k] >= vals[k + 1]]
    cand = sorted(cand, key=lambda k: -vals[k])[:3]
    best = sigma_max_mp(Acl, B, C, mp.mpf(0))
    bestw = mp.mpf(0)
    invphi = (mp.sqrt(5) - 1) / 2
    for k in cand:
        a_, b_ = mp.log(ws[k - 1]), mp.log(ws[k + 1])
        f = lambda lw: sigma_max_mp(Acl, B, C, mp.exp(lw))
        c_ = b_ - invphi * (b_ - a_)
        d_ = a_ + invphi * (b_ - a_)
        fc, fd = f(c_), f(d_)
        for _ in range(60):
            if fc > fd:
                b_, d_, fd = d_, c_, fc
                c_ = b_ - invphi * (b_ - a_)
                fc = f(c_)
            else:
                a_, c_, fc = c_, d_, fd
                d_ = a_ + invphi * (b_ - a_)
                fd = f(d_)
        v, lw = (fc, c_) if fc > fd else (fd, d_)
        if v > best:
            best, bestw = v, mp.exp(lw)
    return best, bestw


def brl_ok(Acl, B, C, gamma):
    """Bounded-real test in mp: for Hurwitz Acl, ||C (sI - Acl)^-1 B||_inf < gamma iff
    [[Acl, B B'/gamma^2], [-C'C, -Acl']] has no imaginary-axis eigenvalue (same scaling and
    tolerance as the synthesis test). Returns (ok, min|Re|/||H||)."""
    n = Acl.rows
    G = B * T(B) / gamma**2
    Q = T(C) * C
    nG, nQ, nA = fro(G), fro(Q), fro(Acl)
    a = mp.sqrt(nG / nQ) if nQ > 0 and nG > 0 else (nG / nA if nG > 0 else mp.mpf(1))
    H = mp.matrix(2 * n, 2 * n)
    for i in range(n):
        for j in range(n):
            H[i, j] = Acl[i, j]
            H[i, n + j] = G[i, j] / a
            H[n + i, j] = -a * Q[i, j]
            H[n + i, n + j] = -Acl[j, i]
    E = mp.eig(H, left=False, right=False)
    minre = min(abs(mp.re(e)) for e in E) / fro(H)
    return minre > TOL_IMAG, minre


def closed_loop_check(pl, P, gc, lo, hi):
    """Central gain from P at gc; closed-loop stability (mp eig), ||T_zw||_inf (sweep + mp
    refinement) and the bounded-real test at gc. Consistent iff lo <= ||T|| < gc, BRL passes."""
    K = -pl.Ri * (T(pl.B2) * P + T(pl.S))
    Acl = pl.A + pl.B2 * K
    Ccl = pl.C1 + pl.D12 * K
    Ecl = mp.eig(Acl, left=False, right=False)
    mxre = max(mp.re(e) for e in Ecl)
    if fro(Ccl) == 0:
        nrm, wpk = mp.mpf(0), mp.mpf(0)
    else:
        nrm, wpk = hinf_norm(Acl, pl.B1, Ccl)
    brl, brl_re = brl_ok(Acl, pl.B1, Ccl, gc)
    okc = mxre < 0 and brl and (nrm >= lo) and (nrm < gc)
    rel = (nrm - hi) / hi if hi > 0 else nrm
    print(f"  check: central K at gamma_c = {fmt(gc, 20)}: max|K| = {fmt(max(abs(x) for x in K), 6)}, "
          f"max Re eig(A+B2K) = {fmt(mxre, 8)}; ||T_zw||_inf = {fmt(nrm, 20)} at w = {fmt(wpk, 8)} "
          f"((||T|| - gamma*)/gamma* = {fmt(rel, 4)}); bounded-real test at gamma_c: "
          f"{'pass' if brl else 'FAIL'} (min|Re|/||H|| = {fmt(brl_re, 4)}); consistent: {okc}",
          flush=True)
    return nrm, okc


# ----------------------------------------------------------------------------- driver

def fmt(x, d=15):
    if x is None:
        return "-"
    if x == mp.inf:
        return "inf"
    return mp.nstr(x, d)


def describe(r):
    s = (f"gamma={fmt(r['gamma'], 20)} ok={r['ok']} reason={r['reason']} "
         f"min|Re lam(H)|/||H||={fmt(r['minre'], 4)} nstab={r['nstab']} cond(U1)={fmt(r['condU1'], 4)} "
         f"||P||={fmt(r['normP'], 6)} lam_min(P)={fmt(r['minP'], 6)} resid={fmt(r['resid'], 3)}")
    if "maxre_game_cl" in r:
        s += f" maxRe(At+GP)={fmt(r['maxre_game_cl'], 6)}"
    return s


def solve(path, args):
    name = os.path.basename(path).removesuffix(".toml")
    t0 = time.time()
    raw = load(path, args.decimal)
    pl = Plant(raw)
    n = pl.n
    print(f"== {name} (n={n}, dps={mp.dps}, data={'decimal' if args.decimal else 'f64'})", flush=True)
    ntests = [0]

    def mt(g, full=False):
        ntests[0] += 1
        r = test(pl, g, full)
        if args.verbose:
            print("   ", describe(r), flush=True)
        return r

    # special case gamma* = 0
    if fro(pl.Qt) == 0:
        Eat = mp.eig(pl.At, left=False, right=False)
        mx = max(mp.re(e) for e in Eat)
        if mx < 0:
            print(f"  Qt = C1'C1 - S R^-1 S' = 0 exactly; max Re eig(At) = {fmt(mx, 12)}")
            g = mp.mpf(1)
            last = None
            while g >= args.floor:
                r = mt(g, full=True)
                if not r["ok"]:
                    raise RuntimeError("gamma*=0 case but mp test fails at " + fmt(g))
                last = r
                g /= 1000
            print("  gamma* = 0: At Hurwitz and Qt = 0, so P = 0 is stabilising for every gamma > 0")
            print("  smallest tested:", describe(last))
            if args.check:
                closed_loop_check(pl, last["P"], last["gamma"], mp.mpf(0), mp.mpf(0))
            dt = time.time() - t0
            print(f"  tests={ntests[0]} time={dt:.1f}s")
            return dict(name=name, n=n, gamma_star=mp.mpf(0), lo=mp.mpf(0), hi=last["gamma"],
                        loses_first="none(gamma*=0)", digits="exact", time=dt, rlo=None, rhi=last)

    pn = [np.array(raw[k].tolist(), dtype=float) for k in ("A", "B1", "B2", "C1", "D12")]
    g0 = np_bracket(pn, args.floor)
    print(f"  double pre-stage guess: {g0!r}", flush=True)
    g0 = mp.mpf(g0)
    w = mp.mpf("1e-6")
    hi = g0 * (1 + w)
    rhi = mt(hi)
    while not rhi["ok"]:
        w *= 10
        hi = g0 * (1 + w)
        rhi = mt(hi)
    w = mp.mpf("1e-6")
    lo = g0 * (1 - w)
    rlo = mt(lo)
    while rlo["ok"]:
        hi, rhi = lo, rlo
        w *= 10
        lo = g0 * (1 - min(w, mp.mpf("0.9")))
        rlo = mt(lo)
    print(f"  mp bracket established: [{fmt(lo, 20)}, {fmt(hi, 20)}]", flush=True)
    while hi - lo > args.rtol * hi:
        mid = (lo + hi) / 2
        r = mt(mid)
        if r["ok"]:
            hi, rhi = mid, r
        else:
            lo, rlo = mid, r
    rhi = test(pl, hi, full=True)
    assert rhi["ok"] and not rlo["ok"]
    digits = int(math.floor(-math.log10(float((hi - lo) / hi))))
    print("  at lo:", describe(rlo))
    print("  at hi:", describe(rhi))
    res = dict(name=name, n=n, gamma_star=hi, lo=lo, hi=hi, loses_first=rlo["reason"],
               digits=str(digits), rlo=rlo, rhi=rhi)
    # trend a bit further out, to show which quantity degenerates
    for f in ("1e-9", "1e-6"):
        for sgn in (+1, -1):
            g = hi * (1 + sgn * mp.mpf(f))
            ntests[0] += 1
            r = test(pl, g)
            print(f"  at gamma*(1{'+' if sgn > 0 else '-'}{f}):", describe(r))
    if args.check:
        gc = hi * (1 + mp.mpf("1e-7"))
        r = test(pl, gc, full=True)
        assert r["ok"], "test fails at gamma*(1+1e-7)"
        res["check"] = closed_loop_check(pl, r["P"], gc, lo, hi)
    dt = time.time() - t0
    print(f"  gamma* = {fmt(hi, 20)}  bracket [{fmt(lo, 20)}, {fmt(hi, 20)}]  loses first: "
          f"{rlo['reason']}  tests={ntests[0]}  time={dt:.1f}s", flush=True)
    res["time"] = dt
    return res


def sci(x):
    """17 significant digits, scientific notation, from the mp value (no double rounding)."""
    if x == 0:
        return "0"
    return "{:.16e}".format(Decimal(mp.nstr(x, 20, min_fixed=1, max_fixed=0)))


def write_csv(path, rows):
    header = "name,n,gamma_star,bracket_lo,bracket_hi,loses_first,digits"
    old = {}
    if os.path.exists(path):
        with open(path) as f:
            lines = f.read().splitlines()
        for ln in lines[1:]:
            if ln.strip():
                old[ln.split(",")[0]] = ln
    for r in rows:
        old[r["name"]] = ",".join([r["name"], str(r["n"]), sci(r["gamma_star"]), sci(r["lo"]), sci(r["hi"]),
                                   r["loses_first"], r["digits"]])
    with open(path, "w") as f:
        f.write(header + "\n")
        for k in sorted(old):
            f.write(old[k] + "\n")


def main():
    global TOL_IMAG, TOL_REL, COND_MAX
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("plants", nargs="+")
    ap.add_argument("--dps", type=int, default=50)
    ap.add_argument("--rtol", type=float, default=1e-12)
    ap.add_argument("--floor", type=float, default=1e-16)
    ap.add_argument("--check", action="store_true")
    ap.add_argument("--decimal", action="store_true")
    ap.add_argument("--verbose", "-v", action="store_true")
    ap.add_argument("--csv")
    args = ap.parse_args()
    mp.dps = args.dps
    TOL_IMAG = mp.mpf(10) ** (-(args.dps * 2 // 5))   # 1e-20 at 50 digits
    TOL_REL = TOL_IMAG
    COND_MAX = mp.mpf(10) ** (args.dps - 10)          # 1e40 at 50 digits
    args.rtol = mp.mpf(args.rtol)
    args.floor = mp.mpf(args.floor)
    rows = []
    t0 = time.time()
    for p in args.plants:
        rows.append(solve(p, args))
        if args.csv:
            write_csv(args.csv, rows)
    print(f"total time {time.time() - t0:.1f}s")


if __name__ == "__main__":
    main()
