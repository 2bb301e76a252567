//! The `render` and `keyframes` commands (and `plan --video`): their flags and what they
//! run, kept here so that `main.rs` only dispatches.
use super::encode;
use super::keyframes;
use super::replay::PlanFiles;
use super::{render_video, CameraChoice, Output, VideoOptions, VideoStats};
use crate::app::publish;
use crate::with_scene;
use crate::world::scene::{AnyScene, Overrides, Scene};
use anyhow::Context;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// `contact-rrt render`.
#[derive(Debug, clap::Args)]
pub struct RenderArgs {
    /// The MJCF scene the plan was made on.
    pub scene: PathBuf,
    /// The plan's output directory (plan.json, trajectory.csv).
    pub plan_dir: PathBuf,
    /// FILE.gif, FILE.mp4 (needs ffmpeg) or a directory for PNG frames
    /// [default: PLAN_DIR/plan.gif].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Frames per second.
    #[arg(long, value_parser = fps, default_value = "30", allow_negative_numbers = true)]
    pub fps: f64,
    /// Frame size WxH, pixels (at most the scene's <visual><global offwidth offheight>).
    #[arg(long, value_parser = size, default_value = "640x480")]
    pub size: (usize, usize),
    /// `auto` (the plane of motion from the side) or the name of a <camera> of the scene.
    #[arg(long, default_value = "auto")]
    pub camera: CameraChoice,
    /// Simulated seconds per second of video.
    #[arg(long, value_parser = crate::app::args::positive, default_value = "1", allow_negative_numbers = true)]
    pub speed: f64,
    /// 1: render and encode on one thread; 2: encode alongside (also Mesa's llvmpipe
    /// threads, LP_NUM_THREADS, unless set).
    #[arg(long, value_parser = crate::app::args::at_least_one, default_value = "2", allow_negative_numbers = true)]
    pub threads: usize,
    /// No shadows (about twice as fast on llvmpipe).
    #[arg(long)]
    pub no_shadows: bool,
    /// Multisampling of the offscreen buffer, 0 to 16 [default: the scene's
    /// <visual><quality offsamples>, MuJoCo's default 4]; 0 is about twice as fast.
    #[arg(long, value_parser = clap::value_parser!(u8).range(0..=16))]
    pub samples: Option<u8>,
    /// Replace an existing --out file that is not a contact-rrt video, or another
    /// command's output set in the --out directory.
    #[arg(long)]
    pub force: bool,
}

/// `contact-rrt keyframes`.
#[derive(Debug, clap::Args)]
pub struct KeyframesArgs {
    /// The MJCF scene the plan was made on.
    pub scene: PathBuf,
    /// The plan's output directory (plan.json, trajectory.csv).
    pub plan_dir: PathBuf,
    /// Seconds of simulated time between keys (the initial and final states are always keys).
    #[arg(long, value_parser = crate::app::args::positive, default_value = "0.5", allow_negative_numbers = true)]
    pub every: f64,
    /// The scene copy with keys [default: SCENE's directory, <stem>.keyframes.xml].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Where qpos.csv (the state after each step) goes [default: PLAN_DIR/qpos.csv].
    #[arg(long)]
    pub qpos: Option<PathBuf>,
    /// Replace an existing --qpos file that no output set of its directory names.
    #[arg(long)]
    pub force: bool,
}

/// Frames per second: finite, 1 to 100.
fn fps(s: &str) -> Result<f64, String> {
    let v = crate::app::args::positive(s)?;
    if (1.0..=100.0).contains(&v) {
        Ok(v)
    } else {
        Err(format!("`{s}` must be between 1 and 100 frames per second"))
    }
}

/// A frame size `WxH`, each 16 to 8192 pixels.
pub fn size(s: &str) -> Result<(usize, usize), String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("`{s}` is not WxH (e.g. 640x480)"))?;
    let p = |v: &str| {
        v.trim()
            .parse::<usize>()
            .ok()
            .filter(|n| (16..=8192).contains(n))
            .ok_or_else(|| format!("`{s}`: each side must be a whole number of 16 to 8192 pixels"))
    };
    Ok((p(w)?, p(h)?))
}

/// The shadow map size used for videos: MuJoCo's default of 4096 pixels costs llvmpipe
/// a third of each frame; 2048 looks the same at video sizes.
pub const VIDEO_SHADOW_SIZE: usize = 2048;

