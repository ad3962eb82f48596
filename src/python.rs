//! The Python package `impactless` (feature `python`; `pip install .` builds it with maturin,
//! README "Python package"). Each function resolves its input exactly as the command line does
//! and calls the same library function; bad input raises `ValueError` with the command line's
//! one-line messages (one line per problem), a failed computation `RuntimeError`.

use crate::app::input::InputOptions;
use crate::config::Precision;
use crate::export::{Coordinates, Format};
use crate::failure::{BadInput, Failure};
use crate::progress::{with_cancel, Cancel, Quiet};
use crate::report::WalkColumns;
use crate::scalar::Decimal;
use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

fn py_err(e: Failure) -> PyErr {
    match e {
        Failure::BadInput(b) => PyValueError::new_err(b.0),
        other => PyRuntimeError::new_err(other.to_string()),
    }
}

/// Runs `f` (a long library call) on a worker thread while this thread, without the GIL
/// between checks, watches for signals every 50 ms: on Ctrl-C (`Python::check_signals`
/// raises `KeyboardInterrupt`) it sets the library's [`Cancel`] flag, waits for the worker to
/// stop at its next check, and raises. The library knows only the flag.
fn interruptible<T: Send>(
    py: Python<'_>,
    f: impl FnOnce() -> Result<T, Failure> + Send,
) -> PyResult<T> {
    let cancel = Cancel::new();
    std::thread::scope(|scope| {
        let (done_tx, done_rx) = std::sync::mpsc::channel::<()>();
        // A receiver is not shared between threads; behind a mutex the GIL-free wait may use it.
        let done_rx = std::sync::Mutex::new(done_rx);
        let worker = std::thread::Builder::new()
            // The size of a main thread's stack: the library's recursion depth is the CLI's.
            .stack_size(8 << 20)
            .spawn_scoped(scope, {
                let cancel = cancel.clone();
                move || {
                    let out = with_cancel(&cancel, f);
                    let _ = done_tx.send(());
                    out
                }
            })
            .map_err(|e| PyRuntimeError::new_err(format!("cannot start the computation: {e}")))?;
        loop {
            let finished = py.detach(|| {
                !matches!(
                    done_rx
                        .lock()
                        .expect("only this thread waits")
                        .recv_timeout(std::time::Duration::from_millis(50)),
                    Err(std::sync::mpsc::RecvTimeoutError::Timeout)
                )
            });
            if finished {
                break;
            }
            if let Err(interrupt) = py.check_signals() {
                cancel.cancel();
                let _ = py.detach(|| worker.join());
                return Err(interrupt);
            }
        }
        match worker.join() {
            Ok(out) => out.map_err(py_err),
            Err(_) => Err(PyRuntimeError::new_err("the computation panicked")),
        }
    })
}

fn bad(e: BadInput) -> PyErr {
    PyValueError::new_err(e.0)
}

/// The text of a Python value (`str()`): `0.01` for the float 0.01, so a float argument is
/// read as the decimal it prints as, never as its binary value.
fn text_of(v: &Bound<'_, PyAny>) -> PyResult<String> {
    Ok(v.str()?.to_string())
}

fn options(
    config: Option<PathBuf>,
    steps: Option<u32>,
    dt: Option<&Bound<'_, PyAny>>,
) -> PyResult<InputOptions> {
    let dt = match dt {
        None => None,
        Some(v) => {
            let t = text_of(v)?;
            Some(
                t.parse::<Decimal>()
                    .map_err(|e| PyValueError::new_err(format!("dt: {e}")))?,
            )
        }
    };
    Ok(InputOptions {
        config,
        steps,
        dt,
        max_rows: None,
    })
}

fn precision_of(v: &Bound<'_, PyAny>) -> PyResult<Precision> {
    let t = text_of(v)?;
    t.parse::<Precision>()
        .map_err(|e| PyValueError::new_err(format!("precision: {e}")))
}

