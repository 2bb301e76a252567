//! `contact_rrt._contact_rrt`: the Python extension of contact-rrt (PyO3 + numpy).
//!
//! A thin front end over the library, like the command line: the keyword arguments of
//! `Scene(...)` and `Scene.plan(...)` are turned into the CLI's own flags and parsed by the
//! CLI's own [`Common`] options, so that values are checked by the same rules and bad
//! ones give the same one-line messages; the report is the library's [`report::PlanJson`]
//! and `Plan.save` publishes the set the `plan` command publishes. No `unsafe` here.
use contact_rrt::app::cli::common::Common;
use contact_rrt::app::cli::{output, parse_error_line};
use contact_rrt::app::{plot, report};
use contact_rrt::planner::{self, Method};
use contact_rrt::world::scene::AnyScene;
use contact_rrt::{with_scene, Plan as RPlan};
use numpy::ndarray::{Array1, Array2};
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::create_exception;
use pyo3::exceptions::{
    PyAttributeError, PyException, PyOSError, PyRuntimeError, PyTypeError, PyValueError,
};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyString};
use std::any::{Any, TypeId};
use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::{Arc, Mutex, OnceLock};
use std::time::Instant;

mod executor;
mod interrupt;
mod runs;

create_exception!(
    contact_rrt,
    SceneError,
    PyValueError,
    "Bad input: a scene that cannot be loaded or used, or an option out of range. \
     `str(e)` is the line the command line prints for the same input, without its \
     leading `error: `."
);
create_exception!(
    contact_rrt,
    NoPlan,
    PyException,
    "No verified plan within the limits. `e.reason` is why (the line after `no plan: ` \
     of the command line), `e.report` the report (a dict equal to plan.json) and \
     `e.plan` the unverified Plan (it can still be saved)."
);

/// The keywords of `Scene(...)`: the scene overrides of the CLI.
const SCENE_KEYS: [&str; 5] = ["goal", "goal_base", "tolerance", "max_dwell", "uncertainty"];

/// The keywords of `Scene.plan(...)`: the CLI's planning flags.
const PLAN_KEYS: [&str; 14] = [
    "seed",
    "threads",
    "robust",
    "time_limit",
    "method",
    "max_verifications",
    "max_rollouts",
    "robust_pass",
    "arrival_tolerance",
    "full_batches",
    "full_settles",
    "no_ahead",
    "drawn_order",
    "no_polish",
];

/// Stack of the thread that loads a scene (MuJoCo's XML reader recurses; as the CLI's).
const LOADER_STACK: usize = 64 << 20;

/// The CLI's `plan` flags, parsed from the keyword arguments.
#[derive(clap::Parser, Clone)]
#[command(name = "contact-rrt")]
struct Flags {
    /// The scene file.
    scene: PathBuf,
    /// The options the planning commands share.
    #[command(flatten)]
    common: Common,
    /// Planner.
    #[arg(long, value_enum, default_value = "underactuated")]
    method: Method,
}

/// A keyword's value as the text of its flag: a sequence as comma-separated items.
fn flag_text(v: &Bound<'_, PyAny>) -> PyResult<String> {
    if v.is_instance_of::<PyString>() {
        return v.extract();
    }
    if let Ok(items) = v.try_iter() {
        let parts: PyResult<Vec<String>> = items.map(|i| Ok(i?.str()?.to_string())).collect();
        return Ok(parts?.join(","));
    }
    Ok(v.str()?.to_string())
}

/// The keyword arguments `kw` (only `allowed` ones) as CLI flags after `path`, parsed.
fn parse_flags(
    path: &str,
    kw: Option<&Bound<'_, PyDict>>,
    allowed: &[&str],
    what: &str,
) -> PyResult<Flags> {
    // A loop over seeds with the same other keywords parses once: a seed that is a
    // non-negative int is set after the (remembered) parse; any other goes to clap, for
    // its message.
    if let Some(kw) = kw {
        let seed = kw
            .get_item("seed")?
            .filter(|v| !v.is_instance_of::<PyBool>());
        if let Some(seed) = seed.and_then(|v| v.extract::<u64>().ok()) {
            let rest = kw.copy()?;
            rest.del_item("seed")?;
            let mut flags: Flags = parse_args(&[path.to_string()], Some(&rest), allowed, what)?;
            flags.common.seed = seed;
            return Ok(flags);
        }
    }
    parse_args(&[path.to_string()], kw, allowed, what)
}

