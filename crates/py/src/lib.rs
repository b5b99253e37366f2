//! `debris_sph._native`: the Rust side of the Python package `debris_sph` (pyo3, abi3 ≥ 3.9).
//! Cases are loaded, overridden and validated by the same code as the CLI's; a run releases the
//! GIL and takes it back only to report progress and to check for Ctrl-C; errors arrive as
//! `CaseError` / `SimulationError` with the CLI's message. The Python layer
//! (`python/debris_sph`) adds the `Result` reader (h5py), progress bars and ensembles.

use debris_sph::case::{BuiltCase, Case, CaseError as RustCaseError};
use debris_sph::run::{self as runner, Control, Progress, RunError, RunOptions, RunSummary};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::create_exception;
use pyo3::exceptions::{PyException, PyUserWarning, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use std::path::PathBuf;
use std::sync::{mpsc, Arc, Mutex};
use std::time::{Duration, Instant};

create_exception!(_native, CaseError, PyValueError, "A case file or an override that makes no sense: the message names the key and its line.");
create_exception!(_native, SimulationError, PyException, "A run that stopped: the message names the cause; results up to then are in the output file.");

fn case_err(e: RustCaseError) -> PyErr {
    CaseError::new_err(e.to_string())
}

/// A Python value → a TOML value.
fn to_toml(v: &Bound<'_, PyAny>) -> PyResult<toml::Value> {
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
        let mut t = toml::value::Table::new();
        for (k, x) in d.iter() {
            t.insert(k.extract::<String>()?, to_toml(&x)?);
        }
        return Ok(toml::Value::Table(t));
    }
    if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
        return Ok(toml::Value::Array(v.try_iter()?.map(|x| to_toml(&x?)).collect::<PyResult<_>>()?));
    }
    // numpy scalars and arrays, and anything else with float() or tolist().
    if let Ok(l) = v.call_method0("tolist") {
        return to_toml(&l);
    }
    if let Ok(f) = v.call_method0("__float__") {
        return Ok(toml::Value::Float(f.extract()?));
    }
    Err(PyValueError::new_err(format!("cannot use a {} as a case value", v.get_type().name()?)))
}

/// A case: loaded from a file or text, overridden key by key, validated at every change.
#[pyclass(name = "NativeCase", module = "debris_sph._native", from_py_object)]
#[derive(Clone)]
pub struct NativeCase {
    inner: Case,
}

#[pymethods]
impl NativeCase {
    /// Load and validate a case file.
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<Self> {
        Ok(NativeCase { inner: Case::from_path(&path).map_err(case_err)? })
    }

    /// Parse TOML text; `origin` names it in messages, relative paths are read from `base_dir`.
    #[staticmethod]
    #[pyo3(signature = (text, origin = "<text>", base_dir = None))]
    fn from_toml(text: &str, origin: &str, base_dir: Option<PathBuf>) -> PyResult<Self> {
        Ok(NativeCase { inner: Case::from_text_in(text, origin, base_dir).map_err(case_err)? })
    }

    /// A case from a dict of the case format (nested dicts and lists, as the TOML would be).
    #[staticmethod]
    #[pyo3(signature = (value, origin = "<dict>", base_dir = None))]
    fn from_dict(value: &Bound<'_, PyDict>, origin: &str, base_dir: Option<PathBuf>) -> PyResult<Self> {
        let v = to_toml(value.as_any())?;
        let text = toml::to_string(&v).map_err(|e| CaseError::new_err(format!("{origin}: cannot write the dict as TOML: {e}")))?;
        Ok(NativeCase { inner: Case::from_text_in(&text, origin, base_dir).map_err(case_err)? })
    }

