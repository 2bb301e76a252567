//! Headless rendering against the real MuJoCo and Mesa (EGL surfaceless, llvmpipe): the
//! frames of a plan, its overlays where they belong, the keyframe export, and the errors
//! when EGL is missing or a frame is too large.
use crate::common;
use assert_cmd::Command;
use common::repo;
use contact_rrt::app::render::replay::PlanFiles;
use contact_rrt::app::render::{frame_steps, keyframes, PlanRenderer, VideoOptions};
use contact_rrt::app::report;
use contact_rrt::mujoco::{Data, GlLibraries, Model, RenderError, Renderer};
use contact_rrt::planner::{plan, Method, PlanConfig};
use contact_rrt::world::scene::{Overrides, Scene};
use std::path::Path;

/// Plans the scene at `path` (seed 0) into `dir` and reads the plan back.
fn planned(path: &Path, dir: &Path) -> (Scene, PlanFiles) {
    let scene = Scene::load(path, &Overrides::default()).unwrap();
    let files = planned_in(&scene, dir);
    (scene, files)
}

/// Plans `scene` (seed 0, one thread) into `dir` and reads the plan back.
fn planned_in<const D: usize>(scene: &Scene<D>, dir: &Path) -> PlanFiles {
    let p = plan(
        scene,
        &PlanConfig {
            seed: 0,
            threads: 1,
            ..PlanConfig::default()
        },
    )
    .unwrap();
    assert!(p.success, "{:?}", p.failure);
    report::write_plan_files(dir, scene, &p).unwrap();
    PlanFiles::read(dir).unwrap()
}

fn pixel(rgb: &[u8], width: usize, x: f64, y: f64) -> [u8; 3] {
    let i = 3 * (y.round() as usize * width + x.round() as usize);
    [rgb[i], rgb[i + 1], rgb[i + 2]]
}

fn differing_pixels(a: &[u8], b: &[u8]) -> usize {
    a.chunks_exact(3)
        .zip(b.chunks_exact(3))
        .filter(|(p, q)| p.iter().zip(q.iter()).any(|(x, y)| x.abs_diff(*y) > 24))
        .count()
}

/// The shelf's red (rgba 0.8 0.3 0.3), lit or in shade: red clearly above green and blue.
fn shelf_red(p: [u8; 3]) -> bool {
    let [r, g, b] = p.map(i32::from);
    r > 60 && r > 2 * g && r > 2 * b
}

/// The current-tip overlay's yellow.
fn tip_yellow(p: [u8; 3]) -> bool {
    let [r, g, b] = p.map(i32::from);
    r > 170 && g > 150 && b < 100
}