/// The keyword arguments `kw` (only `allowed` ones) as CLI flags after the positional
/// arguments `args`, parsed as `T` (the CLI's rules and messages).
fn parse_args<T: clap::Parser + Clone + Send + 'static>(
    args: &[String],
    kw: Option<&Bound<'_, PyDict>>,
    allowed: &[&str],
    what: &str,
) -> PyResult<T> {
    let mut argv = vec!["contact-rrt".to_string()];
    for (k, v) in kw.into_iter().flat_map(|d| d.iter()) {
        let key: String = k.extract()?;
        if !allowed.contains(&key.as_str()) {
            return Err(PyTypeError::new_err(format!(
                "{what} got an unexpected keyword argument '{key}' (it takes {})",
                allowed.join(", ")
            )));
        }
        let flag = format!("--{}", key.replace('_', "-"));
        if v.is_none() {
            continue;
        }
        if v.is_instance_of::<PyBool>() {
            if v.extract::<bool>()? {
                argv.push(flag);
            }
            continue;
        }
        argv.push(format!("{flag}={}", flag_text(&v)?));
    }
    // The positional arguments (scene paths) after `--`: values, never flags, whatever
    // they start with (`-x.xml`, `--help`).
    argv.push("--".into());
    argv.extend(args.iter().cloned());
    parsed(argv)
}

/// `argv` parsed as `T`, remembered: clap builds its whole command for every parse,
/// which cost a pendulum plan 4% of its time when a loop plans seed after seed with the
/// same keywords.
fn parsed<T: clap::Parser + Clone + Send + 'static>(argv: Vec<String>) -> PyResult<T> {
    type Memo = HashMap<(TypeId, Vec<String>), Box<dyn Any + Send>>;
    static MEMO: Mutex<Option<Memo>> = Mutex::new(None);
    let key = (TypeId::of::<T>(), argv);
    let mut memo = MEMO.lock().unwrap_or_else(|p| p.into_inner());
    let memo = memo.get_or_insert_with(HashMap::new);
    if let Some(t) = memo.get(&key).and_then(|b| b.downcast_ref::<T>()) {
        return Ok(t.clone());
    }
    let t = T::try_parse_from(&key.1).map_err(|e| scene_error(&python_terms(&e)))?;
    // Bounded: a sweep over many distinct keywords only forgets.
    if memo.len() >= 256 {
        memo.clear();
    }
    memo.insert(key, Box::new(t.clone()));
    Ok(t)
}

/// A clap error's line in Python terms: each argument it names (`'--time-limit
/// <TIME_LIMIT>'`, `'--full-batches'`, `'<SCENES>...'`) becomes the keyword argument it
/// came from (`'time_limit'`, `'scenes'`); the values quoted are left as given.
pub(crate) fn python_terms(e: &clap::Error) -> String {
    use clap::error::{ContextKind, ContextValue};
    let mut line = parse_error_line(e);
    for kind in [ContextKind::InvalidArg, ContextKind::PriorArg] {
        let names = match e.get(kind) {
            Some(ContextValue::String(s)) => vec![s.clone()],
            Some(ContextValue::Strings(v)) => v.clone(),
            _ => Vec::new(),
        };
        for name in names {
            let quoted = format!("'{}'", keyword(&name));
            line = line.replace(&format!("'{name}'"), &quoted);
            // A missing positional is named bare (`... not provided: <SCENES>...`).
            if name.starts_with('<') {
                line = line.replace(&name, &quoted);
            }
        }
    }
    line
}

/// The keyword argument of a clap argument's display name: `--time-limit <TIME_LIMIT>`
/// is `time_limit`, `<SCENES>...` is `scenes`, `<SCENE>` is `path`.
fn keyword(name: &str) -> String {
    match name.strip_prefix("--") {
        Some(flag) => flag
            .split([' ', '='])
            .next()
            .unwrap_or(flag)
            .replace('-', "_"),
        None if name.starts_with("<SCENES>") => "scenes".into(),
        None if name.starts_with("<SCENE>") => "path".into(),
        None => name.to_string(),
    }
}