/// The nominal impactless walk as columns.
///
/// Arguments: ``config`` a TOML file (``impactless config --default`` prints one), ``steps``
/// the number of steps K (default 6), ``dt`` the sampling interval in s as an exact decimal
/// (a float is read as the decimal it prints as; default 0.01), ``precision`` ``"f64"`` or
/// MPFR bits (e.g. 256), ``coordinates`` ``"absolute"`` (the paper's y) or ``"joint"`` (the
/// exported model's joint coordinates, README "Joint-coordinate CSV").
///
/// Returns a dict of the CSV's columns (README "CSV columns"): ``t`` in s, ``x_H``, ``y_H`` in
/// m, angles in rad, ``d_*`` per s, ``dd_*`` per s², ``tau_*`` in N·m, ``F_*`` in N, ``M_*`` in
/// N·m, each a float64 numpy array; ``phase`` and ``standing_leg`` arrays of strings. With MPFR
/// precision also ``text``: a dict of the same numeric columns as arrays of the exact decimal
/// text the CSV prints.
#[pyfunction]
#[pyo3(signature = (config=None, steps=None, dt=None, precision=None, coordinates="absolute"))]
fn walk<'py>(
    py: Python<'py>,
    config: Option<PathBuf>,
    steps: Option<u32>,
    dt: Option<&Bound<'py, PyAny>>,
    precision: Option<&Bound<'py, PyAny>>,
    coordinates: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let opts = options(config, steps, dt)?;
    let precision = match precision {
        None => Precision::F64,
        Some(p) => precision_of(p)?,
    };
    let coordinates = coordinates
        .parse::<Coordinates>()
        .map_err(|e| PyValueError::new_err(format!("coordinates: {e}")))?;
    let columns = interruptible(py, || {
        crate::app::walk::columns(&opts, coordinates, precision, &Quiet)
    })?;
    walk_dict(py, columns)
}

/// The dict `walk` returns (and `simulate`'s `columns`), from the columns the library computed: `t`, `phase`,
/// `standing_leg`, then the other numeric columns in the CSV's order, float64 arrays (the
/// computed values' nearest f64), and for an MPFR walk `text`, the CSV's text of every
/// numeric column.
fn walk_dict(py: Python<'_>, columns: WalkColumns) -> PyResult<Bound<'_, PyDict>> {
    let WalkColumns {
        names,
        values,
        texts,
        phase,
        standing_leg,
    } = columns;
    let numpy = py.import("numpy")?;
    let out = PyDict::new(py);
    let mut values = names.iter().zip(values);
    if let Some((name, t)) = values.next() {
        out.set_item(name, PyArray1::from_vec(py, t))?;
    }
    out.set_item("phase", numpy.call_method1("array", (phase,))?)?;
    out.set_item(
        "standing_leg",
        numpy.call_method1("array", (standing_leg,))?,
    )?;
    for (name, column) in values {
        out.set_item(name, PyArray1::from_vec(py, column))?;
    }
    if let Some(texts) = texts {
        let text = PyDict::new(py);
        for (name, column) in names.iter().zip(texts) {
            text.set_item(name, numpy.call_method1("array", (column,))?)?;
        }
        out.set_item("text", text)?;
    }
    Ok(out)
}

/// The closed loop (README "Closed loop"): the feedback law of Eqs. (10)–(13) on a simulated
/// biped, as ``impactless simulate``.
///
/// Arguments: ``scenario`` ``"nominal"``, ``"offset"``, ``"mass"``, ``"push"`` or ``"noise"``
/// (default: the config's ``[perturbation]``, else nominal), ``feedback`` (``False``: τ_n only),
/// ``step`` the integrator step bound in s (exact decimal, default 0.004), ``seed`` of the
/// measurement noise, ``config``, ``steps``, ``dt``, ``precision`` as in :func:`walk`.
///
/// Returns a dict: ``summary``, the per-step summary of ``impactless simulate --json``
/// (touchdown impulses in N·s and N·m·s, gaps in m and rad, ``fell``, …), and ``columns``, the
/// rows as :func:`walk` returns them (the plant's y, ẏ, ÿ, the τ applied in N·m, the reactions
/// in N and N·m) plus ``phi_star`` (m or rad), ``dlam_*`` (N, N·m) and ``dtau_*`` (N·m).
#[pyfunction]
#[pyo3(signature = (scenario=None, feedback=true, config=None, steps=None, dt=None, step=None, precision=None, seed=None))]
#[allow(clippy::too_many_arguments)]
fn simulate<'py>(
    py: Python<'py>,
    scenario: Option<String>,
    feedback: bool,
    config: Option<PathBuf>,
    steps: Option<u32>,
    dt: Option<&Bound<'py, PyAny>>,
    step: Option<&Bound<'py, PyAny>>,
    precision: Option<&Bound<'py, PyAny>>,
    seed: Option<u64>,
) -> PyResult<Bound<'py, PyDict>> {
    use crate::app::simulate::{simulate_output, SimulateOptions};
    let input = options(config, steps, dt)?;
    let step = match step {
        None => None,
        Some(v) => Some(
            text_of(v)?
                .parse::<Decimal>()
                .map_err(|e| PyValueError::new_err(format!("step: {e}")))?,
        ),
    };
    let precision = match precision {
        None => Precision::F64,
        Some(p) => precision_of(p)?,
    };
    let opts = SimulateOptions {
        input,
        scenario,
        no_feedback: !feedback,
        step,
        precision: Some(precision),
        seed,
        json: true,
    };
    let out = interruptible(py, || simulate_output(&opts))?;
    let summary = String::from_utf8(out.summary).expect("the summary is UTF-8");
    let result = PyDict::new(py);
    result.set_item(
        "summary",
        py.import("json")?.call_method1("loads", (summary,))?,
    )?;
    result.set_item("columns", walk_dict(py, out.columns)?)?;
    Ok(result)
}