#[test]
fn three_frames_differ_and_the_shelf_and_final_tip_are_where_they_project() {
    let tmp = tempfile::tempdir().unwrap();
    let (scene, files) = planned(&repo("models/pendulum_shelf.xml"), tmp.path());
    let opts = VideoOptions {
        width: 320,
        height: 240,
        ..VideoOptions::default()
    };
    let mut pr = PlanRenderer::new(&scene, &files, &opts, &GlLibraries::from_env())
        .unwrap_or_else(|e| panic!("{e}"));
    let steps = frame_steps(&files, opts.fps, opts.speed);
    assert_eq!(steps[0], 0);
    assert_eq!(*steps.last().unwrap(), files.ctrl.len());
    let picks = [0, steps[steps.len() / 2], *steps.last().unwrap()];
    // The shelf's front face, in the middle (box at x 0.6, z 0.4, half sizes 0.2 0.3 0.4).
    let shelf = [0.6, -0.3, 0.4];
    let mut frames = Vec::new();
    for s in picks {
        let rgb = pr.frame(s).unwrap().to_vec();
        let [x, y] = pr.renderer().project(shelf).unwrap();
        assert!((0.0..320.0).contains(&x) && (0.0..240.0).contains(&y));
        let p = pixel(&rgb, 320, x, y);
        assert!(
            shelf_red(p),
            "step {s}: pixel {p:?} at the shelf's projection ({x:.0}, {y:.0})"
        );
        frames.push(rgb);
    }
    for (i, j) in [(0, 1), (1, 2), (0, 2)] {
        let n = differing_pixels(&frames[i], &frames[j]);
        assert!(n > 300, "frames {i} and {j} differ in only {n} pixels");
    }
    // The last frame: the tip overlay (yellow) is drawn where plan.json's final tip
    // projects: the centroid of the yellow pixels near it is within 2 pixels.
    let fin = files.info.final_tip.clone().unwrap();
    let tip_y = scene.tip.position(&pr.replay().data)[1];
    let [px, py] = pr.renderer().project([fin[0], tip_y, fin[1]]).unwrap();
    let last = &frames[2];
    let (mut n, mut sx, mut sy) = (0.0, 0.0, 0.0);
    for y in (py as i64 - 10).max(0)..(py as i64 + 11).min(240) {
        for x in (px as i64 - 10).max(0)..(px as i64 + 11).min(320) {
            if tip_yellow(pixel(last, 320, x as f64, y as f64)) {
                n += 1.0;
                sx += x as f64;
                sy += y as f64;
            }
        }
    }
    assert!(n >= 4.0, "no tip overlay near ({px:.1}, {py:.1})");
    let (cx, cy) = (sx / n, sy / n);
    assert!(
        (cx - px).hypot(cy - py) <= 2.0,
        "tip overlay centred at ({cx:.1}, {cy:.1}), final tip projects to ({px:.1}, {py:.1})"
    );
    // ... and nowhere near the start's tip.
    assert!(pr.note().is_none(), "{:?}", pr.note());
}

#[test]
fn a_failed_plan_renders_to_its_final_state() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = common::pendulum();
    let p = plan(
        &scene,
        &PlanConfig {
            method: Method::Baseline,
            threads: 1,
            ..PlanConfig::default()
        },
    )
    .unwrap();
    assert!(
        !p.success,
        "the baseline reaches the goal on the pendulum scene"
    );
    report::write_plan_files(tmp.path(), &scene, &p).unwrap();
    let files = PlanFiles::read(tmp.path()).unwrap();
    assert!(!files.info.success);
    let opts = VideoOptions {
        width: 96,
        height: 72,
        ..VideoOptions::default()
    };
    let mut pr = PlanRenderer::new(&scene, &files, &opts, &GlLibraries::from_env())
        .unwrap_or_else(|e| panic!("{e}"));
    let last = *frame_steps(&files, opts.fps, opts.speed).last().unwrap();
    pr.frame(last).unwrap();
    assert_eq!(pr.replay().steps(), files.ctrl.len());
    // The replay ends exactly where the verifying simulation did.
    assert!(pr.note().is_none(), "{:?}", pr.note());
}

#[test]
fn keyframe_scene_loads_and_its_last_key_is_the_final_state() {
    let tmp = tempfile::tempdir().unwrap();
    // A scene that already has a <keyframe> element: ours are appended to it.
    let xml = std::fs::read_to_string(repo("models/pendulum_shelf.xml")).unwrap();
    let xml = xml.replace(
        "  <actuator>",
        "  <keyframe>\n    <key name=\"home\" qpos=\"0 1 0\"/>\n  </keyframe>\n\n  <actuator>",
    );
    let scene_path = tmp.path().join("pendulum.xml");
    std::fs::write(&scene_path, &xml).unwrap();
    let plan_dir = tmp.path().join("plan");
    let (scene, files) = planned(&scene_path, &plan_dir);
    let (states, stopped) = keyframes::replay_states(&scene.model, &files).unwrap();
    assert!(stopped.is_none());
    assert_eq!(states.len(), files.ctrl.len() + 1);
    let keys = keyframes::every(&states, 0.5);
    let out = keyframes::default_path(&scene_path);
    std::fs::write(&out, keyframes::with_keyframes(&xml, &keys).unwrap()).unwrap();
    let m = Model::from_xml(&out).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(m.nkey(), keys.len() + 1);
    assert_eq!(m.key(0).unwrap().1, &[0.0, 1.0, 0.0]);
    // The final state, replayed independently as the README says.
    let mut d = Data::new(&scene.model).unwrap();
    d.reset().unwrap();
    d.qpos_mut().copy_from_slice(&files.info.initial_qpos);
    for row in &files.ctrl {
        d.ctrl_mut().copy_from_slice(row);
        d.step().unwrap();
    }
    let (t, qpos) = m.key(m.nkey() - 1).unwrap();
    assert_eq!(qpos, d.qpos(), "the last key is not the final qpos");
    assert_eq!(t, d.time_s());
    // Keys every 0.5 s of simulated time from 0.
    assert_eq!(m.key(1).unwrap().0, 0.0);
    assert!((m.key(2).unwrap().0 - 0.5).abs() < 1e-9);
    // qpos.csv: one row per step, the last one the final qpos.
    let csv = keyframes::qpos_csv(&scene.model, &states);
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("step,t,x,z,theta"));
    let last: Vec<f64> = csv
        .lines()
        .last()
        .unwrap()
        .split(',')
        .skip(2)
        .map(|v| v.parse().unwrap())
        .collect();
    assert_eq!(last, d.qpos());
    assert_eq!(csv.lines().count(), files.ctrl.len() + 1);
}

