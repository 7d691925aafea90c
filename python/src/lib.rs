//! Python bindings of maglev-design: a thin layer over the library's pipeline and its typed
//! results. Problems are read and validated by the library's own reader (the same messages as
//! the command line); a run is `pipeline::run`, with the GIL released; results come back as
//! the exact text of `summary.json` (the Python layer parses it) and numpy arrays. The Python
//! package `maglev_design` wraps this module; see its docstrings and `_core.pyi`.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::PathBuf;
use std::sync::Mutex;

use maglev_design::History;
use maglev_design::io::design::parse_design;
use maglev_design::io::problem::{ProblemError as InputError, ProblemFile};
use maglev_design::pipeline::{self, DesignProgress, Hooks, Run, RunError};
use numpy::{IntoPyArray, PyArray2, PyArrayMethods};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};

pyo3::create_exception!(
    _core,
    ProblemError,
    PyValueError,
    "Bad input: the problem was refused. Attributes: file, key, value, allowed (None where the \
     kind of error has no such part) and kind (unknown-key, missing, invalid, conflict, syntax, read)."
);
pyo3::create_exception!(
    _core,
    NumericalError,
    PyRuntimeError,
    "A computation failed (no steady state, a non-finite result, a failed QP)."
);
pyo3::create_exception!(
    _core,
    InternalError,
    PyRuntimeError,
    "maglev-design panicked: a bug, reported as an exception rather than an abort."
);

/// A `ProblemError` exception carrying the parts of the library's error.
fn problem_error(py: Python<'_>, e: &InputError) -> PyErr {
    let message = e.to_string();
    let err = ProblemError::new_err(message.clone());
    let (kind, file, key, value, allowed): (&str, &str, Option<&str>, Option<&str>, Option<&str>) =
        match e {
            InputError::Read { file, message } => ("read", file, None, None, Some(message)),
            InputError::Syntax { file, message } => ("syntax", file, None, None, Some(message)),
            InputError::UnknownKey { file, key, hint } => {
                ("unknown-key", file, Some(key), None, Some(hint))
            }
            InputError::Missing { file, key, what } => {
                ("missing", file, Some(key), None, Some(what))
            }
            InputError::Invalid {
                file,
                key,
                value,
                allowed,
            } => ("invalid", file, Some(key), Some(value), Some(allowed)),
            InputError::Conflict { file, keys, why } => {
                ("conflict", file, Some(keys), None, Some(why))
            }
            // A kind of refusal this binding does not know yet: its message alone.
            _ => ("other", "", None, None, Some(message.as_str())),
        };
    let v = err.value(py);
    for (name, x) in [
        ("kind", Some(kind)),
        ("file", Some(file)),
        ("key", key),
        ("value", value),
        ("allowed", allowed),
    ] {
        // Setting an attribute on a fresh exception instance cannot fail.
        let _ = v.setattr(name, x);
    }
    err
}

fn run_error(py: Python<'_>, e: &RunError) -> PyErr {
    match e {
        RunError::Input(p) => problem_error(py, p),
        _ => NumericalError::new_err(e.to_string()),
    }
}

/// Runs `f` with the GIL released, turning a panic into `InternalError`.
fn compute<T: Send>(py: Python<'_>, f: impl FnOnce() -> T + Send) -> PyResult<T> {
    py.detach(|| catch_unwind(AssertUnwindSafe(f)))
        .map_err(|payload| {
            let what = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "a panic".into());
            InternalError::new_err(format!(
                "maglev-design panicked ({what}); this is a bug, please report it with the problem file"
            ))
        })
}

/// A `ProblemError` for a dict value with no TOML form.
fn dict_error(py: Python<'_>, key: &str, message: String) -> PyErr {
    problem_error(
        py,
        &InputError::Invalid {
            file: "<dict>".into(),
            key: key.into(),
            value: message,
            allowed: "dict, list, str, bool, int or float".into(),
        },
    )
}

