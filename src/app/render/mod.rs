//! Watching a plan: `trajectory.csv` replayed in MuJoCo and rendered headless (EGL,
//! [`crate::mujoco::Renderer`]) with the plan's overlays, to an animated GIF, PNG frames
//! or an MP4; and the replay exported for other tools (keyframes, `qpos.csv`).
pub mod camera;
pub mod cli;
pub mod encode;
pub mod groups;
pub mod keyframes;
pub mod overlay;
pub mod replay;

use crate::mujoco::{self, GlLibraries, RenderError, Renderer};
use crate::world::scene::Scene;
pub use camera::CameraChoice;
pub use encode::Output;
use overlay::Overlay;
use replay::{PlanFiles, Replay};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// How a plan is rendered.
#[derive(Debug, Clone, PartialEq)]
pub struct VideoOptions {
    /// Frame width, pixels (default 640).
    pub width: usize,
    /// Frame height, pixels (default 480).
    pub height: usize,
    /// Frames per second of the video (default 30).
    pub fps: f64,
    /// Simulated seconds per second of video (default 1).
    pub speed: f64,
    /// The camera (default auto).
    pub camera: CameraChoice,
    /// Shadows (default on).
    pub shadows: bool,
    /// 1: render and encode on one thread; 2 or more: encode on a second thread while
    /// the next frame is simulated and rendered (default 2).
    pub threads: usize,
    /// Replace an existing file (or another command's set) that is not a contact-rrt
    /// output of its directory (default off; `--force`).
    pub force: bool,
    /// Stop rendering here, keeping the frames so far (`plan --video`'s time limit).
    pub deadline: Option<Instant>,
    /// The MJCF geom groups drawn (`--groups`); default `None`: groups 0, 1 and 2, and a
    /// body's collision geoms of any group when it has none in those ([`groups`]).
    pub groups: Option<[bool; 6]>,
}

impl Default for VideoOptions {
    fn default() -> Self {
        VideoOptions {
            width: 640,
            height: 480,
            fps: 30.0,
            speed: 1.0,
            camera: CameraChoice::Auto,
            shadows: true,
            threads: 2,
            force: false,
            deadline: None,
            groups: None,
        }
    }
}

/// Why a video could not be made.
#[derive(Debug, thiserror::Error)]
pub enum VideoError {
    /// Rendering is unavailable or failed (no EGL, frame too large, ...).
    #[error(transparent)]
    Render(#[from] RenderError),
    /// The plan directory or the scene is unusable.
    #[error("{0}")]
    Plan(String),
    /// MuJoCo failed during the replay.
    #[error(transparent)]
    MuJoCo(#[from] mujoco::Error),
    /// The output could not be written.
    #[error("cannot write {}: {io}", path.display())]
    Output {
        /// The output path.
        path: PathBuf,
        /// What failed.
        io: std::io::Error,
    },
}

/// What a rendering run did.
#[derive(Debug, Clone, PartialEq)]
pub struct VideoStats {
    /// Frames written.
    pub frames: usize,
    /// The frames of the whole video, when the deadline cut it short.
    pub cut_from: Option<usize>,
    /// Simulated duration of the plan, s.
    pub plan_s: f64,
    /// Wall-clock time of the whole run (replay, rendering, encoding), s.
    pub wall_s: f64,
    /// Anything the viewer should know: the replay stopped early, or its final tip is not
    /// plan.json's.
    pub note: Option<String>,
}

/// The step counts the frames show: frame k the state after `round(k * speed / (fps *
/// dt))` rows of trajectory.csv; frame 0 the initial state; the last frame the last row.
pub fn frame_steps(plan: &PlanFiles, fps: f64, speed: f64) -> Vec<usize> {
    let n = plan.ctrl.len();
    let per_frame = speed / (fps * plan.info.timestep_s);
    let mut v: Vec<usize> = (0..)
        .map(|k| (k as f64 * per_frame).round() as usize)
        .take_while(|&s| s < n)
        .collect();
    if v.last() != Some(&n) {
        v.push(n);
    }
    v
}

/// Replays a plan and renders its frames with overlays.
pub struct PlanRenderer<'s, const D: usize> {
    plan: &'s PlanFiles,
    scene: &'s Scene<D>,
    renderer: Renderer<'s>,
    replay: Replay<'s>,
    overlay: Overlay,
}

impl<'s, const D: usize> PlanRenderer<'s, D> {
    /// A renderer at the plan's initial state; EGL from `libs`.
    pub fn new(
        scene: &'s Scene<D>,
        plan: &'s PlanFiles,
        opts: &VideoOptions,
        libs: &GlLibraries,
    ) -> Result<PlanRenderer<'s, D>, VideoError> {
        plan.check_against(scene).map_err(VideoError::Plan)?;
        let replay = Replay::new(&scene.model, plan)?;
        let size = (opts.width, opts.height);
        let (cam, frame) = camera::resolve(&opts.camera, scene, &replay.data, size, plan)
            .map_err(VideoError::Plan)?;
        let mut renderer = Renderer::with_libraries(&scene.model, opts.width, opts.height, libs)?;
        renderer.set_camera(cam);
        renderer.set_shadows(opts.shadows);
        match opts.groups {
            Some(g) => renderer.set_geom_groups(g),
            None => renderer.set_geom_filter(groups::default_filter(&scene.model)),
        }
        let tip_y = scene.tip.position(&replay.data)[1];
        let overlay = Overlay::new(plan, scene.plane_y, tip_y, &frame);
        Ok(PlanRenderer {
            plan,
            scene,
            renderer,
            replay,
            overlay,
        })
    }