#[test]
fn missing_egl_and_too_large_frames_are_clear_errors() {
    let m = Model::from_xml(repo("models/pendulum_shelf.xml")).unwrap();
    let libs = GlLibraries {
        egl: "/nonexistent/libEGL.so.1".into(),
        ..GlLibraries::default()
    };
    match Renderer::with_libraries(&m, 64, 48, &libs) {
        Err(e @ RenderError::NoEgl { .. }) => {
            let msg = e.to_string();
            assert!(
                msg.contains("libegl1") && msg.contains("libegl-mesa0"),
                "{msg}"
            );
        }
        Err(e) => panic!("expected NoEgl, got {e}"),
        Ok(_) => panic!("a renderer without EGL"),
    }
    let libs = GlLibraries {
        opengl: "/nonexistent/libOpenGL.so.0".into(),
        ..GlLibraries::default()
    };
    assert!(matches!(
        Renderer::with_libraries(&m, 64, 48, &libs),
        Err(RenderError::NoOpenGl { .. })
    ));
    // pendulum_shelf.xml sets offwidth 1280, offheight 720.
    match Renderer::new(&m, 1281, 720) {
        Err(e @ RenderError::BufferTooLarge { .. }) => {
            let msg = e.to_string();
            assert!(
                msg.contains("<visual><global offwidth=\"1281\" offheight=\"720\"/>"),
                "{msg}"
            );
        }
        Err(e) => panic!("expected BufferTooLarge, got {e}"),
        Ok(_) => panic!("a frame larger than the offscreen buffer"),
    };
}

