//! `bench(...)` and `robustness(...)`: the CLI's jobs of the same names, their reports
//! (dicts equal to bench.json and robustness.json) built by the library's own code; and
//! the pieces `contact_rrt.sweep` distributes: one trial (`Scene.bench_trial`), one seed
//! of robustness (`Scene.robustness_seed`), and the reports rebuilt from such records
//! (`bench_report`, `robustness_report`) by the code `bench`, `robustness` and `merge` use.
use super::{
    interrupt, load_scene, parse_args, parse_flags, scene_error, Scene, PLAN_KEYS, SCENE_KEYS,
};
use contact_rrt::app::bench::{self, BenchReport, Trial};
use contact_rrt::app::cli::bench::{methods, Methods};
use contact_rrt::app::cli::common::{scene_files, Common};
use contact_rrt::app::heldout::{self, CellRecord, ModeReport, PlanRecord};
use contact_rrt::app::shard::{check_seeds, Shard};
use contact_rrt::planner::{Method, PlanConfig, PlanError};
use contact_rrt::with_scene;
use contact_rrt::world::scene::AnyScene;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyString};
use std::path::PathBuf;

/// The CLI's `bench` flags.
#[derive(clap::Parser, Clone)]
#[command(name = "contact-rrt")]
struct BenchFlags {
    /// Scenes, or directories of scenes.
    #[arg(required = true)]
    scenes: Vec<PathBuf>,
    /// The options the planning commands share.
    #[command(flatten)]
    common: Common,
    /// Trials per method.
    #[arg(long, value_parser = contact_rrt::app::args::runs, default_value = "20", allow_negative_numbers = true)]
    trials: usize,
    /// Which planners: a method, a group or a comma list (the CLI's).
    #[arg(long, value_parser = methods, default_value = "both")]
    method: Methods,
}

/// The CLI's `robustness` flags.
#[derive(clap::Parser, Clone)]
#[command(name = "contact-rrt")]
struct RobustnessFlags {
    /// Scenes, or directories of scenes.
    #[arg(required = true)]
    scenes: Vec<PathBuf>,
    /// The options the planning commands share.
    #[command(flatten)]
    common: Common,
    /// Seeds per scene.
    #[arg(long, value_parser = contact_rrt::app::args::runs, default_value = "20", allow_negative_numbers = true)]
    seeds: usize,
    /// Also run every verified plan in closed loop in each held-out world.
    #[arg(long)]
    closed_loop: bool,
    /// With closed_loop: the latency charged per replan, s (default: measured).
    #[arg(long, requires = "closed_loop", value_parser = contact_rrt::app::args::non_negative, allow_negative_numbers = true)]
    latency: Option<f64>,
}

/// The keywords of `Scene.robustness_seed(...)`: `plan`'s but `method`, and the
/// closed loop's, as the CLI's `robustness` flags.
#[derive(clap::Parser, Clone)]
#[command(name = "contact-rrt")]
struct SeedFlags {
    /// The scene file.
    scene: PathBuf,
    /// The options the planning commands share.
    #[command(flatten)]
    common: Common,
    /// Also run every verified plan in closed loop in each held-out world.
    #[arg(long)]
    closed_loop: bool,
    /// With closed_loop: the latency charged per replan, s (default: measured).
    #[arg(long, requires = "closed_loop", value_parser = contact_rrt::app::args::non_negative, allow_negative_numbers = true)]
    latency: Option<f64>,
}

/// The closed loop of a robustness run's flags: `--closed-loop [--latency S]`.
fn closed_config(
    closed_loop: bool,
    latency: Option<f64>,
    cfg: &PlanConfig,
) -> Option<contact_rrt::closed::ExecConfig> {
    closed_loop.then(|| contact_rrt::closed::ExecConfig {
        latency_s: latency,
        ..contact_rrt::closed::ExecConfig::new(cfg.clone())
    })
}

/// The keywords of `bench(...)`.
fn bench_keys() -> Vec<&'static str> {
    let mut k: Vec<&str> = SCENE_KEYS.to_vec();
    k.extend(PLAN_KEYS);
    k.push("trials");
    k
}

