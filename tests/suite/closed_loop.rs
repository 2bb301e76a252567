//! The closed loop (issue 35, items 2-3 and 5): `execute` runs the model's plan on a world
//! that is not the model, observes it, corrects its model and replans. The worlds are
//! real MuJoCo models: models/worlds/ holds the scenes with the shelf moved or its
//! friction raised; success is judged in the world alone.
use crate::common;
use assert_cmd::Command;
use common::{assert_bad_input, cfg, floats, pendulum, plan_json, replayed_tip, repo};
use contact_rrt::closed::{self, ExecConfig, Executor, Observation, Plant};
use contact_rrt::planner::Method;
use contact_rrt::world::scene::{Overrides, Scene};

fn cli() -> Command {
    Command::cargo_bin("contact-rrt").unwrap()
}

fn world(scene: &Scene, file: &str) -> Scene {
    Scene::open_world(&repo(file), scene, &Overrides::default()).unwrap()
}

fn exec_cfg(seed: u64, threads: usize) -> ExecConfig {
    ExecConfig {
        latency_s: Some(0.02),
        ..ExecConfig::new(cfg(Method::Underactuated, seed, threads))
    }
}

#[test]
fn a_shelf_4_cm_lower_or_higher_is_found_and_landed_on_where_open_loop_misses() {
    let scene = pendulum();
    for (file, dz) in [
        ("models/worlds/pendulum_shelf_low4.xml", -0.04),
        ("models/worlds/pendulum_shelf_high4.xml", 0.04),
    ] {
        let w = world(&scene, file);
        // The world's goal moved with its shelf.
        assert!((w.goal_tip[1] - (scene.goal_tip[1] + dz)).abs() < 1e-9);
        let run = closed::execute(&scene, &w, exec_cfg(0, 2), 0).unwrap();
        let (c, o) = (run.closed.unwrap(), run.open.unwrap());
        assert!(
            !o.success,
            "{file}: open loop landed ({:.1} mm)",
            o.tip_error_m * 1e3
        );
        assert!(
            c.success,
            "{file}: closed loop missed ({:.1} mm)",
            c.tip_error_m * 1e3
        );
        assert!(c.tip_error_m < 0.5 * w.tolerance_m);
        assert!(!run.replans.is_empty());
        let dz_found = run.estimate.obstacle_shift_m[1];
        assert!(
            (dz_found - dz).abs() < 0.01,
            "{file}: estimated shift {dz_found}"
        );
    }
}

#[test]
fn in_a_world_that_is_the_model_the_closed_loop_is_the_open_loop() {
    let scene = pendulum();
    let w = world(&scene, "models/pendulum_shelf.xml");
    let run = closed::execute(&scene, &w, exec_cfg(0, 2), 0).unwrap();
    let (c, o) = (run.closed.unwrap(), run.open.unwrap());
    assert!(run.replans.is_empty() && run.kept.is_empty());
    assert!(c.success && o.success);
    // The same steps as the open loop (which holds on to its own rest rule a little
    // longer or shorter), so the same landing.
    let n = c.rows.len().min(o.rows.len());
    assert_eq!(c.rows[..n], o.rows[..n]);
    let d = (c.final_tip[0] - o.final_tip[0]).hypot(c.final_tip[1] - o.final_tip[1]);
    assert!(d < 1e-4, "{d}");
}

#[test]
fn the_executor_reads_nothing_of_the_world_but_its_observations() {
    // Run against a world, recording every observation; then feed the same observations
    // to a second executor with no world at all: it must command the same, step for step.
    let scene = pendulum();
    let w = world(&scene, "models/worlds/pendulum_shelf_low4.xml");
    let mut plant = Plant::new(&w, 0.001, 7).unwrap();
    let mut ex = Executor::new(&scene, exec_cfg(3, 2)).unwrap();
    let mut seen: Vec<Observation> = Vec::new();
    let mut sent: Vec<Vec<f64>> = Vec::new();
    for k in 0..2000 {
        let t = plant.time_s();
        if k % 4 == 0 {
            let o = plant.observe();
            ex.step(&o).unwrap();
            seen.push(o);
        }
        let u = ex.command(t);
        plant.step(&u).unwrap();
        sent.push(u);
    }
    assert!(
        !ex.replans().is_empty(),
        "the world should have set off a replan"
    );
    let mut blind = Executor::new(&scene, exec_cfg(3, 1)).unwrap();
    let mut again = Vec::new();
    let mut obs = seen.iter();
    for k in 0..2000 {
        let t = k as f64 * scene.model.timestep_s();
        if k % 4 == 0 {
            blind.step(obs.next().unwrap()).unwrap();
        }
        again.push(blind.command(t));
    }
    assert_eq!(sent, again);
}

#[test]
fn a_seed_gives_the_same_execution_at_any_thread_count() {
    let scene = pendulum();
    let w = world(&scene, "models/worlds/pendulum_shelf_high4.xml");
    let runs = [1, 2].map(|threads| closed::execute(&scene, &w, exec_cfg(5, threads), 5).unwrap());
    let rows = |r: &closed::Execution<2>| r.closed.as_ref().unwrap().rows.clone();
    assert_eq!(rows(&runs[0]), rows(&runs[1]));
    assert_eq!(runs[0].replans.len(), runs[1].replans.len());
    assert_eq!(runs[0].estimate, runs[1].estimate);
}

