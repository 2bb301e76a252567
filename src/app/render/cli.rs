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
    /// The MJCF geom groups drawn, 0 to 5, comma-separated (e.g. 0,1,2) [default: 0,1,2,
    /// and a body's collision geoms of any group when it has no geom in those].
    #[arg(long, value_parser = super::groups::parse_groups)]
    pub groups: Option<[bool; 6]>,
    /// Draw the plan even if its set is incomplete (no manifest.json, or files not matching
    /// it) or it does not replay to plan.json's final tip in this scene; replace an
    /// existing --out file that is not a contact-rrt video, or another command's output set
    /// in the --out directory.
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
    /// Seconds of simulated time between keys, at least the scene's timestep (the initial
    /// and final states are always keys).
    #[arg(long, value_parser = crate::app::args::positive, default_value = "0.5", allow_negative_numbers = true)]
    pub every: f64,
    /// The scene copy with keys [default: SCENE's directory, <stem>.keyframes.xml].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Where qpos.csv (the state after each step) goes [default: PLAN_DIR/qpos.csv].
    #[arg(long)]
    pub qpos: Option<PathBuf>,
    /// Write keys for a plan whose set is incomplete or that does not replay to plan.json's
    /// final tip in this scene, and replace existing files keyframes did not write.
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

/// Loads the scene (of either dimension) and the plan of a complete set made on it
/// ([`PlanFiles::check_scene`]); errors are bad input. With `force`, an incomplete set or
/// a plan that does not replay in the scene is used anyway, and the note says so.
fn load(
    scene: &Path,
    plan_dir: &Path,
    force: bool,
) -> anyhow::Result<(AnyScene, PlanFiles, Option<String>)> {
    let mut scene = AnyScene::load(scene, &Overrides::default())?;
    with_scene!(&mut scene, s => s.model.set_shadow_size(VIDEO_SHADOW_SIZE));
    let (plan, mut note) = PlanFiles::read_set(plan_dir, force).map_err(anyhow::Error::msg)?;
    with_scene!(&scene, s => plan.check_against(s)).map_err(anyhow::Error::msg)?;
    match with_scene!(&scene, s => plan.check_scene(s, plan_dir)) {
        Ok(()) => {}
        Err(e) if force => {
            let forced = format!("{e} (used anyway: --force)");
            note = Some(note.map_or(forced.clone(), |n| format!("{n}\nnote: {forced}")));
        }
        Err(e) => anyhow::bail!("{e}; --force uses it anyway"),
    }
    Ok((scene, plan, note))
}