    /// Set keys (dotted paths, list items by index) to Python values, in place, each item
    /// (key, value): keys that only make sense together (mDBC walls and the layers they need)
    /// pass in either order (`Case::set_keys`).
    fn set_many(&mut self, items: Vec<(String, Bound<'_, PyAny>)>) -> PyResult<()> {
        let settings = items.iter().map(|(k, v)| Ok((k.clone(), to_toml(v)?))).collect::<PyResult<Vec<_>>>()?;
        self.inner.set_keys(&settings, "Python").map_err(case_err)
    }

    fn to_toml(&self) -> PyResult<String> {
        self.inner.to_toml().map_err(case_err)
    }

    #[getter]
    fn name(&self) -> String {
        self.inner.file.name.clone()
    }

    /// Simulated time, s.
    #[getter]
    fn t_end(&self) -> f64 {
        self.inner.file.time.t_end
    }

    #[getter]
    fn origin(&self) -> String {
        self.inner.origin.clone()
    }

    #[getter]
    fn base_dir(&self) -> Option<PathBuf> {
        self.inner.base_dir().map(|p| p.to_path_buf())
    }

    /// The keys overridden so far and what set them.
    fn overrides(&self) -> Vec<(String, String)> {
        self.inner.overrides().to_vec()
    }

    /// Generate the particles and return them as numpy arrays: `position` (N×3, m),
    /// `velocity` (N×3, m/s), `density` (kg/m³), `kind` (0 fluid, 1 boundary, 2 floating body),
    /// `object` (index into `info()["objects"]`) — to look at a case before running it.
    fn particles<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let built = py.detach(|| self.inner.build()).map_err(case_err)?;
        let p = built.simulation.particles();
        let n = p.len();
        let pos: Vec<f64> = (0..n).flat_map(|i| p.pos.get(i)).collect();
        let vel: Vec<f32> = (0..n).flat_map(|i| p.vel.get(i)).collect();
        let d = PyDict::new(py);
        d.set_item("position", PyArray1::from_vec(py, pos).reshape([n, 3])?)?;
        d.set_item("velocity", PyArray1::from_vec(py, vel).reshape([n, 3])?)?;
        d.set_item("density", PyArray1::from_slice(py, &p.rho))?;
        d.set_item("kind", PyArray1::from_vec(py, p.kind.iter().map(|k| *k as u8).collect::<Vec<u8>>()))?;
        d.set_item("object", PyArray1::from_slice(py, &p.object))?;
        Ok(d)
    }

    /// Build the case (generate the particles) and describe it.
    fn info<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let built = py.detach(|| self.inner.build()).map_err(case_err)?;
        let d = info_dict(py, &built)?;
        // One snapshot of the state at rest written and measured: its uncompressed bound (a
        // state at rest compresses better than a flowing one; `debris-sph info` times steps).
        let inner = &self.inner;
        let (built, size) = py.detach(move || {
            let size = debris_sph::output::snapshot_size(inner, &built);
            (built, size)
        });
        let size = size.map_err(|e| pyo3::exceptions::PyOSError::new_err(e.to_string()))?;
        d.set_item("snapshots", debris_sph::output::snapshot_count(built.t_end, built.output_interval))?;
        d.set_item("snapshot_bytes_uncompressed", size.raw)?;
        d.set_item("checkpoint_bytes", debris_sph::output::checkpoint_bytes(&self.inner, &built).map_err(case_err)?)?;
        Ok(d)
    }
}

