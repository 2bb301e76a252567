//! The contact-rrt command line: parse, call the library, print, exit code.
//!
//! Exit codes: 0 a verified plan (or a finished bench), 1 no plan within the limits,
//! 2 bad input.
use anyhow::Context;
use clap::{Parser, Subcommand, ValueEnum};
use contact_rrt::app::{args, bench, heldout, plot, publish, render, report};
use contact_rrt::planner::{self, Method, PlanConfig};
use contact_rrt::robust::RobustConfig;
use contact_rrt::with_scene;
use contact_rrt::world::scene::{AnyScene, Overrides, Scene};
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::{Duration, Instant};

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
    /// Renders a saved plan to a GIF, PNG frames or an MP4 (headless MuJoCo on EGL).
    Render(render::cli::RenderArgs),
    /// Writes a copy of the scene with <keyframe> entries of a saved plan, and its qpos.csv.
    Keyframes(render::cli::KeyframesArgs),
}

/// Options both commands share.
#[derive(clap::Args)]
struct Common {
    /// Seed of every random choice (bench: of the first trial).
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Rollout threads (default: all cores, at most 64 are used); plans do not depend on it.
    #[arg(long, value_parser = args::at_least_one, allow_negative_numbers = true)]
    threads: Option<usize>,
    /// Goal tip X,Z (X,Y,Z in a 3-D scene; m), instead of the scene's crrt_goal_tip.
    #[arg(long, value_parser = args::coords, allow_hyphen_values = true)]
    goal: Option<args::Coords>,
    /// Actuated goal X,Z (X,Y,Z in a 3-D scene; m), instead of the scene's crrt_goal_base.
    #[arg(long, value_parser = args::coords, allow_hyphen_values = true)]
    goal_base: Option<args::Coords>,
    /// Tolerance on tip and base (m), instead of the scene's crrt_tolerance.
    #[arg(long, value_parser = args::positive, allow_negative_numbers = true)]
    tolerance: Option<f64>,
    /// Longest wait for the part to come to rest at a pseudo goal (s), instead of the
    /// scene's crrt_max_dwell (default 20).
    #[arg(long, value_parser = args::positive, allow_negative_numbers = true)]
    max_dwell: Option<f64>,
    /// Whole-plan simulations (each after an RRT to an accepted pseudo goal) before giving up.
    #[arg(long, value_parser = args::at_least_one, default_value = "8", allow_negative_numbers = true)]
    max_verifications: usize,
    /// Roll every batch out whole instead of stopping at its first accepted candidate
    /// (for comparison; plans differ).
    #[arg(long)]
    full_batches: bool,
    /// Let every rollout's settle run until rest or the settle cap, instead of stopping
    /// it once its tip has come to a stop far from the goal (for comparison; plans differ).
    #[arg(long)]
    full_settles: bool,
    /// Run the whole-plan simulation only after the rollouts, instead of starting the first
    /// candidate's beside its rollout (for comparison; plans are the same).
    #[arg(long)]
    no_ahead: bool,
    /// Roll uniform candidates out in the order drawn, instead of the ones whose contact
    /// phase trails the part into place first (for comparison; plans differ).
    #[arg(long)]
    drawn_order: bool,
    /// Plan robustly over an ensemble of K perturbed copies of the model (drawn from the
    /// seed and the scene's crrt_uncertainty): a candidate must land on every member, and
    /// so must the whole plan. 0 plans on the nominal model alone.
    #[arg(long, value_name = "K", default_value = "0", value_parser = args::ensemble_size, allow_negative_numbers = true)]
    robust: usize,
    /// Uncertainty ranges over the scene's crrt_uncertainty, e.g.
    /// "friction 0.7 1.5 damping 0.2 2 obstacle_mm 5" (names: friction, mass, damping,
    /// stiffness, gain: factors lo hi; obstacle_mm: largest shift).
    #[arg(long, value_name = "SPEC")]
    uncertainty: Option<String>,
    /// Fraction of ensemble members that must land within tolerance, rounded up
    /// (0 < F <= 1; default: all but one of 4, every member of 3 or fewer).
    #[arg(long, value_name = "F", value_parser = args::fraction, default_value = "0.75", allow_negative_numbers = true)]
    robust_pass: f64,
    /// With --robust: a rollout's tip must be within this of the goal tip when the
    /// commanded motion ends (m; default: the tolerance).
    #[arg(long, value_name = "M", value_parser = args::positive, allow_negative_numbers = true)]
    arrival_tolerance: Option<f64>,
    /// Wall-clock limit per plan (s).
    #[arg(long, value_parser = args::positive, default_value = "60", allow_negative_numbers = true)]
    time_limit: f64,
    /// Output directory (created if needed).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Print JSON instead of the human summary.
    #[arg(long)]
    json: bool,
}

