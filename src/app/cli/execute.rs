//! `contact-rrt execute`: a plan made on the model, run in closed loop on a world that is
//! not the model (a world file, or one drawn from the uncertainty spec); the summary or
//! `execution.json`, and `--out`'s set in the world's terms. Exit code 0 if it landed in
//! the world, 1 if not (or no plan), 2 for bad input.
use super::common::Common;
use super::output::{check_out, emit};
use crate::app::execution::{self, ExecutionJson, Settings};
use crate::closed::{self, ExecConfig};
use crate::planner::Method;
use crate::robust::{perturbed_scene, Perturbation};
use crate::with_scene;
use crate::world::scene::Scene;
use anyhow::Context;
use rand::SeedableRng;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// The files of `--out`'s set besides the plan set's.
pub const EXECUTION_FILE: &str = "execution.json";

/// `contact-rrt execute`.
#[derive(clap::Args)]
pub struct ExecuteArgs {
    /// The MJCF scene: the model the plans are made on (its <custom> metadata is the task).
    scene: PathBuf,
    /// The world: an MJCF of the same robot and part (same nq, nv, nu) whose physics or
    /// obstacles may differ. Its own planning metadata is not read.
    #[arg(
        long,
        value_name = "WORLD.xml",
        required_unless_present = "world_uncertainty",
        conflicts_with = "world_uncertainty"
    )]
    world: Option<PathBuf>,
    /// Draw the world from the scene's uncertainty spec with these ranges over it, e.g.
    /// "friction 0.5 2 obstacle_mm 40" (the names of --uncertainty).
    #[arg(long, value_name = "SPEC")]
    world_uncertainty: Option<String>,
    /// Seed of the world drawn by --world-uncertainty.
    #[arg(
        long,
        value_name = "N",
        default_value_t = 0,
        requires = "world_uncertainty"
    )]
    world_seed: u64,
    /// Observations per second.
    #[arg(long, value_name = "HZ", default_value = "50", value_parser = crate::app::args::positive, allow_negative_numbers = true)]
    rate: f64,
    /// The latency charged per replan, s (default: the replan's measured wall-clock time;
    /// fix it for runs that repeat exactly).
    #[arg(long, value_name = "S", value_parser = crate::app::args::non_negative, allow_negative_numbers = true)]
    latency: Option<f64>,
    /// Gaussian noise (sigma) on every observed qpos and qvel.
    #[arg(long, value_name = "SIGMA", default_value = "0", value_parser = crate::app::args::non_negative, allow_negative_numbers = true)]
    noise: f64,
    /// React when the observed tip or X_a strays from the plan's prediction by more than
    /// this, m: correct the model, then keep the plan if it still lands on the corrected
    /// model, or replan (default: half the tolerance).
    #[arg(long, value_name = "M", value_parser = crate::app::args::positive, allow_negative_numbers = true)]
    deviation: Option<f64>,
    /// Replans at most.
    #[arg(long, value_name = "N", default_value = "8")]
    max_replans: usize,
    #[command(flatten)]
    common: Common,
}

/// Runs `execute`.
pub fn run(a: ExecuteArgs) -> anyhow::Result<ExitCode> {
    let inputs: Vec<PathBuf> = [Some(a.scene.clone()), a.world.clone()]
        .into_iter()
        .flatten()
        .collect();
    let names = [&crate::app::report::PLAN_FILES[..], &[EXECUTION_FILE]].concat();
    if let Some(dir) = &a.common.out {
        check_out(dir, &a.common.claim("execute", &inputs), &names)?;
    }
    if let Some(w) = &a.world {
        if !w.is_file() {
            anyhow::bail!("the world {} is not a file", w.display());
        }
    }
    let quiet = Common {
        out: None,
        ..a.common.clone()
    };
    let (scene, cfg) = quiet.setup(&a.scene, &inputs[1..], Method::Underactuated)?;
    with_scene!(&scene, s => execute_on(s, &a, cfg))
}

/// The world `a` names, under `scene`'s task, and its parameters if drawn.
fn world_of<const D: usize>(
    scene: &Scene<D>,
    a: &ExecuteArgs,
) -> anyhow::Result<(Scene<D>, Option<Perturbation>)> {
    if let Some(path) = &a.world {
        let w = Scene::open_world(path, scene, &a.common.overrides())?;
        return Ok((w, None));
    }
    let spec = a.world_uncertainty.as_deref().unwrap_or_default();
    let u = scene
        .uncertainty
        .with(spec, "--world-uncertainty")
        .map_err(anyhow::Error::msg)?;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(a.world_seed);
    let p = u.sample(&mut rng, D);
    Ok((perturbed_scene(scene, &p)?, Some(p)))
}

fn execute_on<const D: usize>(
    scene: &Scene<D>,
    a: &ExecuteArgs,
    plan: crate::planner::PlanConfig,
) -> anyhow::Result<ExitCode> {
    let (world, drawn) = world_of(scene, a)?;
    let mut cfg = ExecConfig::new(plan);
    cfg.rate_hz = a.rate;
    cfg.latency_s = a.latency;
    cfg.noise_sigma = a.noise;
    cfg.deviation_m = a.deviation;
    cfg.max_replans = a.max_replans;
    let settings = Settings {
        scene: a.scene.display().to_string(),
        world: a
            .world
            .as_deref()
            .unwrap_or(Path::new("(drawn from the uncertainty spec)"))
            .display()
            .to_string(),
        world_perturbation: drawn,
        seed: a.common.seed,
        rate_hz: a.rate,
        latency_s: a.latency,
        noise_sigma: a.noise,
        deviation_m: a.deviation.unwrap_or(0.5 * scene.tolerance_m),
    };
    let run = closed::execute(scene, &world, cfg, a.common.seed)?;
    let json = serde_json::to_string_pretty(&ExecutionJson::new(&settings, &run))
        .expect("execution JSON serializes");
    let mut text = if a.common.json {
        json.clone() + "\n"
    } else {
        execution::summary(&settings, &run)
    };
    if let (Some(dir), Some(plan)) = (&a.common.out, execution::world_plan(&world, &run)) {
        let svg = crate::app::plot::plan_svg(&world, &plan)
            .map_err(|e| anyhow::anyhow!("drawing plan.svg: {e}"))?;
        let inputs: Vec<PathBuf> = [Some(a.scene.clone()), a.world.clone()]
            .into_iter()
            .flatten()
            .collect();
        crate::app::report::write_set_of(
            "execute",
            dir,
            &world,
            &plan,
            &svg,
            &[(EXECUTION_FILE, json.as_bytes())],
            &inputs,
            a.common.force,
        )
        .with_context(|| format!("cannot write into {}", dir.display()))?;
        if !a.common.json {
            text += &format!(
                "  wrote plan.json, trajectory.csv, plan.svg, {EXECUTION_FILE}, manifest.json into {}\n",
                dir.display()
            );
        }
    }
    emit(&text)?;
    match &run.closed {
        Some(c) if c.success => Ok(ExitCode::SUCCESS),
        Some(_) => {
            eprintln!("missed: the closed loop did not land in the world");
            Ok(ExitCode::from(1))
        }
        None => {
            let why = run
                .first
                .failure
                .as_ref()
                .map_or_else(|| "unknown reason".into(), ToString::to_string);
            eprintln!("no plan: {why}");
            Ok(ExitCode::from(1))
        }
    }
}