/// Loads the scene at `path` with `over` on a thread of its own (as the CLI does); the
/// error is the CLI's message.
fn load_scene(path: PathBuf, over: contact_rrt::Overrides) -> Result<AnyScene, String> {
    std::thread::Builder::new()
        .name("scene-load".into())
        .stack_size(LOADER_STACK)
        .spawn(move || AnyScene::load(&path, &over))
        .map_err(|e| format!("cannot start the loading thread: {e}"))?
        .join()
        .map_err(|_| "loading the scene stopped without a result".to_string())?
        .map_err(|e| format!("{:#}", anyhow::Error::from(e)))
}

/// A [`SceneError`] from a CLI error line (`error: ` dropped).
pub(crate) fn scene_error(line: &str) -> PyErr {
    SceneError::new_err(line.strip_prefix("error: ").unwrap_or(line).to_string())
}

/// A loaded scene: one MJCF file and its planning problem, with the overrides applied.
///
/// `Scene(path, *, goal=None, goal_base=None, tolerance=None, max_dwell=None,
/// uncertainty=None)`: the keywords are the CLI's `--goal`, `--goal-base`, `--tolerance`,
/// `--max-dwell` and `--uncertainty` (points as sequences of numbers). Raises
/// `SceneError` (a `ValueError`) on bad input, with the CLI's message.
#[pyclass(frozen, module = "contact_rrt")]
pub(crate) struct Scene {
    /// The loaded scene, shared with the plans made on it.
    pub(crate) inner: Arc<AnyScene>,
    /// The path as given.
    path: String,
    /// The file loaded, absolute (where a pickled scene is loaded again).
    file: PathBuf,
    /// The overrides as given (a pickled scene's).
    overrides: Py<PyDict>,
}

impl Scene {
    /// Loads `file` with the keyword overrides `overrides`; the scene is named `shown` (its
    /// path as the user gave it, in reports).
    fn load(
        py: Python<'_>,
        shown: String,
        file: PathBuf,
        overrides: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let flags = parse_flags(&shown, overrides, &SCENE_KEYS, "Scene()")?;
        let over = flags.common.overrides();
        // The workers start while the scene loads, as in the CLI.
        contact_rrt::sim::pool::prepare(contact_rrt::PlanConfig::default().threads);
        let loaded = file.clone();
        let mut scene = py
            .detach(move || load_scene(loaded, over))
            .map_err(|m| scene_error(&m))?;
        with_scene!(&mut scene, s => s.path = PathBuf::from(&shown));
        let overrides = match overrides {
            Some(d) => d.copy()?.unbind(),
            None => PyDict::new(py).unbind(),
        };
        Ok(Scene {
            inner: Arc::new(scene),
            path: shown,
            file: std::path::absolute(&file).unwrap_or(file),
            overrides,
        })
    }
}

/// `options` without `qpos` and `qvel`, and the start state they give (qvel zeros if
/// only qpos is given; qvel alone is refused).
fn split_start<'py>(
    py: Python<'py>,
    options: Option<&Bound<'py, PyDict>>,
) -> PyResult<(Option<Bound<'py, PyDict>>, Option<StartValues>)> {
    let Some(kw) = options else {
        return Ok((None, None));
    };
    let (qpos, qvel) = (kw.get_item("qpos")?, kw.get_item("qvel")?);
    if qpos.is_none() && qvel.is_none() {
        return Ok((Some(kw.clone()), None));
    }
    let rest = kw.copy()?;
    let values = |v: &Bound<'py, PyAny>, name: &str| -> PyResult<Vec<f64>> {
        if v.is_instance_of::<PyString>() {
            return Err(scene_error(&format!(
                "{name} must be a sequence of numbers, not a str"
            )));
        }
        v.extract::<Vec<f64>>()
            .map_err(|_| scene_error(&format!("{name} must be a sequence of numbers")))
    };
    let Some(qpos) = qpos else {
        return Err(scene_error(
            "qvel is given without qpos: give both, or qpos alone",
        ));
    };
    let qpos = values(&qpos, "qpos")?;
    rest.del_item("qpos")?;
    let qvel = match qvel {
        Some(v) => {
            rest.del_item("qvel")?;
            Some(values(&v, "qvel")?)
        }
        None => None,
    };
    let _ = py;
    Ok((Some(rest), Some((qpos, qvel))))
}

/// `Scene.plan`'s `qpos=` and `qvel=` (if given).
type StartValues = (Vec<f64>, Option<Vec<f64>>);

