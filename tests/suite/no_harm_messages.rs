//! Exit codes that mean one thing and messages that name the real cause, through the real
//! binary: a video that fails after a verified plan is a warning (exit 0, the summary and
//! the report still printed); scenes with a non-positive timestep, negative joint damping,
//! armature or stiffness, two actuators on one joint, a `<position kp="0">`, a tip site on
//! the robot or the world, or a `<size>` too large for memory are refused at load naming
//! that element; robust member rollouts are not counted as verification time; `render`
//! to an unwritable output fails before rendering.
use crate::common;
use common::{pendulum_variant, repo, variant};
use std::path::Path;
use std::process::{Command, Output};

/// Runs the binary with `args` (and `env`), under a small time limit for plans.
fn run(args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_contact-rrt"));
    c.args(args);
    for (k, v) in env {
        c.env(k, v);
    }
    c.output().expect("the binary runs")
}

/// The non-empty lines of stderr.
fn stderr_lines(out: &Output) -> Vec<String> {
    String::from_utf8_lossy(&out.stderr)
        .lines()
        .filter(|l| !l.trim().is_empty())
        .map(str::to_string)
        .collect()
}

/// `plan scene` must exit 2 with one `error:` line containing every one of `want`.
fn refused(scene: &Path, want: &[&str]) {
    let out = run(
        &["plan", scene.to_str().unwrap(), "--time-limit", "20"],
        &[],
    );
    let lines = stderr_lines(&out);
    assert_eq!(out.status.code(), Some(2), "{scene:?}: {lines:?}");
    assert_eq!(lines.len(), 1, "{scene:?}: {lines:?}");
    assert!(lines[0].starts_with("error: "), "{}", lines[0]);
    for w in want {
        assert!(lines[0].contains(w), "{scene:?}: `{w}` not in {}", lines[0]);
    }
}

const NO_EGL: (&str, &str) = ("CONTACT_RRT_LIBEGL", "/nonexistent/libEGL.so.1");

#[test]
fn a_failed_video_is_a_warning_and_render_checks_its_output_first() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = repo("models/pendulum_shelf.xml");
    let scene = scene.to_str().unwrap();
    for json in [true, false] {
        let dir = tmp.path().join(format!("out_{json}"));
        let d = dir.to_str().unwrap();
        let mut args = vec!["plan", scene, "--out", d, "--video", "--threads", "2"];
        if json {
            args.push("--json");
        }
        let out = run(&args, &[NO_EGL]);
        let lines = stderr_lines(&out);
        assert_eq!(out.status.code(), Some(0), "{lines:?}");
        assert_eq!(lines.len(), 1, "{lines:?}");
        assert!(
            lines[0].starts_with("warning: ") && lines[0].contains("libegl1"),
            "{}",
            lines[0]
        );
        let stdout = String::from_utf8_lossy(&out.stdout);
        if json {
            let v: serde_json::Value = serde_json::from_str(&stdout).expect("the --json report");
            assert_eq!(v["success"], true);
        } else {
            assert!(stdout.contains("verified plan"), "{stdout}");
        }
        assert!(dir.join("plan.json").is_file());
        assert!(!dir.join("plan.gif").exists());
    }

    // `render` to a place it cannot write fails on the output, before EGL is even loaded.
    let plan_dir = tmp.path().join("out_true");
    let not_a_dir = tmp.path().join("file.txt");
    std::fs::write(&not_a_dir, "x").unwrap();
    for target in ["frames", "plan.gif", "plan.mp4"] {
        let o = not_a_dir.join(target);
        let out = run(
            &[
                "render",
                scene,
                plan_dir.to_str().unwrap(),
                "--out",
                o.to_str().unwrap(),
            ],
            &[NO_EGL],
        );
        let lines = stderr_lines(&out);
        assert_eq!(out.status.code(), Some(2), "{lines:?}");
        assert_eq!(lines.len(), 1, "{lines:?}");
        assert!(
            lines[0].contains("cannot write") && lines[0].contains("is not a directory"),
            "{target}: {}",
            lines[0]
        );
    }
}

#[test]
fn bad_physics_is_refused_naming_the_attribute() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path();
    let cases: [(&str, (&str, &str), &[&str]); 6] = [
        (
            "neg_dt.xml",
            ("timestep=\"0.005\"", "timestep=\"-0.005\""),
            &["<option timestep> is -0.005", "positive"],
        ),
        (
            "zero_dt.xml",
            ("timestep=\"0.005\"", "timestep=\"0\""),
            &["<option timestep> is 0", "positive"],
        ),
        (
            "neg_damping.xml",
            ("damping=\"0.06\"", "damping=\"-0.06\""),
            &["joint `theta`", "damping=\"-0.06\""],
        ),
        (
            "neg_armature.xml",
            ("damping=\"0.06\"", "damping=\"0.06\" armature=\"-0.01\""),
            &["joint `theta`", "armature=\"-0.01\""],
        ),
        (
            "neg_stiffness.xml",
            (
                "damping=\"140\" range=\"-1 1.6\"",
                "damping=\"140\" stiffness=\"-2\" range=\"-1 1.6\"",
            ),
            &["joint `x`", "stiffness=\"-2\""],
        ),
        (
            "kp0.xml",
            ("joint=\"x\" kp=\"5000\"", "joint=\"x\" kp=\"0\""),
            &["actuator `act_x`", "kp = 0"],
        ),
    ];
    for (name, edit, want) in cases {
        refused(&pendulum_variant(p, name, &[edit]), want);
    }
    // A buffer too large for memory names the <size> attribute, not nstack.
    for (name, edit, want) in [
        (
            "nconmax.xml",
            ("nconmax=\"20\"", "nconmax=\"2000000000\""),
            "nconmax",
        ),
        ("njmax.xml", ("njmax=\"60\"", "njmax=\"300000\""), "njmax"),
    ] {
        let scene = pendulum_variant(p, name, &[edit]);
        refused(
            &scene,
            &[&format!("<size {want}="), &format!("lower {want}")],
        );
    }
}