fn info_dict<'py>(py: Python<'py>, built: &BuiltCase) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let sim = &built.simulation;
    let p = sim.params();
    d.set_item("dimensions", p.dim.count())?;
    d.set_item("dp", p.dp)?;
    d.set_item("h", p.h)?;
    d.set_item("c0", p.c0)?;
    d.set_item("particle_mass", p.mass)?;
    let parts = sim.particles();
    let fluid = parts.count(sph_core::ParticleKind::Fluid);
    let floating = parts.count(sph_core::ParticleKind::Floating);
    d.set_item("particles", parts.len())?;
    d.set_item("fluid_particles", fluid)?;
    d.set_item("boundary_particles", parts.len() - fluid - floating)?;
    d.set_item("floating_particles", floating)?;
    d.set_item("t_end", built.t_end)?;
    d.set_item("output_interval", built.output_interval)?;
    d.set_item("domain_min", p.settings.domain_min.to_vec())?;
    d.set_item("domain_max", p.settings.domain_max.to_vec())?;
    let objects = PyList::empty(py);
    for o in &built.objects {
        let od = PyDict::new(py);
        od.set_item("name", &o.name)?;
        od.set_item("kind", o.kind)?;
        od.set_item("particles", o.particles)?;
        od.set_item("min", o.min.to_vec())?;
        od.set_item("max", o.max.to_vec())?;
        objects.append(od)?;
    }
    d.set_item("objects", objects)?;
    d.set_item("gauges", built.gauges.iter().map(|g| g.name.clone()).collect::<Vec<_>>())?;
    Ok(d)
}

fn summary_dict<'py>(py: Python<'py>, s: &RunSummary) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("case", &s.case_name)?;
    d.set_item("particles_initial", s.particles_initial)?;
    d.set_item("particles_final", s.particles_final)?;
    d.set_item("fluid_initial", s.fluid_initial)?;
    d.set_item("steps", s.steps)?;
    d.set_item("sim_time", s.sim_time)?;
    d.set_item("wall_time_s", s.timing.wall_s)?;
    d.set_item("cpu_time_s", s.timing.cpu_s)?;
    d.set_item("threads", s.timing.threads)?;
    d.set_item("particle_steps", s.particle_steps)?;
    d.set_item("particle_steps_per_s", s.particle_steps_per_s())?;
    d.set_item("removed", s.removed_total())?;
    d.set_item("dt_clamped", s.dt_clamped)?;
    d.set_item("no_penetration_corrections", s.no_penetration)?;
    d.set_item("output", &s.output)?;
    d.set_item("xdmf", &s.xdmf)?;
    d.set_item("coupling_wall_time_s", s.coupling_wall_s)?;
    d.set_item("backend", &s.backend)?;
    let bodies = PyList::empty(py);
    for b in &s.bodies {
        let bd = PyDict::new(py);
        bd.set_item("name", &b.name)?;
        bd.set_item("mass", b.mass)?;
        bd.set_item("impact_force_x", b.impact_force_x)?;
        bd.set_item("impact_time", b.impact_time)?;
        bd.set_item("impact_force_x_sampled", b.impact_force_x_sampled)?;
        bd.set_item("impact_time_sampled", b.impact_time_sampled)?;
        bd.set_item("contact_peaks", b.contact_peaks.clone())?;
        bd.set_item("final_position", b.final_position.to_vec())?;
        bodies.append(bd)?;
    }
    d.set_item("bodies", bodies)?;
    Ok(d)
}

fn progress_dict<'py>(py: Python<'py>, p: &Progress) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("time", p.time)?;
    d.set_item("t_end", p.t_end)?;
    d.set_item("steps", p.steps)?;
    d.set_item("particles", p.particles)?;
    d.set_item("dt", p.dt)?;
    d.set_item("wall_s", p.wall_s)?;
    Ok(d)
}

/// Messages from the thread that does the work to the Python thread that watches it.
enum Msg<P, R> {
    Progress(P),
    Done(R),
    Failed(String),
}