/// The keywords of `robustness(...)`.
fn robustness_keys() -> Vec<&'static str> {
    let mut k: Vec<&str> = SCENE_KEYS.to_vec();
    k.extend(PLAN_KEYS.iter().filter(|k| **k != "method"));
    k.extend(["seeds", "closed_loop", "latency"]);
    k
}

/// The ensemble size of `robustness` for `--robust K` (0: the CLI's 4).
fn robustness_members(robust: usize) -> usize {
    if robust == 0 {
        4
    } else {
        robust
    }
}

/// `scenes` (a path, or a sequence of paths) as the CLI's positional arguments.
fn scene_args(scenes: &Bound<'_, PyAny>) -> PyResult<Vec<String>> {
    let os = scenes.py().import("os")?;
    let one =
        |p: &Bound<'_, PyAny>| -> PyResult<String> { os.call_method1("fspath", (p,))?.extract() };
    if scenes.is_instance_of::<PyString>() || scenes.hasattr("__fspath__")? {
        return Ok(vec![one(scenes)?]);
    }
    scenes.try_iter()?.map(|p| one(&p?)).collect()
}

/// Every scene file of `args` (directories as their *.xml files), loaded with `common`'s
/// overrides, the GIL released.
fn load_all(py: Python<'_>, args: &[PathBuf], common: &Common) -> PyResult<Vec<AnyScene>> {
    let files = scene_files(args).map_err(|e| scene_error(&format!("{e:#}")))?;
    let over = common.overrides();
    py.detach(|| {
        files
            .into_iter()
            .map(|f| load_scene(f, over.clone()))
            .collect::<Result<Vec<_>, String>>()
    })
    .map_err(|m| scene_error(&m))
}

/// A planning error as the CLI's message.
fn plan_error(e: PlanError) -> PyErr {
    scene_error(&format!("{:#}", anyhow::Error::from(e)))
}

/// `value` as a new Python object (through its JSON, as the CLI writes it).
pub(crate) fn to_py<'py>(
    py: Python<'py>,
    value: &impl serde::Serialize,
) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(value)
        .map_err(|e| PyValueError::new_err(format!("cannot serialize the report: {e}")))?;
    py.import("json")?.call_method1("loads", (text,))
}

/// A Python object (records as dicts) read back as `T`.
fn from_py<T: serde::de::DeserializeOwned>(v: &Bound<'_, PyAny>, what: &str) -> PyResult<T> {
    let text: String = v
        .py()
        .import("json")?
        .call_method1("dumps", (v,))?
        .extract()?;
    serde_json::from_str(&text).map_err(|e| PyValueError::new_err(format!("bad {what}: {e}")))
}

/// The bench of the CLI: `bench(scenes, *, trials=20, seed=0, method="both", threads=None,
/// robust=0, time_limit=60.0, ...)` takes `bench`'s flags (and the scene overrides) as
/// keywords and returns its report, the GIL released: a dict equal to the bench.json of
/// `contact-rrt bench SCENES --json` for one scene file, else the suite's list.
#[pyfunction]
#[pyo3(name = "bench", signature = (scenes, **options))]
pub fn run_bench<'py>(
    py: Python<'py>,
    scenes: &Bound<'py, PyAny>,
    options: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let keys = bench_keys();
    let a: BenchFlags = parse_args(&scene_args(scenes)?, options, &keys, "bench()")?;
    check_seeds(a.common.seed, a.trials, "seed", "trials").map_err(|m| scene_error(&m))?;
    let methods: &[Method] = &a.method.0;
    let cfg = a.common.config(methods[0]);
    contact_rrt::sim::pool::prepare(cfg.threads);
    let loaded = load_all(py, &a.scenes, &a.common)?;
    let seeds = Shard::whole().seeds(a.trials, a.common.seed);
    let reports: Vec<BenchReport> = interrupt::run(py, |cancel| {
        loaded
            .iter()
            .map(|scene| {
                with_scene!(scene, s => {
                    let cfg = PlanConfig {
                        robust: a.common.robust_config(s, a.common.robust),
                        cancel: Some(cancel),
                        ..cfg.clone()
                    };
                    bench::run(s, methods, &seeds, &cfg, || {})
                })
            })
            .collect::<Result<Vec<_>, PlanError>>()
    })?
    .map_err(plan_error)?;
    match reports.as_slice() {
        [one] => to_py(py, one),
        _ => to_py(py, &reports),
    }
}

