//! Plans from any state (issue 35, item 1): `plan --start FILE`, `--start-key NAME`,
//! `--from PLAN_DIR --at T` and the library's `Scene::set_start_state`. The part may be
//! moving and X_a inside C; a bad state is one line on stderr and exit 2, nothing written.
use crate::common;
use assert_cmd::Command;
use common::{
    assert_bad_input, cfg, floats, pendulum, pendulum_variant, plan_json, replayed_tip, repo,
};
use contact_rrt::planner::{plan, Method};
use contact_rrt::world::scene::StartState;
use std::path::{Path, PathBuf};

fn cli() -> Command {
    Command::cargo_bin("contact-rrt").unwrap()
}

/// Plans `scene` into `dir/first`, then from its state `at` seconds in into
/// `dir/second`: that run's output (exit 0 asserted) and `dir/second`.
fn plan_from_earlier(scene: &Path, at: &str, dir: &Path) -> (std::process::Output, PathBuf) {
    let (first, second) = (dir.join("first"), dir.join("second"));
    cli()
        .args(["plan", scene.to_str().unwrap(), "--threads", "2", "--out"])
        .arg(&first)
        .assert()
        .success();
    let out = cli()
        .args([
            "plan",
            scene.to_str().unwrap(),
            "--threads",
            "2",
            "--at",
            at,
        ])
        .arg("--from")
        .arg(&first)
        .arg("--out")
        .arg(&second)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert_eq!(out.status.code(), Some(0), "{err}");
    (out, second)
}

/// Asserts that `dir`'s plan replays on `scene` to its stored final tip within 1e-6 m.
fn assert_replays(scene: &Path, dir: &Path) {
    let tip = replayed_tip(scene, dir);
    let stored = floats(&plan_json(dir)["final_tip"]);
    let err = (tip[0] - stored[0]).hypot(tip[2] - stored[1]);
    assert!(err < 1e-6, "replayed tip {tip:?} against {stored:?}");
}

#[test]
fn a_plan_from_an_earlier_plans_state_starts_there_moving_and_replays_exactly() {
    let dir = tempfile::tempdir().unwrap();
    let scene = repo("models/pendulum_shelf.xml");
    let (out, second) = plan_from_earlier(&scene, "2.0", dir.path());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("from a measured state: X_a ("), "{text}");
    let j = plan_json(&second);
    assert_eq!(j["success"], true);
    assert_eq!(j["measured_start"], true);
    // 2 s into the first plan the carrier is on its way and the pendulum swings.
    let qvel = floats(&j["initial_qvel"]);
    assert!(qvel.iter().map(|v| v.abs()).sum::<f64>() > 0.1, "{qvel:?}");
    assert_ne!(
        j["initial_qpos"],
        plan_json(&dir.path().join("first"))["initial_qpos"]
    );
    // Any client replays it from the state it starts in.
    assert_replays(&scene, &second);
}

#[test]
fn an_arm_plans_from_its_state_in_an_earlier_plan_and_replays_exactly() {
    // The arm's joint targets start from its joint positions, not the IK from home.
    let dir = tempfile::tempdir().unwrap();
    let scene = repo("models/ur5_paper_shelf.xml");
    let (_, second) = plan_from_earlier(&scene, "1.5", dir.path());
    let j = plan_json(&second);
    assert_eq!(j["success"], true);
    assert!(floats(&j["initial_qvel"]).iter().any(|v| v.abs() > 0.05));
    assert_replays(&scene, &second);
}

#[test]
fn a_swinging_part_and_a_start_inside_c_plan() {
    let base = pendulum();
    // At crrt_start, the pendulum swinging at 2 rad/s.
    let mut swinging = base.try_clone().unwrap();
    let state = StartState {
        qpos: vec![-0.5, 0.75, 0.4],
        qvel: vec![0.0, 0.0, 2.0],
    };
    swinging.set_start_state(&state).unwrap();
    assert!(swinging.measured_start && swinging.escape.is_none());
    let p = plan(&swinging, &cfg(Method::Underactuated, 0, 2)).unwrap();
    assert!(p.success, "{:?}", p.failure);
    assert_eq!(p.initial_qpos, state.qpos);
    assert_eq!(p.initial_qvel, state.qvel);
    // The scene it was copied from is untouched.
    assert!(!base.measured_start);
    assert_eq!(base.initial_qvel, vec![0.0; 3]);
    // Right of the shelf, close enough for the part to reach it: inside C, so the plan
    // first moves out.
    let mut inside = base.try_clone().unwrap();
    inside
        .set_start_state(&StartState {
            qpos: vec![0.95, 1.0, -0.2],
            qvel: vec![0.1, 0.0, -0.5],
        })
        .unwrap();
    assert!(inside.escape.is_some(), "the start {:?}", inside.start);
    let p = plan(&inside, &cfg(Method::Underactuated, 0, 2)).unwrap();
    assert!(p.success, "{:?}", p.failure);
    assert_eq!(p.max_robot_contact_n(), 0.0);
}

