//! `lmisyn._lmisyn`, the native module of the Python package `lmisyn` (PyO3).
//!
//! The Rust library is the single implementation: this module converts Python values to the
//! library's types (checking them, naming the field on a bad one), calls the library with the
//! GIL released, and hands back the library's own result objects serialised to JSON — the
//! objects the commands print with `--json` (`docs/contracts.md`) — except `synth`, whose
//! result stays the library's struct ([`SynthOutput`]) until a field is read, so that a call
//! costs what the library's does. The Python layer (`python/lmisyn/__init__.py`) turns them
//! into typed result classes.
//!
//! Errors: bad input raises `ValueError` (`TypeError` for a wrong type) naming the field;
//! a Riccati design or an analysis that cannot be carried out raises `lmisyn.Infeasible` or
//! `lmisyn.NumericalFailure` (both `lmisyn.LmisynError`); a panic inside the library becomes
//! `lmisyn.LmisynError` rather than unwinding into the interpreter. Ctrl-C during `synth` or
//! `verify` (on the main thread) stops the run and raises `KeyboardInterrupt`.

use lmisyn::analysis::{analyze_gain, analyze_open_loop, AnalysisError};
use lmisyn::plant::{
    Plant as RPlant, PlantDirection, UncertainParameter, UncertainPlant as RUncertainPlant,
    MAX_PARAMETERS,
};
use lmisyn::problem::Problem as RProblem;
use lmisyn::riccati::{riccati_baseline, BaselineError, BaselineOptions, FailureKind};
use lmisyn::sim::SimSpec;
use lmisyn::synth::{
    deadline_after, synthesize, GammaSearch, Lyapunov, Method, SynthError, SynthObserver,
    SynthOptions, VertexStrategy, DEFAULT_BACKOFF, DEFAULT_MARGIN, DEFAULT_RTOL,
};
use lmisyn::verify::{verify as run_verify, Model, VerifyError, VerifyOptions};
use nalgebra::DMatrix;
use numpy::{IntoPyArray, PyArray2, PyReadonlyArray2};
use pyo3::exceptions::{PyException, PyKeyboardInterrupt, PyTypeError, PyValueError};
use pyo3::prelude::*;
use serde::Serialize;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::time::{Duration, Instant};

pyo3::create_exception!(
    lmisyn,
    LmisynError,
    PyException,
    "Base class of the errors lmisyn raises besides ValueError / TypeError for bad input."
);
pyo3::create_exception!(
    lmisyn,
    Infeasible,
    LmisynError,
    "No controller exists at the asked level (the command's exit code 1). `result` holds the \
     result object when there is one."
);
pyo3::create_exception!(
    lmisyn,
    NumericalFailure,
    LmisynError,
    "The solver or the verification could not deliver a verified answer, or the time budget ran \
     out first (the command's exit code 3). `result` holds the result object when there is one."
);

// ---------------------------------------------------------------------------------------------
// Conversions

/// `obj` as a real, finite, non-empty 2-D matrix; every failure is a `ValueError` naming `field`.
fn matrix(py: Python<'_>, obj: &Bound<'_, PyAny>, field: &str) -> PyResult<DMatrix<f64>> {
    let bad = |what: String| PyValueError::new_err(format!("{field}: {what}"));
    let array = match obj.extract::<PyReadonlyArray2<f64>>() {
        Ok(a) => a,
        Err(_) => {
            let np = py.import("numpy")?;
            let raw = np
                .call_method1("asarray", (obj,))
                .map_err(|e| bad(format!("expected a real matrix: {e}")))?;
            let kind: String = raw.getattr("dtype")?.getattr("kind")?.extract()?;
            if !matches!(kind.as_str(), "i" | "u" | "f") {
                let dtype = raw.getattr("dtype")?.str()?.to_string();
                return Err(bad(format!(
                    "expected a real matrix of numbers, found dtype {dtype}"
                )));
            }
            let ndim: usize = raw.getattr("ndim")?.extract()?;
            if ndim != 2 {
                let shape = raw.getattr("shape")?.str()?.to_string();
                return Err(bad(format!(
                    "expected a 2-D array (rows x columns), found shape {shape}"
                )));
            }
            np.call_method1("ascontiguousarray", (raw, "float64"))?
                .extract::<PyReadonlyArray2<f64>>()?
        }
    };
    let view = array.as_array();
    let (rows, cols) = view.dim();
    if rows == 0 || cols == 0 {
        return Err(bad(format!(
            "expected a non-empty matrix, found shape ({rows}, {cols})"
        )));
    }
    if let Some(((i, j), v)) = view.indexed_iter().find(|(_, v)| !v.is_finite()) {
        return Err(bad(format!(
            "entry [{i}][{j}] must be a finite number, found {v}"
        )));
    }
    Ok(DMatrix::from_fn(rows, cols, |i, j| view[(i, j)]))
}

fn optional_matrix(
    py: Python<'_>,
    obj: Option<&Bound<'_, PyAny>>,
    field: &str,
) -> PyResult<Option<DMatrix<f64>>> {
    match obj {
        Some(o) if !o.is_none() => matrix(py, o, field).map(Some),
        _ => Ok(None),
    }
}