/// The robustness run of the CLI: `robustness(scenes, *, seeds=20, seed=0, robust=0 (4
/// members), threads=None, time_limit=60.0, ...)` takes `robustness`'s flags (and the scene
/// overrides) as keywords and returns its report, the GIL released: a list (per scene,
/// nominal then robust) equal to the robustness.json of `contact-rrt robustness ... --json`.
#[pyfunction]
#[pyo3(name = "robustness", signature = (scenes, **options))]
pub fn run_robustness<'py>(
    py: Python<'py>,
    scenes: &Bound<'py, PyAny>,
    options: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let keys = robustness_keys();
    let a: RobustnessFlags = parse_args(&scene_args(scenes)?, options, &keys, "robustness()")?;
    check_seeds(a.common.seed, a.seeds, "seed", "seeds").map_err(|m| scene_error(&m))?;
    let k = robustness_members(a.common.robust);
    let loaded = load_all(py, &a.scenes, &a.common)?;
    let seeds = Shard::whole().seeds(a.seeds, a.common.seed);
    let reports: Vec<ModeReport> = interrupt::run(py, |cancel| {
        let mut all = Vec::new();
        for scene in &loaded {
            all.extend(with_scene!(scene, s => {
                let mut cfg = a.common.config(Method::Underactuated);
                cfg.cancel = Some(cancel);
                cfg.robust = a.common.robust_config(s, k);
                contact_rrt::sim::pool::prepare(cfg.threads);
                let closed = closed_config(a.closed_loop, a.latency, &cfg);
                heldout::run(s, &cfg, &seeds, k, closed.as_ref(), || {})
            })?);
        }
        Ok::<_, PlanError>(all)
    })?
    .map_err(plan_error)?;
    to_py(py, &reports)
}

/// Reads back the trial records of one scene, sorted as the CLI's run has them.
fn sorted_trials(trials: &Bound<'_, PyAny>, methods: &[Method]) -> PyResult<Vec<Trial>> {
    let mut t: Vec<Trial> = from_py(trials, "trial records")?;
    let rank = |t: &Trial| methods.iter().position(|m| *m == t.method);
    if let Some(bad) = t.iter().find(|t| rank(t).is_none()) {
        return Err(PyValueError::new_err(format!(
            "a trial of method {:?} is not of the methods given",
            bad.method
        )));
    }
    t.sort_by_key(|t| (rank(t), t.seed));
    Ok(t)
}

/// `bench_report(scene, trials, methods=None, threads=1)`: the bench report (a dict equal
/// to a bench.json) of one scene's trial records (`Scene.bench_trial`'s dicts), sorted
/// method by method (in the order of `methods`, by default that of the trials) and by
/// seed, the summaries computed by the CLI's code. `threads`: the report's field.
#[pyfunction]
#[pyo3(signature = (scene, trials, methods = None, threads = 1))]
pub fn bench_report<'py>(
    py: Python<'py>,
    scene: String,
    trials: &Bound<'py, PyAny>,
    methods: Option<Vec<String>>,
    threads: usize,
) -> PyResult<Bound<'py, PyAny>> {
    let methods: Vec<Method> = match methods {
        Some(names) => names
            .iter()
            .map(|n| {
                <Method as clap::ValueEnum>::from_str(n, false)
                    .map_err(|_| PyValueError::new_err(format!("unknown method {n:?}")))
            })
            .collect::<PyResult<_>>()?,
        None => {
            let all: Vec<Trial> = from_py(trials, "trial records")?;
            let mut m: Vec<Method> = Vec::new();
            for t in &all {
                if !m.contains(&t.method) {
                    m.push(t.method);
                }
            }
            m
        }
    };
    let trials = sorted_trials(trials, &methods)?;
    to_py(py, &bench::report(scene, threads, &methods, trials))
}

