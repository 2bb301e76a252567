//! The options `plan`, `bench` and `robustness` share, and what they give: the scene
//! overrides, the planner and robust configurations, the scenes loaded.
use super::output::check_out;
use crate::app::args;
use crate::app::publish::Claim;
use crate::planner::{Method, PlanConfig};
use crate::robust::RobustConfig;
use crate::with_scene;
use crate::world::scene::{AnyScene, Overrides, Scene};
use anyhow::Context;
use std::path::{Path, PathBuf};
use std::sync::mpsc::{self, RecvTimeoutError};
use std::time::{Duration, Instant};

/// The help heading of the flags that plan robustly.
const ROBUST: &str = "Robust planning";
/// The help heading of the flags that undo a speed-up, to measure it.
const COMPARISON: &str = "Comparison (for benchmarks; the defaults plan faster)";

/// Options the planning commands share.
#[derive(clap::Args, Clone)]
pub struct Common {
    /// Seed of every random choice (bench: of the first trial).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Rollout threads (default: all cores; no more than the cores, and at most 64, are
    /// used); plans do not depend on it.
    #[arg(long, value_parser = args::at_least_one, allow_negative_numbers = true)]
    pub threads: Option<usize>,
    /// Goal tip X,Z (X,Y,Z in a 3-D scene; m), instead of the scene's crrt_goal_tip.
    #[arg(long, value_parser = args::coords, allow_hyphen_values = true)]
    pub goal: Option<args::Coords>,
    /// Actuated goal X,Z (X,Y,Z in a 3-D scene; m), instead of the scene's crrt_goal_base.
    #[arg(long, value_parser = args::coords, allow_hyphen_values = true)]
    pub goal_base: Option<args::Coords>,
    /// Tolerance on tip and base (m), instead of the scene's crrt_tolerance.
    #[arg(long, value_parser = args::positive, allow_negative_numbers = true)]
    pub tolerance: Option<f64>,
    /// Longest wait for the part to come to rest at a pseudo goal (s), instead of the
    /// scene's crrt_max_dwell (default 20).
    #[arg(long, value_parser = args::positive, allow_negative_numbers = true)]
    pub max_dwell: Option<f64>,
    /// Whole-plan simulations (each after an RRT to an accepted pseudo goal) before giving up.
    #[arg(long, value_parser = args::at_least_one, default_value = "8", allow_negative_numbers = true)]
    pub max_verifications: usize,
    /// Rollouts before giving up (default: no cap; the search goes on, widening its draw,
    /// until --time-limit).
    #[arg(long, value_parser = args::at_least_one, allow_negative_numbers = true)]
    pub max_rollouts: Option<usize>,
    /// Wall-clock limit per plan (s, at most 1000000); it covers loading the scene too.
    #[arg(long, value_parser = args::time_limit, default_value = "60", allow_negative_numbers = true)]
    pub time_limit: f64,
    /// Output directory (created if needed).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Replace, in --out, another command's output set or files no set there names.
    #[arg(long)]
    pub force: bool,
    /// Print JSON instead of the human summary.
    #[arg(long)]
    pub json: bool,
    /// Plan robustly over an ensemble of K perturbed copies of the model (drawn from the
    /// seed and the scene's crrt_uncertainty): a candidate must land on every member, and
    /// so must the whole plan. 0 plans on the nominal model alone.
    #[arg(long, value_name = "K", default_value = "0", value_parser = args::ensemble_size, allow_negative_numbers = true, help_heading = ROBUST)]
    pub robust: usize,
    /// Uncertainty ranges over the scene's crrt_uncertainty, e.g.
    /// "friction 0.7 1.5 damping 0.2 2 obstacle_mm 5" (names: friction, mass, damping,
    /// stiffness, gain: factors lo hi; obstacle_mm: largest shift).
    #[arg(long, value_name = "SPEC", help_heading = ROBUST)]
    pub uncertainty: Option<String>,
    /// Fraction of ensemble members that must land within tolerance, rounded up
    /// (0 < F <= 1; default: all but one of 4, every member of 3 or fewer).
    #[arg(long, value_name = "F", value_parser = args::fraction, default_value = "0.75", allow_negative_numbers = true, help_heading = ROBUST)]
    pub robust_pass: f64,
    /// With --robust: a rollout's tip must be within this of the goal tip when the
    /// commanded motion ends (m; default: the tolerance).
    #[arg(long, value_name = "M", value_parser = args::positive, allow_negative_numbers = true, help_heading = ROBUST)]
    pub arrival_tolerance: Option<f64>,
    /// Roll every batch out whole instead of stopping at its first accepted candidate
    /// (for comparison; plans differ).
    #[arg(long, help_heading = COMPARISON)]
    pub full_batches: bool,
    /// Let every rollout's settle run until rest or the settle cap, instead of stopping
    /// it once its tip has come to a stop far from the goal (for comparison; plans differ).
    #[arg(long, help_heading = COMPARISON)]
    pub full_settles: bool,
    /// Run the whole-plan simulation only after the rollouts, instead of starting the first
    /// candidate's beside its rollout (for comparison; plans are the same).
    #[arg(long, help_heading = COMPARISON)]
    pub no_ahead: bool,
    /// Roll uniform candidates out in the order drawn, instead of the ones whose contact
    /// phase trails the part into place first (for comparison; plans differ).
    #[arg(long, help_heading = COMPARISON)]
    pub drawn_order: bool,
    /// End every plan at X_a(g), instead of moving a landed plan's end (by at most half
    /// the tolerance) so that its tip lands closer (for comparison; plans differ).
    #[arg(long, help_heading = COMPARISON)]
    pub no_polish: bool,
}