#[test]
fn a_key_of_the_scene_is_a_start() {
    let dir = tempfile::tempdir().unwrap();
    let path = pendulum_variant(
        dir.path(),
        "keyed.xml",
        &[(
            "</mujoco>",
            r#"<keyframe><key name="swing" qpos="-0.4 0.8 0.3" qvel="0 0 1.5"/></keyframe></mujoco>"#,
        )],
    );
    let out = dir.path().join("out");
    cli()
        .args([
            "plan",
            path.to_str().unwrap(),
            "--start-key",
            "swing",
            "--threads",
            "2",
        ])
        .arg("--out")
        .arg(&out)
        .assert()
        .success();
    let j = plan_json(&out);
    assert_eq!(floats(&j["initial_qpos"]), [-0.4, 0.8, 0.3]);
    assert_eq!(floats(&j["initial_qvel"]), [0.0, 0.0, 1.5]);
    let e = cli()
        .args(["plan", path.to_str().unwrap(), "--start-key", "swnig"])
        .output()
        .unwrap();
    assert_eq!(e.status.code(), Some(2));
    let err = String::from_utf8_lossy(&e.stderr);
    assert!(
        err.contains("no <key> named `swnig` (it has `swing`)"),
        "{err}"
    );
}

#[test]
fn bad_start_states_are_one_line_exit_2_and_nothing_written() {
    let dir = tempfile::tempdir().unwrap();
    let scene = repo("models/pendulum_shelf.xml");
    let earlier = dir.path().join("earlier");
    cli()
        .args(["plan", scene.to_str().unwrap(), "--threads", "2", "--out"])
        .arg(&earlier)
        .assert()
        .success();
    let state = |name: &str, text: &str| {
        let f = dir.path().join(name);
        std::fs::write(&f, text).unwrap();
        f.display().to_string()
    };
    let cases: Vec<(Vec<String>, &str)> = vec![
        (
            vec![
                "--start".into(),
                state("short.json", r#"{"qpos":[0.5,1.3],"qvel":[0,0,0]}"#),
            ],
            "qpos has 2 values; the model's nq is 3",
        ),
        (
            vec![
                "--start".into(),
                state("nan.json", r#"{"qpos":[0.5,1.3,NaN],"qvel":[0,0,0]}"#),
            ],
            "is not a start state",
        ),
        (
            vec![
                "--start".into(),
                state("typo.json", r#"{"qpos":[0.5,1.3,0],"qvle":[0,0,0]}"#),
            ],
            "unknown field `qvle`",
        ),
        (
            vec![
                "--start".into(),
                state("range.json", r#"{"qpos":[9.5,1.3,0],"qvel":[0,0,0]}"#),
            ],
            "puts joint `x` at 9.5, outside its range [-1, 1.6]",
        ),
        (
            vec![
                "--start".into(),
                state("inside.json", r#"{"qpos":[0.6,0.7,0],"qvel":[0,0,0]}"#),
            ],
            "in the start state the robot touches an obstacle",
        ),
        (
            vec![
                "--start".into(),
                state("low.json", r#"{"qpos":[-0.5,0.5,0],"qvel":[0,0,0]}"#),
            ],
            "outside crrt_bounds",
        ),
        (
            vec![
                "--start".into(),
                dir.path().join("missing.json").display().to_string(),
            ],
            "cannot read the start state",
        ),
        (
            vec![
                "--from".into(),
                earlier.display().to_string(),
                "--at".into(),
                "99".into(),
            ],
            "is past the end of the plan",
        ),
        (
            vec![
                "--from".into(),
                earlier.display().to_string(),
                "--at".into(),
                "-1".into(),
            ],
            "--at -1: give a time in seconds, 0 or more",
        ),
        (vec!["--from".into(), earlier.display().to_string()], "--at"),
        (
            vec![
                "--start".into(),
                state("ok.json", r#"{"qpos":[-0.5,0.75,0],"qvel":[0,0,0]}"#),
                "--start-key".into(),
                "k".into(),
            ],
            "cannot be used with",
        ),
    ];
    for (args, expected) in cases {
        let out_dir = dir.path().join("never");
        let o = cli()
            .arg("plan")
            .arg(&scene)
            .args(&args)
            .arg("--out")
            .arg(&out_dir)
            .output()
            .unwrap();
        assert_bad_input(&o, expected, &out_dir, &format!("{args:?}"));
    }
    // A start state is an input: never written over, even with --force.
    let f = earlier.join("plan.json");
    let before = std::fs::read(&f).unwrap();
    let o = cli()
        .arg("plan")
        .arg(&scene)
        .arg("--from")
        .arg(&earlier)
        .args(["--at", "1", "--force", "--out"])
        .arg(&earlier)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("is an input of `plan`"));
    assert_eq!(std::fs::read(&f).unwrap(), before);
}
