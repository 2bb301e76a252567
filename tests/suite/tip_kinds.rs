//! The tip as a site, a body (plus an offset in its frame) or a geom (its centre or an end
//! along its long axis), through the real binary: the three kinds of one point give the
//! same plan; a composite rope, whose generated bodies have no sites, plans with its end
//! body as the tip; two kinds at once, or a body or geom tip on the robot, are refused at
//! load with one line (exit 2).
use crate::common;
use common::{pendulum_variant, repo};
use contact_rrt::mujoco::Data;
use contact_rrt::world::scene::{Overrides, Scene};
use std::path::Path;
use std::process::{Command, Output};

const SITE: &str = "<site name=\"tip\" pos=\"0 0 -0.5\" size=\"0.012\" rgba=\"1 0.1 0.1 1\"/>";
const TIP_KEY: &str = "<text name=\"crrt_tip_site\" data=\"tip\"/>";
/// The pendulum's tip site is 0.5 m below the hinge, on the rod's axis: the origin of body
/// `pendulum` plus (0, 0, -0.5), and the end of capsule `rod` (fromto 0 0 0 -> 0 0 -0.48,
/// radius 0.02: its - end, 0.24 + 0.02 m from its centre along its local z, which MuJoCo
/// points from `to` to `from`).
const BODY_TIP: &str = "<text name=\"crrt_tip_body\" data=\"pendulum\"/><numeric name=\"crrt_tip_offset\" data=\"0 0 -0.5\"/>";
const GEOM_TIP: &str =
    "<text name=\"crrt_tip_geom\" data=\"rod\"/><text name=\"crrt_tip_geom_end\" data=\"-\"/>";

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_contact-rrt"))
        .args(args)
        .output()
        .expect("the binary runs")
}