/// A robustness report of one scene and mode, as read back (its tallies recomputed).
#[derive(serde::Deserialize)]
struct ModePart {
    /// Ensemble size (0: nominal).
    members: usize,
    /// The held-out grid.
    cells: Vec<CellRecord>,
    /// The plans.
    plans: Vec<PlanRecord>,
}

/// `robustness_report(scene, parts)`: the report of one scene and mode (a dict equal to
/// an entry of robustness.json) from reports of that mode over some of its seeds (e.g.
/// `Scene.robustness_seed`'s), their plans joined in seed order and the tallies
/// recomputed by the CLI's code.
#[pyfunction]
pub fn robustness_report<'py>(
    py: Python<'py>,
    scene: String,
    parts: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyAny>> {
    let parts: Vec<ModePart> = from_py(parts, "robustness reports")?;
    let Some(first) = parts.first() else {
        return Err(PyValueError::new_err(
            "robustness_report needs at least one report",
        ));
    };
    if parts.iter().any(|p| p.members != first.members) {
        return Err(PyValueError::new_err("the reports are of different modes"));
    }
    let grid: Vec<_> = first.cells.iter().map(|c| c.perturbation).collect();
    let mut plans: Vec<PlanRecord> = parts.iter().flat_map(|p| p.plans.iter().cloned()).collect();
    plans.sort_by_key(|p| p.seed);
    to_py(py, &heldout::report(scene, &grid, first.members, plans))
}

/// The methods `Scene.bench_trial` and `Scene.robustness_seed` (see lib.rs).
impl Scene {
    /// One trial of `bench` on this scene (the GIL released): the record, a dict equal to
    /// an entry of bench.json's `trials`, of `method` planned with `seed`. Keywords: those
    /// of `plan` (`seed=0`, `method`, `threads`, `robust`, `time_limit`, ...).
    pub(crate) fn run_bench_trial<'py>(
        &self,
        py: Python<'py>,
        options: Option<&Bound<'py, PyDict>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let f = parse_flags(&self.path, options, &PLAN_KEYS, "Scene.bench_trial()")?;
        let scene = &*self.inner;
        let report = interrupt::run(py, |cancel| {
            with_scene!(scene, s => {
                let mut cfg = f.common.config(f.method);
                cfg.cancel = Some(cancel);
                cfg.robust = f.common.robust_config(s, f.common.robust);
                contact_rrt::sim::pool::prepare(cfg.threads);
                bench::run(s, &[f.method], &[f.common.seed], &cfg, || {})
            })
        })?
        .map_err(plan_error)?;
        to_py(py, &report.trials[0])
    }

    /// One seed of `robustness` on this scene (the GIL released): `seed` planned
    /// nominally and with an ensemble (`robust`, 0: 4 members), each verified plan
    /// replayed on the held-out grid; the two reports (nominal, robust) of that seed
    /// alone, as dicts. Keywords: those of `plan` but `method`.
    pub(crate) fn run_robustness_seed<'py>(
        &self,
        py: Python<'py>,
        options: Option<&Bound<'py, PyDict>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let mut keys: Vec<&str> = PLAN_KEYS
            .iter()
            .copied()
            .filter(|k| *k != "method")
            .collect();
        keys.extend(["closed_loop", "latency"]);
        let f: SeedFlags = parse_args(
            std::slice::from_ref(&self.path),
            options,
            &keys,
            "Scene.robustness_seed()",
        )?;
        let k = robustness_members(f.common.robust);
        let scene = &*self.inner;
        let reports = interrupt::run(py, |cancel| {
            with_scene!(scene, s => {
                let mut cfg = f.common.config(Method::Underactuated);
                cfg.cancel = Some(cancel);
                cfg.robust = f.common.robust_config(s, k);
                contact_rrt::sim::pool::prepare(cfg.threads);
                let closed = closed_config(f.closed_loop, f.latency, &cfg);
                heldout::run(s, &cfg, &[f.common.seed], k, closed.as_ref(), || {})
            })
        })?
        .map_err(plan_error)?;
        to_py(py, &reports)
    }
}