/// Run `case` to its t_end on the CPU. The run goes on a thread of its own; the calling
/// (Python) thread waits for it with the GIL released, and takes the GIL back every `every`
/// seconds (wall) to check for Ctrl-C and to call `callback(progress: dict)`. A
/// KeyboardInterrupt, or an exception raised by the callback, stops the run cleanly at its next
/// step (the file stays readable, its status says why) and is raised again. Returns the run
/// summary.
#[pyfunction(name = "run")]
#[pyo3(signature = (case, out, threads = None, snapshots = true, callback = None, every = 0.2, backend = "cpu"))]
#[allow(clippy::too_many_arguments)]
fn run_case<'py>(
    py: Python<'py>,
    case: &NativeCase,
    out: PathBuf,
    threads: Option<usize>,
    snapshots: bool,
    callback: Option<Py<PyAny>>,
    every: f64,
    backend: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let gpu = match backend {
        "cpu" => false,
        "gpu" => true,
        b => return Err(PyValueError::new_err(format!("backend {b:?}: 'cpu' or 'gpu'"))),
    };
    let inner = case.inner.clone();
    let opts = RunOptions { out_dir: out, snapshots };
    // The CLI's disk check after the first step, raised in Python as a UserWarning.
    let (warn_tx, warn_rx) = mpsc::channel::<String>();
    let r = drive(py, threads, callback, every, progress_dict, run_finished, Some(warn_rx), move |on_progress| {
        let mut checked_progress = with_disk_check(&opts.out_dir, "`snapshots=False`", warn_tx, on_progress);
        if gpu {
            runner::run_gpu(&inner, &opts, &mut checked_progress)
        } else {
            runner::run(&inner, &opts, &mut checked_progress)
        }
    })?;
    run_result(py, r)
}

/// Whether a run's progress report is its last (t_end reached, to rounding).
fn run_finished(p: &Progress) -> bool {
    p.time >= p.t_end * (1.0 - 1e-12)
}

/// Continue the interrupted run in `out` from its checkpoint (written at every output interval
/// and when a run is interrupted); as [`run_case`] otherwise. On the same thread count the
/// results equal an uninterrupted run's bit for bit.
#[pyfunction(name = "resume")]
#[pyo3(signature = (out, threads = None, callback = None, every = 0.2))]
fn resume_run<'py>(py: Python<'py>, out: PathBuf, threads: Option<usize>, callback: Option<Py<PyAny>>, every: f64) -> PyResult<Bound<'py, PyDict>> {
    // The disk check as in `run`, for the snapshots still to write.
    let (warn_tx, warn_rx) = mpsc::channel::<String>();
    let r = drive(py, threads, callback, every, progress_dict, run_finished, Some(warn_rx), move |on_progress| {
        let mut checked_progress = with_disk_check(&out, "a run with `snapshots=False`", warn_tx, on_progress);
        runner::resume(&out, &mut checked_progress)
    })?;
    run_result(py, r)
}

/// The run's disk check ([`runner::with_disk_check`]) in Python's words, each warning sent to
/// `warnings`, which [`drive`] raises as a UserWarning; `no_snapshots` says how a run writes none.
fn with_disk_check<'a>(
    dir: &'a std::path::Path,
    no_snapshots: &'a str,
    warnings: mpsc::Sender<String>,
    progress: &'a mut dyn FnMut(&Progress) -> Control,
) -> impl FnMut(&Progress) -> Control + 'a {
    let warn = move |w| {
        let _ = warnings.send(w);
    };
    runner::with_disk_check(dir, "`debris_sph.resume(out)`", no_snapshots, warn, progress)
}

fn run_result<'py>(py: Python<'py>, r: Result<RunSummary, runner::RunFailure>) -> PyResult<Bound<'py, PyDict>> {
    match r {
        Ok(summary) => summary_dict(py, &summary),
        Err(failure) => match &failure.error {
            RunError::Case(e) => Err(CaseError::new_err(e.to_string())),
            _ => Err(SimulationError::new_err(failure.to_string())),
        },
    }
}

