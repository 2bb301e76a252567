//! Three-dimensional X_a end to end on the x-y-z gantry with a ball-joint pendulum
//! (models/gantry_pendulum_3d.xml), every success checked by the real MuJoCo.
use crate::common;
use assert_cmd::Command;
use common::{cfg, gantry, repo, variant};
use contact_rrt::app::report::{write_plan_files, PlanJson};
use contact_rrt::mujoco::{Data, Model, ObjType};
use contact_rrt::planner::{plan, Method, Plan};
use contact_rrt::world::geometry::lerp;
use contact_rrt::world::region::Keepout;

#[test]
fn a_gantry_plan_replays_from_trajectory_csv_to_the_bit() {
    let scene = gantry();
    assert_eq!(scene.start.len(), 3);
    let p = plan(&scene, &cfg(Method::Underactuated, 5, 2)).unwrap();
    assert!(p.success, "{:?}", p.failure);
    let dir = tempfile::tempdir().unwrap();
    write_plan_files(dir.path(), &scene, &p).unwrap();
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("plan.json")).unwrap())
            .unwrap();
    for key in ["goal_tip", "actuated_goal", "final_tip", "pseudo_goal"] {
        assert_eq!(json[key].as_array().unwrap().len(), 3, "{key}");
    }
    assert!(json["waypoints"]
        .as_array()
        .unwrap()
        .iter()
        .all(|w| w.as_array().unwrap().len() == 3));
    let csv = std::fs::read_to_string(dir.path().join("trajectory.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(
        header,
        ["step", "t", "act_x", "act_y", "act_z", "tip_x", "tip_y", "tip_z"]
    );

    // A fresh model, as any MuJoCo client would: reset, set initial_qpos, replay ctrl.
    let model = Model::from_xml(repo("models/gantry_pendulum_3d.xml")).unwrap();
    let mut d = Data::new(&model).unwrap();
    d.reset().unwrap();
    let q0 = common::numbers(&json["initial_qpos"]);
    d.qpos_mut().copy_from_slice(&q0);
    let tip = model.id(ObjType::Site, "tip").unwrap();
    let mut rows = 0;
    for (line, row) in lines.zip(&p.trajectory) {
        let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        d.ctrl_mut().copy_from_slice(&v[2..5]);
        d.step().unwrap();
        assert_eq!(row.tip, [v[5], v[6], v[7]], "row {rows}");
        rows += 1;
    }
    // Only mj_step between rows, as the README's recipe says; then the final poses.
    d.kinematics().unwrap();
    assert_eq!(rows, json["sim_steps"].as_u64().unwrap() as usize);
    assert_eq!(
        d.site_xpos(tip).to_vec(),
        common::numbers(&json["final_tip"])
    );
    let err = json["tip_error_m"].as_f64().unwrap();
    assert!(err <= scene.tolerance_m, "{err}");
}

#[test]
fn every_tree_and_path_edge_in_three_dimensions_stays_outside_c() {
    let scene = gantry();
    let region = &scene.region;
    // The pendulum's reach: the 0.48 m rod (radius 0.02) from the ball joint at the base.
    assert!((scene.reach_m() - 0.5).abs() < 1e-9, "{}", scene.reach_m());
    let mut out_of_plane = 0;
    for seed in 0..6 {
        let p = plan(&scene, &cfg(Method::Underactuated, seed, 2)).unwrap();
        assert!(p.success, "seed {seed}: {:?}", p.failure);
        // The contact phase, from p through its via points to g, enters C.
        let c = p.candidate.as_ref().unwrap();
        let path = &p.waypoints[..p.waypoints.len() - 1 - c.via.len()];
        assert_eq!(path.last(), Some(&c.p), "seed {seed}");
        let edges: Vec<_> = p
            .tree
            .edges()
            .chain(path.windows(2).map(|w| (w[0], w[1])))
            .collect();
        assert!(!edges.is_empty());
        for (a, b) in edges {
            assert!(region.segment_free(a, b, Keepout::ContactRegion));
            // Independently of the exact test: dense samples, 3-D distances to the solids.
            for k in 0..=100 {
                let q = lerp(a, b, k as f64 / 100.0);
                assert!(
                    region.obstacle_distance(q) > scene.reach_m(),
                    "seed {seed}: {q:?} in C"
                );
            }
        }
        let c = p.candidate.unwrap();
        assert!(!region.in_contact_region(c.p));
        // The wall puts the start's plane y = -0.35 near the shelf inside C.
        out_of_plane += usize::from((c.p[1] - scene.start[1]).abs() > 0.1);
    }
    assert_eq!(
        out_of_plane, 6,
        "every pseudo goal lies out of the start's plane"
    );
}