#[derive(clap::Args)]
struct PlanArgs {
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
}

#[derive(Clone, Copy, ValueEnum)]
enum Methods {
    Underactuated,
    Baseline,
    Both,
}

#[derive(clap::Args)]
struct BenchArgs {
    /// MJCF scenes, or directories whose *.xml files are scenes (a suite): one row each.
    #[arg(required = true)]
    scenes: Vec<PathBuf>,
    #[command(flatten)]
    common: Common,
    /// Trials per method.
    #[arg(long, value_parser = args::at_least_one, default_value = "20", allow_negative_numbers = true)]
    trials: usize,
    /// Which planners.
    #[arg(long, value_enum, default_value = "both")]
    method: Methods,
}

#[derive(clap::Args)]
struct RobustnessArgs {
    /// MJCF scenes, or directories whose *.xml files are scenes.
    #[arg(required = true)]
    scenes: Vec<PathBuf>,
    #[command(flatten)]
    common: Common,
    /// Seeds per scene (each planned nominally and robustly).
    #[arg(long, value_parser = args::at_least_one, default_value = "20", allow_negative_numbers = true)]
    seeds: usize,
}

fn main() -> ExitCode {
    let started = Instant::now();
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) if !e.use_stderr() => {
            // --help and --version: print as clap does, exit 0.
            let _ = e.print();
            return ExitCode::SUCCESS;
        }
        Err(e) => {
            // One line: clap's first, without the usage block that follows it.
            let text = e.render().to_string();
            let mut lines = text.lines().map(str::trim).filter(|l| !l.is_empty());
            let mut line = lines.next().unwrap_or("error: bad arguments").to_string();
            if line.ends_with(':') {
                line = format!("{line} {}", lines.next().unwrap_or(""));
            }
            eprintln!("{line} (see --help)");
            return ExitCode::from(2);
        }
    };
    let result = match cli.command {
        Command::Plan(a) => plan(a, started),
        Command::Bench(a) => run_bench(a),
        Command::Robustness(a) => run_robustness(a),
        Command::Render(a) => render::cli::run_render(&a).and_then(|l| done(&l)),
        Command::Keyframes(a) => render::cli::run_keyframes(&a).and_then(|l| done(&l)),
    };
    result.unwrap_or_else(|e| {
        eprintln!("error: {e:#}");
        ExitCode::from(2)
    })
}

/// The scene overrides the shared options give.
fn overrides(c: &Common) -> Overrides {
    Overrides {
        goal_tip: c.goal.clone().map(|c| c.0),
        goal_base: c.goal_base.clone().map(|c| c.0),
        tolerance_m: c.tolerance,
        start: None,
        max_dwell_s: c.max_dwell,
        uncertainty: c.uncertainty.clone(),
    }
}

/// The planner configuration the shared options give.
fn config(c: &Common, method: Method) -> PlanConfig {
    let mut cfg = PlanConfig {
        method,
        seed: c.seed,
        time_limit_s: c.time_limit,
        max_verifications: c.max_verifications,
        early_exit: !c.full_batches,
        ..PlanConfig::default()
    };
    if c.full_settles {
        cfg.rollout.decisive = None;
    }
    cfg.ahead = !c.no_ahead;
    cfg.sampler.trail_first = !c.drawn_order;
    if let Some(t) = c.threads {
        cfg.threads = t;
    }
    cfg
}

/// Validates the shared options and loads the scene; errors here are bad input.
fn setup(scene: &Path, c: &Common, method: Method) -> anyhow::Result<(AnyScene, PlanConfig)> {
    if let Some(dir) = &c.out {
        check_writable(dir)?;
    }
    let mut cfg = config(c, method);
    // The workers start while the scene loads.
    contact_rrt::sim::pool::prepare(cfg.threads);
    let scene = AnyScene::load(scene, &overrides(c))?;
    cfg.robust = with_scene!(&scene, s => robust_config(c, s, c.robust));
    Ok((scene, cfg))
}

/// The robust-planning settings the shared options give for `scene`, with `members`.
fn robust_config<const D: usize>(c: &Common, scene: &Scene<D>, members: usize) -> RobustConfig {
    RobustConfig {
        members,
        uncertainty: scene.uncertainty,
        pass_fraction: c.robust_pass,
        arrival_tolerance_m: c.arrival_tolerance,
    }
}