/// The model as URDF or MJCF text (``format`` ``"urdf"`` or ``"mjcf"``), from ``config`` (a
/// TOML file) or Table 1. Lengths in m, masses in kg, inertias about the centres of mass in
/// kg·m² (spec/07-interoperability.md).
///
/// ``contact=True`` (MJCF only): feet that touch the ground, as ``impactless export --format
/// mjcf --contact`` (spec/07 §7.8).
#[pyfunction]
#[pyo3(signature = (format="urdf", config=None, contact=false))]
fn export(format: &str, config: Option<PathBuf>, contact: bool) -> PyResult<String> {
    let format = format
        .parse::<Format>()
        .map_err(|e| PyValueError::new_err(format!("format: {e}")))?;
    if contact {
        return crate::app::export::contact_text(format, config.as_deref()).map_err(bad);
    }
    crate::app::export::export_text(format, config.as_deref()).map_err(bad)
}

/// The precision-drift report of f64 against MPFR with ``precision`` bits (default 256), as
/// the dict of ``impactless drift --json``. ``config``, ``steps``, ``dt`` as in :func:`walk`.
#[pyfunction]
#[pyo3(signature = (config=None, steps=None, dt=None, precision=256))]
fn drift<'py>(
    py: Python<'py>,
    config: Option<PathBuf>,
    steps: Option<u32>,
    dt: Option<&Bound<'py, PyAny>>,
    precision: u32,
) -> PyResult<Bound<'py, PyAny>> {
    use crate::reference::{MAX_PRECISION, MIN_PRECISION};
    if !(MIN_PRECISION..=MAX_PRECISION).contains(&precision) {
        // The command line's text (`drift --precision`), after the argument's name.
        return Err(PyValueError::new_err(format!(
            "precision: {}",
            crate::analysis::drift::reference_bits_rule()
        )));
    }
    let opts = options(config, steps, dt)?;
    let report = interruptible(py, || {
        crate::app::drift::drift(&opts, precision, &crate::progress::Quiet)
    })?;
    py.import("json")?.call_method1("loads", (report.json(),))
}