/// The files a command reads: the scene and the plan's set (and its directory).
fn inputs(scene: &Path, plan_dir: &Path) -> Vec<(&'static str, PathBuf)> {
    let mut v = vec![
        ("the scene", scene.to_path_buf()),
        ("the plan directory", plan_dir.to_path_buf()),
    ];
    v.extend(
        super::replay::set_paths(plan_dir)
            .into_iter()
            .map(|p| ("the plan's", p)),
    );
    v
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

/// Runs `render`: prints one line about the video written.
pub fn run_render(a: &RenderArgs) -> anyhow::Result<String> {
    set_llvmpipe_threads(a.threads);
    let out = Output::from_path(&a.out.clone().unwrap_or_else(|| a.plan_dir.join("plan.gif")));
    super::replay::refuse_input("--out", out.path(), &inputs(&a.scene, &a.plan_dir))
        .map_err(anyhow::Error::msg)?;
    encode::check(&out, a.force)
        .with_context(|| format!("cannot write {}", out.path().display()))?;
    let (mut scene, plan, note) = load(&a.scene, &a.plan_dir, a.force)?;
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
        groups: a.groups,
    };
    let mut stats = with_scene!(&scene, s => render_with_bar(s, &plan, &opts, &out))?;
    if note.is_some() {
        stats.note = note; // says more than the renderer's own note on the same replay
    }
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

/// Refuses keyframes outputs that are inputs, the same file twice, or existing files it
/// did not write (unless `force`).
fn check_keyframes_outputs(
    a: &KeyframesArgs,
    xml: &str,
    model: &crate::mujoco::Model,
    out: &Path,
    qpos: &Path,
) -> Result<(), String> {
    let mut ins = inputs(&a.scene, &a.plan_dir);
    ins.extend(
        keyframes::referenced_files(&a.scene, xml)
            .into_iter()
            .map(|p| ("a file the scene refers to,", p)),
    );
    super::replay::refuse_input("--out", out, &ins)?;
    super::replay::refuse_input("--qpos", qpos, &ins)?;
    if crate::app::publish::same_file(out, qpos) {
        return Err(format!(
            "--out {} and --qpos {} are the same file: give two paths",
            out.display(),
            qpos.display()
        ));
    }
    let foreign = |p: &Path, ours: bool, what: &str| {
        (p.exists() && !ours && !a.force).then(|| {
            format!(
                "{} exists and is not {what} written by keyframes: not replaced (remove it, choose another path, or --force)",
                p.display()
            )
        })
    };
    let scene_ok = keyframes::written_by_keyframes(out);
    let qpos_ok = keyframes::is_qpos_csv(model, qpos);
    match foreign(out, scene_ok, "a scene")
        .or_else(|| foreign(qpos, qpos_ok, "a qpos.csv of this scene"))
    {
        Some(e) => Err(e),
        None => Ok(()),
    }
}

/// Runs `keyframes`: prints what it wrote.
pub fn run_keyframes(a: &KeyframesArgs) -> anyhow::Result<String> {
    let (scene, plan, note) = load(&a.scene, &a.plan_dir, a.force)?;
    let xml = std::fs::read_to_string(&a.scene)
        .with_context(|| format!("cannot read {}", a.scene.display()))?;
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| keyframes::default_path(&a.scene));
    let qpos_path = a
        .qpos
        .clone()
        .unwrap_or_else(|| a.plan_dir.join("qpos.csv"));
    let model = with_scene!(&scene, s => &s.model);
    // Keys are states after whole steps: a shorter interval would only repeat them (and
    // one of 1e-12 s never got past the first: `next += every` stopped growing).
    if a.every < model.timestep_s() {
        anyhow::bail!(
            "--every {} s is shorter than the scene's <option timestep> of {} s",
            a.every,
            model.timestep_s()
        );
    }
    keyframes::check_output_dir(&a.scene, &xml, &out).map_err(anyhow::Error::msg)?;
    check_keyframes_outputs(a, &xml, model, &out, &qpos_path).map_err(anyhow::Error::msg)?;
    // qpos.csv joins the output set of its directory (a plan's, say), so that a new set
    // there removes it; a qpos.csv of this scene counts as this command's own.
    let (qpos_dir, qpos_name) = split(&qpos_path)?;
    let read: Vec<PathBuf> = inputs(&a.scene, &a.plan_dir)
        .into_iter()
        .map(|(_, p)| p)
        .collect();
    let claim = publish::Claim {
        command: "keyframes",
        force: a.force,
        inputs: &read,
    };
    let ours = |p: &Path| keyframes::is_qpos_csv(model, p);
    publish::check_place(&qpos_dir, &qpos_name, &claim, &ours)
        .with_context(|| format!("cannot write {}", qpos_path.display()))?;
    let (states, stopped) = keyframes::replay_states(model, &plan)?;
    let keys = keyframes::every(&states, a.every);
    let text = keyframes::with_keyframes(&xml, &keys)
        .map_err(|e| anyhow::anyhow!("cannot add keys to {}: {e}", a.scene.display()))?;
    keyframes::publish_scene(&out, &text).map_err(anyhow::Error::msg)?;
    let csv = keyframes::qpos_csv(model, &states);
    publish::place(&qpos_dir, &qpos_name, &claim, &ours, &mut |p| {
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
    for n in note
        .iter()
        .chain(stopped.map(|s| format!("the replay stopped at {s}")).iter())
    {
        line += &format!("\nnote: {n}");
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