/// `method_names(spec)`: the methods a `--method` value stands for (a method, a group:
/// `both`, `mpc`, `kinodynamic`, `peers`, `all`, or a comma list), by their CLI names.
#[pyfunction]
pub fn method_names(spec: &str) -> PyResult<Vec<String>> {
    use clap::ValueEnum;
    let methods = Method::parse_list(spec).map_err(PyValueError::new_err)?;
    Ok(methods
        .iter()
        .filter_map(|m| m.to_possible_value())
        .map(|v| v.get_name().to_string())
        .collect())
}

/// `scene_paths(scenes)`: the scene files of `scenes` (a path or a sequence of paths;
/// directories as their *.xml files, sorted), as the CLI's `bench` and `robustness` take
/// them and their reports name them.
#[pyfunction]
pub fn scene_paths(scenes: &Bound<'_, PyAny>) -> PyResult<Vec<String>> {
    let args: Vec<PathBuf> = scene_args(scenes)?.into_iter().map(PathBuf::from).collect();
    let files = scene_files(&args).map_err(|e| scene_error(&format!("{e:#}")))?;
    Ok(files.iter().map(|f| f.display().to_string()).collect())
}

/// `check_run(scenes, seeds, **options)`: what `sweep` checks before it starts Ray, as
/// `bench(...)` would: the scenes exist as scene files, the options are `bench`'s
/// (`seed`, `method`, `robust`, the scene overrides, ...), and `seeds` is a count (1 to
/// 100000, from `seed`) or a non-empty sequence of seeds (each 0 <= s < 2^64). Returns the
/// seeds; raises `SceneError` (`TypeError` for a `seeds` of another type) naming the
/// argument.
#[pyfunction]
#[pyo3(signature = (scenes, seeds, **options))]
pub fn check_run(
    scenes: &Bound<'_, PyAny>,
    seeds: &Bound<'_, PyAny>,
    options: Option<&Bound<'_, PyDict>>,
) -> PyResult<Vec<u64>> {
    let keys = bench_keys();
    let a: BenchFlags = parse_args(&scene_args(scenes)?, options, &keys, "sweep()")?;
    let files = scene_files(&a.scenes).map_err(|e| scene_error(&format!("{e:#}")))?;
    // A scene that cannot be there is refused now; the rest, as bench() would, by the
    // first task that loads it.
    if let Some(missing) = files.iter().find(|f| !f.exists()) {
        return Err(scene_error(&format!(
            "cannot load {}: no such file; check the path",
            missing.display()
        )));
    }
    let bad_type = || {
        pyo3::exceptions::PyTypeError::new_err(format!(
            "seeds must be a count (int) or a sequence of seeds, not {}",
            seeds
                .get_type()
                .name()
                .map_or("?".into(), |n| n.to_string())
        ))
    };
    if seeds.is_instance_of::<PyBool>() || seeds.is_instance_of::<PyString>() {
        return Err(bad_type());
    }
    if let Ok(n) = seeds.extract::<i128>() {
        let runs = usize::try_from(n)
            .ok()
            .filter(|n| (1..=contact_rrt::app::args::MAX_RUNS).contains(n))
            .ok_or_else(|| {
                scene_error(&format!(
                    "seeds {n} must be at least 1 and at most {}",
                    contact_rrt::app::args::MAX_RUNS
                ))
            })?;
        check_seeds(a.common.seed, runs, "seed", "seeds").map_err(|m| scene_error(&m))?;
        return Ok(Shard::whole().seeds(runs, a.common.seed));
    }
    let items = seeds.try_iter().map_err(|_| bad_type())?;
    let mut list = Vec::new();
    for item in items {
        let item = item?;
        let seed = (!item.is_instance_of::<PyBool>())
            .then(|| item.extract::<u64>().ok())
            .flatten()
            .ok_or_else(|| {
                scene_error(&format!(
                    "seeds: {} is not a seed (an int from 0 to 2^64 - 1)",
                    item.repr().map_or("?".into(), |r| r.to_string())
                ))
            })?;
        list.push(seed);
    }
    if list.is_empty() {
        return Err(scene_error(
            "seeds is empty: give a count or at least one seed",
        ));
    }
    Ok(list)
}
