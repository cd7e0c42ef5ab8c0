"""Type stubs of the native module lmisyn._lmisyn (python/src/lib.rs). The public API is
re-exported and documented by lmisyn/__init__.py; the functions here return the commands'
``--json`` objects as JSON text (``synth``: a :class:`SynthOutput`), which that module turns
into result classes."""

from os import PathLike
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

ArrayLike = npt.ArrayLike
Matrix = npt.NDArray[np.float64]

DEFAULT_RTOL: float
DEFAULT_BACKOFF: float
DEFAULT_MARGIN: float

class LmisynError(Exception):
    """Base class of lmisyn's errors other than ValueError / TypeError for bad input."""

class Infeasible(LmisynError):
    """No controller exists at the asked level (exit code 1); ``result`` when there is one."""

    result: Any

class NumericalFailure(LmisynError):
    """No verified answer: solver or verification failure, or the time budget ran out (exit
    code 3); ``result`` when there is one."""

    result: Any

class Plant:
    """``x' = A x + B1 w + B2 u``, ``z = C1 x + D11 w + D12 u`` (continuous time). Matrices are
    real, finite, non-empty 2-D arrays; ``D11`` defaults to zeros. Bad shapes or entries raise
    ValueError naming the matrix."""

    def __init__(
        self,
        A: ArrayLike,
        B1: ArrayLike,
        B2: ArrayLike,
        C1: ArrayLike,
        D12: ArrayLike,
        D11: Optional[ArrayLike] = None,
    ) -> None: ...
    @property
    def A(self) -> Matrix: ...
    @property
    def B1(self) -> Matrix: ...
    @property
    def B2(self) -> Matrix: ...
    @property
    def C1(self) -> Matrix: ...
    @property
    def D11(self) -> Matrix: ...
    @property
    def D12(self) -> Matrix: ...
    @property
    def n_states(self) -> int: ...
    @property
    def n_inputs(self) -> int: ...
    @property
    def n_disturbances(self) -> int: ...
    @property
    def n_outputs(self) -> int: ...

class Parameter:
    """An uncertain real parameter δ ∈ [lo, hi] and its direction matrices (each optional, of
    the shape of the nominal matrix): ``plant(δ) = nominal + δ · direction``."""

    def __init__(
        self,
        name: str,
        lo: float,
        hi: float,
        *,
        A: Optional[ArrayLike] = None,
        B1: Optional[ArrayLike] = None,
        B2: Optional[ArrayLike] = None,
        C1: Optional[ArrayLike] = None,
        D11: Optional[ArrayLike] = None,
        D12: Optional[ArrayLike] = None,
    ) -> None: ...
    @property
    def name(self) -> str: ...
    @property
    def lo(self) -> float: ...
    @property
    def hi(self) -> float: ...
    @property
    def directions(self) -> Dict[str, Matrix]: ...

class UncertainPlant:
    """A plant affine in the parameters of a box; vertex i has δ_j = hi_j where bit j of i is
    set, lo_j otherwise."""

    def __init__(self, plant: Plant, parameters: Sequence[Parameter] = ...) -> None: ...
    @property
    def nominal(self) -> Plant: ...
    @property
    def parameters(self) -> List[Parameter]: ...
    @property
    def n_parameters(self) -> int: ...
    @property
    def n_vertices(self) -> int: ...
    def at(self, delta: Sequence[float]) -> Plant: ...
    def vertex(self, index: int) -> Tuple[List[float], Plant]: ...

class Problem:
    """A problem file (docs/contracts.md): the plant and its box, specs, TWIP model."""

    @property
    def name(self) -> str: ...
    @property
    def description(self) -> Optional[str]: ...
    @property
    def source(self) -> Optional[str]: ...
    @property
    def plant(self) -> UncertainPlant: ...
    @property
    def specs(self) -> Optional[Dict[str, Any]]: ...
    @property
    def is_twip(self) -> bool: ...

AnyPlant = Union[Plant, UncertainPlant, Problem]

def load(path: Union[str, PathLike[str]]) -> Problem: ...
def loads(text: str, name: str = ...) -> Problem: ...
def synth(
    plant: AnyPlant,
    method: str = ...,
    nominal: bool = ...,
    search: str = ...,
    rtol: float = ...,
    backoff: float = ...,
    vertices: str = ...,
    alpha: float = ...,
    max_gain: Optional[float] = ...,
    margin: float = ...,
    lqr_lmi: bool = ...,
    time_limit: Optional[float] = ...,
    lyapunov: str = ...,
) -> SynthOutput: ...

class SynthOutput:
    """The library's result of one ``synth`` call, converted only when read."""

    @property
    def status(self) -> str: ...
    @property
    def robust(self) -> bool: ...
    @property
    def gamma(self) -> Optional[float]: ...
    @property
    def K(self) -> Optional[Matrix]: ...
    @property
    def X(self) -> Optional[Matrix]: ...
    def to_json(self) -> str:
        """The object ``lmisyn synth --json`` prints, as JSON text."""
        ...

def riccati(plant: AnyPlant, method: str = ..., backoff: Optional[float] = ...) -> str: ...
def compare(plant: AnyPlant, method: str = ..., backoff: float = ...) -> str: ...
def analyze(plant: AnyPlant, K: Optional[ArrayLike] = ...) -> str: ...
def verify(
    plant: AnyPlant,
    K: ArrayLike,
    samples: int = ...,
    seed: int = ...,
    model: str = ...,
    specs_json: Optional[str] = ...,
) -> str: ...
def _bench_rust_synth(
    plant: AnyPlant, repeats: int, method: str = ..., nominal: bool = ...
) -> List[Tuple[float, float]]: ...
