//! The contact-rrt command line: parse, call the library, print, exit code.
//!
//! Exit codes: 0 a verified plan (or a finished bench), 1 no plan within the limits,
//! 2 bad input.
use anyhow::Context;
use clap::{Parser, Subcommand};
use contact_rrt::args;
use contact_rrt::geometry::Point;
use contact_rrt::planner::{self, Method, PlanConfig};
use contact_rrt::report;
use contact_rrt::scene::{Overrides, Scene};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "contact-rrt",
    version,
    about = "Plans motions of underactuated systems that use contact (MuJoCo 2.2)"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Plans one motion on a scene and verifies it in simulation.
    Plan(PlanArgs),
}

#[derive(clap::Args)]
struct PlanArgs {
    /// The MJCF scene (its <custom> metadata is the planning problem).
    scene: PathBuf,
    /// Planner.
    #[arg(long, value_enum, default_value = "underactuated")]
    method: Method,
    /// Seed of every random choice.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Rollout threads (default: all cores); the plan does not depend on it.
    #[arg(long, value_parser = args::at_least_one)]
    threads: Option<usize>,
    /// Goal tip X,Z (m), instead of the scene's crrt_goal_tip.
    #[arg(long, value_parser = args::point, allow_hyphen_values = true)]
    goal: Option<Point>,
    /// Actuated goal X,Z (m), instead of the scene's crrt_goal_base.
    #[arg(long, value_parser = args::point, allow_hyphen_values = true)]
    goal_base: Option<Point>,
    /// Tolerance on tip and base (m), instead of the scene's crrt_tolerance.
    #[arg(long, value_parser = args::positive)]
    tolerance: Option<f64>,
    /// Wall-clock limit (s).
    #[arg(long, value_parser = args::positive, default_value = "60")]
    time_limit: f64,
    /// Directory for plan.json and trajectory.csv.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Print the plan report as JSON instead of the summary.
    #[arg(long)]
    json: bool,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
    }
}

fn run(cli: Cli) -> anyhow::Result<ExitCode> {
    match cli.command {
        Command::Plan(a) => plan(a),
    }
}

fn plan(a: PlanArgs) -> anyhow::Result<ExitCode> {
    if let Some(dir) = &a.out {
        check_writable(dir)?;
    }
    let over = Overrides {
        goal_tip: a.goal,
        goal_base: a.goal_base,
        tolerance_m: a.tolerance,
        start: None,
    };
    let scene = Scene::load(&a.scene, &over)?;
    let mut cfg = PlanConfig {
        method: a.method,
        seed: a.seed,
        time_limit_s: a.time_limit,
        ..PlanConfig::default()
    };
    if let Some(t) = a.threads {
        cfg.threads = t;
    }
    let plan = planner::plan(&scene, &cfg)?;
    if a.json {
        println!(
            "{}",
            report::PlanJson::new(&scene, &plan).to_string_pretty()
        );
    } else {
        print!("{}", report::summary(&scene, &plan));
    }
    if let Some(dir) = &a.out {
        report::write_plan_files(dir, &scene, &plan)
            .with_context(|| format!("cannot write into {}", dir.display()))?;
    }
    if plan.success {
        Ok(ExitCode::SUCCESS)
    } else {
        eprintln!(
            "no plan: {}",
            plan.failure.as_deref().unwrap_or("unknown reason")
        );
        Ok(ExitCode::from(1))
    }
}

/// Prints to stdout; a closed pipe (`| head`) is not an error.
fn emit(text: &str) -> anyhow::Result<()> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|_| out.flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(e.into()),
        _ => Ok(()),
    }
}

/// Fails before any planning if `dir` cannot be created or written.
fn check_writable(dir: &std::path::Path) -> anyhow::Result<()> {
    std::fs::create_dir_all(dir)
        .with_context(|| format!("--out {}: cannot create the directory", dir.display()))?;
    let probe = dir.join(".contact-rrt-write-test");
    std::fs::write(&probe, b"")
        .with_context(|| format!("--out {}: directory is not writable", dir.display()))?;
    let _ = std::fs::remove_file(probe);
    Ok(())
}