/// Certifies the walk CSV ``file`` of another implementation against this reference in
/// ``against`` arithmetic (``"f64"`` or bits, default 256) with tolerance ``tol`` relative to
/// each column's peak; the dict of ``impactless compare --json`` (``pass`` is the verdict).
#[pyfunction]
#[pyo3(signature = (file, config=None, steps=None, dt=None, against=None, tol=1e-9))]
fn compare<'py>(
    py: Python<'py>,
    file: PathBuf,
    config: Option<PathBuf>,
    steps: Option<u32>,
    dt: Option<&Bound<'py, PyAny>>,
    against: Option<&Bound<'py, PyAny>>,
    tol: f64,
) -> PyResult<Bound<'py, PyAny>> {
    if crate::analysis::check_tolerance(tol).is_err() {
        // The command line's text (`compare --tol`), after the argument's name.
        return Err(PyValueError::new_err(format!(
            "tol: {}",
            crate::analysis::TOLERANCE_RULE
        )));
    }
    let opts = options(config, steps, dt)?;
    let against = match against {
        None => Precision::Bits(crate::reference::DEFAULT_PRECISION),
        Some(a) => precision_of(a)?,
    };
    let report = interruptible(py, || {
        crate::app::compare::compare(&file, &opts, against, tol)
    })?;
    py.import("json")?.call_method1("loads", (report.json(),))
}

/// The values of a 1-D float input `v` (a numpy float64 array, or any sequence of numbers)
/// into `out`, which must have exactly their number; `name` and `what` word the error.
fn read_values(v: &Bound<'_, PyAny>, out: &mut [f64], name: &str, what: &str) -> PyResult<()> {
    let wrong = |got: usize| {
        PyValueError::new_err(format!(
            "{name}: expected {} values ({what}), got {got}",
            out.len()
        ))
    };
    if let Ok(a) = v.cast::<PyArray1<f64>>() {
        let ro = a.readonly();
        let values = ro.as_slice()?;
        if values.len() != out.len() {
            return Err(wrong(values.len()));
        }
        out.copy_from_slice(values);
        return Ok(());
    }
    let values: Vec<f64> = v.extract().map_err(|_| {
        PyValueError::new_err(format!(
            "{name}: expected a sequence of {} numbers ({what})",
            out.len()
        ))
    })?;
    if values.len() != out.len() {
        return Err(wrong(values.len()));
    }
    out.copy_from_slice(&values);
    Ok(())
}

fn control_err(e: crate::control::ControlError) -> PyErr {
    match e {
        crate::control::ControlError::Walk(_) => PyRuntimeError::new_err(e.to_string()),
        _ => PyValueError::new_err(e.to_string()),
    }
}

fn leg_name(leg: crate::model::Leg) -> &'static str {
    match leg {
        crate::model::Leg::R => "R",
        crate::model::Leg::L => "L",
    }
}

fn phase_dict<'py>(
    py: Python<'py>,
    p: &crate::control::PhaseAt<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    use crate::program::PhaseKind;
    let d = PyDict::new(py);
    d.set_item("name", &p.name)?;
    d.set_item("index", p.index)?;
    let double = p.kind == PhaseKind::Double;
    d.set_item("kind", if double { "double" } else { "single" })?;
    d.set_item("standing_leg", leg_name(p.standing))?;
    let other = leg_name(p.other_leg());
    d.set_item("managed_leg", double.then_some(other))?;
    d.set_item("swing_leg", (!double).then_some(other))?;
    d.set_item("t_local", p.t_local)?;
    d.set_item("start", p.start)?;
    d.set_item("end", p.end)?;
    Ok(d)
}

fn array<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v)
}