/// Loads the scene (of either dimension) and the plan; errors are bad input.
fn load(scene: &Path, plan_dir: &Path) -> anyhow::Result<(AnyScene, PlanFiles)> {
    let mut scene = AnyScene::load(scene, &Overrides::default())?;
    with_scene!(&mut scene, s => s.model.set_shadow_size(VIDEO_SHADOW_SIZE));
    let plan = PlanFiles::read(plan_dir).map_err(anyhow::Error::msg)?;
    with_scene!(&scene, s => plan.check_against(s)).map_err(anyhow::Error::msg)?;
    Ok((scene, plan))
}

/// Mesa's llvmpipe takes its thread count from LP_NUM_THREADS when it starts: set it
/// (unless the user did) before the first EGL context.
fn set_llvmpipe_threads(threads: usize) {
    if std::env::var_os("LP_NUM_THREADS").is_none() {
        // Called before any rendering thread exists (at the start of the command).
        std::env::set_var("LP_NUM_THREADS", threads.to_string());
    }
}

/// Renders with a progress bar on a terminal.
fn render_with_bar<const D: usize>(
    scene: &Scene<D>,
    plan: &PlanFiles,
    opts: &VideoOptions,
    out: &Output,
) -> anyhow::Result<VideoStats> {
    let bar = crate::app::cli::output::progress_bar(0, "frames");
    let stats = render_video(scene, plan, opts, out, &|done, total| {
        bar.set_length(total as u64);
        bar.set_position(done as u64);
    });
    bar.finish_and_clear();
    Ok(stats?)
}

/// One line about a finished video.
fn describe(out: &Output, s: &VideoStats) -> String {
    let mut line = format!(
        "wrote {} ({} frames of a {:.2} s plan in {:.2} s, {:.1} frames/s)",
        out.path().display(),
        s.frames,
        s.plan_s,
        s.wall_s,
        s.frames as f64 / s.wall_s.max(1e-9)
    );
    if let Some(n) = &s.note {
        line += &format!("\nnote: {n}");
    }
    if let Some(all) = s.cut_from {
        line += &format!(
            "\nwarning: the video was cut at frame {} of {all} by the time limit (--time-limit); the plan is written whole, `contact-rrt render` makes the whole video",
            s.frames
        );
    }
    line
}

/// Whether `a` and `b` name one existing file or directory.
fn same(a: &Path, b: &Path) -> bool {
    match (std::fs::canonicalize(a), std::fs::canonicalize(b)) {
        (Ok(x), Ok(y)) => x == y,
        _ => false,
    }
}

/// Refuses an output path (`flag`) that is one of the command's inputs: the scene, the
/// plan directory or a file of it.
fn not_an_input(flag: &str, out: &Path, scene: &Path, plan_dir: &Path) -> anyhow::Result<()> {
    let plan_files = ["plan.json", "trajectory.csv", publish::MANIFEST].map(|n| plan_dir.join(n));
    let input = [scene.to_path_buf(), plan_dir.to_path_buf()]
        .iter()
        .chain(&plan_files)
        .find(|i| same(out, i))
        .cloned();
    match input {
        Some(i) => anyhow::bail!(
            "{flag} {} is {}, an input of this command; write elsewhere",
            out.display(),
            i.display()
        ),
        None => Ok(()),
    }
}

/// Runs `render`: prints one line about the video written.
pub fn run_render(a: &RenderArgs) -> anyhow::Result<String> {
    set_llvmpipe_threads(a.threads);
    let out = Output::from_path(&a.out.clone().unwrap_or_else(|| a.plan_dir.join("plan.gif")));
    if !matches!(out, Output::Frames(_)) {
        not_an_input("--out", out.path(), &a.scene, &a.plan_dir)?;
    }
    encode::check(&out, a.force)
        .with_context(|| format!("cannot write {}", out.path().display()))?;
    let (mut scene, plan) = load(&a.scene, &a.plan_dir)?;
    if let Some(n) = a.samples {
        with_scene!(&mut scene, s => s.model.set_offscreen_samples(n.into()));
    }
    let opts = VideoOptions {
        width: a.size.0,
        height: a.size.1,
        fps: a.fps,
        speed: a.speed,
        camera: a.camera.clone(),
        shadows: !a.no_shadows,
        threads: a.threads,
        force: a.force,
        deadline: None,
    };
    let stats = with_scene!(&scene, s => render_with_bar(s, &plan, &opts, &out))?;
    Ok(describe(&out, &stats))
}