/// A Python value of a problem dict as TOML: dicts, lists, str, bool, int and float only.
fn to_toml(v: &Bound<'_, PyAny>, path: &str) -> PyResult<toml::Value> {
    if v.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(v.extract()?));
    }
    if v.is_instance_of::<PyInt>() {
        return Ok(toml::Value::Integer(v.extract()?));
    }
    if v.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(v.extract()?));
    }
    if v.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(v.extract()?));
    }
    if let Ok(d) = v.cast::<PyDict>() {
        let mut t = toml::Table::new();
        for (k, x) in d.iter() {
            let k: String = k
                .extract()
                .map_err(|_| dict_error(v.py(), path, "a key that is not a str".into()))?;
            let sub = if path.is_empty() {
                k.clone()
            } else {
                format!("{path}.{k}")
            };
            t.insert(k, to_toml(&x, &sub)?);
        }
        return Ok(toml::Value::Table(t));
    }
    if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
        let items: Vec<Bound<'_, PyAny>> = v.try_iter()?.collect::<PyResult<_>>()?;
        return items
            .iter()
            .enumerate()
            .map(|(i, x)| to_toml(x, &format!("{path}[{i}]")))
            .collect::<PyResult<Vec<_>>>()
            .map(toml::Value::Array);
    }
    // numpy scalars and other numbers: as a float if they convert to one.
    if let Ok(x) = v.extract::<f64>() {
        return Ok(toml::Value::Float(x));
    }
    Err(dict_error(
        v.py(),
        path,
        format!("a {}", v.get_type().name()?),
    ))
}

/// A run's progress, handed to a Python callback as dicts. The callback runs with the GIL
/// taken for the call; its first exception is kept and raised when the run is done.
struct Progress {
    callback: Option<Py<PyAny>>,
    failure: Mutex<Option<PyErr>>,
}