/// The feedback controller of the paper's Sec. 3 (Eqs. 10–13) for another simulator or a
/// robot, called once per control step (spec/07-interoperability.md §7.7).
///
/// ``Controller(config=None, feedback=True, coordinates="joint", steps=None)``: the nominal
/// walk, gains (``[feedback]``) and force program of ``config`` (a TOML file; Table 1 and the
/// defaults without one), resolved and validated as ``impactless simulate`` does (bad input
/// raises ``ValueError`` with its messages). ``feedback=False``: τ = τ_n only.
///
/// ``coordinates="joint"``: states are the exported model's joint coordinates
/// ``q = [hip_x, hip_z, trunk_angle, R_hip, R_knee, R_ankle, L_hip, L_knee, L_ankle]`` (m,
/// rad) and ``v`` (m/s, rad/s), the reaction the ankle wrench ``[fx, fz, my]`` (N, N, N·m;
/// the ground's force on the foot at ``i_ankle_frame``, world axes; ``my = −M``).
/// ``coordinates="absolute"``: the paper's ``y = [x_H, y_H, th_R1, th_R2, th_R3, th_L1,
/// th_L2, th_L3, th_T]``, ``ẏ`` and ``[F_x, F_y, M]``. τ is the six hinge torques
/// ``R_hip, R_knee, R_ankle, L_hip, L_knee, L_ankle`` in N·m in both.
///
/// Time ``t`` in s from 0 to ``end``; a call at a phase switch belongs to the new phase
/// (right-continuous). The force integral of Eq. (11) is kept by the object: calls must not
/// go back in time (``reset()`` starts over).
#[pyclass(name = "Controller", module = "impactless")]
struct PyController {
    inner: crate::control::StepController<f64>,
    last: Option<crate::control::Command<f64>>,
}

#[pymethods]
impl PyController {
    #[new]
    #[pyo3(signature = (config=None, feedback=true, coordinates="joint", steps=None))]
    fn new(
        config: Option<PathBuf>,
        feedback: bool,
        coordinates: &str,
        steps: Option<u32>,
    ) -> PyResult<Self> {
        use crate::app::simulate::{resolved_setup, SimulateOptions};
        let coordinates = coordinates
            .parse::<Coordinates>()
            .map_err(|e| PyValueError::new_err(format!("coordinates: {e}")))?;
        let opts = SimulateOptions {
            input: options(config, steps, None)?,
            no_feedback: !feedback,
            ..SimulateOptions::default()
        };
        let (_, setup) = resolved_setup(&opts).map_err(py_err)?;
        let inner = crate::control::StepController::new(
            &setup.model,
            &setup.gait,
            &setup.gains,
            feedback,
            coordinates,
        )
        .map_err(|e| py_err(Failure::Computation(e)))?;
        Ok(PyController { inner, last: None })
    }

    /// The end of the walk, s.
    #[getter]
    fn end(&self) -> f64 {
        *self.inner.end()
    }

    /// Whether Δτ is applied.
    #[getter]
    fn feedback(&self) -> bool {
        self.inner.feedback()
    }