fn to_numpy<'py>(py: Python<'py>, m: &DMatrix<f64>) -> Bound<'py, PyArray2<f64>> {
    numpy::ndarray::Array2::from_shape_fn((m.nrows(), m.ncols()), |(i, j)| m[(i, j)])
        .into_pyarray(py)
}

fn json<T: Serialize>(value: &T) -> PyResult<String> {
    serde_json::to_string(value)
        .map_err(|e| LmisynError::new_err(format!("serialising the result failed: {e}")))
}

/// Runs `f` without the GIL; a panic inside the library becomes `lmisyn.LmisynError`.
fn without_gil<T: Send>(py: Python<'_>, f: impl FnOnce() -> T + Send) -> PyResult<T> {
    py.allow_threads(|| catch_unwind(AssertUnwindSafe(f)))
        .map_err(|panic| {
            let what = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown".into());
            LmisynError::new_err(format!("internal error (a panic in the library): {what}"))
        })
}

fn choice<T: Copy>(field: &str, value: &str, options: &[(&str, T)]) -> PyResult<T> {
    options
        .iter()
        .find(|(name, _)| *name == value)
        .map(|(_, v)| *v)
        .ok_or_else(|| {
            let names: Vec<String> = options.iter().map(|(n, _)| format!("'{n}'")).collect();
            PyValueError::new_err(format!(
                "{field}: expected {}, found '{value}'",
                names.join(" or ")
            ))
        })
}

fn method(value: &str) -> PyResult<Method> {
    choice(
        "method",
        value,
        &[("hinf", Method::Hinf), ("h2", Method::H2)],
    )
}

// ---------------------------------------------------------------------------------------------
// Plants

/// A plant `x' = A x + B1 w + B2 u`, `z = C1 x + D11 w + D12 u` (continuous time).
#[pyclass(module = "lmisyn", name = "Plant", frozen)]
#[derive(Clone)]
struct Plant {
    inner: RPlant,
}

#[pymethods]
impl Plant {
    #[new]
    #[pyo3(signature = (A, B1, B2, C1, D12, D11=None))]
    #[allow(non_snake_case)]
    fn new(
        py: Python<'_>,
        A: &Bound<'_, PyAny>,
        B1: &Bound<'_, PyAny>,
        B2: &Bound<'_, PyAny>,
        C1: &Bound<'_, PyAny>,
        D12: &Bound<'_, PyAny>,
        D11: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let inner = RPlant::new(
            matrix(py, A, "A")?,
            matrix(py, B1, "B1")?,
            matrix(py, B2, "B2")?,
            matrix(py, C1, "C1")?,
            optional_matrix(py, D11, "D11")?,
            matrix(py, D12, "D12")?,
        )
        .map_err(|e| PyValueError::new_err(format!("Plant: {e}")))?;
        Ok(Plant { inner })
    }
    #[getter(A)]
    fn a<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        to_numpy(py, &self.inner.a)
    }
    #[getter(B1)]
    fn b1<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        to_numpy(py, &self.inner.b1)
    }
    #[getter(B2)]
    fn b2<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        to_numpy(py, &self.inner.b2)
    }
    #[getter(C1)]
    fn c1<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        to_numpy(py, &self.inner.c1)
    }
    #[getter(D11)]
    fn d11<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        to_numpy(py, &self.inner.d11)
    }
    #[getter(D12)]
    fn d12<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        to_numpy(py, &self.inner.d12)
    }
    #[getter]
    fn n_states(&self) -> usize {
        self.inner.n_states()
    }
    #[getter]
    fn n_inputs(&self) -> usize {
        self.inner.n_inputs()
    }
    #[getter]
    fn n_disturbances(&self) -> usize {
        self.inner.n_disturbances()
    }
    #[getter]
    fn n_outputs(&self) -> usize {
        self.inner.n_outputs()
    }
    fn __repr__(&self) -> String {
        let p = &self.inner;
        format!(
            "Plant(n_states={}, n_inputs={}, n_disturbances={}, n_outputs={})",
            p.n_states(),
            p.n_inputs(),
            p.n_disturbances(),
            p.n_outputs()
        )
    }
}

/// One uncertain real parameter δ in `[lo, hi]` with its direction matrices.
#[pyclass(module = "lmisyn", name = "Parameter", frozen)]
#[derive(Clone)]
struct Parameter {
    inner: UncertainParameter,
}