/// `_scene_from_pickle(path, file, overrides)`: a pickled `Scene`, loaded again from its
/// absolute `file` and named by the `path` it was given.
#[pyfunction]
fn _scene_from_pickle(
    py: Python<'_>,
    path: String,
    file: PathBuf,
    overrides: &Bound<'_, PyDict>,
) -> PyResult<Scene> {
    Scene::load(py, path, file, Some(overrides))
}

#[pymethods]
impl Scene {
    #[new]
    #[pyo3(signature = (path, **overrides))]
    fn new(py: Python<'_>, path: PathBuf, overrides: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        Scene::load(py, path.display().to_string(), path, overrides)
    }

    /// Pickles as the file and the overrides: unpickling loads the scene again (on a Ray
    /// worker, say), from the file's absolute path.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        let f = py
            .import("contact_rrt._contact_rrt")?
            .getattr("_scene_from_pickle")?;
        let args = (
            self.path.clone(),
            self.file.clone(),
            self.overrides.bind(py).copy()?,
        );
        Ok((f, args.into_pyobject(py)?.into_any()))
    }

    /// The scene file, as given.
    #[getter]
    fn path(&self) -> &str {
        &self.path
    }

    /// The dimension D of X_a: 2 (x, z) or 3 (x, y, z).
    #[getter]
    fn dim(&self) -> usize {
        match &*self.inner {
            AnyScene::Planar(_) => 2,
            AnyScene::Spatial(_) => 3,
        }
    }

    /// The actuator names: the columns of `Plan.ctrl`.
    #[getter]
    fn actuator_names(&self) -> Vec<String> {
        with_scene!(&*self.inner, s => s.actuator_names())
    }

    /// Plans on this scene, with the GIL released, and verifies the plan by simulating it
    /// whole. Keywords: the CLI's planning flags (`seed=0`, `threads`, `robust=0`,
    /// `time_limit=60.0` (s, of planning: the scene is already loaded), `method`,
    /// `max_verifications`, `robust_pass`, `arrival_tolerance`, `full_batches`,
    /// `full_settles`, `no_ahead`, `drawn_order`, `no_polish`). `qpos=` and `qvel=` (sequences of the
    /// model's nq and nv; qvel zeros if left out) plan from that measured state, as the
    /// CLI's `--start`, instead of the scene's start at rest. Returns a verified `Plan`;
    /// raises `NoPlan` without one, `SceneError` on bad input.
    #[pyo3(signature = (**options))]
    fn plan(
        slf: &Bound<'_, Self>,
        py: Python<'_>,
        options: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Plan> {
        let (options, start) = split_start(py, options)?;
        if let Some((qpos, qvel)) = start {
            // A copy of this scene starting there owns the plan.
            let this = slf.get();
            let nv = with_scene!(&*this.inner, s => s.model.nv());
            let state = contact_rrt::world::scene::StartState {
                qpos,
                qvel: qvel.unwrap_or_else(|| vec![0.0; nv]),
            };
            let mut copy = with_scene!(&*this.inner, s => s.try_clone().map(AnyScene::from))
                .map_err(|e| scene_error(&e.to_string()))?;
            with_scene!(&mut copy, s => s.set_start_state(&state))
                .map_err(|e| scene_error(&e.to_string()))?;
            let started = Bound::new(
                py,
                Scene {
                    inner: Arc::new(copy),
                    path: this.path.clone(),
                    file: this.file.clone(),
                    overrides: this.overrides.bind(py).copy()?.unbind(),
                },
            )?;
            return Scene::plan_on(&started, py, options.as_ref());
        }
        Scene::plan_on(slf, py, options.as_ref())
    }

    /// One trial of `bench` on this scene (the GIL released): the record, a dict equal to
    /// an entry of bench.json's `trials`, of `method` planned with `seed`. Keywords: those
    /// of `plan` (`seed=0`, `method`, `threads`, `robust`, `time_limit`, ...).
    #[pyo3(signature = (**options))]
    fn bench_trial<'py>(
        &self,
        py: Python<'py>,
        options: Option<&Bound<'py, PyDict>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.run_bench_trial(py, options)
    }

    /// One seed of `robustness` on this scene (the GIL released): `seed` planned
    /// nominally and with an ensemble (`robust`, 0: 4 members), each verified plan
    /// replayed on the held-out grid; the two reports (nominal, robust) of that seed
    /// alone, as a list of dicts. Keywords: those of `plan` but `method`, and
    /// `closed_loop=True` (`latency=S`) to run each plan in closed loop in each cell too.
    #[pyo3(signature = (**options))]
    fn robustness_seed<'py>(
        &self,
        py: Python<'py>,
        options: Option<&Bound<'py, PyDict>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.run_robustness_seed(py, options)
    }

    /// The closed loop for your own loop: plans on this scene (as `plan`, from its start;
    /// raises `NoPlan` without a plan), then `ex.step(t, qpos, qvel)` takes each
    /// observation and returns the ctrl to apply, replanning from the observed state when
    /// the world leaves the plan's prediction. Keywords: `plan`'s, and `rate_hz=50.0`
    /// (observations per second), `latency_s` (charged per replan; default measured),
    /// `noise_sigma=0.0` (the sensor's), `deviation_m` (default half the tolerance),
    /// `max_replans=8`.
    #[pyo3(signature = (**options))]
    fn executor(
        slf: &Bound<'_, Self>,
        py: Python<'_>,
        options: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<executor::Executor> {
        Scene::make_executor(slf, py, options)
    }

    fn __repr__(&self) -> String {
        format!("Scene({:?}, dim={})", self.path, self.dim())
    }
}