#[test]
fn an_arm_lands_the_strip_on_a_shelf_6_cm_lower() {
    let scene: Scene =
        Scene::load(repo("models/ur5_paper_shelf.xml"), &Overrides::default()).unwrap();
    let w = world(&scene, "models/worlds/ur5_shelf_low6.xml");
    let run = closed::execute(&scene, &w, exec_cfg(0, 2), 0).unwrap();
    let (c, o) = (run.closed.unwrap(), run.open.unwrap());
    assert!(!o.success);
    assert!(
        c.success,
        "closed loop missed by {:.1} mm",
        c.tip_error_m * 1e3
    );
    assert!((run.estimate.obstacle_shift_m[1] + 0.06).abs() < 0.01);
}

#[test]
fn an_arm_lowers_the_strip_onto_a_shelf_it_sinks_into_at_friction_x10() {
    let scene: Scene =
        Scene::load(repo("models/ur5_paper_shelf.xml"), &Overrides::default()).unwrap();
    let w = world(&scene, "models/worlds/ur5_friction10.xml");
    let cfg = ExecConfig {
        latency_s: Some(0.1),
        ..ExecConfig::new(cfg(Method::Underactuated, 1, 2))
    };
    let run = closed::execute(&scene, &w, cfg, 0).unwrap();
    let (c, o) = (run.closed.unwrap(), run.open.unwrap());
    assert!(!o.success, "open loop landed");
    assert!(
        c.success,
        "closed loop missed by {:.1} mm",
        c.tip_error_m * 1e3
    );
    // No plan on the corrected model ends at the goal base: the strip was hung onto it.
    assert!(run.replans.iter().any(|r| r.hanging_end && r.planned));
    // The friction explains what was seen, with no shift of the shelf beside it.
    assert!(run.estimate.friction > 5.0, "{:?}", run.estimate);
    assert_eq!(
        run.estimate.obstacle_shift_m,
        [0.0, 0.0],
        "{:?}",
        run.estimate
    );
}

#[test]
fn execute_writes_a_plan_set_in_the_worlds_terms_that_replays_on_the_world() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let world = repo("models/worlds/pendulum_shelf_low4.xml");
    let o = cli()
        .args([
            "execute",
            "models/pendulum_shelf.xml",
            "--threads",
            "2",
            "--latency",
            "0.02",
        ])
        .current_dir(repo(""))
        .arg("--world")
        .arg(&world)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{err}");
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("closed loop: landed"), "{text}");
    assert!(
        text.contains("open loop in the same world: missed"),
        "{text}"
    );
    let ex: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("execution.json")).unwrap()).unwrap();
    assert_eq!(ex["closed_loop"]["success"], true);
    assert_eq!(ex["open_loop"]["success"], false);
    assert!(!ex["replans"].as_array().unwrap().is_empty());
    let j = plan_json(&out);
    assert_eq!(floats(&j["goal_tip"])[1], 0.76);
    assert_eq!(j["timestep_s"], 0.005);
    // Any MuJoCo 2.2.2 client replays the rows on the world to the stored final tip.
    let tip = replayed_tip(&world, &out);
    let stored = floats(&j["final_tip"]);
    assert!((tip[0] - stored[0]).hypot(tip[2] - stored[1]) < 1e-6);
    // And `render WORLD.xml DIR` takes the set (its checks, not the video, are the point).
    cli()
        .args(["keyframes"])
        .arg(&world)
        .arg(&out)
        .arg("--out")
        .arg(dir.path().join("kf"))
        .assert()
        .success();
}

#[test]
fn bad_execute_inputs_are_one_line_exit_2_and_nothing_written() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("never");
    let scene = repo("models/pendulum_shelf.xml");
    let cases: [(&[&str], &str); 6] = [
        (
            &["--world", "models/ur5_paper_shelf.xml"],
            "the world's nq is",
        ),
        (&["--world", "models/worlds/none.xml"], "is not a file"),
        (
            &[
                "--world",
                "models/worlds/pendulum_shelf_low4.xml",
                "--rate",
                "0",
            ],
            "must be positive",
        ),
        (
            &[
                "--world",
                "models/worlds/pendulum_shelf_low4.xml",
                "--rate",
                "nan",
            ],
            "not finite",
        ),
        (
            &[
                "--world",
                "models/worlds/pendulum_shelf_low4.xml",
                "--noise",
                "-0.1",
            ],
            "must be 0 or more",
        ),
        (&["--world-uncertainty", "friction 2 1"], "0 < lo <= hi"),
    ];
    for (args, want) in cases {
        let o = cli()
            .current_dir(repo(""))
            .arg("execute")
            .arg(&scene)
            .args(args)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        assert_bad_input(&o, want, &out, &format!("{args:?}"));
    }
}

#[test]
fn robustness_closed_loop_adds_a_closed_loop_column() {
    let o = cli()
        .current_dir(repo(""))
        .args([
            "robustness",
            "models/pendulum_shelf.xml",
            "--seeds",
            "1",
            "--threads",
            "2",
            "--closed-loop",
            "--latency",
            "0.02",
            "--json",
        ])
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let r: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let nominal = &r[0];
    assert_eq!(nominal["closed_pairs_within"], nominal["pairs"]);
    let ratio = nominal["closed_motion_ratio"].as_f64().unwrap();
    assert!(ratio <= 1.2, "closed-loop motion {ratio}x the open loop's");
}
