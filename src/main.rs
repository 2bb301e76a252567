//! The contact-rrt command line: parses the arguments and dispatches to the command's
//! module in `contact_rrt::app::cli`, which does the work and prints.
//!
//! Exit codes: 0 a verified plan (or a finished bench), 1 no plan within the limits,
//! 2 bad input, 3 a regression against `bench --compare`'s baseline.
use clap::{Parser, Subcommand};
use contact_rrt::app::cli::{
    self, bench::BenchArgs, execute::ExecuteArgs, merge::MergeArgs, plan::PlanArgs,
    robustness::RobustnessArgs,
};
use contact_rrt::app::render::cli::{KeyframesArgs, RenderArgs};
use std::process::ExitCode;
use std::time::Instant;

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
    /// Plans one motion on a scene and verifies it by simulating it whole.
    Plan(PlanArgs),
    /// Runs seeded trials of each method and prints the paper's Table I.
    Bench(BenchArgs),
    /// Plans seeds nominally and robustly (--robust K, default 4), then replays every
    /// verified plan on a held-out grid of perturbed models and counts what still lands.
    Robustness(RobustnessArgs),
    /// Plans on the scene, then runs the plan in closed loop on a world that is not the
    /// model (--world FILE, or --world-uncertainty): observes it, corrects the model,
    /// replans from the observed state.
    Execute(ExecuteArgs),
    /// Merges the --out sets of the shards of one `bench --shard I/N` or `robustness
    /// --shard I/N` run into the whole run's report, tables and figures.
    Merge(MergeArgs),
    /// Renders a saved plan to a GIF, PNG frames or an MP4 (headless MuJoCo on EGL).
    Render(RenderArgs),
    /// Writes a copy of the scene with <keyframe> entries of a saved plan, and its qpos.csv.
    Keyframes(KeyframesArgs),
}

fn main() -> ExitCode {
    // A plan's time limit counts from here.
    let started = Instant::now();
    match Cli::try_parse() {
        Ok(cli) => run(cli.command, started),
        Err(e) => cli::parse_failed(&e),
    }
}

/// Runs `command`; an error is bad input.
fn run(command: Command, started: Instant) -> ExitCode {
    let result = match command {
        Command::Plan(a) => cli::plan::run(a, started),
        Command::Bench(a) => cli::bench::run(a),
        Command::Robustness(a) => cli::robustness::run(a),
        Command::Execute(a) => cli::execute::run(a),
        Command::Merge(a) => cli::merge::run(a),
        Command::Render(a) => cli::render(&a),
        Command::Keyframes(a) => cli::keyframes(&a),
    };
    result.unwrap_or_else(cli::failed)
}