impl Common {
    /// The scene overrides the options give.
    pub fn overrides(&self) -> Overrides {
        Overrides {
            goal_tip: self.goal.clone().map(|c| c.0),
            goal_base: self.goal_base.clone().map(|c| c.0),
            tolerance_m: self.tolerance,
            start: None,
            max_dwell_s: self.max_dwell,
            uncertainty: self.uncertainty.clone(),
        }
    }

    /// The planner configuration the options give.
    pub fn config(&self, method: Method) -> PlanConfig {
        let mut cfg = PlanConfig {
            method,
            seed: self.seed,
            time_limit_s: self.time_limit,
            max_verifications: self.max_verifications,
            max_rollouts: self.max_rollouts,
            early_exit: !self.full_batches,
            ..PlanConfig::default()
        };
        if self.full_settles {
            cfg.rollout.decisive = None;
        }
        cfg.ahead = !self.no_ahead;
        cfg.sampler.trail_first = !self.drawn_order;
        cfg.real_state.polish = !self.no_polish;
        if let Some(t) = self.threads {
            cfg.threads = t;
        }
        cfg
    }

    /// Every option that shapes the plans, by flag name (`--threads` and the outputs'
    /// options do not): what a sharded run records, so that `merge` can tell its shards.
    pub fn plan_options(&self) -> serde_json::Value {
        serde_json::json!({
            "goal": self.goal.as_ref().map(|c| &c.0),
            "goal_base": self.goal_base.as_ref().map(|c| &c.0),
            "tolerance": self.tolerance,
            "max_dwell": self.max_dwell,
            "max_verifications": self.max_verifications,
            "max_rollouts": self.max_rollouts,
            "time_limit": self.time_limit,
            "robust": self.robust,
            "uncertainty": self.uncertainty,
            "robust_pass": self.robust_pass,
            "arrival_tolerance": self.arrival_tolerance,
            "full_batches": self.full_batches,
            "full_settles": self.full_settles,
            "no_ahead": self.no_ahead,
            "drawn_order": self.drawn_order,
            "no_polish": self.no_polish,
        })
    }

    /// The robust-planning settings the options give for `scene`, with `members`.
    pub fn robust_config<const D: usize>(&self, scene: &Scene<D>, members: usize) -> RobustConfig {
        RobustConfig {
            members,
            uncertainty: scene.uncertainty,
            pass_fraction: self.robust_pass,
            arrival_tolerance_m: self.arrival_tolerance,
        }
    }

    /// The claim of `command` on `--out`, which reads `inputs`.
    pub fn claim<'a>(&self, command: &'a str, inputs: &'a [PathBuf]) -> Claim<'a> {
        Claim {
            command,
            force: self.force,
            inputs,
        }
    }