#[test]
fn a_gantry_plan_does_not_depend_on_the_thread_count() {
    let scene = gantry();
    let strip = |p: &Plan<3>| {
        let mut v = serde_json::to_value(PlanJson::new(&scene, p)).unwrap();
        v.as_object_mut().unwrap().remove("timings");
        v.to_string()
    };
    for seed in [2, 9] {
        let a = plan(&scene, &cfg(Method::Underactuated, seed, 1)).unwrap();
        for threads in [2, 3] {
            let b = plan(&scene, &cfg(Method::Underactuated, seed, threads)).unwrap();
            assert_eq!(strip(&a), strip(&b), "seed {seed}, {threads} threads");
            assert_eq!(a.trajectory, b.trajectory);
        }
    }
}

#[test]
fn the_baseline_lands_the_pendulum_leaning_the_wrong_way() {
    let scene = gantry();
    for seed in 0..5 {
        let b = plan(&scene, &cfg(Method::Baseline, seed, 1)).unwrap();
        let o = b.outcome.as_ref().expect("the baseline is simulated");
        assert!(o.base_error_m < scene.tolerance_m, "seed {seed}");
        // Same X_a(g), but the pendulum hangs off the shelf: the paper's failure.
        assert!(
            !b.success && o.tip_error_m > 10.0 * scene.tolerance_m,
            "seed {seed}"
        );
    }
}

