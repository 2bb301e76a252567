//! Rendering throughput: frames per second of `contact-rrt render` at 640x480, 30 fps, on
//! both default scenes, with 1 and 2 threads (2: the GIF is encoded on a second thread
//! while the next frame is simulated and rendered, and Mesa's llvmpipe rasterises on 2
//! threads; and 2 threads without multisampling, `--samples=0`). Each scene is planned once (seed 0); each configuration runs `RUNS` times
//! and the median is reported, with the wall time a 10 s plan would take at that rate.
//!
//! `cargo bench --bench render` (prints a Markdown table).
use contact_rrt::app::report;
use contact_rrt::planner::{plan, PlanConfig};
use contact_rrt::world::scene::{Overrides, Scene};
use std::path::Path;
use std::process::Command;
use std::time::Instant;

const RUNS: usize = 3;

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let tmp = tempfile::tempdir().expect("a temporary directory");
    println!("| scene | threads | frames | plan (s) | wall (s), median of {RUNS} | frames/s | 10 s plan at 30 fps (s) |");
    println!("|---|---|---|---|---|---|---|");
    for name in ["pendulum_shelf", "ur5_paper_shelf"] {
        let scene_path = root.join(format!("models/{name}.xml"));
        let scene = Scene::load(&scene_path, &Overrides::default()).expect("the scene loads");
        let p = plan(
            &scene,
            &PlanConfig {
                seed: 0,
                threads: 2,
                ..PlanConfig::default()
            },
        )
        .expect("a plan");
        let dir = tmp.path().join(name);
        report::write_plan_files(&dir, &scene, &p).expect("the plan is written");
        let plan_s = p.trajectory.last().map(|r| r.t).unwrap_or(0.0);
        for (threads, extra) in [(1, None), (2, None), (2, Some("--samples=0"))] {
            let mut walls = Vec::new();
            let mut frames = 0;
            for _ in 0..RUNS {
                let out = dir.join(format!("bench_{threads}.gif"));
                let t = Instant::now();
                let o = Command::new(env!("CARGO_BIN_EXE_contact-rrt"))
                    .arg("render")
                    .arg(&scene_path)
                    .arg(&dir)
                    .args(["--size", "640x480", "--fps", "30", "--threads"])
                    .arg(threads.to_string())
                    .arg("--out")
                    .arg(&out)
                    .args(extra)
                    .env_remove("LP_NUM_THREADS")
                    .output()
                    .expect("the binary runs");
                assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
                walls.push(t.elapsed().as_secs_f64());
                // "wrote F (N frames of ...": the frame count.
                let line = String::from_utf8_lossy(&o.stdout).to_string();
                frames = line
                    .split('(')
                    .nth(1)
                    .and_then(|s| s.split_whitespace().next())
                    .and_then(|n| n.parse().ok())
                    .unwrap_or(0);
            }
            walls.sort_by(f64::total_cmp);
            let wall = walls[RUNS / 2];
            let fps = frames as f64 / wall;
            println!(
                "| {name} | {threads}{} | {frames} | {plan_s:.2} | {wall:.2} | {fps:.1} | {:.1} |",
                extra.map(|e| format!(", {e}")).unwrap_or_default(),
                300.0 / fps
            );
        }
    }
}