/// The [`NoPlan`] exception for `plan`, carrying the reason, the report and the plan.
fn no_plan(py: Python<'_>, plan: Plan, reason: String) -> PyResult<PyErr> {
    let report = plan.report(py)?;
    let err = NoPlan::new_err(reason.clone());
    let value = err.value(py);
    value.setattr("reason", reason)?;
    value.setattr("report", report)?;
    value.setattr("plan", Py::new(py, plan)?)?;
    Ok(err)
}

/// A plan of either dimension.
pub(crate) enum AnyPlan {
    /// On a planar scene.
    Planar(RPlan<2>),
    /// On a spatial scene.
    Spatial(RPlan<3>),
}

/// Runs `$body` with `$s` the scene and `$p` the plan of the same dimension.
macro_rules! with_plan {
    ($self:expr, $s:ident, $p:ident => $body:expr) => {
        match (&*$self.scene, &$self.plan) {
            (AnyScene::Planar($s), AnyPlan::Planar($p)) => $body,
            (AnyScene::Spatial($s), AnyPlan::Spatial($p)) => $body,
            _ => unreachable!("a plan is made on a scene of its own dimension"),
        }
    };
}

/// `_plan_from_pickle(scene, data)`: a pickled `Plan` on its (unpickled) scene.
#[pyfunction]
fn _plan_from_pickle(scene: &Bound<'_, Scene>, data: &[u8]) -> PyResult<Plan> {
    let bad = |e: bincode::Error| PyValueError::new_err(format!("not a pickled Plan: {e}"));
    let plan = match &*scene.get().inner {
        AnyScene::Planar(_) => AnyPlan::Planar(bincode::deserialize(data).map_err(bad)?),
        AnyScene::Spatial(_) => AnyPlan::Spatial(bincode::deserialize(data).map_err(bad)?),
    };
    let plan = Plan::new(scene, plan);
    let fits = with_plan!(plan, s, p => {
        let nu = s.actuator_names().len();
        // A plan that simulated nothing has no initial state.
        let qpos = p.initial_qpos.is_empty() || p.initial_qpos.len() == s.model.nq();
        qpos && p.trajectory.iter().all(|r| r.ctrl.len() == nu)
    });
    if !fits {
        return Err(PyValueError::new_err(format!(
            "the pickled plan is not one of {} (another model's sizes)",
            scene.get().path
        )));
    }
    Ok(plan)
}

/// A plan: the report's fields as attributes (`plan.success`, `plan.tip_error_m`, ...),
/// `report` (a dict equal to plan.json), the verifying simulation's rows as numpy arrays
/// (`t`, `ctrl`, `tip`, `x_a`), and `save(dir)`.
#[pyclass(frozen, module = "contact_rrt")]
pub(crate) struct Plan {
    /// The scene planned on.
    scene: Arc<AnyScene>,
    /// Its Python object (a pickled plan carries it; pickle stores a scene shared by
    /// several plans once).
    owner: Py<Scene>,
    /// The library's plan.
    pub(crate) plan: AnyPlan,
    /// plan.json's text, made on first use (as the arrays): a plan in a loop pays for
    /// what it reads.
    json: OnceLock<String>,
    /// The verifying simulation's rows as arrays, made on first use.
    rows: OnceLock<Rows>,
    /// qpos and qvel after each step, replayed on first use.
    states: OnceLock<States>,
}