#[pymethods]
impl Parameter {
    #[new]
    #[pyo3(signature = (name, lo, hi, *, A=None, B1=None, B2=None, C1=None, D11=None, D12=None))]
    #[allow(non_snake_case, clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        name: String,
        lo: f64,
        hi: f64,
        A: Option<&Bound<'_, PyAny>>,
        B1: Option<&Bound<'_, PyAny>>,
        B2: Option<&Bound<'_, PyAny>>,
        C1: Option<&Bound<'_, PyAny>>,
        D11: Option<&Bound<'_, PyAny>>,
        D12: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        if name.is_empty() || name.chars().any(char::is_control) {
            return Err(PyValueError::new_err(format!(
                "Parameter.name: expected a non-empty name without control characters, found {name:?}"
            )));
        }
        let field = |f: &str| format!("Parameter {name:?}.{f}");
        for (f, v) in [("lo", lo), ("hi", hi)] {
            if !v.is_finite() {
                return Err(PyValueError::new_err(format!(
                    "{}: expected a finite number, found {v}",
                    field(f)
                )));
            }
        }
        if !(lo < hi) {
            return Err(PyValueError::new_err(format!(
                "{}: expected lo < hi, found lo = {lo}, hi = {hi}",
                field("range")
            )));
        }
        let direction = PlantDirection {
            a: optional_matrix(py, A, &field("A"))?,
            b1: optional_matrix(py, B1, &field("B1"))?,
            b2: optional_matrix(py, B2, &field("B2"))?,
            c1: optional_matrix(py, C1, &field("C1"))?,
            d11: optional_matrix(py, D11, &field("D11"))?,
            d12: optional_matrix(py, D12, &field("D12"))?,
        };
        Ok(Parameter {
            inner: UncertainParameter {
                name,
                lo,
                hi,
                direction,
            },
        })
    }
    #[getter]
    fn name(&self) -> &str {
        &self.inner.name
    }
    #[getter]
    fn lo(&self) -> f64 {
        self.inner.lo
    }
    #[getter]
    fn hi(&self) -> f64 {
        self.inner.hi
    }
    /// The direction matrices given (`plant(δ) = nominal + δ · direction`), by name.
    #[getter]
    fn directions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
        let d = pyo3::types::PyDict::new(py);
        let dir = &self.inner.direction;
        for (name, m) in [
            ("A", &dir.a),
            ("B1", &dir.b1),
            ("B2", &dir.b2),
            ("C1", &dir.c1),
            ("D11", &dir.d11),
            ("D12", &dir.d12),
        ] {
            if let Some(m) = m {
                d.set_item(name, to_numpy(py, m))?;
            }
        }
        Ok(d)
    }
    fn __repr__(&self) -> String {
        format!(
            "Parameter({:?}, {}, {})",
            self.inner.name, self.inner.lo, self.inner.hi
        )
    }
}

/// A plant affine in the parameters δ of a box: `plant(δ) = nominal + Σ δ_i · direction_i`.
#[pyclass(module = "lmisyn", name = "UncertainPlant", frozen)]
#[derive(Clone)]
struct UncertainPlant {
    inner: RUncertainPlant,
}

#[pymethods]
impl UncertainPlant {
    #[new]
    #[pyo3(signature = (plant, parameters=Vec::new()))]
    fn new(plant: PyRef<'_, Plant>, parameters: Vec<PyRef<'_, Parameter>>) -> PyResult<Self> {
        if parameters.len() > MAX_PARAMETERS {
            return Err(PyValueError::new_err(format!(
                "parameters: at most {MAX_PARAMETERS} parameters, found {}",
                parameters.len()
            )));
        }
        let mut list = Vec::with_capacity(parameters.len());
        for (i, p) in parameters.iter().enumerate() {
            let p = p.inner.clone();
            if list.iter().any(|q: &UncertainParameter| q.name == p.name) {
                return Err(PyValueError::new_err(format!(
                    "parameters[{i}].name: {:?} is used twice; names must be unique",
                    p.name
                )));
            }
            // Checked one at a time so that the message names the parameter.
            RUncertainPlant::new(plant.inner.clone(), vec![p.clone()]).map_err(|e| {
                PyValueError::new_err(format!("parameters[{i}] ({:?}): direction {e}", p.name))
            })?;
            list.push(p);
        }
        let inner = RUncertainPlant::new(plant.inner.clone(), list)
            .map_err(|e| PyValueError::new_err(format!("parameters: {e}")))?;
        Ok(UncertainPlant { inner })
    }
    /// The plant at δ = 0.
    #[getter]
    fn nominal(&self) -> Plant {
        Plant {
            inner: self.inner.nominal.clone(),
        }
    }
    #[getter]
    fn parameters(&self) -> Vec<Parameter> {
        self.inner
            .parameters
            .iter()
            .map(|p| Parameter { inner: p.clone() })
            .collect()
    }
    #[getter]
    fn n_parameters(&self) -> usize {
        self.inner.n_parameters()
    }
    #[getter]
    fn n_vertices(&self) -> u64 {
        self.inner.vertex_count()
    }
    /// The plant at the parameter values `delta` (one per parameter, any point, not only the box).
    fn at(&self, delta: Vec<f64>) -> PyResult<Plant> {
        let n = self.inner.n_parameters();
        if delta.len() != n || delta.iter().any(|d| !d.is_finite()) {
            return Err(PyValueError::new_err(format!(
                "delta: expected {n} finite numbers (one per parameter), found {delta:?}"
            )));
        }
        Ok(Plant {
            inner: self.inner.at(&delta),
        })
    }
    /// Vertex `index` (bit j set ⇔ δ_j = hi_j): `(delta, plant)`.
    fn vertex(&self, index: u64) -> PyResult<(Vec<f64>, Plant)> {
        if index >= self.inner.vertex_count() {
            return Err(PyValueError::new_err(format!(
                "index: expected 0 <= index < {}, found {index}",
                self.inner.vertex_count()
            )));
        }
        let v = self.inner.vertex(index);
        Ok((v.delta, Plant { inner: v.plant }))
    }
    fn __repr__(&self) -> String {
        let names: Vec<&str> = self
            .inner
            .parameters
            .iter()
            .map(|p| p.name.as_str())
            .collect();
        format!(
            "UncertainPlant(n_states={}, parameters={names:?})",
            self.inner.nominal.n_states()
        )
    }
}