    /// The joint names in the order of ``q`` (the exported model's).
    #[getter]
    fn joints(&self) -> Vec<&'static str> {
        crate::export::JOINT_NAMES.to_vec()
    }

    /// The torques τ = τ_n + Δτ (Eq. 11), N·m, of the hinges R_hip, R_knee, R_ankle, L_hip,
    /// L_knee, L_ankle, at time ``t`` (s) from the measured state ``q`` (m, rad), ``v`` (m/s,
    /// rad/s) and, in double support, the managed leg's measured ``wrench`` (N, N, N·m; see
    /// the class; ``None``: no force feedback). A numpy float64 array of 6. Advances the
    /// force integral; ``last()`` gives the parts of this call.
    #[pyo3(signature = (t, q, v, wrench=None))]
    fn torque<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
        q: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        wrench: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let what = match self.inner.coordinates() {
            Coordinates::Joint => ("joint coordinates", "[fx, fz, my]"),
            Coordinates::Absolute => ("the paper's coordinates", "[F_x, F_y, M]"),
        };
        let mut x = crate::model::Coords::<f64>::zeros();
        let mut xd = crate::model::Coords::<f64>::zeros();
        read_values(q, x.as_mut_slice(), "q", what.0)?;
        read_values(v, xd.as_mut_slice(), "v", what.0)?;
        let mut w = crate::model::Reaction::<f64>::zeros();
        let reaction = match wrench {
            Some(wv) if !wv.is_none() => {
                read_values(wv, w.as_mut_slice(), "wrench", what.1)?;
                Some(&w)
            }
            _ => None,
        };
        let cmd = self
            .inner
            .command(&t, &x, &xd, reaction)
            .map_err(control_err)?;
        let out = array(py, cmd.tau.as_slice());
        self.last = Some(cmd);
        Ok(out)
    }

    /// The parts of the last ``torque`` call: ``tau``, ``dtau`` (Δτ), ``tau_n`` (N·m, 6 each),
    /// ``phi_star``, ``dphi_star`` (φ*, φ̇* in the rows of φ, Eqs. 14–15: m or rad and per s; 9
    /// each, rows that are not program constraints 0), ``phi_star_max``, ``dlam``
    /// (Δλ_b = λ_b − λ_bn, [N, N, N·m], 0 in single support or without a wrench), ``lambda_bn``,
    /// ``integral`` (∫Δλ_b dt, N·s, N·s, N·m·s), ``phase`` (as :meth:`phase`). ``None`` before
    /// the first call.
    fn last<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let Some(c) = &self.last else {
            return Ok(None);
        };
        let d = PyDict::new(py);
        d.set_item("tau", array(py, c.tau.as_slice()))?;
        d.set_item("dtau", array(py, c.delta_tau.as_slice()))?;
        d.set_item("tau_n", array(py, c.tau_n.as_slice()))?;
        d.set_item("phi_star", array(py, c.phi_star.as_slice()))?;
        d.set_item("dphi_star", array(py, c.dphi_star.as_slice()))?;
        d.set_item("phi_star_max", c.phi_star_max)?;
        d.set_item("dlam", array(py, c.delta_lambda.as_slice()))?;
        d.set_item("lambda_bn", array(py, c.lambda_bn.as_slice()))?;
        d.set_item("integral", array(py, c.integral.as_slice()))?;
        d.set_item("phase", phase_dict(py, &c.phase)?)?;
        Ok(Some(d))
    }

    /// The phase of ``t`` (s): ``name`` (``SS0``, ``DS1``, …), ``index``, ``kind``
    /// (``"single"``/``"double"``), ``standing_leg``, ``managed_leg`` (DS) or ``swing_leg``
    /// (SS), ``t_local`` (s into the phase), ``start``, ``end`` (s). Right-continuous.
    fn phase<'py>(&self, py: Python<'py>, t: f64) -> PyResult<Bound<'py, PyDict>> {
        let p = self.inner.phase(&t).map_err(control_err)?;
        phase_dict(py, &p)
    }

    /// The nominal walk at ``t`` (s): ``y``, ``yd``, ``ydd`` (the paper's coordinates), ``q``,
    /// ``v``, ``a`` (joint coordinates; m, rad and their rates), ``tau`` (τ_n, N·m, 6),
    /// ``reaction_R``, ``reaction_L`` ([F_x, F_y, M], N, N·m), ``wrench_R``, ``wrench_L``
    /// ([fx, fz, my] at the ankle frames), ``phase`` (as :meth:`phase`).
    fn nominal<'py>(&self, py: Python<'py>, t: f64) -> PyResult<Bound<'py, PyDict>> {
        use crate::export::{ankle_wrench, to_joint};
        let (st, p) = self.inner.nominal(&t).map_err(control_err)?;
        let m = &st.motion;
        let d = PyDict::new(py);
        d.set_item("y", array(py, m.y.as_slice()))?;
        d.set_item("yd", array(py, m.yd.as_slice()))?;
        d.set_item("ydd", array(py, m.ydd.as_slice()))?;
        d.set_item("q", array(py, to_joint(&m.y).as_slice()))?;
        d.set_item("v", array(py, to_joint(&m.yd).as_slice()))?;
        d.set_item("a", array(py, to_joint(&m.ydd).as_slice()))?;
        d.set_item("tau", array(py, st.tau.as_slice()))?;
        for (leg, r) in ["R", "L"].into_iter().zip(&st.reactions) {
            d.set_item(format!("reaction_{leg}"), array(py, r.as_slice()))?;
            d.set_item(format!("wrench_{leg}"), array(py, &ankle_wrench(r)))?;
        }
        d.set_item("phase", phase_dict(py, &p)?)?;
        Ok(d)
    }

    /// Forgets the previous call and the force integral (to run the walk again).
    fn reset(&mut self) {
        self.inner.reset();
        self.last = None;
    }
}