/// The verifying simulation's rows: time after each step, s (N); ctrl applied before each
/// step (N x nu); the tip and X_a after each step (N x D).
struct Rows {
    t: Py<PyArray1<f64>>,
    ctrl: Py<PyArray2<f64>>,
    tip: Py<PyArray2<f64>>,
    x_a: Py<PyArray2<f64>>,
}

/// qpos (N x nq) and qvel (N x nv) after each step.
type States = (Py<PyArray2<f64>>, Py<PyArray2<f64>>);

/// `rows` of `width` values each, as an N x width array.
fn matrix<'a>(
    py: Python<'_>,
    width: usize,
    rows: impl Iterator<Item = &'a [f64]>,
) -> PyResult<Py<PyArray2<f64>>> {
    let flat: Vec<f64> = rows.flatten().copied().collect();
    let n = flat.len().checked_div(width).unwrap_or(0);
    let a = Array2::from_shape_vec((n, width), flat)
        .map_err(|e| PyValueError::new_err(format!("ragged trajectory rows: {e}")))?;
    Ok(a.into_pyarray(py).unbind())
}

impl Plan {
    /// The Python view of `plan` on `scene`.
    fn new(owner: &Bound<'_, Scene>, plan: AnyPlan) -> Plan {
        Plan {
            scene: Arc::clone(&owner.get().inner),
            owner: owner.clone().unbind(),
            plan,
            json: OnceLock::new(),
            rows: OnceLock::new(),
            states: OnceLock::new(),
        }
    }

    /// plan.json's text.
    fn json_text(&self) -> &str {
        self.json.get_or_init(
            || with_plan!(self, s, p => report::PlanJson::new(s, p).to_string_pretty()),
        )
    }

    /// The rows as arrays.
    fn rows(&self, py: Python<'_>) -> PyResult<&Rows> {
        if let Some(r) = self.rows.get() {
            return Ok(r);
        }
        let nu = with_scene!(&*self.scene, s => s.actuator_names().len());
        let rows = with_plan!(self, s, pl => {
            let rows = &pl.trajectory;
            let t: Vec<f64> = rows.iter().map(|r| r.t).collect();
            Rows {
                t: Array1::from_vec(t).into_pyarray(py).unbind(),
                ctrl: matrix(py, nu, rows.iter().map(|r| r.ctrl.as_slice()))?,
                tip: matrix(py, s.goal_tip.len(), rows.iter().map(|r| r.tip.as_slice()))?,
                x_a: matrix(py, s.goal_tip.len(), rows.iter().map(|r| r.base.as_slice()))?,
            }
        });
        // Another thread may have set it meanwhile: either value is the same.
        let _ = self.rows.set(rows);
        Ok(self.rows.get().expect("set above"))
    }

    /// Why there is no verified plan (the CLI's `no plan: ` line), or None.
    fn failure_reason(&self) -> Option<String> {
        with_plan!(self, _s, p => (!p.success).then(|| {
            p.failure
                .as_ref()
                .map_or_else(|| "unknown reason".into(), ToString::to_string)
        }))
    }

    /// qpos and qvel after each step (N x nq, N x nv): the plan replayed from its initial
    /// state in the scene's MuJoCo 2.2 (reset, `initial_qpos`, each row's ctrl for one
    /// `mj_step`, as docs/outputs.md says any client may), which is deterministic, so these
    /// are the verifying simulation's states.
    fn replayed_states(&self, py: Python<'_>) -> PyResult<States> {
        if let Some((q, v)) = self.states.get() {
            return Ok((q.clone_ref(py), v.clone_ref(py)));
        }
        let replay = || -> contact_rrt::mujoco::Result<(Vec<f64>, Vec<f64>, usize, usize)> {
            with_plan!(self, s, p => {
                let mut d = contact_rrt::mujoco::Data::new(&s.model)?;
                d.reset()?;
                d.qpos_mut().copy_from_slice(&p.initial_qpos);
                if p.initial_qvel.len() == d.qvel().len() {
                    d.qvel_mut().copy_from_slice(&p.initial_qvel);
                }
                let (nq, nv) = (d.qpos().len(), d.qvel().len());
                let n = p.trajectory.len();
                let (mut qpos, mut qvel) = (Vec::with_capacity(n * nq), Vec::with_capacity(n * nv));
                for row in &p.trajectory {
                    d.ctrl_mut().copy_from_slice(&row.ctrl);
                    d.step()?;
                    qpos.extend_from_slice(d.qpos());
                    qvel.extend_from_slice(d.qvel());
                }
                Ok((qpos, qvel, nq, nv))
            })
        };
        let (qpos, qvel, nq, nv) = py
            .detach(replay)
            .map_err(|e| PyRuntimeError::new_err(format!("replaying the plan failed: {e}")))?;
        let q = matrix(py, nq, qpos.chunks(nq.max(1)))?;
        let v = matrix(py, nv, qvel.chunks(nv.max(1)))?;
        let _ = self.states.set((q.clone_ref(py), v.clone_ref(py)));
        Ok((q, v))
    }