/// The speed–accuracy study of `case` (`debris-sph study convergence`): every variant at every
/// dp, the measure compared with the case's reference and with the finest run. `variants`:
/// strings `"NAME: key=value; key=value"`. `callback(progress: dict)` is called at the start of
/// every run and as it goes (variant, dp, run, runs, time, t_end, particles); Ctrl-C or an
/// exception in it stops the study. Returns {measure, quantity, reference, rows, variants,
/// markdown, csv}.
#[pyfunction(name = "convergence")]
#[pyo3(signature = (case, dps, measure = None, variants = Vec::new(), threads = None, callback = None, every = 0.2))]
#[allow(clippy::too_many_arguments)]
fn convergence_study<'py>(
    py: Python<'py>,
    case: &NativeCase,
    dps: Vec<f64>,
    measure: Option<String>,
    variants: Vec<String>,
    threads: Option<usize>,
    callback: Option<Py<PyAny>>,
    every: f64,
) -> PyResult<Bound<'py, PyDict>> {
    use debris_sph::convergence::{convergence, StudyError, StudyProgress, StudySpec, Variant};
    let variants = variants.iter().map(|v| Variant::parse(v)).collect::<Result<Vec<_>, _>>().map_err(|e| PyValueError::new_err(e.to_string()))?;
    let spec = StudySpec { dps, measure, variants };
    let base = case.inner.clone();
    let r = drive(
        py,
        threads,
        callback,
        every,
        study_progress_dict,
        |p: &StudyProgress| p.time == 0.0,
        None,
        move |on_progress| convergence(&base, &spec, on_progress),
    )?;
    let c = r.map_err(|e| match e {
        StudyError::Case(e) => CaseError::new_err(e.to_string()),
        StudyError::Setup(m) => PyValueError::new_err(m),
        e => SimulationError::new_err(e.to_string()),
    })?;
    let d = PyDict::new(py);
    d.set_item("measure", &c.measure)?;
    d.set_item("quantity", &c.quantity)?;
    d.set_item("reference", c.reference.as_ref().map(|r| r.0.clone()))?;
    let rows = PyList::empty(py);
    for r in &c.rows {
        let x = PyDict::new(py);
        x.set_item("variant", &r.variant)?;
        x.set_item("dp", r.dp)?;
        x.set_item("particles", r.particles)?;
        x.set_item("steps", r.steps)?;
        x.set_item("wall_s", r.wall_s)?;
        x.set_item("particle_steps", r.particle_steps)?;
        x.set_item("error", r.error)?;
        x.set_item("reference_error", r.reference_error)?;
        x.set_item("reference_deviation", r.reference_deviation)?;
        x.set_item("peak", r.peak)?;
        x.set_item("failure", &r.failure)?;
        rows.append(x)?;
    }
    d.set_item("rows", rows)?;
    let vs = PyList::empty(py);
    for v in &c.variants {
        let x = PyDict::new(py);
        x.set_item("name", &v.name)?;
        x.set_item("settings", &v.settings)?;
        x.set_item("observed_order", v.observed_order)?;
        x.set_item("peak_extrapolated", v.peak_extrapolated)?;
        vs.append(x)?;
    }
    d.set_item("variants", vs)?;
    d.set_item("markdown", c.markdown())?;
    d.set_item("csv", c.csv())?;
    Ok(d)
}

fn study_progress_dict<'py>(py: Python<'py>, p: &debris_sph::convergence::StudyProgress) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("variant", &p.variant)?;
    d.set_item("dp", p.dp)?;
    d.set_item("run", p.run)?;
    d.set_item("runs", p.runs)?;
    d.set_item("time", p.time)?;
    d.set_item("t_end", p.t_end)?;
    d.set_item("particles", p.particles)?;
    Ok(d)
}