    /// The frame after `steps` rows (never going back): RGB, top-down.
    pub fn frame(&mut self, steps: usize) -> Result<&[u8], VideoError> {
        self.replay.advance_to(self.plan, steps)?;
        self.renderer.update(&mut self.replay.data)?;
        let (_, forward, up) = self.renderer.camera_frame();
        let tip = self.scene.tip.position(&self.replay.data);
        let renderer = &self.renderer;
        let (w, h) = renderer.size();
        let view = overlay::View {
            forward,
            up,
            pixel_m: &|p| renderer.pixel_size_at(p),
            project: &|p| renderer.project(p),
            size: (w as f64, h as f64),
        };
        let markers = self.overlay.markers(self.replay.steps(), tip, &view);
        self.renderer.add_markers(&markers);
        Ok(self.renderer.render()?)
    }

    /// The renderer (its camera and projection are those of the last frame).
    pub fn renderer(&self) -> &Renderer<'s> {
        &self.renderer
    }

    /// The replay (its state is that of the last frame).
    pub fn replay(&self) -> &Replay<'s> {
        &self.replay
    }

    /// A note when the replay stopped early or its final tip is not plan.json's.
    pub fn note(&self) -> Option<String> {
        if let Some(s) = self.replay.stopped() {
            return Some(format!("the replay stopped at {s}"));
        }
        let fin = self.plan.info.final_tip.as_deref()?;
        if self.replay.steps() < self.plan.ctrl.len() {
            return None;
        }
        let tip = self.scene.tip.position(&self.replay.data);
        let fin = replay::world(fin, tip[1]);
        let err = (0..3)
            .map(|i| (tip[i] - fin[i]).powi(2))
            .sum::<f64>()
            .sqrt();
        (err > 1e-9).then(|| {
            format!("the replayed final tip is {err:.2e} m from plan.json's final_tip (was the scene changed?)")
        })
    }
}

/// The most frames one video may have (an hour at 30 fps).
pub const MAX_FRAMES: usize = 108_000;