    /// The report as a new dict.
    fn report<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        py.import("json")?
            .call_method1("loads", (self.json_text(),))
    }
}

#[pymethods]
impl Plan {
    /// The report: a new dict equal to plan.json.
    #[getter(report)]
    fn report_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.report(py)
    }

    /// plan.json's text, exactly as `plan --out` writes it.
    #[getter]
    fn json(&self) -> &str {
        self.json_text()
    }

    /// Simulated time after each step of the verifying simulation, s (shape N).
    #[getter]
    fn t(&self, py: Python<'_>) -> PyResult<Py<PyArray1<f64>>> {
        Ok(self.rows(py)?.t.clone_ref(py))
    }

    /// The ctrl applied before each step (N x nu; columns: `actuator_names`).
    #[getter]
    fn ctrl(&self, py: Python<'_>) -> PyResult<Py<PyArray2<f64>>> {
        Ok(self.rows(py)?.ctrl.clone_ref(py))
    }

    /// The tip after each step (N x D).
    #[getter]
    fn tip(&self, py: Python<'_>) -> PyResult<Py<PyArray2<f64>>> {
        Ok(self.rows(py)?.tip.clone_ref(py))
    }

    /// X_a after each step (N x D).
    #[getter]
    fn x_a(&self, py: Python<'_>) -> PyResult<Py<PyArray2<f64>>> {
        Ok(self.rows(py)?.x_a.clone_ref(py))
    }

    /// qpos after each step (N x nq), replayed in the scene's MuJoCo on first use (the
    /// verifying simulation's states, bit for bit).
    #[getter]
    fn qpos(&self, py: Python<'_>) -> PyResult<Py<PyArray2<f64>>> {
        Ok(self.replayed_states(py)?.0)
    }

    /// qvel after each step (N x nv), replayed with `qpos`.
    #[getter]
    fn qvel(&self, py: Python<'_>) -> PyResult<Py<PyArray2<f64>>> {
        Ok(self.replayed_states(py)?.1)
    }

    /// Writes the set `plan --out DIR` writes: plan.json, trajectory.csv and plan.svg,
    /// published atomically with manifest.json (the GIL released). `force`: replace another
    /// command's set, or files no set of `dir` names. Raises `OSError` with the CLI's
    /// message when it may not.
    #[pyo3(signature = (dir, force = false))]
    fn save(&self, py: Python<'_>, dir: PathBuf, force: bool) -> PyResult<()> {
        py.detach(|| {
            let inputs = with_scene!(&*self.scene, s => s.inputs());
            let claim = contact_rrt::app::publish::Claim {
                command: "plan",
                force,
                inputs: &inputs,
            };
            output::check_out(&dir, &claim, &report::PLAN_FILES)?;
            with_plan!(self, s, p => {
                let svg = plot::plan_svg(s, p)
                    .map_err(|e| anyhow::anyhow!("drawing plan.svg: {e}"))?;
                report::write_plan_set(&dir, s, p, &svg, &[], force)
                    .map_err(|e| anyhow::anyhow!("cannot write into {}: {e}", dir.display()))?;
            });
            Ok::<(), anyhow::Error>(())
        })
        .map_err(|e| PyOSError::new_err(format!("{e:#}")))
    }

    /// The report's field `name` (a new object each time).
    fn __getattr__(&self, py: Python<'_>, name: &str) -> PyResult<Py<PyAny>> {
        let report = self.report(py)?;
        match report.get_item(name) {
            Ok(v) => Ok(v.unbind()),
            Err(_) => Err(PyAttributeError::new_err(format!(
                "'Plan' object has no attribute '{name}'"
            ))),
        }
    }

    fn __dir__(&self, py: Python<'_>) -> PyResult<Vec<String>> {
        let mut names = self
            .report(py)?
            .try_iter()?
            .map(|k| k?.extract())
            .collect::<PyResult<Vec<String>>>()?;
        names.extend(["report", "json", "t", "ctrl", "tip", "x_a", "save"].map(String::from));
        names.sort();
        Ok(names)
    }

    /// Pickles as its scene (which loads again) and the library's plan in bincode (every
    /// float bit for bit): the unpickled plan saves, reports and replays the same.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        let f = py
            .import("contact_rrt._contact_rrt")?
            .getattr("_plan_from_pickle")?;
        let bytes = match &self.plan {
            AnyPlan::Planar(p) => bincode::serialize(p),
            AnyPlan::Spatial(p) => bincode::serialize(p),
        }
        .map_err(|e| PyRuntimeError::new_err(format!("cannot pickle the plan: {e}")))?;
        let args = (
            self.owner.clone_ref(py),
            pyo3::types::PyBytes::new(py, &bytes),
        );
        Ok((f, args.into_pyobject(py)?.into_any()))
    }

    fn __repr__(&self) -> String {
        with_plan!(self, _s, p => format!(
            "Plan(success={}, tip_error_m={}, steps={})",
            if p.success { "True" } else { "False" },
            p.outcome.as_ref().map_or("None".into(), |o| format!("{:?}", o.tip_error_m)),
            p.trajectory.len()
        ))
    }
}

