//! `contact-rrt plan`: one plan on a scene, its `--out` files and video, the summary or
//! JSON; exit code 1 without a verified plan. A `--video` that fails after the plan is
//! written is a warning on stderr: the exit code is the plan's.
use super::common::Common;
use super::output::{check_out, emit};
use crate::app::start::StartSource;
use crate::app::{plot, render, report, trace};
use crate::planner::{self, Method, PlanConfig};
use crate::with_scene;
use crate::world::scene::Scene;
use anyhow::Context;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

/// `contact-rrt plan`.
#[derive(clap::Args)]
pub struct PlanArgs {
    /// The MJCF scene (its <custom> metadata is the planning problem).
    scene: PathBuf,
    #[command(flatten)]
    common: Common,
    /// Planner.
    #[arg(long, value_enum, default_value = "underactuated")]
    method: Method,
    /// Also render the plan to DIR/plan.gif (needs --out; see `render`).
    #[arg(long, requires = "out")]
    video: bool,
    /// Also record where the plan's time goes, on every thread, to DIR/trace.json (needs
    /// --out): a Chrome trace, for Perfetto or benches/python/timeline.py.
    #[arg(long, requires = "out")]
    trace: bool,
    #[command(flatten)]
    start: StartArgs,
}

/// Where the plan starts; by default X_a at crrt_start with the part at rest.
#[derive(clap::Args)]
#[command(next_help_heading = "Start state (default: crrt_start, at rest)")]
struct StartArgs {
    /// Start from a measured state: a JSON file {"qpos": [...], "qvel": [...]} of the
    /// model's nq and nv (the part may be moving, X_a anywhere in the bounds).
    #[arg(long, value_name = "FILE", conflicts_with_all = ["start_key", "from"])]
    start: Option<PathBuf>,
    /// Start from a <key> of the scene: its qpos and qvel.
    #[arg(long, value_name = "NAME", conflicts_with = "from")]
    start_key: Option<String>,
    /// Start from the state an earlier plan (its --out DIR, made on this scene) reached
    /// at --at, replayed from its files.
    #[arg(long, value_name = "PLAN_DIR", requires = "at")]
    from: Option<PathBuf>,
    /// The time into --from's plan, s.
    #[arg(
        long,
        value_name = "S",
        requires = "from",
        allow_negative_numbers = true
    )]
    at: Option<f64>,
}

impl StartArgs {
    /// The source given, if any.
    fn source(&self) -> Option<StartSource> {
        if let Some(f) = &self.start {
            return Some(StartSource::File(f.clone()));
        }
        if let Some(k) = &self.start_key {
            return Some(StartSource::Key(k.clone()));
        }
        match (&self.from, self.at) {
            (Some(dir), Some(at_s)) => Some(StartSource::Plan {
                dir: dir.clone(),
                at_s,
            }),
            _ => None,
        }
    }
}

/// Runs `plan`; the time limit counts from `started`.
pub fn run(a: PlanArgs, started: Instant) -> anyhow::Result<ExitCode> {
    let start = a.start.source();
    let start_inputs = start.as_ref().map(StartSource::inputs).unwrap_or_default();
    if let (Some(dir), true) = (&a.common.out, a.trace) {
        let names = [&report::PLAN_FILES[..], &[report::TRACE_FILE]].concat();
        let inputs = [std::slice::from_ref(&a.scene), &start_inputs[..]].concat();
        check_out(dir, &a.common.claim("plan", &inputs), &names)?;
    }
    let (mut scene, mut cfg) = a.common.setup(&a.scene, &start_inputs, a.method)?;
    if let Some(source) = &start {
        with_scene!(&mut scene, s => start_from(s, source))?;
    }
    if let (Some(dir), true) = (&a.common.out, a.video) {
        render::cli::check_video_after_plan(dir, a.common.force)?;
    }
    // The limit covers the whole command, scene loading included.
    cfg.deadline = Some(a.common.deadline(started));
    let (text, failure) = with_scene!(&scene, s => plan_in(s, &a, &cfg))?;
    // The plan is published: a video that fails is a warning, never the plan's exit code.
    let video = match (&a.common.out, a.video) {
        (Some(dir), true) => Some(with_scene!(&mut scene, s => {
            render::cli::video_after_plan(s, dir, a.common.force, cfg.deadline)
        })),
        _ => None,
    };
    emit(&text)?;
    match video {
        Some(Ok(line)) => eprintln!("{line}"),
        Some(Err(e)) => eprintln!(
            "warning: the plan is written but plan.gif is not: {}",
            format!("{e:#}").replace('\n', " ")
        ),
        None => {}
    }
    match failure {
        None => Ok(ExitCode::SUCCESS),
        Some(why) => {
            eprintln!("no plan: {why}");
            Ok(ExitCode::from(1))
        }
    }
}

/// Sets `scene`'s start to the state `source` names.
fn start_from<const D: usize>(scene: &mut Scene<D>, source: &StartSource) -> anyhow::Result<()> {
    let state = source.state(scene).map_err(anyhow::Error::msg)?;
    scene.set_start_state(&state)?;
    Ok(())
}

/// Plans, writes `--out`'s files, and returns the text to print and, without a plan, why.
fn plan_in<const D: usize>(
    scene: &Scene<D>,
    a: &PlanArgs,
    cfg: &PlanConfig,
) -> anyhow::Result<(String, Option<String>)> {
    let recording = a.trace.then(trace::Recording::start).transpose()?;
    let plan = planner::plan(scene, cfg)?;
    let trace = recording.map(trace::Recording::finish);
    if let Some(dir) = &a.common.out {
        let svg =
            plot::plan_svg(scene, &plan).map_err(|e| anyhow::anyhow!("drawing plan.svg: {e}"))?;
        let extra: Vec<(&str, &[u8])> =
            trace.iter().map(|t| (report::TRACE_FILE, &t[..])).collect();
        report::write_plan_set(dir, scene, &plan, &svg, &extra, a.common.force)
            .with_context(|| format!("cannot write into {}", dir.display()))?;
    }
    let text = if a.common.json {
        report::PlanJson::new(scene, &plan).to_string_pretty() + "\n"
    } else {
        let mut text = report::summary(scene, &plan);
        if let Some(dir) = &a.common.out {
            let mut names = report::PLAN_FILES.to_vec();
            names.extend(trace.iter().map(|_| report::TRACE_FILE));
            names.push(crate::app::publish::MANIFEST);
            text += &format!("  wrote {} into {}\n", names.join(", "), dir.display());
        }
        text
    };
    let failure = (!plan.success).then(|| {
        plan.failure
            .as_ref()
            .map_or_else(|| "unknown reason".into(), ToString::to_string)
    });
    Ok((text, failure))
}