/// A problem file: the plant and its box, the optional `[specs]` and `[twip]` sections.
#[pyclass(module = "lmisyn", name = "Problem", frozen)]
struct Problem {
    inner: RProblem,
}

#[pymethods]
impl Problem {
    #[getter]
    fn name(&self) -> &str {
        &self.inner.name
    }
    #[getter]
    fn description(&self) -> Option<&str> {
        self.inner.description.as_deref()
    }
    #[getter]
    fn source(&self) -> Option<String> {
        self.inner.source.as_ref().map(|p| p.display().to_string())
    }
    #[getter]
    fn plant(&self) -> UncertainPlant {
        UncertainPlant {
            inner: self.inner.plant.clone(),
        }
    }
    /// The specs `verify` judges the runs against, as a dict: the `[specs]` section, or the
    /// seed paper's defaults for a `[twip]` problem without one; `None` when there are none.
    #[getter]
    fn specs<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        match lmisyn::verify::resolve_spec(&self.inner) {
            Ok(spec) => Ok(Some(
                py.import("json")?.call_method1("loads", (json(&spec)?,))?,
            )),
            Err(_) => Ok(None),
        }
    }
    /// True when the plant was built from a `[twip]` section (the nonlinear model is available).
    #[getter]
    fn is_twip(&self) -> bool {
        self.inner.twip.is_some()
    }
    fn __repr__(&self) -> String {
        format!(
            "Problem({:?}, n_states={}, parameters={})",
            self.inner.name,
            self.inner.plant.nominal.n_states(),
            self.inner.plant.n_parameters()
        )
    }
}

/// The plant a function was given: `Plant`, `UncertainPlant` or `Problem`, and a name.
fn design_plant(obj: &Bound<'_, PyAny>) -> PyResult<(RUncertainPlant, Option<String>)> {
    if let Ok(p) = obj.downcast::<Plant>() {
        return Ok((RUncertainPlant::certain(p.get().inner.clone()), None));
    }
    if let Ok(p) = obj.downcast::<UncertainPlant>() {
        return Ok((p.get().inner.clone(), None));
    }
    if let Ok(p) = obj.downcast::<Problem>() {
        let p = &p.get().inner;
        return Ok((p.plant.clone(), Some(p.name.clone())));
    }
    Err(PyTypeError::new_err(format!(
        "plant: expected lmisyn.Plant, lmisyn.UncertainPlant or lmisyn.Problem, found {}",
        obj.get_type().name()?
    )))
}

/// Reads a problem file (the TOML of `docs/contracts.md`).
#[pyfunction]
fn load(py: Python<'_>, path: std::path::PathBuf) -> PyResult<Problem> {
    if !path.exists() {
        return Err(pyo3::exceptions::PyFileNotFoundError::new_err(format!(
            "{}: no such file",
            path.display()
        )));
    }
    let inner = without_gil(py, || RProblem::from_file(&path))?
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    Ok(Problem { inner })
}

/// Parses problem-file text; `name` is used in messages and as the default problem name.
#[pyfunction]
#[pyo3(signature = (text, name="<string>.toml"))]
fn loads(text: &str, name: &str) -> PyResult<Problem> {
    let inner =
        RProblem::from_toml_str(text, name).map_err(|e| PyValueError::new_err(e.to_string()))?;
    Ok(Problem { inner })
}

// ---------------------------------------------------------------------------------------------
// Ctrl-C

/// How often a run on the main thread asks the interpreter for pending signals.
const SIGNAL_POLL: Duration = Duration::from_millis(10);

thread_local! {
    /// Whether this thread is the interpreter's main thread, with the process id it was found
    /// in (after a fork the forking thread is the child's main thread).
    static MAIN_THREAD: std::cell::Cell<Option<(u32, bool)>> = const { std::cell::Cell::new(None) };
}

/// True on the interpreter's main thread; asks `threading` once per thread (and process), not
/// on every call.
fn on_main_thread(py: Python<'_>) -> PyResult<bool> {
    let pid = std::process::id();
    if let Some((p, main)) = MAIN_THREAD.get() {
        if p == pid {
            return Ok(main);
        }
    }
    let threading = py.import("threading")?;
    let current = threading.call_method0("current_thread")?;
    let main = current.is(&threading.call_method0("main_thread")?);
    MAIN_THREAD.set(Some((pid, main)));
    Ok(main)
}

