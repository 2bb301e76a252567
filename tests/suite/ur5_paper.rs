//! The same planner on the UR5 + paper-strip scene: IK actuation, the strip's reach, a few
//! verified plans, and an exact replay of the joint-target trajectory.
use crate::common;
use common::repo;
use contact_rrt::app::report::write_plan_files;
use contact_rrt::mujoco::{Data, Model, ObjType};
use contact_rrt::planner::{plan, Method, PlanConfig};
use contact_rrt::world::scene::{Overrides, Scene};

fn ur5() -> Scene {
    Scene::load(repo("models/ur5_paper_shelf.xml"), &Overrides::default()).expect("UR5 scene")
}

#[test]
fn the_scene_derives_the_strips_reach_and_where_the_arm_reaches() {
    let s = ur5();
    assert_eq!(s.model.nu(), 6);
    // 10 segments of 20 mm: the strip reaches 0.2 m (plus its capsule radius) from the grip.
    assert!((s.reach_m() - 0.202).abs() < 0.002, "reach {}", s.reach_m());
    let grid = s
        .region
        .reachable
        .as_ref()
        .expect("an arm has a reachability grid");
    let region = &s.region;
    assert!(region.in_bounds(s.start) && region.in_bounds(s.goal_base));
    // The far top corner of the bounds is out of the arm's reach.
    assert!(!grid.reachable([0.84, 0.74]));
    assert!(grid.ok.iter().filter(|&&o| o).count() > grid.ok.len() / 2);
}

#[test]
fn ik_places_and_tracks_the_gripper_with_its_orientation_held() {
    let s = ur5();
    let mut d = Data::new(&s.model).unwrap();
    for at in [[0.3, 0.5], [0.6, 0.45], [0.2, 0.3]] {
        s.actuation.place(&mut d, at).unwrap();
        let m: [f64; 2] = s.actuation.measure(&d);
        assert!(
            (m[0] - at[0]).abs() < 1e-6 && (m[1] - at[1]).abs() < 1e-6,
            "{m:?} vs {at:?}"
        );
        for _ in 0..500 {
            s.actuation.command(&mut d, at).unwrap();
            d.step().unwrap();
        }
        let m: [f64; 2] = s.actuation.measure(&d);
        // Position actuators sag a little under gravity; a few millimetres at most.
        assert!(
            contact_rrt::world::geometry::dist(m, at) < 0.004,
            "{m:?} vs {at:?}"
        );
        // The strip hangs straight down below the grip: orientation held.
        let tip = s.tip(&d);
        assert!(
            (tip[0] - m[0]).abs() < 0.01 && (m[1] - tip[1] - 0.2).abs() < 0.01,
            "tip {tip:?}"
        );
    }
}

#[test]
fn rrt_underactuated_succeeds_where_the_baseline_cannot() {
    let s = ur5();
    for seed in 0..3 {
        let p = plan(
            &s,
            &PlanConfig {
                seed,
                threads: 2,
                ..PlanConfig::default()
            },
        )
        .unwrap();
        assert!(p.success, "seed {seed}: {:?}", p.failure);
        let o = p.outcome.unwrap();
        assert!(o.tip_error_m <= s.tolerance_m && o.base_error_m <= s.tolerance_m);
    }
    let b = plan(
        &s,
        &PlanConfig {
            method: Method::Baseline,
            threads: 2,
            ..PlanConfig::default()
        },
    )
    .unwrap();
    let o = b.outcome.expect("the baseline is simulated");
    assert!(
        !b.success && o.base_error_m < s.tolerance_m && o.tip_error_m > 0.1,
        "{o:?}"
    );
}

#[test]
fn trajectory_csv_holds_the_joint_targets_and_replays_exactly() {
    let s = ur5();
    let p = plan(
        &s,
        &PlanConfig {
            seed: 5,
            threads: 2,
            ..PlanConfig::default()
        },
    )
    .unwrap();
    assert!(p.success);
    let dir = tempfile::tempdir().unwrap();
    write_plan_files(dir.path(), &s, &p).unwrap();
    let csv = std::fs::read_to_string(dir.path().join("trajectory.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(
        &header[2..8],
        [
            "shoulder_pan",
            "shoulder_lift",
            "elbow",
            "wrist_1",
            "wrist_2",
            "wrist_3"
        ]
    );
    let model = Model::from_xml(repo("models/ur5_paper_shelf.xml")).unwrap();
    let mut d = Data::new(&model).unwrap();
    d.qpos_mut().copy_from_slice(&p.initial_qpos);
    let tip = model.id(ObjType::Site, "tip").unwrap();
    for line in lines {
        let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        d.ctrl_mut().copy_from_slice(&v[2..8]);
        d.step().unwrap();
    }
    d.kinematics().unwrap(); // the final state's own poses
    let x = d.site_xpos(tip);
    let want = p.outcome.unwrap().tip;
    assert_eq!([x[0], x[2]], want);
}