/// The perturbation of a scenario as ``impactless simulate --scenario NAME`` applies it
/// (``name=None``: the config's ``[perturbation]``, else nominal): a dict of ``name``,
/// ``hip_offset`` (m), ``trunk_offset_deg`` (degrees), ``trunk_mass_scale``, ``push_force``
/// (N, forward, on the trunk centre of mass), ``push_start``, ``push_end`` (s; ``None``
/// without a push), ``noise_y``, ``noise_yd``, ``noise_lambda`` (standard deviations).
#[pyfunction]
#[pyo3(signature = (name=None, config=None))]
fn scenario<'py>(
    py: Python<'py>,
    name: Option<String>,
    config: Option<PathBuf>,
) -> PyResult<Bound<'py, PyDict>> {
    use crate::app::simulate::{resolved_setup, SimulateOptions};
    let opts = SimulateOptions {
        input: options(config, None, None)?,
        scenario: name,
        ..SimulateOptions::default()
    };
    let (name, setup) = resolved_setup(&opts).map_err(py_err)?;
    let p = &setup.perturbation;
    let end = crate::program::Timeline::new(&setup.gait).end();
    let window = p.push_window(&end);
    let d = PyDict::new(py);
    d.set_item("name", name)?;
    d.set_item("hip_offset", p.hip_offset.to_f64())?;
    d.set_item("trunk_offset_deg", p.trunk_offset_deg.to_f64())?;
    d.set_item("trunk_mass_scale", p.trunk_mass_scale.to_f64())?;
    d.set_item("push_force", p.push_force.to_f64())?;
    let secs = |q: &rug::Rational| <f64 as crate::scalar::Real>::from_rational(q);
    d.set_item("push_start", window.as_ref().map(|w| secs(&w.0)))?;
    d.set_item("push_end", window.as_ref().map(|w| secs(&w.1)))?;
    d.set_item("noise_y", p.noise_y.to_f64())?;
    d.set_item("noise_yd", p.noise_yd.to_f64())?;
    d.set_item("noise_lambda", p.noise_lambda.to_f64())?;
    Ok(d)
}

/// The points of a sweep over ``vary`` (``impactless sweep --vary`` texts, e.g.
/// ``"gait.v0=0.3:0.8:11"``) on the ``config`` file, in the CLI's point order (both force
/// programs unless ``gait.force_program`` is varied or set in the file, as the CLI): a list
/// of dicts {``section.key``: value text}, each the ``config_overrides`` of :func:`sweep_point`.
#[pyfunction]
#[pyo3(signature = (vary, config=None))]
fn sweep_grid<'py>(
    py: Python<'py>,
    vary: Vec<String>,
    config: Option<PathBuf>,
) -> PyResult<Vec<Bound<'py, PyDict>>> {
    let opts = options(config, None, None)?;
    let points = crate::app::sweep::grid_points(&vary, &opts).map_err(py_err)?;
    points
        .into_iter()
        .map(|pairs| {
            let d = PyDict::new(py);
            for (k, v) in pairs {
                d.set_item(k, v)?;
            }
            Ok(d)
        })
        .collect()
}

/// The CSV header line of ``impactless sweep`` over ``vary`` on the ``config`` file (without
/// newline).
#[pyfunction]
#[pyo3(signature = (vary, config=None))]
fn sweep_header(vary: Vec<String>, config: Option<PathBuf>) -> PyResult<String> {
    let opts = options(config, None, None)?;
    crate::app::sweep::header_of(&vary, &opts).map_err(py_err)
}

