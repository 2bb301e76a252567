//! `Scene.executor(...)`: the closed loop for the user's own loop (their PyPI `mujoco`
//! world, or a robot driver). The executor plans on the scene at once; then
//! `ex.step(t, qpos, qvel)` takes each observation and returns the ctrl to apply, and
//! `ex.command(t)` the ctrl for any time up to the next observation. Replans run with the
//! GIL released, Ctrl-C stopping them as it stops a plan.
use crate::{interrupt, scene_error, AnyPlan, Plan, Scene};
use contact_rrt::app::args;
use contact_rrt::closed::{ExecConfig, Executor as Inner, Observation};
use contact_rrt::world::scene::AnyScene;
use numpy::ndarray::Array1;
use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The keywords of `Scene.executor(...)` besides `Scene.plan`'s.
pub(crate) const EXECUTOR_KEYS: [&str; 5] = [
    "rate_hz",
    "latency_s",
    "noise_sigma",
    "deviation_m",
    "max_replans",
];

/// An executor of either dimension.
enum AnyExecutor {
    Planar(Inner<2>),
    Spatial(Inner<3>),
}

/// Runs `$body` with `$e` the executor, whatever its dimension.
macro_rules! with_executor {
    ($x:expr, $e:ident => $body:expr) => {
        match $x {
            AnyExecutor::Planar($e) => $body,
            AnyExecutor::Spatial($e) => $body,
        }
    };
}

/// The closed loop: `ex.step(t, qpos, qvel)` -> ctrl (numpy), `ex.command(t)` -> ctrl,
/// `ex.replans`, `ex.kept`, `ex.done`, `ex.estimate`, `ex.plan` (the first plan). Time t
/// is the world's, s, 0 when the world is at the scene's start (`ex.plan.report
/// ["initial_qpos"]`, at rest).
#[pyclass(module = "contact_rrt")]
pub(crate) struct Executor {
    inner: AnyExecutor,
    plan: Py<Plan>,
}

/// `options` split into `Scene.plan`'s keywords and the executor's settings (each checked
/// by the CLI's rules for `execute`'s flags).
pub(crate) fn split_options<'py>(
    py: Python<'py>,
    options: Option<&Bound<'py, PyDict>>,
) -> PyResult<(Option<Bound<'py, PyDict>>, ExecSettings)> {
    let mut s = ExecSettings::default();
    let Some(kw) = options else {
        return Ok((None, s));
    };
    let rest = kw.copy()?;
    let text = |v: &Bound<'py, PyAny>| -> PyResult<String> { Ok(v.str()?.to_string()) };
    let check = |name: &str, r: Result<f64, String>| {
        r.map_err(|e| scene_error(&format!("invalid value for '{name}': {e}")))
    };
    for key in EXECUTOR_KEYS {
        let Some(v) = kw.get_item(key)? else {
            continue;
        };
        rest.del_item(key)?;
        if v.is_none() {
            continue;
        }
        match key {
            "rate_hz" => s.rate_hz = check(key, args::positive(&text(&v)?))?,
            "latency_s" => s.latency_s = Some(check(key, args::non_negative(&text(&v)?))?),
            "noise_sigma" => s.noise_sigma = check(key, args::non_negative(&text(&v)?))?,
            "deviation_m" => s.deviation_m = Some(check(key, args::positive(&text(&v)?))?),
            _ => {
                s.max_replans = v.extract().map_err(|_| {
                    scene_error("invalid value for 'max_replans': give a count, 0 or more")
                })?
            }
        }
    }
    let _ = py;
    Ok((Some(rest), s))
}

/// The executor's settings from the keywords.
#[derive(Debug, Clone, Copy)]
pub(crate) struct ExecSettings {
    rate_hz: f64,
    latency_s: Option<f64>,
    noise_sigma: f64,
    deviation_m: Option<f64>,
    max_replans: usize,
}

impl Default for ExecSettings {
    fn default() -> Self {
        let d = ExecConfig::new(Default::default());
        ExecSettings {
            rate_hz: d.rate_hz,
            latency_s: d.latency_s,
            noise_sigma: d.noise_sigma,
            deviation_m: d.deviation_m,
            max_replans: d.max_replans,
        }
    }
}