/// The binary: a GIF and PNG frames written, EGL missing and bad sizes refused with one
/// line and exit code 2.
#[test]
fn render_command_writes_gif_and_frames_and_refuses_clearly() {
    let tmp = tempfile::tempdir().unwrap();
    let (_, files) = planned(&repo("models/pendulum_shelf.xml"), tmp.path());
    let scene = repo("models/pendulum_shelf.xml");
    let gif_path = tmp.path().join("small.gif");
    let run = |size: &str, extra: &[&str]| {
        Command::cargo_bin("contact-rrt")
            .unwrap()
            .arg("render")
            .arg(&scene)
            .arg(tmp.path())
            .args(["--size", size, "--fps", "4"])
            .args(extra)
            .output()
            .unwrap()
    };
    let out = run(
        "96x72",
        &["--out", gif_path.to_str().unwrap(), "--threads", "1"],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let decoder = gif::DecodeOptions::new()
        .read_info(std::fs::File::open(&gif_path).unwrap())
        .unwrap();
    assert_eq!((decoder.width(), decoder.height()), (96, 72));
    let mut decoder = decoder;
    let mut n = 0;
    while decoder.read_next_frame().unwrap().is_some() {
        n += 1;
    }
    assert_eq!(n, frame_steps(&files, 4.0, 1.0).len());

    let frames = tmp.path().join("frames");
    let out = run(
        "96x72",
        &["--out", frames.to_str().unwrap(), "--speed", "4"],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let (manifest, _) = contact_rrt::app::publish::read_set(&frames)
        .unwrap()
        .unwrap();
    assert_eq!(manifest.files.len(), frame_steps(&files, 4.0, 4.0).len());
    assert_eq!(manifest.files[0].name, "frame_00000.png");

    let one_line_exit_2 = |out: std::process::Output, needle: &str| {
        let err = String::from_utf8_lossy(&out.stderr).to_string();
        assert_eq!(out.status.code(), Some(2), "{err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert!(err.contains(needle), "{err}");
    };
    let out = Command::cargo_bin("contact-rrt")
        .unwrap()
        .env("CONTACT_RRT_LIBEGL", "/nonexistent/libEGL.so.1")
        .arg("render")
        .arg(&scene)
        .arg(tmp.path())
        .output()
        .unwrap();
    one_line_exit_2(out, "install the Debian packages libegl1 and libegl-mesa0");
    one_line_exit_2(run("2000x100", &[]), "offwidth");
    one_line_exit_2(run("64", &[]), "WxH");
    one_line_exit_2(run("96x72", &["--camera", "nope"]), "no camera `nope`");
    // A camera of the scene, by name (the same model otherwise, so the plan fits it).
    let with_camera = common::pendulum_variant(
        tmp.path(),
        "with_camera.xml",
        &[(
            "    <light pos",
            "    <camera name=\"side\" pos=\"0.3 -3.5 1.1\" xyaxes=\"1 0 0 0 0 1\"/>\n    <light pos",
        )],
    );
    let out = Command::cargo_bin("contact-rrt")
        .unwrap()
        .arg("render")
        .arg(&with_camera)
        .arg(tmp.path())
        .args(["--size", "96x72", "--fps", "2", "--camera", "side", "--out"])
        .arg(tmp.path().join("side.gif"))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let out = Command::cargo_bin("contact-rrt")
        .unwrap()
        .args(["render", "models/pendulum_shelf.xml"])
        .arg(tmp.path().join("none"))
        .current_dir(repo(""))
        .output()
        .unwrap();
    one_line_exit_2(out, "plan.json");
}

/// MP4 goes through ffmpeg when it is on the PATH; without it, one line says to install it.
#[test]
fn mp4_goes_through_ffmpeg_or_says_to_install_it() {
    let tmp = tempfile::tempdir().unwrap();
    planned(&repo("models/pendulum_shelf.xml"), tmp.path());
    let mp4 = tmp.path().join("plan.mp4");
    let render = |path: Option<&Path>| {
        let mut c = Command::cargo_bin("contact-rrt").unwrap();
        if let Some(p) = path {
            c.env("PATH", p);
        }
        c.arg("render")
            .arg(repo("models/pendulum_shelf.xml"))
            .arg(tmp.path())
            .args(["--size", "96x72", "--fps", "4", "--out"])
            .arg(&mp4)
            .output()
            .unwrap()
    };
    let empty = tmp.path().join("no_programs");
    std::fs::create_dir(&empty).unwrap();
    let out = render(Some(&empty));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("ffmpeg is not on the PATH") && err.trim().lines().count() == 1,
        "{err}"
    );
    assert!(!mp4.exists());
    if std::process::Command::new("ffmpeg")
        .arg("-version")
        .output()
        .is_err()
    {
        eprintln!("ffmpeg is not installed here: MP4 output itself not exercised");
        return;
    }
    let out = render(None);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let bytes = std::fs::read(&mp4).unwrap();
    assert_eq!(&bytes[4..8], b"ftyp", "not an MP4 file");
    assert!(contact_rrt::app::publish::temporaries(tmp.path())
        .unwrap()
        .is_empty());
}

#[test]
fn a_three_dimensional_plan_renders_with_its_tip_where_plan_json_says() {
    use contact_rrt::app::render::camera::CameraChoice;
    let tmp = tempfile::tempdir().unwrap();
    let scene: Scene<3> =
        Scene::open(repo("models/gantry_pendulum_3d.xml"), &Overrides::default()).unwrap();
    let files = planned_in(&scene, tmp.path());
    assert_eq!(
        files.tip[0].len(),
        3,
        "trajectory.csv has tip_x,tip_y,tip_z"
    );
    for camera in [CameraChoice::Auto, CameraChoice::Named("overview".into())] {
        let opts = VideoOptions {
            width: 320,
            height: 240,
            camera,
            ..VideoOptions::default()
        };
        let mut pr = PlanRenderer::new(&scene, &files, &opts, &GlLibraries::from_env())
            .unwrap_or_else(|e| panic!("{e}"));
        let first = pr.frame(0).unwrap().to_vec();
        let last = pr.frame(files.ctrl.len()).unwrap().to_vec();
        let n = differing_pixels(&first, &last);
        assert!(n > 300, "first and last frames differ in only {n} pixels");
        // The tip overlay is drawn at plan.json's (x, y, z) final tip.
        let fin = files.info.final_tip.clone().unwrap();
        let [px, py] = pr.renderer().project([fin[0], fin[1], fin[2]]).unwrap();
        let near = (-3..=3)
            .flat_map(|dy| (-3..=3).map(move |dx| (dx as f64, dy as f64)))
            .filter(|(dx, dy)| {
                let (x, y) = (px + dx, py + dy);
                (0.0..319.0).contains(&x)
                    && (0.0..239.0).contains(&y)
                    && tip_yellow(pixel(&last, 320, x, y))
            })
            .count();
        assert!(near >= 4, "no tip overlay near ({px:.1}, {py:.1})");
        assert!(pr.note().is_none(), "{:?}", pr.note());
    }
}

/// The robot's green in the group-3 scene below, lit or in shade.
fn robot_green(p: [u8; 3]) -> bool {
    let [r, g, b] = p.map(i32::from);
    g > 60 && g > 2 * r && g > 2 * b
}

#[test]
fn a_robot_with_only_group_3_geoms_is_drawn_by_default_and_hidden_by_groups_0() {
    let tmp = tempfile::tempdir().unwrap();
    // Menagerie-like: the robot's (and the part's) geoms all in group 3, which MuJoCo's
    // default geom groups (0, 1, 2) do not draw.
    let scene = common::pendulum_variant(
        tmp.path(),
        "group3.xml",
        &[
            (
                "size=\"0.04\" mass=\"1.0\" rgba=\"0.95 0.95 0.95 1\"",
                "size=\"0.04\" mass=\"1.0\" rgba=\"0.1 0.9 0.1 1\" group=\"3\"",
            ),
            (
                "rgba=\"0.2 0.4 0.9 1\"",
                "rgba=\"0.2 0.4 0.9 1\" group=\"3\"",
            ),
        ],
    );
    let (scene, files) = planned(&scene, tmp.path());
    let green = |groups: Option<[bool; 6]>| {
        let opts = VideoOptions {
            width: 320,
            height: 240,
            groups,
            ..VideoOptions::default()
        };
        let mut pr = PlanRenderer::new(&scene, &files, &opts, &GlLibraries::from_env())
            .unwrap_or_else(|e| panic!("{e}"));
        let rgb = pr.frame(0).unwrap().to_vec();
        // Near the base (X_a at the start); the goal overlay elsewhere is green too.
        let base = [scene.start[0], scene.plane_y, scene.start[1]];
        let [bx, by] = pr.renderer().project(base).unwrap();
        let mut n = 0;
        for y in (by as i64 - 12).max(0)..(by as i64 + 13).min(240) {
            for x in (bx as i64 - 12).max(0)..(bx as i64 + 13).min(320) {
                n += usize::from(robot_green(pixel(&rgb, 320, x as f64, y as f64)));
            }
        }
        n
    };
    let shown = green(None);
    let hidden = green(Some([true, false, false, false, false, false]));
    let all = green(Some([true, true, true, true, false, false]));
    assert!(shown >= 20, "the default draws {shown} robot pixels");
    assert_eq!(hidden, 0, "--groups 0 draws {hidden} robot pixels");
    assert_eq!(all, shown, "--groups 0,1,2,3 draws what the default does");
}