/// One point of a sweep: ``config_overrides`` {``"gait.v0"``: 0.5, ...} (values as decimals,
/// exact fractions ``"p/q"``, whole numbers or spellings; a float is read as the decimal it
/// prints as) on the ``config`` file, ``steps`` and ``dt``, as point ``point`` of a sweep with
/// ``tau_max`` (N·m) and the drift against ``drift_bits`` bits. Returns the CLI's row as a
/// dict in column order (README "impactless sweep": ``point``, the keys, ``valid``, the
/// figures, ``message``): floats, bools, strings, ``None`` for an empty cell.
#[pyfunction]
#[pyo3(signature = (config_overrides, config=None, steps=None, dt=None, point=0, tau_max=None, drift_bits=None))]
#[allow(clippy::too_many_arguments)]
fn sweep_point<'py>(
    py: Python<'py>,
    config_overrides: &Bound<'py, PyDict>,
    config: Option<PathBuf>,
    steps: Option<u32>,
    dt: Option<&Bound<'py, PyAny>>,
    point: u64,
    tau_max: Option<f64>,
    drift_bits: Option<u32>,
) -> PyResult<Bound<'py, PyDict>> {
    let opts = options(config, steps, dt)?;
    let mut overrides = Vec::new();
    for (k, v) in config_overrides.iter() {
        overrides.push((k.extract::<String>()?, text_of(&v)?));
    }
    let (columns, cells) = interruptible(py, || {
        crate::app::sweep::point_of(&opts, &overrides, point, tau_max, drift_bits)
            .map_err(Failure::from)
    })?;
    let d = PyDict::new(py);
    for (c, v) in columns.iter().zip(cells) {
        use crate::sweep::Cell;
        match v {
            Cell::Num(x) if c.name == "point" => d.set_item(&c.name, x as u64)?,
            Cell::Num(x) => d.set_item(&c.name, x)?,
            Cell::Text(t) => d.set_item(&c.name, t)?,
            Cell::Bool(b) => d.set_item(&c.name, b)?,
            Cell::Empty => d.set_item(&c.name, py.None())?,
        }
    }
    Ok(d)
}

/// The CSV line (with its newline) of a row dict of :func:`sweep_point`, exactly as
/// ``impactless sweep`` writes it.
#[pyfunction]
fn sweep_line(row: &Bound<'_, PyDict>) -> PyResult<String> {
    use crate::sweep::Cell;
    use pyo3::types::{PyBool, PyFloat, PyInt, PyString};
    let mut cells = Vec::new();
    for (_, v) in row.iter() {
        let cell = if v.is_none() {
            Cell::Empty
        } else if v.is_instance_of::<PyBool>() {
            Cell::Bool(v.extract()?)
        } else if v.is_instance_of::<PyInt>() || v.is_instance_of::<PyFloat>() {
            Cell::Num(v.extract()?)
        } else if v.is_instance_of::<PyString>() {
            Cell::Text(v.extract()?)
        } else {
            return Err(PyValueError::new_err(format!(
                "sweep_line: a cell is a float, bool, str or None, not {}",
                v.get_type().name()?
            )));
        };
        cells.push(cell);
    }
    Ok(crate::sweep::csv_line(&cells))
}

/// The certified numerical reference for the impactless walk of Blajer & Schiehlen (1992):
/// ``walk``, ``export``, ``drift``, ``compare``, ``simulate``, ``scenario``, ``Controller``,
/// ``sweep_point`` (with ``sweep_grid``, ``sweep_header``, ``sweep_line``).
#[pymodule]
fn impactless(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_function(wrap_pyfunction!(walk, m)?)?;
    m.add_function(wrap_pyfunction!(export, m)?)?;
    m.add_function(wrap_pyfunction!(drift, m)?)?;
    m.add_function(wrap_pyfunction!(compare, m)?)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(scenario, m)?)?;
    m.add_class::<PyController>()?;
    m.add_function(wrap_pyfunction!(sweep_grid, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_header, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_point, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_line, m)?)?;
    Ok(())
}