/// Polls `PyErr_CheckSignals` (briefly taking the GIL) at most every [`SIGNAL_POLL`], on the
/// interpreter's main thread only (where Python delivers signals); keeps the error a handler
/// raised (`KeyboardInterrupt` for Ctrl-C).
struct SignalPoll {
    enabled: bool,
    last: Instant,
    raised: Option<PyErr>,
}

impl SignalPoll {
    fn new(py: Python<'_>) -> PyResult<Self> {
        Ok(SignalPoll {
            enabled: on_main_thread(py)?,
            last: Instant::now(),
            raised: None,
        })
    }

    /// True once a signal handler raised.
    fn interrupted(&mut self) -> bool {
        if self.raised.is_some() {
            return true;
        }
        if !self.enabled || self.last.elapsed() < SIGNAL_POLL {
            return false;
        }
        self.last = Instant::now();
        if let Err(e) = Python::with_gil(|py| py.check_signals()) {
            self.raised = Some(e);
        }
        self.raised.is_some()
    }

    fn error(&mut self) -> PyErr {
        self.raised
            .take()
            .unwrap_or_else(|| PyKeyboardInterrupt::new_err("the run was interrupted"))
    }
}

impl SynthObserver for SignalPoll {
    fn cancelled(&mut self) -> bool {
        self.interrupted()
    }
}

// ---------------------------------------------------------------------------------------------
// Commands

fn synth_error(e: SynthError) -> PyErr {
    let text = lmisyn::report::format::error_chain(&e)
        .replace("--search dual", "search='dual'")
        .replace("--method hinf", "method='hinf'")
        .replace("--nominal", "nominal=True")
        .replace("--lyapunov vertex", "lyapunov='vertex'")
        .replace("--max-gain", "max_gain");
    match e {
        SynthError::InvalidOption { .. }
        | SynthError::H2NeedsZeroD11 { .. }
        | SynthError::NonFinitePlant { .. }
        | SynthError::TooManyVertices { .. }
        | SynthError::IncompatibleOptions { .. }
        | SynthError::SolverSettings(_) => PyValueError::new_err(text),
        _ => LmisynError::new_err(text),
    }
}

#[allow(clippy::too_many_arguments)]
fn synth_options(
    method_name: &str,
    nominal: bool,
    search: &str,
    rtol: f64,
    backoff: f64,
    vertices: &str,
    alpha: f64,
    max_gain: Option<f64>,
    margin: f64,
    lqr_lmi: bool,
    time_limit: Option<f64>,
    lyapunov: &str,
) -> PyResult<SynthOptions> {
    let options = SynthOptions {
        method: method(method_name)?,
        nominal,
        search: choice(
            "search",
            search,
            &[
                ("bisect", GammaSearch::Bisect),
                ("direct", GammaSearch::Direct),
                ("dual", GammaSearch::Dual),
            ],
        )?,
        rtol,
        vertices: choice(
            "vertices",
            vertices,
            &[
                ("active", VertexStrategy::Active),
                ("all", VertexStrategy::All),
            ],
        )?,
        backoff,
        max_gain,
        decay_rate: alpha,
        margin,
        lqr_lmi,
        lyapunov: choice(
            "lyapunov",
            lyapunov,
            &[("common", Lyapunov::Common), ("vertex", Lyapunov::Vertex)],
        )?,
        deadline: time_limit
            .map(deadline_after)
            .transpose()
            .map_err(synth_error)?,
        ..SynthOptions::default()
    };
    options.validate().map_err(synth_error)?;
    Ok(options)
}

/// `lmisyn synth`: the LMI design; the result is the library's, unconverted ([`SynthOutput`]).
#[pyfunction]
#[pyo3(signature = (plant, method="hinf", nominal=false, search="bisect", rtol=DEFAULT_RTOL,
    backoff=DEFAULT_BACKOFF, vertices="active", alpha=0.0, max_gain=None, margin=DEFAULT_MARGIN,
    lqr_lmi=true, time_limit=None, lyapunov="common"))]
#[allow(clippy::too_many_arguments)]
fn synth(
    py: Python<'_>,
    plant: &Bound<'_, PyAny>,
    method: &str,
    nominal: bool,
    search: &str,
    rtol: f64,
    backoff: f64,
    vertices: &str,
    alpha: f64,
    max_gain: Option<f64>,
    margin: f64,
    lqr_lmi: bool,
    time_limit: Option<f64>,
    lyapunov: &str,
) -> PyResult<SynthOutput> {
    // A problem file's pole regions and second (H2) channel apply, as in `lmisyn synth`.
    let (regions, channel) = match plant.downcast::<Problem>() {
        Ok(p) => {
            let p = &p.get().inner;
            (p.regions.clone(), p.h2_channel.clone())
        }
        Err(_) => (Vec::new(), None),
    };
    let (plant, _) = design_plant(plant)?;
    let mut options = synth_options(
        method, nominal, search, rtol, backoff, vertices, alpha, max_gain, margin, lqr_lmi,
        time_limit, lyapunov,
    )?;
    options.regions = regions;
    let mut poll = SignalPoll::new(py)?;
    let outcome = without_gil(py, || {
        lmisyn::synth::synthesize_with_channel(&plant, channel.as_ref(), &options, &mut poll)
    })?;
    match outcome {
        Ok(r) => Ok(SynthOutput { inner: r }),
        Err(SynthError::Cancelled) => Err(poll.error()),
        Err(e) => Err(synth_error(e)),
    }
}