/// The scene files of the bench arguments: files as given, directories as their *.xml
/// files (sorted by name, not descending into subdirectories).
fn scene_files(args: &[PathBuf]) -> anyhow::Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    for a in args {
        if a.is_dir() {
            let mut v: Vec<PathBuf> = std::fs::read_dir(a)
                .with_context(|| format!("cannot read the suite directory {}", a.display()))?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.is_file() && p.extension().is_some_and(|x| x == "xml"))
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

/// Every scene of the arguments, loaded (or the first error) before any trial runs.
fn load_scenes(args: &[PathBuf], c: &Common) -> anyhow::Result<Vec<AnyScene>> {
    let over = overrides(c);
    Ok(scene_files(args)?
        .iter()
        .map(|f| AnyScene::load(f, &over))
        .collect::<Result<Vec<_>, _>>()?)
}

fn plan(a: PlanArgs, started: Instant) -> anyhow::Result<ExitCode> {
    let (mut scene, mut cfg) = setup(&a.scene, &a.common, a.method)?;
    // The limit covers the whole command, scene loading included.
    cfg.deadline = Some(started + Duration::from_secs_f64(a.common.time_limit));
    let (text, failure) = with_scene!(&scene, s => plan_in(s, &a, &cfg))?;
    if let (Some(dir), true) = (&a.common.out, a.video) {
        eprintln!(
            "{}",
            with_scene!(&mut scene, s => render::cli::video_after_plan(s, dir))?
        );
    }
    emit(&text)?;
    match failure {
        None => Ok(ExitCode::SUCCESS),
        Some(why) => {
            eprintln!("no plan: {why}");
            Ok(ExitCode::from(1))
        }
    }
}

/// Plans, writes `--out`'s files, and returns the text to print and, without a plan, why.
fn plan_in<const D: usize>(
    scene: &Scene<D>,
    a: &PlanArgs,
    cfg: &PlanConfig,
) -> anyhow::Result<(String, Option<String>)> {
    let plan = planner::plan(scene, cfg)?;
    if let Some(dir) = &a.common.out {
        let svg =
            plot::plan_svg(scene, &plan).map_err(|e| anyhow::anyhow!("drawing plan.svg: {e}"))?;
        report::write_plan_set(dir, scene, &plan, &svg)
            .with_context(|| format!("cannot write into {}", dir.display()))?;
    }
    let text = if a.common.json {
        report::PlanJson::new(scene, &plan).to_string_pretty() + "\n"
    } else {
        report::summary(scene, &plan)
    };
    let failure = (!plan.success).then(|| {
        plan.failure
            .as_ref()
            .map_or_else(|| "unknown reason".into(), ToString::to_string)
    });
    Ok((text, failure))
}

fn run_bench(a: BenchArgs) -> anyhow::Result<ExitCode> {
    let methods: &[Method] = match a.method {
        Methods::Underactuated => &[Method::Underactuated],
        Methods::Baseline => &[Method::Baseline],
        Methods::Both => &[Method::Underactuated, Method::Baseline],
    };
    if let Some(dir) = &a.common.out {
        check_writable(dir)?;
    }
    let cfg = config(&a.common, methods[0]);
    contact_rrt::sim::pool::prepare(cfg.threads);
    let scenes = load_scenes(&a.scenes, &a.common)?;
    let bar = progress_bar((a.trials * methods.len() * scenes.len()) as u64, "trials");
    let mut reports = Vec::new();
    for scene in &scenes {
        reports.push(with_scene!(scene, scene => {
            let cfg = PlanConfig {
                robust: robust_config(&a.common, scene, a.common.robust),
                ..cfg.clone()
            };
            bench::run(scene, methods, a.trials, a.common.seed, &cfg, || bar.inc(1))
        })?);
    }
    bar.finish_and_clear();
    let footer = format!(
        "{} trials per method and scene, seeds {}..{}, {} threads\n",
        a.trials,
        a.common.seed,
        a.common.seed + a.trials as u64 - 1,
        cfg.threads
    );
    let (table, json) = if reports.len() == 1 {
        let r = &reports[0];
        (
            format!("{}\n{} on {}\n", r.markdown(), footer.trim_end(), r.scene),
            serde_json::to_string_pretty(r).expect("bench report serializes"),
        )
    } else {
        (
            format!("{}\n{footer}", bench::suite_markdown(&reports)),
            serde_json::to_string_pretty(&reports).expect("bench reports serialize"),
        )
    };
    if let Some(dir) = &a.common.out {
        // One set: table.md, bench.json and the plots, published together.
        let mut files = vec![
            ("table.md".to_string(), table.clone().into_bytes()),
            ("bench.json".to_string(), json.clone().into_bytes()),
        ];
        for r in &reports {
            let svg =
                plot::bench_svg(r).map_err(|e| anyhow::anyhow!("drawing plan_time.svg: {e}"))?;
            let name = if reports.len() == 1 {
                "plan_time.svg".to_string()
            } else {
                let stem = Path::new(&r.scene)
                    .file_stem()
                    .map(|s| s.to_string_lossy().into_owned())
                    .unwrap_or_default();
                format!("plan_time_{stem}.svg")
            };
            // Two scenes with one file stem: the last one's plot, as before.
            match files.iter_mut().find(|(n, _)| *n == name) {
                Some(f) => f.1 = svg.into_bytes(),
                None => files.push((name, svg.into_bytes())),
            }
        }
        let files: Vec<(&str, &[u8])> = files.iter().map(|(n, b)| (n.as_str(), &b[..])).collect();
        publish::publish(dir, &files)
            .with_context(|| format!("cannot write into {}", dir.display()))?;
    }
    emit(&if a.common.json { json + "\n" } else { table })?;
    Ok(ExitCode::SUCCESS)
}

/// A progress bar on stderr, drawn only on a terminal.
fn progress_bar(len: u64, what: &str) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(len);
    if std::io::stderr().is_terminal() {
        bar.set_style(
            indicatif::ProgressStyle::with_template(&format!(
                "{{bar:40}} {{pos}}/{{len}} {what}, {{elapsed}} elapsed, eta {{eta}}"
            ))
            .expect("the template is valid"),
        );
    } else {
        bar.set_draw_target(indicatif::ProgressDrawTarget::hidden());
    }
    bar
}