impl Progress {
    /// Calls the callback with a dict of `kind` and what `fill` adds.
    fn send(&self, kind: &str, fill: impl FnOnce(&Bound<'_, PyDict>) -> PyResult<()>) {
        let Some(cb) = &self.callback else { return };
        Python::attach(|py| {
            let d = PyDict::new(py);
            let r = d
                .set_item("kind", kind)
                .and_then(|_| fill(&d))
                .and_then(|_| cb.call1(py, (d,)).map(|_| ()));
            if let Err(e) = r {
                self.failure
                    .lock()
                    .unwrap_or_else(|e| e.into_inner())
                    .get_or_insert(e);
            }
        });
    }

    /// A finished case.
    fn case(&self, study: &str, done: usize, total: usize) {
        self.send("case", |d| {
            d.set_item("study", study)?;
            d.set_item("done", done)?;
            d.set_item("total", total)
        })
    }

    /// An SQP iteration, in the objective's own unit.
    fn iteration(&self, p: &DesignProgress) {
        self.send("iteration", |d| {
            d.set_item("iteration", p.iteration)?;
            d.set_item("objective", p.objective)?;
            d.set_item("name", &p.name)?;
            d.set_item("unit", p.unit)?;
            d.set_item("worst_violation", p.worst_violation)
        })
    }

    /// The callback's first exception, if it raised one.
    fn finish(self) -> PyResult<()> {
        match self.failure.into_inner().unwrap_or_else(|e| e.into_inner()) {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }
}

/// A problem file (or the same text built from a dict), validated by the library's reader.
#[pyclass(module = "maglev_design._core", frozen)]
struct Problem {
    file: ProblemFile,
    design: bool,
}

impl Problem {
    /// Validates the text as the command line's `check` does: the study and any `[design]`.
    fn new(py: Python<'_>, file: ProblemFile) -> PyResult<Self> {
        let design = parse_design(&file.text, &file.file, &file.stem)
            .map_err(|e| problem_error(py, &e))?
            .is_some();
        if !design {
            file.study().map_err(|e| problem_error(py, &e))?;
        }
        Ok(Problem { file, design })
    }
}

#[pymethods]
impl Problem {
    /// Reads and validates a problem file.
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let file = ProblemFile::read(&path).map_err(|e| problem_error(py, &e))?;
        Problem::new(py, file)
    }

    /// Validates a problem given as TOML text; `file` names it in messages, `stem` is its
    /// name (the default output folder).
    #[staticmethod]
    #[pyo3(signature = (text, file = "<text>".to_string(), stem = "problem".to_string()))]
    fn from_toml(py: Python<'_>, text: String, file: String, stem: String) -> PyResult<Self> {
        Problem::new(py, ProblemFile { file, stem, text })
    }

    /// Validates a problem given as a dict with the keys of a problem file.
    #[staticmethod]
    #[pyo3(signature = (data, stem = "problem".to_string()))]
    fn from_dict(py: Python<'_>, data: &Bound<'_, PyDict>, stem: String) -> PyResult<Self> {
        let toml::Value::Table(t) = to_toml(data.as_any(), "")? else {
            unreachable!("a dict is a table")
        };
        let text =
            toml::to_string(&t).map_err(|e| dict_error(py, "", format!("no TOML form: {e}")))?;
        Problem::new(
            py,
            ProblemFile {
                file: "<dict>".into(),
                stem,
                text,
            },
        )
    }

    /// The problem as TOML text, ready to save as a problem file.
    fn to_toml(&self) -> String {
        self.file.text.clone()
    }

    /// The file's path as given (or `<dict>`, `<text>`).
    #[getter]
    fn file(&self) -> String {
        self.file.file.clone()
    }

    /// The problem's short name: the file stem.
    #[getter]
    fn stem(&self) -> String {
        self.file.stem.clone()
    }

    /// Whether the problem has a `[design]` table.
    #[getter]
    fn is_design(&self) -> bool {
        self.design
    }

    /// Runs the problem (the design study first, if any), with the GIL released. `progress`
    /// is called with a dict per finished case and per SQP iteration; `replay_dir` holds an
    /// `evaluations.jsonl` from an earlier run to replay.
    #[pyo3(signature = (progress = None, replay_dir = None))]
    fn run(
        &self,
        py: Python<'_>,
        progress: Option<Py<PyAny>>,
        replay_dir: Option<PathBuf>,
    ) -> PyResult<RunResult> {
        let progress = Progress {
            callback: progress,
            failure: Mutex::new(None),
        };
        let case_done = |study: &str, done: usize, total: usize| progress.case(study, done, total);
        let file = self.file.clone();
        let outcome = compute(py, || {
            // The design hook must be 'static: it reports through a channel drained here.
            let (tx, rx) = std::sync::mpsc::channel::<DesignProgress>();
            let tx = Mutex::new(tx);
            let hooks = Hooks {
                case_done: Some(&case_done),
                design_iteration: Some(std::sync::Arc::new(move |p: &DesignProgress| {
                    let _ = tx.lock().expect("not poisoned").send(p.clone());
                })),
            };
            std::thread::scope(|s| {
                let drain = s.spawn(|| {
                    for p in rx {
                        progress.iteration(&p);
                    }
                });
                let r = pipeline::run(file, replay_dir.as_deref(), &hooks);
                drop(hooks);
                let _ = drain.join();
                r
            })
        })?;
        progress.finish()?;
        outcome
            .map(|run| RunResult { run })
            .map_err(|e| run_error(py, &e))
    }
}

/// What a run computed.
#[pyclass(module = "maglev_design._core", frozen)]
struct RunResult {
    run: Run,
}

/// A history's arrays as a dict of numpy arrays. The deflection series cover two unit
/// lengths of load travel (`t_s`, `xi_v`, the midspans); the vehicle series cover the crossing
/// (`crossing_samples` long, at the first `crossing_samples` times).
fn history_dict<'py>(py: Python<'py>, h: &History) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let n = h.crossing_samples;
    let on_crossing = |v: &[f64]| v[..n.min(v.len())].to_vec();
    d.set_item("t_s", h.t_s.clone().into_pyarray(py))?;
    d.set_item("xi_v", h.xi_v.clone().into_pyarray(py))?;
    d.set_item(
        "midspan_deflection_m",
        h.midspan_deflection_m.clone().into_pyarray(py),
    )?;
    d.set_item(
        "second_midspan_deflection_m",
        h.second_midspan_deflection_m.clone().into_pyarray(py),
    )?;
    d.set_item("crossing_samples", n)?;
    for (name, v) in [
        ("envelope_x_m", &h.envelope.x_m),
        ("envelope_max_m", &h.envelope.max_m),
        ("envelope_min_m", &h.envelope.min_m),
    ] {
        d.set_item(name, v.clone().into_pyarray(py))?;
    }
    for (name, v) in [
        ("contact_deflection_m", &h.contact_deflection_m),
        ("contact_velocity_m_s", &h.contact_velocity_m_s),
        ("primary_acc_m_s2", &h.primary_acc_m_s2),
        ("secondary_acc_m_s2", &h.secondary_acc_m_s2),
        ("contact_force_N", &h.contact_force_n),
        ("primary_stroke_m", &h.primary_stroke_m),
        ("secondary_stroke_m", &h.secondary_stroke_m),
    ] {
        d.set_item(name, on_crossing(v).into_pyarray(py))?;
    }
    Ok(d)
}

#[pymethods]
impl RunResult {
    /// The exact text of `summary.json`.
    fn summary_json(&self) -> PyResult<String> {
        let mut out = Vec::new();
        self.run
            .summary
            .write_json(&mut out)
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        String::from_utf8(out).map_err(|e| PyRuntimeError::new_err(e.to_string()))
    }