impl Executor {
    /// The executor of `plan` (verified, made on `scene` with `cfg`).
    pub(crate) fn new(
        py: Python<'_>,
        scene: &AnyScene,
        plan: Py<Plan>,
        cfg: contact_rrt::PlanConfig,
        s: ExecSettings,
    ) -> PyResult<Executor> {
        let ec = ExecConfig {
            rate_hz: s.rate_hz,
            latency_s: s.latency_s,
            noise_sigma: s.noise_sigma,
            deviation_m: s.deviation_m,
            max_replans: s.max_replans,
            ..ExecConfig::new(cfg)
        };
        let bad = |e: contact_rrt::mujoco::Error| scene_error(&e.to_string());
        let inner = match (scene, &plan.bind(py).get().plan) {
            (AnyScene::Planar(sc), AnyPlan::Planar(p)) => {
                AnyExecutor::Planar(Inner::with_plan(sc, ec, p.clone()).map_err(bad)?)
            }
            (AnyScene::Spatial(sc), AnyPlan::Spatial(p)) => {
                AnyExecutor::Spatial(Inner::with_plan(sc, ec, p.clone()).map_err(bad)?)
            }
            _ => unreachable!("a plan is made on a scene of its own dimension"),
        };
        Ok(Executor { inner, plan })
    }
}

/// A sequence of numbers, by name for errors.
fn numbers(v: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<f64>> {
    v.extract::<Vec<f64>>()
        .map_err(|_| scene_error(&format!("{name} must be a sequence of numbers")))
}

#[pymethods]
impl Executor {
    /// Takes the observation at world time `t` (s): `qpos` and `qvel` of the model's nq
    /// and nv. Returns the ctrl to apply now (numpy, one value per actuator). May replan
    /// (the GIL released; Ctrl-C stops it).
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
        qpos: &Bound<'py, PyAny>,
        qvel: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        if !t.is_finite() {
            return Err(scene_error(&format!("t must be finite, got {t}")));
        }
        let obs = Observation {
            t,
            qpos: numbers(qpos, "qpos")?,
            qvel: numbers(qvel, "qvel")?,
        };
        let inner = &mut self.inner;
        let out = interrupt::run(py, |cancel| {
            with_executor!(inner, e => {
                e.set_cancel(Some(cancel));
                let r = e.step(&obs);
                e.set_cancel(None);
                r
            })
        })?;
        let ctrl = out.map_err(|e| scene_error(&e.to_string()))?;
        Ok(Array1::from_vec(ctrl).into_pyarray(py))
    }

    /// The ctrl for the physics step that starts at world time `t` (s), up to the next
    /// observation: the plan in force, at the plan's own resolution.
    fn command<'py>(&self, py: Python<'py>, t: f64) -> PyResult<Bound<'py, PyArray1<f64>>> {
        if !t.is_finite() {
            return Err(scene_error(&format!("t must be finite, got {t}")));
        }
        let ctrl = with_executor!(&self.inner, e => e.command(t));
        Ok(Array1::from_vec(ctrl).into_pyarray(py))
    }

    /// The replans so far, as dicts (time, reason, latency, model correction, ...).
    #[getter]
    fn replans<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        crate::runs::to_py(py, &with_executor!(&self.inner, e => e.replans().to_vec()))
    }

    /// The model corrections that kept the plan (its forecast from the observed state
    /// landed on the corrected model), as dicts.
    #[getter]
    fn kept<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        crate::runs::to_py(py, &with_executor!(&self.inner, e => e.kept().to_vec()))
    }

    /// True once the plan in force has ended and the world rests where it predicts.
    #[getter]
    fn done(&self) -> bool {
        with_executor!(&self.inner, e => e.done())
    }

    /// The model correction in force, as a dict (factors and obstacle shifts).
    #[getter]
    fn estimate<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        crate::runs::to_py(py, &with_executor!(&self.inner, e => *e.estimate()))
    }

    /// The first plan, made on the scene from its start.
    #[getter]
    fn plan(&self, py: Python<'_>) -> Py<Plan> {
        self.plan.clone_ref(py)
    }

    /// When the newest plan's rows end, s of world time.
    #[getter]
    fn end_s(&self) -> f64 {
        with_executor!(&self.inner, e => e.end_s())
    }

    fn __repr__(&self) -> String {
        with_executor!(&self.inner, e => format!(
            "Executor(replans={}, done={})",
            e.replans().len(),
            e.done()
        ))
    }
}

impl Scene {
    /// `Scene.executor(**options)`.
    pub(crate) fn make_executor(
        slf: &Bound<'_, Scene>,
        py: Python<'_>,
        options: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Executor> {
        let (rest, settings) = split_options(py, options)?;
        let (plan, cfg) = Scene::plan_with_config(slf, py, rest.as_ref())?;
        let scene = std::sync::Arc::clone(&slf.get().inner);
        Executor::new(py, &scene, Py::new(py, plan)?, cfg, settings)
    }
}