#[test]
fn a_start_inside_c_in_three_dimensions_first_moves_out() {
    let dir = tempfile::tempdir().unwrap();
    // Beside the shelf, 0.15 m off its +x face: inside C (reach 0.5), the pendulum hanging free.
    let path = variant(
        "models/gantry_pendulum_3d.xml",
        dir.path(),
        "start_in_c.xml",
        &[(r#"data="-0.65 -0.35 0.75""#, r#"data="0.95 0.1 0.9""#)],
    );
    let scene = contact_rrt::world::scene::Scene::<3>::open(&path, &Default::default())
        .expect("scene loads");
    let e = scene.escape.expect("a move out of C");
    assert!(!scene.region.in_contact_region(e));
    let p = plan(&scene, &cfg(Method::Underactuated, 1, 2)).unwrap();
    assert!(p.success, "{:?}", p.failure);
    assert_eq!(p.waypoints[1], e);
}

fn plan_cli(scene: &std::path::Path, extra: &[&str]) -> (i32, String) {
    let out = Command::cargo_bin("contact-rrt")
        .unwrap()
        .arg("plan")
        .arg(scene)
        .args(extra)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr).trim().to_string();
    (out.status.code().unwrap_or(-1), err)
}

#[test]
fn three_dimensional_metadata_errors_name_the_key() {
    let dir = tempfile::tempdir().unwrap();
    let model = "models/gantry_pendulum_3d.xml";
    let cases: [(&str, (&str, &str), &str); 4] = [
        (
            "planar_bounds.xml",
            (
                r#"data="-1.0 -1.4 0.6 1.9 1.3 2.0""#,
                r#"data="-1.0 0.6 1.9 2.0""#,
            ),
            "`crrt_bounds` has 4 values, as a planar scene's, but this scene is 3-D",
        ),
        (
            "planar_start.xml",
            (r#"data="-0.65 -0.35 0.75""#, r#"data="-0.65 0.75""#),
            "`crrt_start` needs 3 value(s), found 2",
        ),
        (
            "two_on_y.xml",
            (
                r#"<joint name="x" type="slide" axis="1 0 0""#,
                r#"<joint name="x" type="slide" axis="0 1 0""#,
            ),
            "drive world y; each must drive another of x, y and z",
        ),
        (
            "task_dims_on_slides.xml",
            (
                r#"<text name="crrt_tip_site" data="tip"/>"#,
                r#"<text name="crrt_tip_site" data="tip"/><text name="crrt_task_dims" data="xyz"/>"#,
            ),
            "`crrt_task_dims` is for arms",
        ),
    ];
    for (name, edit, want) in cases {
        let p = variant(model, dir.path(), name, &[edit]);
        let (code, err) = plan_cli(&p, &[]);
        assert_eq!(code, 2, "{name}: {err}");
        assert!(err.contains(want), "{name}: {err}");
        assert_eq!(err.lines().count(), 1, "{name}: {err}");
    }
    let (code, err) = plan_cli(&repo(model), &["--goal", "0.6,0.8"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--goal needs 3 numbers (x,y,z)"), "{err}");
    let (code, err) = plan_cli(&repo("models/pendulum_shelf.xml"), &["--goal", "0.6,0,0.8"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--goal needs 2 numbers (x,z)"), "{err}");
}

#[test]
fn a_perturbed_gantry_moves_its_obstacles_in_all_three_axes() {
    use contact_rrt::robust::{perturbed_model, Perturbation, Uncertainty};
    let scene = gantry();
    let p = Perturbation {
        obstacle_shift_m: [0.01, -0.02],
        obstacle_shift_y_m: 0.005,
        ..Perturbation::default()
    };
    let m = perturbed_model(&scene, &p).unwrap();
    let (mut a, mut b) = (Data::new(&scene.model).unwrap(), Data::new(&m).unwrap());
    a.kinematics().unwrap();
    b.kinematics().unwrap();
    for o in &scene.obstacles {
        let (p0, p1) = (a.geom_xpos(o.geom), b.geom_xpos(o.geom));
        let moved = [p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]];
        for (got, want) in moved.iter().zip([0.01, 0.005, -0.02]) {
            assert!((got - want).abs() < 1e-12, "{}: {moved:?}", o.name);
        }
    }
    // A 3-D scene's ensemble draws y shifts too, and its held-out grid has two more cells.
    let mut rng = <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(1);
    let members = Uncertainty::default().draw(4, &mut rng, 3);
    assert!(members.iter().any(|m| m.obstacle_shift_y_m != 0.0));
    assert_eq!(Perturbation::held_out_grid(3).len(), 19);
    assert_eq!(Perturbation::held_out_grid(2).len(), 17);
}

#[test]
fn twenty_gantry_seeds_and_five_ur5_3d_seeds_all_verify() {
    let scene = gantry();
    for seed in 0..20 {
        let p = plan(&scene, &cfg(Method::Underactuated, seed, 2)).unwrap();
        assert!(p.success, "gantry seed {seed}: {:?}", p.failure);
    }
    let arm = contact_rrt::world::scene::Scene::<3>::open(
        repo("models/ur5_paper_shelf_3d.xml"),
        &Default::default(),
    )
    .unwrap();
    assert!(arm.actuation.is_arm() && arm.region.reachable.is_some());
    for seed in 0..5 {
        let p = plan(&arm, &cfg(Method::Underactuated, seed, 2)).unwrap();
        assert!(p.success, "UR5 3-D seed {seed}: {:?}", p.failure);
        let o = p.outcome.unwrap();
        assert!(o.tip_error_m <= arm.tolerance_m && o.robot_contact_n == 0.0);
        // The straight approach to the same X_a(g) drags the strip off the shelf.
        let b = plan(&arm, &cfg(Method::Baseline, seed, 2)).unwrap();
        let ob = b.outcome.unwrap();
        assert!(
            !b.success && ob.tip_error_m > 5.0 * arm.tolerance_m,
            "seed {seed}"
        );
    }
}