/// The extension module.
#[pymodule]
fn _contact_rrt(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Scene>()?;
    m.add_class::<Plan>()?;
    m.add_class::<executor::Executor>()?;
    m.add_function(wrap_pyfunction!(runs::run_bench, m)?)?;
    m.add_function(wrap_pyfunction!(runs::run_robustness, m)?)?;
    m.add_function(wrap_pyfunction!(runs::bench_report, m)?)?;
    m.add_function(wrap_pyfunction!(runs::robustness_report, m)?)?;
    m.add_function(wrap_pyfunction!(runs::scene_paths, m)?)?;
    m.add_function(wrap_pyfunction!(runs::method_names, m)?)?;
    m.add_function(wrap_pyfunction!(runs::check_run, m)?)?;
    m.add_function(wrap_pyfunction!(_scene_from_pickle, m)?)?;
    m.add_function(wrap_pyfunction!(_plan_from_pickle, m)?)?;
    m.add("SceneError", m.py().get_type::<SceneError>())?;
    m.add("NoPlan", m.py().get_type::<NoPlan>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("MUJOCO_VERSION", contact_rrt::mujoco::version_string())?;
    Ok(())
}

impl Scene {
    /// [`Scene::plan`] on `slf` as it starts.
    fn plan_on(
        slf: &Bound<'_, Self>,
        py: Python<'_>,
        options: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Plan> {
        Scene::plan_with_config(slf, py, options).map(|(p, _)| p)
    }

    /// [`Scene::plan_on`], and the configuration it planned with.
    fn plan_with_config(
        slf: &Bound<'_, Self>,
        py: Python<'_>,
        options: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<(Plan, contact_rrt::PlanConfig)> {
        let this = slf.get();
        let flags = parse_flags(&this.path, options, &PLAN_KEYS, "Scene.plan()")?;
        let mut cfg = flags.common.config(flags.method);
        cfg.robust =
            with_scene!(&*this.inner, s => flags.common.robust_config(s, flags.common.robust));
        let scene = Arc::clone(&this.inner);
        let planned = interrupt::run(py, |cancel| {
            contact_rrt::sim::pool::prepare(cfg.threads);
            cfg.deadline = Some(flags.common.deadline(Instant::now()));
            cfg.cancel = Some(cancel);
            match &*scene {
                AnyScene::Planar(s) => planner::plan(s, &cfg).map(AnyPlan::Planar),
                AnyScene::Spatial(s) => planner::plan(s, &cfg).map(AnyPlan::Spatial),
            }
            .map_err(|e| format!("{:#}", anyhow::Error::from(e)))
        })?;
        let plan = Plan::new(slf, planned.map_err(|m| scene_error(&m))?);
        cfg.deadline = None;
        cfg.cancel = None;
        match plan.failure_reason() {
            None => Ok((plan, cfg)),
            Some(reason) => Err(no_plan(py, plan, reason)?),
        }
    }
}