/// The library's result of one `synth` call, kept as it is: nothing is converted until asked
/// for. The fields read on almost every call (`status`, `robust`, `gamma`, `K`, `X`) are getters
/// returning the same values the JSON carries; `to_json()` is the command's `--json` object,
/// from which `lmisyn.SynthResult` takes everything else on first access.
#[pyclass(module = "lmisyn._lmisyn", name = "SynthOutput", frozen)]
struct SynthOutput {
    inner: lmisyn::SynthResult,
}

/// A matrix as the JSON round trip gives it: every entry as is, non-finite ones (JSON `null`)
/// as NaN.
fn json_numpy<'py>(py: Python<'py>, m: &DMatrix<f64>) -> Bound<'py, PyArray2<f64>> {
    numpy::ndarray::Array2::from_shape_fn((m.nrows(), m.ncols()), |(i, j)| {
        let v = m[(i, j)];
        if v.is_finite() {
            v
        } else {
            f64::NAN
        }
    })
    .into_pyarray(py)
}

#[pymethods]
impl SynthOutput {
    #[getter]
    fn status(&self) -> &'static str {
        self.inner.status.as_str()
    }
    #[getter]
    fn robust(&self) -> bool {
        self.inner.robust
    }
    /// `None` where the JSON has `null` (no gain, or a non-finite value).
    #[getter]
    fn gamma(&self) -> Option<f64> {
        self.inner.gamma.filter(|g| g.is_finite())
    }
    #[getter(K)]
    fn k<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray2<f64>>> {
        self.inner.k.as_ref().map(|m| json_numpy(py, m))
    }
    #[getter(X)]
    fn x<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray2<f64>>> {
        self.inner.x.as_ref().map(|m| json_numpy(py, m))
    }
    /// The object `lmisyn synth --json` prints, as JSON text.
    fn to_json(&self) -> PyResult<String> {
        json(&self.inner)
    }
}

/// The same synthesis `repeats` times through the Rust library alone (no Python in the loop,
/// no conversion of the results): the reference of `python/bench/bench_overhead.py`. Returns
/// `(wall, cpu)` seconds of each call, timed around `synthesize` alone: wall-clock, and the
/// process's CPU time (all threads, as Python's `time.process_time`; NaN where unavailable).
#[pyfunction]
#[pyo3(signature = (plant, repeats, method="hinf", nominal=true))]
fn _bench_rust_synth(
    py: Python<'_>,
    plant: &Bound<'_, PyAny>,
    repeats: usize,
    method: &str,
    nominal: bool,
) -> PyResult<Vec<(f64, f64)>> {
    let (plant, _) = design_plant(plant)?;
    let options = synth_options(
        method,
        nominal,
        "bisect",
        DEFAULT_RTOL,
        DEFAULT_BACKOFF,
        "active",
        0.0,
        None,
        DEFAULT_MARGIN,
        true,
        None,
        "common",
    )?;
    without_gil(py, || {
        (0..repeats)
            .map(|_| {
                let c = process_cpu_seconds();
                let t = Instant::now();
                let r = synthesize(&plant, &options, &mut lmisyn::Silent);
                let wall = t.elapsed().as_secs_f64();
                let cpu = process_cpu_seconds() - c;
                std::hint::black_box(&r);
                (wall, cpu)
            })
            .collect()
    })
}

/// The process's CPU time in seconds (`CLOCK_PROCESS_CPUTIME_ID`, the clock of Python's
/// `time.process_time` on Unix); NaN elsewhere.
fn process_cpu_seconds() -> f64 {
    #[cfg(unix)]
    {
        let mut ts = libc::timespec {
            tv_sec: 0,
            tv_nsec: 0,
        };
        // SAFETY: clock_gettime writes the timespec it is given and nothing else.
        if unsafe { libc::clock_gettime(libc::CLOCK_PROCESS_CPUTIME_ID, &mut ts) } == 0 {
            return ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9;
        }
    }
    f64::NAN
}

fn baseline_error(e: BaselineError) -> PyErr {
    let text = lmisyn::report::format::error_chain(&e);
    match e.kind() {
        FailureKind::NotApplicable => PyValueError::new_err(text),
        FailureKind::Infeasible => Infeasible::new_err(text),
        FailureKind::Numerical => NumericalFailure::new_err(text),
    }
}

fn backoff_option(backoff: Option<f64>) -> PyResult<BaselineOptions> {
    let mut o = BaselineOptions::default();
    if let Some(b) = backoff {
        if !(b > 0.0 && b.is_finite()) {
            return Err(PyValueError::new_err(format!(
                "backoff: expected a positive finite number, found {b}"
            )));
        }
        o.hinf.backoff = b;
    }
    Ok(o)
}