/// `plan --out DIR --video`'s check before planning: DIR/plan.gif may be written.
pub fn check_video_after_plan(dir: &Path, force: bool) -> anyhow::Result<()> {
    let out = Output::Gif(dir.join("plan.gif"));
    encode::check(&out, force).with_context(|| format!("cannot write {}", out.path().display()))
}

/// `plan --out DIR --video`: renders the plan just written to DIR/plan.gif with the
/// default options, stopping at `deadline` (the frames so far make the video, with a
/// warning); returns the lines to print.
pub fn video_after_plan<const D: usize>(
    scene: &mut Scene<D>,
    dir: &Path,
    force: bool,
    deadline: Option<Instant>,
) -> anyhow::Result<String> {
    let out = Output::Gif(dir.join("plan.gif"));
    if deadline.is_some_and(|d| Instant::now() >= d) {
        return Ok(format!(
            "warning: no video: the time limit (--time-limit) was spent before {} was rendered; the plan is written, `contact-rrt render` makes the video",
            out.path().display()
        ));
    }
    set_llvmpipe_threads(2);
    scene.model.set_shadow_size(VIDEO_SHADOW_SIZE);
    let plan = PlanFiles::read(dir).map_err(anyhow::Error::msg)?;
    let opts = VideoOptions {
        force,
        deadline,
        ..VideoOptions::default()
    };
    let stats = render_with_bar(scene, &plan, &opts, &out)?;
    Ok(describe(&out, &stats))
}

/// Runs `keyframes`: prints what it wrote.
pub fn run_keyframes(a: &KeyframesArgs) -> anyhow::Result<String> {
    let qpos_path = a
        .qpos
        .clone()
        .unwrap_or_else(|| a.plan_dir.join("qpos.csv"));
    not_an_input("--qpos", &qpos_path, &a.scene, &a.plan_dir)?;
    let (qpos_dir, qpos_name) = split(&qpos_path)?;
    let claim = publish::Claim {
        command: "keyframes",
        force: a.force,
    };
    publish::check_place(&qpos_dir, &qpos_name, &claim, &|_| false)
        .with_context(|| format!("cannot write {}", qpos_path.display()))?;
    let (scene, plan) = load(&a.scene, &a.plan_dir)?;
    let xml = std::fs::read_to_string(&a.scene)
        .with_context(|| format!("cannot read {}", a.scene.display()))?;
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| keyframes::default_path(&a.scene));
    keyframes::check_output_dir(&a.scene, &xml, &out).map_err(anyhow::Error::msg)?;
    if same(&out, &qpos_path) || out == qpos_path {
        anyhow::bail!(
            "--out and --qpos both name {}; give them different files",
            out.display()
        );
    }
    let model = with_scene!(&scene, s => &s.model);
    let (states, stopped) = keyframes::replay_states(model, &plan)?;
    let keys = keyframes::every(&states, a.every);
    let text = keyframes::with_keyframes(&xml, &keys).map_err(anyhow::Error::msg)?;
    write(&out, text.as_bytes()).with_context(|| format!("cannot write {}", out.display()))?;
    let csv = keyframes::qpos_csv(model, &states);
    publish::place(&qpos_dir, &qpos_name, &claim, &|_| false, &mut |p| {
        write(p, csv.as_bytes())
    })
    .with_context(|| format!("cannot write {}", qpos_path.display()))?;
    let mut line = format!(
        "wrote {} ({} keys, every {} s) and {} ({} rows)",
        out.display(),
        keys.len(),
        a.every,
        qpos_path.display(),
        states.len().saturating_sub(1)
    );
    if let Some(s) = stopped {
        line += &format!("\nnote: the replay stopped at {s}");
    }
    Ok(line)
}

/// The directory and the file name of an output path.
fn split(path: &Path) -> std::io::Result<(PathBuf, String)> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let name = path
        .file_name()
        .and_then(|n| n.to_str())
        .ok_or_else(|| std::io::Error::new(std::io::ErrorKind::InvalidInput, "not a file name"))?;
    Ok((dir, name.to_string()))
}

/// Writes a file through a temporary and a rename.
fn write(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let (dir, name) = split(path)?;
    crate::app::publish::write_atomic(&dir, &name, bytes)
}
