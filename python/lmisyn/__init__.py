"""lmisyn: robust state-feedback H2 / H-infinity synthesis with LMIs, from Python.

The package is a thin binding of the lmisyn Rust library (``lmisyn._lmisyn``, built with PyO3):
every design, norm and simulation is computed by the library — the same code the ``lmisyn``
command runs — and each result object here is the command's ``--json`` object
(``docs/contracts.md``) with typed, NumPy-valued attributes. State feedback is ``u = -K x``.

>>> import lmisyn
>>> problem = lmisyn.load("problems/twip_paper.toml")            # doctest: +SKIP
>>> result = lmisyn.synth(problem, method="hinf")                 # robust over the box
>>> result.K, result.gamma, result.verified.hinf_norms            # doctest: +SKIP

Errors: bad input raises ``ValueError`` naming the field (``TypeError`` for an argument of the
wrong type); ``synth`` raises :class:`Infeasible` when no controller exists at the asked level and
:class:`NumericalFailure` when no verified gain was found (solver failure or time budget), each
carrying the result as ``.result`` (pass ``check=False`` to get the result with its ``status``
instead); ``riccati`` raises them likewise. All are subclasses of :class:`LmisynError` except the
``ValueError``/``TypeError``. The solver runs without the GIL; Ctrl-C stops a synthesis or a
verification within one SDP solve and raises ``KeyboardInterrupt``.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any, Dict, List, Mapping, Optional, Sequence, Union

import numpy as np

from . import _lmisyn
from ._lmisyn import (
    DEFAULT_BACKOFF,
    DEFAULT_MARGIN,
    DEFAULT_RTOL,
    Infeasible,
    LmisynError,
    NumericalFailure,
    Parameter,
    Plant,
    Problem,
    UncertainPlant,
    load,
    loads,
)

__all__ = [
    "Plant",
    "Parameter",
    "UncertainPlant",
    "Problem",
    "load",
    "loads",
    "from_statespace",
    "synth",
    "riccati",
    "compare",
    "analyze",
    "verify",
    "SynthResult",
    "Verified",
    "ClosedLoop",
    "Note",
    "SolverStats",
    "RiccatiResult",
    "Comparison",
    "Analysis",
    "VerifyReport",
    "LmisynError",
    "Infeasible",
    "NumericalFailure",
    "DEFAULT_RTOL",
    "DEFAULT_BACKOFF",
    "DEFAULT_MARGIN",
]

__version__ = "0.1.0"

AnyPlant = Union[Plant, UncertainPlant, Problem]


# ---------------------------------------------------------------------------------------------
# JSON -> NumPy helpers (no numerics: the values are the library's)


def _matrix(rows: Optional[Sequence[Sequence[float]]]) -> Optional[np.ndarray]:
    if rows is None:
        return None
    return np.array(rows, dtype=float).reshape(len(rows), -1)


def _complex(pairs: Sequence[Sequence[float]]) -> np.ndarray:
    return np.array([complex(re, im) for re, im in pairs], dtype=complex)


def _norm(value: Optional[float], reason: Optional[str]) -> float:
    """A norm from the JSON: the number, ``inf`` for an infinite one (unstable, marginal,
    feedthrough), ``nan`` when it could not be computed."""
    if value is not None:
        return float(value)
    return math.nan if reason == "numerical_failure" else math.inf


def _float(value: Any) -> float:
    if value is None:
        return math.nan
    if value == "infinity":
        return math.inf
    return float(value)


def _design_plant(plant: AnyPlant) -> UncertainPlant:
    if isinstance(plant, Problem):
        return plant.plant
    if isinstance(plant, Plant):
        return UncertainPlant(plant)
    return plant


class _lazy:
    """A read-only attribute computed on first access and then kept in the instance's
    ``__dict__`` (later reads are plain attribute reads). Lighter than
    ``functools.cached_property``, whose lock (Python 3.11) costs more than the fields it
    guards here."""

    def __init__(self, func: Any):
        self.func = func
        self.name = func.__name__
        self.__doc__ = func.__doc__

    def __set_name__(self, owner: type, name: str) -> None:
        self.name = name

    def __get__(self, obj: Any, cls: Optional[type] = None) -> Any:
        if obj is None:
            return self
        value = self.func(obj)
        obj.__dict__[self.name] = value
        return value


# ---------------------------------------------------------------------------------------------
# Result types


@dataclass(frozen=True)
class Note:
    """A remark of a synthesis run: ``code`` a stable name of its kind (``docs/contracts.md``),
    ``text`` the sentence the report prints."""

    code: str
    text: str


@dataclass(frozen=True)
class SolverStats:
    """Work done by the solver (the ``stats`` object of ``lmisyn synth --json``)."""

    sdp_solves: int
    iterations: int
    solve_seconds: float
    total_seconds: float
    active_vertices: np.ndarray
    design_points: int
    statuses: Dict[str, int]
    bisection_steps: int
    deadline_hits: int
    blended_levels: int

    @classmethod
    def _from(cls, d: Mapping[str, Any]) -> "SolverStats":
        return cls(
            sdp_solves=d["sdp_solves"],
            iterations=d["iterations"],
            solve_seconds=d["solve_seconds"],
            total_seconds=d["total_seconds"],
            active_vertices=np.array(d["active_vertices"], dtype=np.int64),
            design_points=d["design_points"],
            statuses=dict(d["statuses"]),
            bisection_steps=d["bisection_steps"],
            deadline_hits=d["deadline_hits"],
            blended_levels=d["blended_levels"],
        )


@dataclass(frozen=True)
class ClosedLoop:
    """The closed loop ``(A - B2 K, B1, C1 - D12 K, D11)`` at a list of points of the box, as
    arrays with one entry (row) per point. Norms are ``inf`` where infinite (the reasons say
    why) and ``nan`` where not computed."""

    vertices: np.ndarray
    """Vertex index per point (bit j set: δ_j = hi_j); -1 for the nominal point."""
    deltas: np.ndarray
    """Parameter values δ, points × parameters."""
    eigenvalues: np.ndarray
    """Closed-loop eigenvalues, points × states (complex)."""
    max_real_eig: np.ndarray
    """Largest real part of the eigenvalues per point."""
    stability: List[str]
    """``stable`` | ``marginal`` | ``unstable`` per point."""
    h2_norm: np.ndarray
    """‖T_zw‖₂ per point."""
    h2_norm_reason: List[Optional[str]]
    hinf_norm: np.ndarray
    """‖T_zw‖∞ per point (the attained lower bound of the Hamiltonian iteration)."""
    hinf_norm_reason: List[Optional[str]]
    hinf_upper_bound: np.ndarray
    """Certified upper bound on ‖T_zw‖∞ per point."""
    hinf_peak_frequency: np.ndarray
    """Frequency of the H∞ peak per point (rad/s; ``inf`` when at ω → ∞)."""

    @classmethod
    def _from(cls, points: Sequence[Mapping[str, Any]], n_parameters: int) -> "ClosedLoop":
        return cls(
            vertices=np.array(
                [-1 if p["vertex"] is None else p["vertex"] for p in points], dtype=np.int64
            ),
            deltas=np.array([p["delta"] for p in points], dtype=float).reshape(
                len(points), n_parameters
            ),
            eigenvalues=np.array([_complex(p["eigenvalues"]) for p in points]),
            max_real_eig=np.array([_float(p["max_real_eig"]) for p in points]),
            stability=[p["stability"] for p in points],
            h2_norm=np.array([_norm(p["h2_norm"], p["h2_norm_reason"]) for p in points]),
            h2_norm_reason=[p["h2_norm_reason"] for p in points],
            hinf_norm=np.array([_norm(p["hinf_norm"], p["hinf_norm_reason"]) for p in points]),
            hinf_norm_reason=[p["hinf_norm_reason"] for p in points],
            hinf_upper_bound=np.array([_float(p["hinf_upper_bound"]) for p in points]),
            hinf_peak_frequency=np.array([_float(p["hinf_peak_frequency"]) for p in points]),
        )


class Verified:
    """The a-posteriori verification of a synthesised gain by the analysis code, at the nominal
    point and (robust designs) every vertex of the box.

    The worst-case figures are the library's (``verified`` in ``lmisyn synth --json``). The
    per-point arrays (:attr:`points`, :attr:`eigenvalues`, :attr:`hinf_norms`, ...) are the same
    analysis at each point, computed by the library on first access.
    """

    def __init__(self, d: Mapping[str, Any], plant: UncertainPlant, K: np.ndarray):
        self._d = dict(d)
        self._plant = plant
        self._K = K
        self.points_checked: int = d["points_checked"]
        self.all_stable: bool = d["all_stable"]
        self.max_real_eig: float = _float(d["max_real_eig"])
        self.max_real_eig_at: str = d["max_real_eig_at"]
        self.hinf_norm: float = _norm(d["hinf_norm"], None)
        self.hinf_norm_at: str = d["hinf_norm_at"]
        self.h2_norm: float = _norm(d["h2_norm"], None)
        self.h2_norm_at: str = d["h2_norm_at"]
        self.certificate_residual: float = _float(d["certificate_residual"])
        self.gain_norm: float = _float(d["gain_norm"])
        self.x_condition: float = _float(d["x_condition"])
        self.fastest_pole: float = _float(d["fastest_pole"])
        self.fastest_pole_at: str = d["fastest_pole_at"]

    @cached_property
    def points(self) -> ClosedLoop:
        """The closed loop at every checked point: the nominal point first, then the vertices
        in index order."""
        a = analyze(self._plant, self._K)
        points = [a.raw["nominal"]] + list(a.raw["closed_loop"] if self._plant.n_parameters else [])
        return ClosedLoop._from(points, self._plant.n_parameters)

    @property
    def eigenvalues(self) -> np.ndarray:
        """Closed-loop eigenvalues, points × states (see :attr:`points`)."""
        return self.points.eigenvalues

    @property
    def hinf_norms(self) -> np.ndarray:
        """‖T_zw‖∞ per point (see :attr:`points`)."""
        return self.points.hinf_norm

    @property
    def h2_norms(self) -> np.ndarray:
        """‖T_zw‖₂ per point (see :attr:`points`)."""
        return self.points.h2_norm

    @property
    def max_real_eigs(self) -> np.ndarray:
        """Largest closed-loop real part per point (see :attr:`points`)."""
        return self.points.max_real_eig

    def to_dict(self) -> Dict[str, Any]:
        """The ``verified`` object of ``lmisyn synth --json``."""
        return dict(self._d)

    def __repr__(self) -> str:
        return (
            f"Verified(points_checked={self.points_checked}, all_stable={self.all_stable}, "
            f"hinf_norm={self.hinf_norm:.6g}, h2_norm={self.h2_norm:.6g}, "
            f"max_real_eig={self.max_real_eig:.6g})"
        )


class SynthResult:
    """The result of :func:`synth`: the object ``lmisyn synth --json`` prints, with NumPy
    attributes. ``K`` is ``None`` when no verified gain was found (``status`` says why).

    The attributes are read from the library's result when first accessed (and then kept):
    a call that only looks at ``K`` and ``gamma`` converts nothing else."""

    def __init__(self, d: Union[Mapping[str, Any], "_lmisyn.SynthOutput"], plant: AnyPlant):
        if isinstance(d, _lmisyn.SynthOutput):
            self._native: Optional[_lmisyn.SynthOutput] = d
            self.status: str = d.status
        else:
            self._native = None
            self.raw = dict(d)
            self.status = d["status"]
        """``optimal`` | ``feasible`` | ``infeasible`` | ``numerical_failure`` | ``time_limit``."""
        self._plant = plant

    @_lazy
    def raw(self) -> Dict[str, Any]:
        """The ``lmisyn synth --json`` object as parsed JSON."""
        assert self._native is not None
        return json.loads(self._native.to_json())

    @_lazy
    def method(self) -> str:
        return self.raw["method"]

    @_lazy
    def robust(self) -> bool:
        return self._native.robust if self._native is not None else self.raw["robust"]

    @_lazy
    def search(self) -> str:
        return self.raw["search"]

    @_lazy
    def vertex_strategy(self) -> str:
        return self.raw["vertex_strategy"]

    @_lazy
    def lyapunov(self) -> str:
        """``common`` (one Lyapunov matrix: also covers time-varying parameters) or ``vertex``
        (one per vertex: constant parameters only)."""
        return self.raw["lyapunov"]

    @_lazy
    def vertex_lyapunov(self) -> Optional[Dict[str, Any]]:
        """The vertex-dependent design's record (``synth --json`` key ``vertex_lyapunov``):
        the common level it started from, the ε search and the vertices certified; ``None``
        for a ``common`` design."""
        return self.raw.get("vertex_lyapunov")

    @_lazy
    def K(self) -> Optional[np.ndarray]:
        return self._native.K if self._native is not None else _matrix(self.raw["K"])

    @_lazy
    def X(self) -> Optional[np.ndarray]:
        return self._native.X if self._native is not None else _matrix(self.raw["X"])

    @_lazy
    def gamma(self) -> Optional[float]:
        return self._native.gamma if self._native is not None else self.raw["gamma"]

    @_lazy
    def gamma_lower(self) -> Optional[float]:
        return self.raw["gamma_lower"]

    @_lazy
    def gamma_lower_gain_limit(self) -> Optional[float]:
        return self.raw["gamma_lower_gain_limit"]

    @_lazy
    def certified_gap(self) -> Optional[float]:
        return self.raw["certified_gap"]

    @_lazy
    def gamma_certificate(self) -> Optional[float]:
        return self.raw["gamma_certificate"]

    @_lazy
    def gamma_best(self) -> Optional[float]:
        return self.raw["gamma_best"]

    @_lazy
    def backoff(self) -> Optional[float]:
        return self.raw["backoff"]

    @_lazy
    def alpha(self) -> float:
        return self.raw["alpha"]

    @_lazy
    def verified(self) -> Optional[Verified]:
        d = self.raw["verified"]
        if d is None or self.K is None:
            return None
        plant = _design_plant(self._plant)
        design = plant if self.robust else UncertainPlant(plant.nominal)
        return Verified(d, design, self.K)

    @_lazy
    def infeasibility(self) -> Optional[Dict[str, Any]]:
        return self.raw["infeasibility"]

    @_lazy
    def message(self) -> str:
        return self.raw["message"]

    @_lazy
    def notes(self) -> List[Note]:
        return [Note(n["code"], n["text"]) for n in self.raw["notes"]]

    @_lazy
    def stats(self) -> SolverStats:
        return SolverStats._from(self.raw["stats"])

    @property
    def ok(self) -> bool:
        """True when a verified gain was returned (status ``optimal`` or ``feasible``)."""
        return self.status in ("optimal", "feasible")

    def to_dict(self) -> Dict[str, Any]:
        """The object ``lmisyn synth --json`` prints for the same problem and options."""
        return json.loads(json.dumps(self.raw))

    def __repr__(self) -> str:
        gamma = "None" if self.gamma is None else f"{self.gamma:.6g}"
        return f"SynthResult(status={self.status!r}, method={self.method!r}, robust={self.robust}, gamma={gamma})"


@dataclass(frozen=True)
class RiccatiResult:
    """The result of :func:`riccati` (``lmisyn riccati --json``): the Riccati design of the
    nominal plant, verified by the analysis code."""

    objective: str
    status: str
    K: np.ndarray
    P: np.ndarray
    gamma: float
    """H∞: the verified ``(1 + backoff) γ*``; H2: the verified H2 norm."""
    gamma_lower: Optional[float]
    gamma_star: Optional[float]
    """H∞: γ*, the smallest γ found achievable."""
    backoff: Optional[float]
    h2_optimum: Optional[float]
    residual: float
    riccati_solves: int
    closed_loop_eigenvalues: np.ndarray
    verified: Dict[str, Any]
    nominal_only: bool
    raw: Dict[str, Any] = field(repr=False)

    @classmethod
    def _from(cls, d: Mapping[str, Any]) -> "RiccatiResult":
        return cls(
            objective=d["objective"],
            status=d["status"],
            K=_matrix(d["K"]),
            P=_matrix(d["P"]),
            gamma=d["gamma"],
            gamma_lower=d["gamma_lower"],
            gamma_star=d["gamma_star"],
            backoff=d["backoff"],
            h2_optimum=d["h2_optimum"],
            residual=d["residual"],
            riccati_solves=d["riccati_solves"],
            closed_loop_eigenvalues=_complex(d["closed_loop_eigenvalues"]),
            verified=dict(d["verified"]),
            nominal_only=d["nominal_only"],
            raw=dict(d),
        )

    def to_dict(self) -> Dict[str, Any]:
        """The object ``lmisyn riccati --json`` prints."""
        return json.loads(json.dumps(self.raw))


@dataclass(frozen=True)
class Comparison:
    """One method's LMI-versus-Riccati comparison on the nominal plant (an entry of
    ``comparisons`` in ``lmisyn compare --json``)."""

    method: str
    lmi: Optional[SynthResult]
    lmi_error: Optional[str]
    riccati: Optional[RiccatiResult]
    riccati_error: Optional[str]
    gain_difference: Optional[np.ndarray]
    gain_relative_difference: Optional[float]
    gamma_relative_difference: Optional[float]
    gamma_best_relative_difference: Optional[float]
    lmi_closed_loop_eigenvalues: np.ndarray
    lmi_seconds: float
    riccati_seconds: float
    explanation: str
    raw: Dict[str, Any] = field(repr=False)

    def to_dict(self) -> Dict[str, Any]:
        return json.loads(json.dumps(self.raw))


@dataclass(frozen=True)
class Analysis:
    """The result of :func:`analyze` (``lmisyn analyze --json``): open-loop facts of the
    nominal plant and, with a gain, the closed loop at the nominal point and every vertex."""

    n_states: int
    n_inputs: int
    n_disturbances: int
    n_outputs: int
    parameters: List[str]
    vertex_count: int
    open_loop_eigenvalues: np.ndarray
    open_loop_max_real_eig: float
    open_loop_stability: str
    stabilizability: Dict[str, Any]
    K: Optional[np.ndarray]
    nominal: Optional[ClosedLoop]
    """With a gain: the nominal point (one entry)."""
    closed_loop: Optional[ClosedLoop]
    """With a gain: every vertex, in index order (the nominal point alone for a certain plant)."""
    worst: Optional[Dict[str, Any]]
    """With a gain: the worst vertex for each criterion (``max_real_eig``, ``h2_norm``,
    ``hinf_norm``)."""
    raw: Dict[str, Any] = field(repr=False)

    def to_dict(self) -> Dict[str, Any]:
        return json.loads(json.dumps(self.raw))


@dataclass(frozen=True)
class VerifyReport:
    """The result of :func:`verify` (``lmisyn verify --json``): simulations at the nominal
    point, every vertex and seeded samples of the box, judged against the specs."""

    passed_all: bool
    """Every run met every spec (the JSON's ``pass``; the command exits 0)."""
    runs: int
    passed: int
    failed: int
    diverged: int
    vertices: int
    samples: int
    seed: int
    model: str
    violations: Dict[str, int]
    worst: Dict[str, Any]
    nominal: Dict[str, Any]
    failed_runs: List[Dict[str, Any]]
    spec: Dict[str, Any]
    raw: Dict[str, Any] = field(repr=False)

    def to_dict(self) -> Dict[str, Any]:
        return json.loads(json.dumps(self.raw))


# ---------------------------------------------------------------------------------------------
# Functions


def from_statespace(sys: Any, ncon: int) -> Plant:
    """A :class:`Plant` from a python-control ``StateSpace`` (continuous time) whose last
    ``ncon`` inputs are the controls ``u`` and the others the disturbances ``w``, and whose
    outputs are the performance outputs ``z`` (state feedback: every state is measured).

    ``A = sys.A``, ``[B1 B2] = sys.B``, ``C1 = sys.C``, ``[D11 D12] = sys.D``.
    """
    for attr in ("A", "B", "C", "D"):
        if not hasattr(sys, attr):
            raise TypeError(
                f"sys: expected a control.StateSpace (with A, B, C, D), found {type(sys).__name__}"
            )
    dt = getattr(sys, "dt", 0)
    if dt not in (0, None):
        raise ValueError(f"sys.dt: expected a continuous-time system (dt = 0), found dt = {dt}")
    B = np.atleast_2d(np.asarray(sys.B, dtype=float))
    D = np.atleast_2d(np.asarray(sys.D, dtype=float))
    m = B.shape[1]
    if isinstance(ncon, bool) or not isinstance(ncon, (int, np.integer)) or not 0 < ncon < m:
        raise ValueError(
            f"ncon: expected an integer with 0 < ncon < {m} (the system's inputs; at least one "
            f"disturbance input must remain), found {ncon!r}"
        )
    nw = m - ncon
    return Plant(
        sys.A,
        B[:, :nw],
        B[:, nw:],
        sys.C,
        D[:, nw:],
        D11=D[:, :nw],
    )


def synth(
    plant: AnyPlant,
    method: str = "hinf",
    nominal: bool = False,
    *,
    rtol: float = DEFAULT_RTOL,
    backoff: float = DEFAULT_BACKOFF,
    search: str = "bisect",
    vertices: str = "active",
    alpha: float = 0.0,
    max_gain: Optional[float] = None,
    margin: float = DEFAULT_MARGIN,
    lqr_lmi: bool = True,
    time_limit: Optional[float] = None,
    lyapunov: str = "common",
    check: bool = True,
) -> SynthResult:
    """LMI state-feedback synthesis, as ``lmisyn synth PROBLEM --method METHOD [--nominal]``.

    Designs ``u = -K x`` minimising the H∞ (``method="hinf"``, bisection on γ) or H2
    (``"h2"``) norm of ``w -> z``, robust over every vertex of the box with a common Lyapunov
    matrix unless ``nominal=True``, and verifies the gain a posteriori at every design point.
    The keyword options are the command's flags (``rtol``, ``backoff``, ``search``
    (``bisect`` | ``direct`` | ``dual``), ``vertices`` (``active`` | ``all``), ``alpha`` (decay
    rate), ``max_gain`` (with ``search="dual"``), ``margin``, ``lqr_lmi=False`` for
    ``--no-lqr-lmi``, ``time_limit`` in seconds, ``lyapunov`` (``common`` | ``vertex``: one
    Lyapunov matrix per vertex, never a worse level than ``common``, valid for constant
    parameters only)).

    Returns a :class:`SynthResult`. With ``check=True`` (default) a run without a verified gain
    raises :class:`Infeasible` (status ``infeasible``) or :class:`NumericalFailure` (status
    ``numerical_failure`` or ``time_limit``), the result attached as ``.result``; with
    ``check=False`` the result is returned and ``result.status`` tells. Bad options or a plant
    the method cannot serve (e.g. H2 with ``D11 != 0``) raise ``ValueError``.
    """
    # Positional: the native signature's order (python/src/lib.rs).
    native = _lmisyn.synth(
        plant, method, nominal, search, rtol, backoff, vertices, alpha, max_gain, margin,
        lqr_lmi, time_limit, lyapunov,
    )
    result = SynthResult(native, plant)
    if check and not result.ok:
        error_type = Infeasible if result.status == "infeasible" else NumericalFailure
        error = error_type(f"{result.status}: {result.message}")
        error.result = result  # type: ignore[attr-defined]
        raise error
    return result


def riccati(plant: AnyPlant, method: str = "h2", backoff: Optional[float] = None) -> RiccatiResult:
    """The Riccati design of the nominal plant, as ``lmisyn riccati PROBLEM --method METHOD``:
    LQR (``"h2"``) or the H∞ central gain at ``(1 + backoff) γ*`` (``"hinf"``; default back-off
    1e-3), verified by the analysis code. Raises ``ValueError`` for a plant outside the Riccati
    route's assumptions (e.g. ``D12`` without full column rank), :class:`Infeasible` when
    ``(A, B2)`` is not stabilisable, :class:`NumericalFailure` when the solve or its
    verification fails."""
    return RiccatiResult._from(json.loads(_lmisyn.riccati(plant, method=method, backoff=backoff)))


def _comparison(d: Mapping[str, Any], plant: UncertainPlant) -> Comparison:
    return Comparison(
        method=d["method"],
        lmi=None if d["lmi"] is None else SynthResult(d["lmi"], plant),
        lmi_error=d["lmi_error"],
        riccati=None
        if d["riccati"] is None
        else RiccatiResult._from({**d["riccati"], "nominal_only": plant.n_parameters > 0}),
        riccati_error=d["riccati_error"],
        gain_difference=_matrix(d["gain_difference"]),
        gain_relative_difference=d["gain_relative_difference"],
        gamma_relative_difference=d["gamma_relative_difference"],
        gamma_best_relative_difference=d["gamma_best_relative_difference"],
        lmi_closed_loop_eigenvalues=_complex(d["lmi_closed_loop_eigenvalues"]),
        lmi_seconds=d["lmi_seconds"],
        riccati_seconds=d["riccati_seconds"],
        explanation=d["explanation"],
        raw=dict(d),
    )


def compare(
    plant: AnyPlant, method: str = "both", backoff: float = DEFAULT_BACKOFF
) -> List[Comparison]:
    """LMI and Riccati designs side by side on the nominal plant, as ``lmisyn compare PROBLEM
    --method METHOD``: one :class:`Comparison` per method (``"h2"``, ``"hinf"`` or ``"both"``,
    in that order). A design that does not apply is reported in ``lmi_error`` /
    ``riccati_error``, not raised."""
    up = _design_plant(plant)
    return [_comparison(d, up) for d in json.loads(_lmisyn.compare(plant, method, backoff))]


def analyze(plant: AnyPlant, K: Optional[Any] = None) -> Analysis:
    """As ``lmisyn analyze PROBLEM [--gain K.csv]``: nominal open-loop eigenvalues and PBH
    stabilisability; with a gain ``K`` (``u = -K x``, inputs × states) also the closed-loop
    eigenvalues, H2 and H∞ norms at the nominal point and every vertex, and the worst vertex
    for each. A ``K`` of the wrong shape or with non-finite entries raises ``ValueError``."""
    d = json.loads(_lmisyn.analyze(plant, K))
    p = len(d["parameters"])
    has_gain = "gain" in d
    return Analysis(
        n_states=d["n_states"],
        n_inputs=d["n_inputs"],
        n_disturbances=d["n_disturbances"],
        n_outputs=d["n_outputs"],
        parameters=list(d["parameters"]),
        vertex_count=d["vertex_count"],
        open_loop_eigenvalues=_complex(d["open_loop_eigenvalues"]),
        open_loop_max_real_eig=_float(d["open_loop_max_real_eig"]),
        open_loop_stability=d["open_loop_stability"],
        stabilizability=d["stabilizability"],
        K=_matrix(d["gain"]) if has_gain else None,
        nominal=ClosedLoop._from([d["nominal"]], p) if has_gain else None,
        closed_loop=ClosedLoop._from(d["closed_loop"], p) if has_gain else None,
        worst=d.get("worst"),
        raw=d,
    )


def verify(
    plant: AnyPlant,
    K: Any,
    samples: int = 100,
    *,
    seed: int = 0,
    model: str = "linear",
    specs: Optional[Mapping[str, Any]] = None,
) -> VerifyReport:
    """As ``lmisyn verify PROBLEM --gain K.csv --samples N``: simulates the closed loop at the
    nominal point, every vertex and ``samples`` seeded uniform samples of the box (linear, or
    ``model="nonlinear"`` for a ``[twip]`` problem) and judges each run against the problem's
    ``[specs]``; ``specs`` (the keys of that section, ``docs/contracts.md``) replaces them, and
    is required for a generic plant built in code. Bad input raises ``ValueError``."""
    if isinstance(samples, bool) or not isinstance(samples, (int, np.integer)) or samples < 0:
        raise ValueError(f"samples: expected a non-negative integer, found {samples!r}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed: expected a non-negative integer, found {seed!r}")
    specs_json = None if specs is None else json.dumps(dict(specs))
    d = json.loads(
        _lmisyn.verify(plant, K, samples=int(samples), seed=int(seed), model=model, specs_json=specs_json)
    )
    return VerifyReport(
        passed_all=d["pass"],
        runs=d["runs"],
        passed=d["passed"],
        failed=d["failed"],
        diverged=d["diverged"],
        vertices=d["vertices"],
        samples=d["samples"],
        seed=d["seed"],
        model=d["model"],
        violations=dict(d["violations"]),
        worst=d["worst"],
        nominal=d["nominal"],
        failed_runs=list(d["failed_runs"]),
        spec=d["spec"],
        raw=d,
    )
