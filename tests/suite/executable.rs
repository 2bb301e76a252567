//! Verified plans are motions a real robot can execute: over every verified plan of the
//! scene suite and both default scenes, the commanded reference (the ctrl columns of
//! trajectory.csv) keeps the scene's speed and acceleration limits at every step (in X_a for
//! slide servos, per joint for an arm), every ctrl stays inside its actuator's range, and
//! the plan replays step by step with no MuJoCo warning that means wrong physics.
use crate::common;
use common::repo;
use contact_rrt::mujoco::Data;
use contact_rrt::planner::{plan, Method, PlanConfig};
use contact_rrt::world::scene::{Overrides, Scene};

/// Largest speed and acceleration of the reference behind the ctrl rows: of X_a (m/s,
/// m/s², the norm over both axes) for slide servos, of any one joint (rad/s, rad/s²) for
/// an arm.
fn commanded_limits<const D: usize>(scene: &Scene<D>, rows: &[Vec<f64>]) -> (f64, f64) {
    let dt = scene.model.timestep_s();
    let (mut v, mut a) = (0.0f64, 0.0f64);
    let arm = scene.actuation.is_arm();
    let norm = |d: Vec<f64>| {
        if arm {
            d.iter().fold(0.0f64, |m, x| m.max(x.abs()))
        } else {
            d.iter().map(|x| x * x).sum::<f64>().sqrt()
        }
    };
    for w in rows.windows(3) {
        let d1: Vec<f64> = (0..w[0].len()).map(|i| w[2][i] - w[1][i]).collect();
        let d2: Vec<f64> = (0..w[0].len())
            .map(|i| w[2][i] - 2.0 * w[1][i] + w[0][i])
            .collect();
        v = v.max(norm(d1) / dt);
        a = a.max(norm(d2) / (dt * dt));
    }
    (v, a)
}

#[test]
fn every_verified_plan_keeps_speed_acceleration_and_ctrl_limits() {
    let mut files = vec![
        repo("models/pendulum_shelf.xml"),
        repo("models/ur5_paper_shelf.xml"),
    ];
    let mut suite: Vec<_> = std::fs::read_dir(repo("tests/scenes"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "xml"))
        .collect();
    suite.sort();
    files.extend(suite);
    let mut checked = 0;
    for f in files {
        let scene = Scene::load(&f, &Overrides::default()).unwrap();
        checked += check_plans(&scene);
    }
    // And the 3-D scenes: a gantry (three servos) and an arm with a 3-D task.
    for f in [
        "models/gantry_pendulum_3d.xml",
        "models/ur5_paper_shelf_3d.xml",
    ] {
        let scene = Scene::<3>::open(repo(f), &Overrides::default()).unwrap();
        checked += check_plans(&scene);
    }
    assert!(checked >= 38, "only {checked} verified plans checked");
}

/// Plans seeds 0..3 of `scene` and checks every verified plan; returns how many it checked.
fn check_plans<const D: usize>(scene: &Scene<D>) -> usize {
    let f = &scene.path;
    let mut checked = 0;
    // Seed 2 plans robustly (its wait at p is timed for the slowest member).
    for seed in 0..3 {
        let p = plan(
            scene,
            &PlanConfig {
                method: Method::Underactuated,
                seed,
                threads: 2,
                robust: contact_rrt::robust::RobustConfig {
                    members: if seed == 2 { 2 } else { 0 },
                    ..Default::default()
                },
                ..PlanConfig::default()
            },
        )
        .unwrap();
        if !p.success {
            continue;
        }
        checked += 1;
        // The rows, with the ctrl held before the first (the servos hold the start).
        let first = p.trajectory[0].ctrl.clone();
        let mut rows = vec![first.clone(), first];
        rows.extend(p.trajectory.iter().map(|r| r.ctrl.clone()));
        let (v, a) = commanded_limits(scene, &rows);
        let name = f.file_name().unwrap().to_string_lossy().to_string();
        let (v_max, a_max) = if scene.actuation.is_arm() {
            scene.limits.joint()
        } else {
            (scene.limits.max_speed_mps, scene.limits.max_accel_mps2)
        };
        assert!(
            v <= v_max * (1.0 + 1e-6),
            "{name} seed {seed}: commanded speed {v} > {v_max}"
        );
        assert!(
            a <= a_max * (1.0 + 1e-6),
            "{name} seed {seed}: commanded acceleration {a} > {a_max}"
        );
        // Replayed in a fresh Data, every step is clean: no dropped contacts or
        // constraints, no instability (the safe step reports either as an error).
        let mut d = Data::new(&scene.model).unwrap();
        d.reset().unwrap();
        d.qpos_mut().copy_from_slice(&p.initial_qpos);
        for (k, r) in p.trajectory.iter().enumerate() {
            d.ctrl_mut().copy_from_slice(&r.ctrl);
            if let Err(e) = d.step() {
                panic!("{name} seed {seed}: step {k} of the replay: {e}");
            }
        }
        d.kinematics().unwrap();
        assert_eq!(scene.tip(&d), p.outcome.as_ref().unwrap().tip, "{name}");
        for r in &p.trajectory {
            for (i, c) in r.ctrl.iter().enumerate() {
                if let Some([lo, hi]) = scene.model.actuator_ctrlrange(i) {
                    assert!(
                        *c >= lo && *c <= hi,
                        "{name}: ctrl {i} = {c} outside {lo}..{hi}"
                    );
                }
            }
        }
    }
    checked
}