/// Renders the whole plan into `out`; `progress(done, total)` after each frame.
pub fn render_video<const D: usize>(
    scene: &Scene<D>,
    plan: &PlanFiles,
    opts: &VideoOptions,
    out: &Output,
    progress: &dyn Fn(usize, usize),
) -> Result<VideoStats, VideoError> {
    let started = Instant::now();
    let expected = plan.duration_s() * opts.fps / opts.speed;
    if expected.is_nan() || expected > MAX_FRAMES as f64 {
        return Err(VideoError::Plan(format!(
            "a {:.1} s plan at {} fps and speed {} would be {expected:.0} frames, more than {MAX_FRAMES}; raise --speed or lower --fps",
            plan.duration_s(),
            opts.fps,
            opts.speed
        )));
    }
    let out_err = |io| VideoError::Output {
        path: out.path().to_path_buf(),
        io,
    };
    check_writable(out).map_err(out_err)?;
    let mut pr = PlanRenderer::new(scene, plan, opts, &GlLibraries::from_env())?;
    let mut sink =
        encode::open(out, opts.width, opts.height, opts.fps, opts.force).map_err(out_err)?;
    let mut steps = frame_steps(plan, opts.fps, opts.speed);
    let all = steps.len();
    // Past the deadline, no frame after the first is rendered.
    let late = |k: usize| k > 0 && opts.deadline.is_some_and(|d| Instant::now() >= d);
    let total = steps.len();
    if opts.threads <= 1 {
        for (k, &s) in steps.clone().iter().enumerate() {
            if late(k) {
                steps.truncate(k);
                break;
            }
            sink.push(pr.frame(s)?).map_err(out_err)?;
            progress(k + 1, total);
        }
        sink.finish().map_err(out_err)?;
    } else {
        // Encode on a second thread while the next frame is simulated and rendered.
        // `None` says every frame was sent; a closed channel without it means the
        // rendering failed, and nothing is written.
        let (tx, rx) = std::sync::mpsc::sync_channel::<Option<Vec<u8>>>(4);
        std::thread::scope(|sc| -> Result<(), VideoError> {
            let encoder = sc.spawn(move || -> std::io::Result<()> {
                for frame in rx {
                    match frame {
                        Some(f) => sink.push(&f)?,
                        None => return sink.finish(),
                    }
                }
                Err(std::io::Error::other("rendering stopped"))
            });
            let mut rendered = Ok(());
            for (k, &s) in steps.clone().iter().enumerate() {
                if late(k) {
                    steps.truncate(k);
                    break;
                }
                match pr.frame(s) {
                    Ok(rgb) => {
                        if tx.send(Some(rgb.to_vec())).is_err() {
                            break; // the encoder failed: its error is reported below
                        }
                    }
                    Err(e) => {
                        rendered = Err(e);
                        break;
                    }
                }
                progress(k + 1, total);
            }
            if rendered.is_ok() {
                let _ = tx.send(None);
            }
            drop(tx);
            let encoded = encoder
                .join()
                .unwrap_or_else(|_| Err(std::io::Error::other("the encoder thread panicked")));
            rendered?;
            encoded.map_err(out_err)
        })?;
    }
    Ok(VideoStats {
        frames: steps.len(),
        cut_from: (steps.len() < all).then_some(all),
        plan_s: plan.duration_s(),
        wall_s: started.elapsed().as_secs_f64(),
        note: pr.note(),
    })
}

/// Fails before any frame is rendered if `out` cannot be written: the nearest existing
/// directory it would go in (its parent; for PNG frames the directory itself, which is
/// created) must take a new file.
fn check_writable(out: &Output) -> std::io::Result<()> {
    let mut dir = match out {
        Output::Frames(d) => d.as_path(),
        Output::Gif(f) | Output::Mp4(f) => f.parent().unwrap_or(Path::new("")),
    };
    while !dir.as_os_str().is_empty() && !dir.exists() {
        dir = dir.parent().unwrap_or(Path::new(""));
    }
    if dir.as_os_str().is_empty() {
        dir = Path::new(".");
    }
    if !dir.is_dir() {
        return Err(std::io::Error::new(
            std::io::ErrorKind::NotADirectory,
            format!("{} is not a directory", dir.display()),
        ));
    }
    let probe = dir.join(crate::app::publish::probe_name());
    std::fs::File::create_new(&probe).map_err(|e| {
        std::io::Error::new(
            e.kind(),
            format!("cannot create a file in {} ({e})", dir.display()),
        )
    })?;
    let _ = std::fs::remove_file(probe);
    Ok(())
}