    /// The time histories: the baseline's cases at the report speed (`"report"`), then every
    /// case that kept one (`time_histories = true`; `"case"`, with its index in `cases`), then
    /// the optimum's at the report speed (`"optimum"`). Each is a dict with `source`, `case`,
    /// `coupling`, `speed_kmh` and the arrays.
    fn histories<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        let mut out = Vec::new();
        let mut add = |source: &str, index: Option<usize>, r: &maglev_design::study::CaseResult| {
            let Some(h) = &r.history else {
                return Ok::<(), PyErr>(());
            };
            let d = history_dict(py, h)?;
            d.set_item("source", source)?;
            d.set_item("case", index)?;
            d.set_item(
                "coupling",
                maglev_design::io::output::coupling_name(r.coupling),
            )?;
            d.set_item("speed_kmh", maglev_design::m_s_to_kmh(r.speed_m_s))?;
            // The load's position along the unit, m (x = v t from entry).
            let x: Vec<f64> = h.t_s.iter().map(|t| r.speed_m_s * t).collect();
            d.set_item("x_m", x.into_pyarray(py))?;
            out.push(d);
            Ok(())
        };
        for r in &self.run.histories {
            add("report", None, r)?;
        }
        for (i, r) in self.run.results.iter().enumerate() {
            add("case", Some(i), r)?;
        }
        if let Some(d) = &self.run.design {
            for r in &d.optimum_histories {
                add("optimum", None, r)?;
            }
        }
        Ok(out)
    }

    /// A design study's record of evaluations: `variable_names`, `variables` (evaluations ×
    /// variables, in the keys' units), `seconds`, and per load case its `speeds_kmh` and, per
    /// quantity, an evaluations × speeds array. None without `[design]`.
    fn design_record<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let Some(d) = &self.run.design else {
            return Ok(None);
        };
        let p = &d.spec.problem;
        let s = &p.statement;
        let records = p.log.records();
        let nv = s.variables.len();
        let out = PyDict::new(py);
        let names: Vec<&str> = s.variables.iter().map(|v| v.key.as_str()).collect();
        out.set_item("variable_names", names)?;
        let x: Vec<Vec<f64>> = records.iter().map(|r| r.variables.clone()).collect();
        out.set_item("variables", matrix(py, &x, nv)?)?;
        let secs: Vec<f64> = records.iter().map(|r| r.seconds).collect();
        out.set_item("seconds", secs.into_pyarray(py))?;
        let cases = PyDict::new(py);
        for (c, spec) in s.cases.iter().enumerate() {
            let cd = PyDict::new(py);
            let speeds: Vec<f64> = spec
                .speeds_m_s
                .iter()
                .map(|v| maglev_design::m_s_to_kmh(*v))
                .collect();
            let ns = speeds.len();
            cd.set_item("speeds_kmh", speeds.into_pyarray(py))?;
            let quantities: std::collections::BTreeSet<_> = records
                .iter()
                .filter_map(|r| r.cases.get(c))
                .flat_map(|m| m.keys().copied())
                .collect();
            for q in quantities {
                let rows: Vec<Vec<f64>> = records
                    .iter()
                    .map(|r| {
                        let v = r.at_speeds(c, q);
                        if v.len() == ns {
                            v.to_vec()
                        } else {
                            vec![f64::NAN; ns]
                        }
                    })
                    .collect();
                cd.set_item(q.name(), matrix(py, &rows, ns)?)?;
            }
            cases.set_item(&spec.name, cd)?;
        }
        out.set_item("cases", cases)?;
        Ok(Some(out))
    }

    /// Writes the report, `summary.json` and the other outputs into `dir`, as the command
    /// line does (the folder appears only when complete); returns the folder.
    fn write_report(&self, py: Python<'_>, dir: PathBuf) -> PyResult<PathBuf> {
        compute(py, || self.run.write(&dir))?
            .map_err(|e| PyRuntimeError::new_err(format!("{}: {e}", dir.display())))
    }
}

/// Rows of equal length as a 2-D numpy array.
fn matrix<'py>(
    py: Python<'py>,
    rows: &[Vec<f64>],
    width: usize,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let flat: Vec<f64> = rows.iter().flatten().copied().collect();
    flat.into_pyarray(py).reshape([rows.len(), width])
}

/// Panics inside the core's computation, so that the tests can see a panic arrive as
/// `InternalError` rather than abort the interpreter.
#[pyfunction]
fn _panic_for_tests(py: Python<'_>) -> PyResult<()> {
    compute(py, || {
        panic!("a panic raised on purpose by _panic_for_tests")
    })
}

/// The compiled core of the `maglev_design` package.
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add_class::<Problem>()?;
    m.add_class::<RunResult>()?;
    m.add_function(wrap_pyfunction!(_panic_for_tests, m)?)?;
    m.add("ProblemError", py.get_type::<ProblemError>())?;
    m.add("NumericalError", py.get_type::<NumericalError>())?;
    m.add("InternalError", py.get_type::<InternalError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