/// Run `job` on a thread of its own (with `threads` workers) while this thread waits with the
/// GIL released, relays progress to `callback` (at most every `every` seconds, and always when
/// `always(progress)`), raises each message from `warnings` as a Python UserWarning and turns
/// Ctrl-C into a clean stop.
#[allow(clippy::too_many_arguments)]
fn drive<'py, P: Clone + Send + 'static, R: Send + 'static>(
    py: Python<'py>,
    threads: Option<usize>,
    callback: Option<Py<PyAny>>,
    every: f64,
    to_dict: fn(Python<'py>, &P) -> PyResult<Bound<'py, PyDict>>,
    always: fn(&P) -> bool,
    warnings: Option<mpsc::Receiver<String>>,
    job: impl FnOnce(&mut dyn FnMut(&P) -> Control) -> R + Send + 'static,
) -> PyResult<R> {
    let stop: Arc<Mutex<Option<String>>> = Arc::new(Mutex::new(None));
    let (tx, rx) = mpsc::channel::<Msg<P, R>>();
    let every = every.max(0.0);
    let stop_flag = Arc::clone(&stop);
    let worker = std::thread::spawn(move || {
        let mut last = Instant::now();
        let progress_tx = tx.clone();
        let mut on_progress = |p: &P| {
            if let Some(reason) = stop_flag.lock().unwrap().clone() {
                return Control::Stop(reason);
            }
            if always(p) || last.elapsed().as_secs_f64() >= every {
                last = Instant::now();
                let _ = progress_tx.send(Msg::Progress(p.clone()));
            }
            Control::Continue
        };
        let msg = match threads {
            Some(n) => match rayon::ThreadPoolBuilder::new().num_threads(n).build() {
                Ok(pool) => Msg::Done(pool.install(|| job(&mut on_progress))),
                Err(e) => Msg::Failed(format!("cannot start {n} threads: {e}")),
            },
            None => Msg::Done(job(&mut on_progress)),
        };
        let _ = tx.send(msg);
    });
    // (A Mutex so that the waiting closure is Send, as detaching requires.)
    let rx = Mutex::new(rx);
    let mut pending: Option<PyErr> = None;
    let wait = Duration::from_secs_f64(every.clamp(0.01, 0.5));
    let result = loop {
        let msg = py.detach(|| rx.lock().unwrap().recv_timeout(wait));
        if pending.is_none() {
            if let Err(e) = py.check_signals() {
                *stop.lock().unwrap() = Some("KeyboardInterrupt".into());
                pending = Some(e);
            }
        }
        // A warning filter that turns warnings into errors stops the run as a callback's
        // exception does.
        while let Some(w) = warnings.as_ref().and_then(|rx| rx.try_recv().ok()) {
            if pending.is_some() {
                break;
            }
            let text = std::ffi::CString::new(w.replace('\0', " ")).unwrap_or_default();
            // Stack level 2: the line that called `debris_sph.run`, not the package's own call.
            if let Err(e) = PyErr::warn(py, &py.get_type::<PyUserWarning>(), &text, 2) {
                *stop.lock().unwrap() = Some(format!("a warning raised {e}"));
                pending = Some(e);
            }
        }
        match msg {
            Ok(Msg::Progress(p)) => {
                if let (Some(cb), None) = (&callback, &pending) {
                    if let Err(e) = to_dict(py, &p).and_then(|d| cb.call1(py, (d,))) {
                        *stop.lock().unwrap() = Some(format!("the progress callback raised {e}"));
                        pending = Some(e);
                    }
                }
            }
            Ok(Msg::Done(r)) => break Ok(r),
            Ok(Msg::Failed(m)) => break Err(m),
            Err(mpsc::RecvTimeoutError::Timeout) => {}
            Err(mpsc::RecvTimeoutError::Disconnected) => break Err("the worker thread ended without a result".to_string()),
        }
    };
    let _ = py.detach(|| worker.join());
    if let Some(e) = pending {
        return Err(e);
    }
    result.map_err(SimulationError::new_err)
}

/// The version of the Rust library.
#[pyfunction]
fn version() -> &'static str {
    env!("CARGO_PKG_VERSION")
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<NativeCase>()?;
    m.add_function(wrap_pyfunction!(run_case, m)?)?;
    m.add_function(wrap_pyfunction!(resume_run, m)?)?;
    m.add_function(wrap_pyfunction!(convergence_study, m)?)?;
    m.add_function(wrap_pyfunction!(version, m)?)?;
    m.add("CaseError", m.py().get_type::<CaseError>())?;
    m.add("SimulationError", m.py().get_type::<SimulationError>())?;
    Ok(())
}