/// `lmisyn riccati`: the Riccati design of the nominal plant (the command's `--json` object).
#[pyfunction]
#[pyo3(signature = (plant, method="h2", backoff=None))]
fn riccati(
    py: Python<'_>,
    plant: &Bound<'_, PyAny>,
    method: &str,
    backoff: Option<f64>,
) -> PyResult<String> {
    #[derive(Serialize)]
    struct RiccatiJson<'a> {
        problem: Option<String>,
        nominal_only: bool,
        #[serde(flatten)]
        result: &'a lmisyn::RiccatiResult,
    }
    let (plant, name) = design_plant(plant)?;
    let objective = self::method(method)?;
    let options = backoff_option(backoff)?;
    let r = without_gil(py, || riccati_baseline(&plant.nominal, objective, &options))?
        .map_err(baseline_error)?;
    json(&RiccatiJson {
        problem: name,
        nominal_only: plant.n_parameters() > 0,
        result: &r,
    })
}

/// `lmisyn compare`: LMI and Riccati on the nominal plant (the command's `comparisons` list).
#[pyfunction]
#[pyo3(signature = (plant, method="both", backoff=DEFAULT_BACKOFF))]
fn compare(
    py: Python<'_>,
    plant: &Bound<'_, PyAny>,
    method: &str,
    backoff: f64,
) -> PyResult<String> {
    let (plant, _) = design_plant(plant)?;
    let methods = match method {
        "both" => vec![Method::H2, Method::Hinf],
        m => vec![self::method(m).map_err(|_| {
            PyValueError::new_err(format!(
                "method: expected 'h2', 'hinf' or 'both', found '{m}'"
            ))
        })?],
    };
    let synth = SynthOptions {
        backoff,
        ..SynthOptions::default()
    };
    synth.validate().map_err(synth_error)?;
    let mut riccati = BaselineOptions::default();
    riccati.hinf.backoff = backoff;
    let comparisons: Vec<lmisyn::Comparison> = without_gil(py, || {
        methods
            .iter()
            .map(|&m| lmisyn::compare(&plant, m, &synth, &riccati))
            .collect()
    })?;
    json(&comparisons)
}

fn analysis_error(e: AnalysisError) -> PyErr {
    let text = lmisyn::report::format::error_chain(&e);
    match e {
        AnalysisError::TooManyVertices { .. }
        | AnalysisError::WrongGainShape { .. }
        | AnalysisError::NonFiniteGain { .. }
        | AnalysisError::NonFinitePlant => PyValueError::new_err(text),
        _ => NumericalFailure::new_err(text),
    }
}

/// `lmisyn analyze`: open-loop facts, and with `K` the closed loop at the nominal point and at
/// every vertex (the command's `--json` object).
#[pyfunction]
#[pyo3(signature = (plant, K=None))]
#[allow(non_snake_case)]
fn analyze(
    py: Python<'_>,
    plant: &Bound<'_, PyAny>,
    K: Option<&Bound<'_, PyAny>>,
) -> PyResult<String> {
    #[derive(Serialize)]
    struct AnalyzeJson<'a> {
        problem: Option<String>,
        n_states: usize,
        n_inputs: usize,
        n_disturbances: usize,
        n_outputs: usize,
        parameters: Vec<&'a str>,
        vertex_count: u64,
        #[serde(flatten)]
        open_loop: &'a lmisyn::OpenLoopAnalysis,
        #[serde(skip_serializing_if = "Option::is_none")]
        gain: Option<Vec<Vec<f64>>>,
        #[serde(flatten, skip_serializing_if = "Option::is_none")]
        closed: Option<&'a lmisyn::GainAnalysis>,
    }
    let (plant, name) = design_plant(plant)?;
    let k = optional_matrix(py, K, "K")?;
    let (open_loop, closed) = without_gil(py, || {
        let open = analyze_open_loop(&plant)?;
        let closed = k.as_ref().map(|k| analyze_gain(&plant, k)).transpose()?;
        Ok::<_, AnalysisError>((open, closed))
    })?
    .map_err(analysis_error)?;
    let nominal = &plant.nominal;
    json(&AnalyzeJson {
        problem: name,
        n_states: nominal.n_states(),
        n_inputs: nominal.n_inputs(),
        n_disturbances: nominal.n_disturbances(),
        n_outputs: nominal.n_outputs(),
        parameters: plant.parameters.iter().map(|p| p.name.as_str()).collect(),
        vertex_count: plant.vertex_count(),
        open_loop: &open_loop,
        gain: k
            .as_ref()
            .map(|k| k.row_iter().map(|r| r.iter().copied().collect()).collect()),
        closed: closed.as_ref(),
    })
}