#[test]
fn two_actuators_on_one_joint_are_named() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path();
    let second_x = pendulum_variant(
        p,
        "dup_x.xml",
        &[
            (
                "<position name=\"act_z\"",
                "<position name=\"act_x2\" joint=\"x\" kp=\"5000\" ctrlrange=\"-1 1.6\"/>\n    <position name=\"act_z\"",
            ),
            ("data=\"act_x act_z\"", "data=\"act_x act_x2\""),
        ],
    );
    refused(&second_x, &["`act_x` and `act_x2`", "joint `x`"]);
    let arm = variant(
        "models/ur5_paper_shelf.xml",
        p,
        "ur5_dup.xml",
        &[(
            "<position name=\"wrist_3\" class=\"wrist\" joint=\"wrist_3\"",
            "<position name=\"wrist_3\" class=\"wrist\" joint=\"wrist_2\"",
        )],
    );
    refused(&arm, &["`wrist_2` and `wrist_3`", "joint `wrist_2`"]);
    let listed_twice = variant(
        "models/ur5_paper_shelf.xml",
        p,
        "ur5_twice.xml",
        &[(
            "elbow wrist_1 wrist_2 wrist_3\"",
            "elbow wrist_1 wrist_2 wrist_2\"",
        )],
    );
    refused(&listed_twice, &["`wrist_2` is listed twice"]);
}

#[test]
fn a_tip_on_the_robot_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path();
    let tip = "<site name=\"tip\" pos=\"0 0 -0.5\" size=\"0.012\" rgba=\"1 0.1 0.1 1\"/>";
    let base_geom = "<geom name=\"base\" type=\"sphere\"";
    let on_cart = pendulum_variant(
        p,
        "tip_cart.xml",
        &[(tip, ""), (base_geom, &format!("{tip}\n      {base_geom}"))],
    );
    refused(
        &on_cart,
        &["tip site `tip`", "body `base`", "underactuated part"],
    );
    let welded = pendulum_variant(
        p,
        "tip_welded.xml",
        &[
            (tip, ""),
            (
                base_geom,
                &format!(
                    "<body name=\"tool\" pos=\"0 0 -0.1\"><geom type=\"sphere\" size=\"0.01\" mass=\"0.01\" contype=\"0\" conaffinity=\"0\"/>{tip}</body>\n      {base_geom}"
                ),
            ),
        ],
    );
    refused(&welded, &["body `tool`", "welded to the robot body `base`"]);
    let on_world = pendulum_variant(
        p,
        "tip_world.xml",
        &[
            (tip, ""),
            (
                "<geom name=\"shelf\"",
                &format!("{tip}\n    <geom name=\"shelf\""),
            ),
        ],
    );
    refused(&on_world, &["tip site `tip`", "world body"]);
    let ur5 = "models/ur5_paper_shelf.xml";
    let tip_key = "<text name=\"crrt_tip_site\" data=\"tip\"/>";
    let on_gripper = variant(
        ur5,
        p,
        "ur5_grip.xml",
        &[(tip_key, "<text name=\"crrt_tip_site\" data=\"grip\"/>")],
    );
    refused(&on_gripper, &["tip site `grip`", "body `gripper`"]);
    let wrist = "<joint name=\"wrist_3\" class=\"wrist\" axis=\"0 1 0\" range=\"-6.2832 6.2832\"/>";
    let on_wrist = variant(
        ur5,
        p,
        "ur5_wrist.xml",
        &[
            (
                wrist,
                &format!("{wrist}\n<site name=\"wtip\" pos=\"0 0.05 0\" size=\"0.004\"/>"),
            ),
            (tip_key, "<text name=\"crrt_tip_site\" data=\"wtip\"/>"),
        ],
    );
    refused(&on_wrist, &["tip site `wtip`", "body `wrist_3_link`"]);
}

#[test]
fn rejected_candidates_member_rollouts_are_not_verify_time() {
    let scene = repo("models/pendulum_shelf.xml");
    let out = run(
        &[
            "plan",
            scene.to_str().unwrap(),
            "--robust",
            "16",
            "--uncertainty",
            "damping 0.2 5 friction 0.3 2 obstacle_mm 30",
            "--time-limit",
            "6",
            "--threads",
            "2",
            "--json",
        ],
        &[],
    );
    let v: serde_json::Value =
        serde_json::from_slice(&out.stdout).expect("the --json report of a failed plan");
    let t = &v["timings"];
    let rejected = v["robust"]["rejected_by_rollouts"].as_u64().unwrap();
    assert!(rejected > 0, "the ensemble rejected no candidate: {v}");
    // Member rollouts screen candidates once a plan's replays have missed.
    let missed = v["robust"]["rejected_whole_plans"].as_u64().unwrap();
    assert!(missed > 0, "screened before any plan missed: {v}");
    assert!(t["members_s"].as_f64().unwrap() > 0.0, "{t}");
    if v["verifications"] == 0 {
        assert_eq!(t["verify_s"].as_f64().unwrap(), 0.0, "{t}");
    }
}