fn run_robustness(a: RobustnessArgs) -> anyhow::Result<ExitCode> {
    if let Some(dir) = &a.common.out {
        check_writable(dir)?;
    }
    let scenes = load_scenes(&a.scenes, &a.common)?;
    let k = if a.common.robust == 0 {
        4
    } else {
        a.common.robust
    };
    let bar = progress_bar((a.seeds * scenes.len()) as u64, "seeds");
    let mut reports = Vec::new();
    for scene in &scenes {
        reports.extend(with_scene!(scene, scene => {
            let mut cfg = config(&a.common, Method::Underactuated);
            cfg.robust = robust_config(&a.common, scene, k);
            heldout::run(scene, &cfg, a.seeds, a.common.seed, k, || bar.inc(1))
        })?);
    }
    bar.finish_and_clear();
    let threads = config(&a.common, Method::Underactuated).threads;
    let table = format!(
        "{}\n{} seeds per scene and mode, seeds {}..{}, {} threads; held-out grid: one parameter per cell, replayed open loop\n",
        heldout::markdown(&reports),
        a.seeds,
        a.common.seed,
        a.common.seed + a.seeds as u64 - 1,
        threads
    );
    let json = serde_json::to_string_pretty(&reports).expect("robustness reports serialize");
    if let Some(dir) = &a.common.out {
        let files: [(&str, &[u8]); 2] = [
            ("table.md", table.as_bytes()),
            ("robustness.json", json.as_bytes()),
        ];
        publish::publish(dir, &files)
            .with_context(|| format!("cannot write into {}", dir.display()))?;
    }
    emit(&if a.common.json { json + "\n" } else { table })?;
    Ok(ExitCode::SUCCESS)
}

/// Prints a command's result line; exit code 0.
fn done(line: &str) -> anyhow::Result<ExitCode> {
    emit(&format!("{line}\n"))?;
    Ok(ExitCode::SUCCESS)
}

/// Prints to stdout; a closed pipe (`| head`) is not an error.
fn emit(text: &str) -> anyhow::Result<()> {
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|_| out.flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(e.into()),
        _ => Ok(()),
    }
}

/// Fails before any planning if `dir` cannot be created or written; creates nothing.
fn check_writable(dir: &Path) -> anyhow::Result<()> {
    // The nearest existing ancestor must be a writable directory.
    let mut existing = dir;
    while !existing.exists() {
        existing = match existing.parent() {
            Some(p) if !p.as_os_str().is_empty() => p,
            _ => Path::new("."),
        };
    }
    if !existing.is_dir() {
        anyhow::bail!(
            "--out {}: {} is not a directory",
            dir.display(),
            existing.display()
        );
    }
    let probe = existing.join(publish::probe_name());
    std::fs::File::create_new(&probe).with_context(|| {
        format!(
            "--out {}: {} is not writable",
            dir.display(),
            existing.display()
        )
    })?;
    let _ = std::fs::remove_file(probe);
    Ok(())
}