/// `plan scene --seed 0 --out dir`: must succeed; returns plan.json.
fn plan(scene: &Path, dir: &Path) -> serde_json::Value {
    let out = run(&[
        "plan",
        scene.to_str().unwrap(),
        "--seed",
        "0",
        "--threads",
        "2",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{scene:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_str(&std::fs::read_to_string(dir.join("plan.json")).unwrap()).unwrap()
}

/// `plan scene` must exit 2 with one `error:` line containing every one of `want`.
fn refused(scene: &Path, want: &[&str]) {
    let out = run(&["plan", scene.to_str().unwrap(), "--time-limit", "20"]);
    let err = String::from_utf8_lossy(&out.stderr);
    let lines: Vec<&str> = err.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(out.status.code(), Some(2), "{scene:?}: {lines:?}");
    assert_eq!(lines.len(), 1, "{scene:?}: {lines:?}");
    assert!(lines[0].starts_with("error: "), "{}", lines[0]);
    for w in want {
        assert!(lines[0].contains(w), "{scene:?}: `{w}` not in {}", lines[0]);
    }
}

#[test]
fn a_body_tip_and_a_geom_tip_are_the_site_tip_and_plan_the_same() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path();
    let site = repo("models/pendulum_shelf.xml");
    let body = pendulum_variant(p, "body.xml", &[(SITE, ""), (TIP_KEY, BODY_TIP)]);
    let geom = pendulum_variant(p, "geom.xml", &[(SITE, ""), (TIP_KEY, GEOM_TIP)]);
    // The same points in the same states: the start, and the model's reference pose swung.
    let scenes: Vec<Scene> = [&site, &body, &geom]
        .iter()
        .map(|f| Scene::load(f, &Overrides::default()).unwrap())
        .collect();
    for qpos in [scenes[0].initial_qpos.clone(), vec![0.3, 1.1, 0.7]] {
        let tips: Vec<[f64; 3]> = scenes
            .iter()
            .map(|s| {
                let mut d = Data::new(&s.model).unwrap();
                d.qpos_mut().copy_from_slice(&qpos);
                d.kinematics().unwrap();
                s.tip.position(&d)
            })
            .collect();
        assert_eq!(tips[0], tips[1], "body tip at {qpos:?}");
        for i in 0..3 {
            assert!((tips[0][i] - tips[2][i]).abs() < 1e-12, "geom tip {tips:?}");
        }
    }
    let plans: Vec<serde_json::Value> = [&site, &body, &geom]
        .iter()
        .enumerate()
        .map(|(i, f)| plan(f, &p.join(format!("out{i}"))))
        .collect();
    let csv = |i: usize| std::fs::read_to_string(p.join(format!("out{i}/trajectory.csv"))).unwrap();
    assert_eq!(csv(0), csv(1), "the body tip's plan is the site tip's");
    let err = |i: usize| plans[i]["tip_error_m"].as_f64().unwrap();
    assert_eq!(err(0), err(1));
    assert!((err(0) - err(2)).abs() < 1e-9, "{} vs {}", err(0), err(2));
    assert!(plans.iter().all(|p| p["success"] == true));
    // plan.json: tip_site for a site tip only; `tip_frame` describes a body or geom tip.
    assert_eq!(plans[0]["tip_site"], "tip");
    assert!(plans[0].get("tip_frame").is_none());
    assert!(plans[1].get("tip_site").is_none());
    assert_eq!(plans[1]["tip_frame"]["kind"], "body");
    assert_eq!(plans[1]["tip_frame"]["name"], "pendulum");
    assert_eq!(
        common::numbers(&plans[1]["tip_frame"]["offset"]),
        [0.0, 0.0, -0.5]
    );
    assert_eq!(plans[2]["tip_frame"]["kind"], "geom");
    assert_eq!(plans[2]["tip_frame"]["end"], "-");
    assert_eq!(
        common::numbers(&plans[2]["tip_frame"]["local_point"]),
        [0.0, 0.0, -0.26]
    );
}

#[test]
fn a_composite_ropes_end_body_is_the_tip_and_plans() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = repo("tests/scenes/mujoco22/composite_rope.xml");
    let json = plan(&scene, tmp.path());
    assert_eq!(json["success"], true);
    assert!(json["tip_error_m"].as_f64().unwrap() <= 0.03);
    assert_eq!(json["tip_frame"]["kind"], "body");
    assert_eq!(json["tip_frame"]["name"], "RB7");
    // The replay (render's check of the set) lands on plan.json's final tip.
    let out = run(&[
        "keyframes",
        scene.to_str().unwrap(),
        tmp.path().to_str().unwrap(),
        "--out",
        tmp.path().join("keys.xml").to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn two_tips_or_a_tip_on_the_robot_are_refused_in_one_line() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path();
    let two = pendulum_variant(p, "two.xml", &[(TIP_KEY, &format!("{TIP_KEY}{BODY_TIP}"))]);
    refused(
        &two,
        &[
            "named 2 times",
            "crrt_tip_site, crrt_tip_body",
            "exactly one",
        ],
    );
    let body_on_robot = pendulum_variant(
        p,
        "body_robot.xml",
        &[(TIP_KEY, "<text name=\"crrt_tip_body\" data=\"base\"/>")],
    );
    refused(
        &body_on_robot,
        &[
            "tip body `base` (crrt_tip_body)",
            "the robot body",
            "underactuated part",
        ],
    );
    let geom_on_robot = pendulum_variant(
        p,
        "geom_robot.xml",
        &[(TIP_KEY, "<text name=\"crrt_tip_geom\" data=\"base\"/>")],
    );
    refused(
        &geom_on_robot,
        &["tip geom `base` (crrt_tip_geom)", "body `base`"],
    );
    let unknown = pendulum_variant(
        p,
        "unknown.xml",
        &[(TIP_KEY, "<text name=\"crrt_tip_body\" data=\"nope\"/>")],
    );
    refused(&unknown, &["`crrt_tip_body` names body `nope`"]);
    let sphere_end = pendulum_variant(
        p,
        "sphere_end.xml",
        &[(
            TIP_KEY,
            "<text name=\"crrt_tip_geom\" data=\"base\"/><text name=\"crrt_tip_geom_end\" data=\"-\"/>",
        )],
    );
    refused(
        &sphere_end,
        &["tip geom `base` (its - end) is a sphere", "no long axis"],
    );
    let stray = pendulum_variant(
        p,
        "stray.xml",
        &[(
            TIP_KEY,
            &format!("{TIP_KEY}<numeric name=\"crrt_tip_offset\" data=\"0 0 1\"/>"),
        )],
    );
    refused(
        &stray,
        &["`crrt_tip_offset` is given without `crrt_tip_body`"],
    );
}