/// `lmisyn verify`: simulation at the nominal point, every vertex and `samples` seeded samples
/// (the command's `--json` object). `specs_json` replaces the problem's `[specs]` section.
#[pyfunction]
#[pyo3(signature = (plant, K, samples=100, seed=0, model="linear", specs_json=None))]
#[allow(non_snake_case)]
fn verify(
    py: Python<'_>,
    plant: &Bound<'_, PyAny>,
    K: &Bound<'_, PyAny>,
    samples: usize,
    seed: u64,
    model: &str,
    specs_json: Option<&str>,
) -> PyResult<String> {
    #[derive(Serialize)]
    struct VerifyJson<'a> {
        problem: &'a str,
        gain_source: &'a str,
        #[serde(rename = "K")]
        k: Vec<Vec<f64>>,
        model: Model,
        parameters: Vec<&'a str>,
        seed: u64,
        vertices: u64,
        samples: usize,
        pass: bool,
        runs: usize,
        passed: usize,
        failed: usize,
        diverged: usize,
        violations: &'a std::collections::BTreeMap<String, usize>,
        worst: &'a lmisyn::verify::WorstRuns,
        nominal: &'a lmisyn::verify::RunRecord,
        failed_runs: &'a [lmisyn::verify::RunRecord],
        spec: &'a SimSpec,
    }
    let mut problem = if let Ok(p) = plant.downcast::<Problem>() {
        p.get().inner.clone()
    } else {
        let (plant, _) = design_plant(plant)?;
        RProblem {
            name: "python".into(),
            description: None,
            source: None,
            plant,
            twip: None,
            specs: None,
            regions: Vec::new(),
            h2_channel: None,
        }
    };
    if let Some(text) = specs_json {
        let spec: SimSpec =
            serde_json::from_str(text).map_err(|e| PyValueError::new_err(format!("specs: {e}")))?;
        spec.validate(problem.plant.nominal.n_states())
            .map_err(|e| PyValueError::new_err(format!("specs: {e}")))?;
        problem.specs = Some(spec);
    }
    let k = matrix(py, K, "K")?;
    let model = choice(
        "model",
        model,
        &[("linear", Model::Linear), ("nonlinear", Model::Nonlinear)],
    )?;
    let options = VerifyOptions {
        samples,
        seed,
        model,
        ..VerifyOptions::default()
    };
    let mut poll = SignalPoll::new(py)?;
    let outcome = without_gil(py, || {
        let mut sink = |_: &lmisyn::verify::RunRecord| {
            if poll.interrupted() {
                Err(std::io::Error::new(
                    std::io::ErrorKind::Interrupted,
                    "interrupted",
                ))
            } else {
                Ok(())
            }
        };
        run_verify(&problem, &k, &options, &mut sink, &|_| {})
    })?;
    let report = match outcome {
        Ok(r) => r,
        Err(VerifyError::Sink(_)) if poll.raised.is_some() => return Err(poll.error()),
        Err(e) => {
            let text = lmisyn::report::format::error_chain(&e).replace("--model", "model=");
            let field = match e {
                VerifyError::GainShape { .. } | VerifyError::NonFiniteGain { .. } => "K: ",
                _ => "",
            };
            return Err(PyValueError::new_err(format!("{field}{text}")));
        }
    };
    let a = &report.aggregates;
    json(&VerifyJson {
        problem: &problem.name,
        gain_source: "python",
        k: k.row_iter().map(|r| r.iter().copied().collect()).collect(),
        model: report.model,
        parameters: problem
            .plant
            .parameters
            .iter()
            .map(|p| p.name.as_str())
            .collect(),
        seed: report.seed,
        vertices: report.vertices,
        samples: report.samples,
        pass: a.all_pass(),
        runs: a.runs,
        passed: a.passed,
        failed: a.failed,
        diverged: a.diverged,
        violations: &a.violations,
        worst: &a.worst,
        nominal: &report.nominal,
        failed_runs: &report.failed_runs,
        spec: &report.spec,
    })
}

#[pymodule]
fn _lmisyn(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    // As the binary does before its first solve (src/lmi/blas.rs).
    lmisyn::lmi::single_threaded_blas();
    m.add("LmisynError", py.get_type::<LmisynError>())?;
    m.add("Infeasible", py.get_type::<Infeasible>())?;
    m.add("NumericalFailure", py.get_type::<NumericalFailure>())?;
    m.add_class::<Plant>()?;
    m.add_class::<Parameter>()?;
    m.add_class::<UncertainPlant>()?;
    m.add_class::<Problem>()?;
    m.add_class::<SynthOutput>()?;
    m.add_function(wrap_pyfunction!(load, m)?)?;
    m.add_function(wrap_pyfunction!(loads, m)?)?;
    m.add_function(wrap_pyfunction!(synth, m)?)?;
    m.add_function(wrap_pyfunction!(riccati, m)?)?;
    m.add_function(wrap_pyfunction!(compare, m)?)?;
    m.add_function(wrap_pyfunction!(analyze, m)?)?;
    m.add_function(wrap_pyfunction!(verify, m)?)?;
    m.add_function(wrap_pyfunction!(_bench_rust_synth, m)?)?;
    m.add("DEFAULT_RTOL", DEFAULT_RTOL)?;
    m.add("DEFAULT_BACKOFF", DEFAULT_BACKOFF)?;
    m.add("DEFAULT_MARGIN", DEFAULT_MARGIN)?;
    Ok(())
}