    /// Validates the options and loads the scene; errors here are bad input.
    pub fn setup(
        &self,
        scene: &Path,
        more_inputs: &[PathBuf],
        method: Method,
    ) -> anyhow::Result<(AnyScene, PlanConfig)> {
        if let Some(dir) = &self.out {
            let inputs = [&[scene.to_path_buf()], more_inputs].concat();
            let claim = self.claim("plan", &inputs);
            check_out(dir, &claim, &crate::app::report::PLAN_FILES)?;
        }
        let deadline = self.deadline(Instant::now());
        let mut cfg = self.config(method);
        // The workers start while the scene loads.
        crate::sim::pool::prepare(cfg.threads);
        let scene = load_within(scene, &self.overrides(), self.time_limit, deadline)?;
        cfg.robust = with_scene!(&scene, s => self.robust_config(s, self.robust));
        Ok((scene, cfg))
    }

    /// Every scene of `args`, loaded (or the first error) before any trial runs.
    pub fn load_scenes(&self, args: &[PathBuf]) -> anyhow::Result<Vec<AnyScene>> {
        let over = self.overrides();
        // Each scene's load has the time limit of one plan.
        scene_files(args)?
            .iter()
            .map(|f| load_within(f, &over, self.time_limit, self.deadline(Instant::now())))
            .collect()
    }

    /// When `--time-limit` runs out for a command started at `started`. Cannot overflow:
    /// the limit is at most [`args::MAX_TIME_LIMIT_S`].
    pub fn deadline(&self, started: Instant) -> Instant {
        let limit = self.time_limit.clamp(0.0, args::MAX_TIME_LIMIT_S);
        started + Duration::from_secs_f64(limit)
    }
}

/// Stack of the thread that loads a scene: MuJoCo's XML reader recurses into nested
/// elements, so it gets more than a spawned thread's default 2 MiB (reserved, not used).
const LOADER_STACK: usize = 64 << 20;

/// Loads `path` on a thread of its own and waits for it until `deadline`. MuJoCo's
/// `mj_loadXML` cannot be interrupted (and a huge model sits in it for minutes), so past the
/// deadline the process ends here: "no plan: time limit ... while loading" and exit code 1,
/// as for any plan the time limit stops (the scene is not bad input; a longer limit loads
/// it). Only the command line may do this; the library's `AnyScene::load` is unchanged.
fn load_within(
    path: &Path,
    over: &Overrides,
    limit_s: f64,
    deadline: Instant,
) -> anyhow::Result<AnyScene> {
    let (tx, rx) = mpsc::channel();
    let (p, o) = (path.to_path_buf(), over.clone());
    let spawned = std::thread::Builder::new()
        .name("scene-load".into())
        .stack_size(LOADER_STACK)
        .spawn(move || {
            let _ = tx.send(AnyScene::load(&p, &o));
        });
    if spawned.is_err() {
        // No thread to spare: load here, without the watch.
        return Ok(AnyScene::load(path, over)?);
    }
    match rx.recv_timeout(deadline.saturating_duration_since(Instant::now())) {
        Ok(loaded) => Ok(loaded?),
        Err(RecvTimeoutError::Timeout) => {
            eprintln!(
                "no plan: time limit of {limit_s} s reached while loading the scene {} (raise --time-limit)",
                path.display()
            );
            std::process::exit(1)
        }
        Err(RecvTimeoutError::Disconnected) => Err(anyhow::anyhow!(
            "loading the scene {} stopped without a result",
            path.display()
        )),
    }
}

/// The scene files of the arguments: files as given, directories as their *.xml files
/// (sorted by name, not descending into subdirectories).
pub fn scene_files(args: &[PathBuf]) -> anyhow::Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    for a in args {
        if a.is_dir() {
            let mut v: Vec<PathBuf> = std::fs::read_dir(a)
                .with_context(|| format!("cannot read the suite directory {}", a.display()))?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.is_file() && p.extension().is_some_and(|x| x == "xml"))
                .filter(|p| !p.to_string_lossy().ends_with(".keyframes.xml"))
                .collect();
            if v.is_empty() {
                anyhow::bail!("the suite directory {} holds no .xml scene", a.display());
            }
            v.sort();
            out.extend(v);
        } else {
            out.push(a.clone());
        }
    }
    Ok(out)
}
