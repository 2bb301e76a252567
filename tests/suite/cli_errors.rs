//! Bad input, impossible goals and MuJoCo failures through the real binary: each exits 2
//! (bad input) or 1 (no plan) with one clear line on stderr, never panics, never hangs,
//! never prints MuJoCo's "Press Enter to exit", and leaves no partial output behind.
use crate::common;
use assert_cmd::Command;
use common::{pendulum_variant, repo};
use std::path::Path;
use std::time::{Duration, Instant};

/// Runs `contact-rrt args...` with `--out` pointed at a fresh directory; checks the rules
/// every case shares and returns (stderr line, out dir, whether out dir holds anything).
fn run(args: &[&str], code: i32) -> (String, tempfile::TempDir) {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let assert = Command::cargo_bin("contact-rrt")
        .unwrap()
        .args(args)
        .arg("--out")
        .arg(&out)
        .timeout(Duration::from_secs(120))
        .assert();
    let output = assert.get_output().clone();
    let stderr = String::from_utf8_lossy(&output.stderr).to_string();
    assert_eq!(
        output.status.code(),
        Some(code),
        "{args:?}: stderr {stderr}"
    );
    assert!(
        !stderr.contains("Press Enter") && !stderr.contains("panicked"),
        "{stderr}"
    );
    let lines: Vec<&str> = stderr.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(
        lines.len(),
        1,
        "{args:?}: expected one line on stderr, got {stderr:?}"
    );
    if code == 2 {
        assert!(lines[0].starts_with("error: "), "{}", lines[0]);
        assert!(
            !out.exists(),
            "{args:?}: exit 2 must leave no output behind"
        );
    }
    (lines[0].to_string(), tmp)
}

fn plan(scene: &Path, extra: &[&str], code: i32) -> String {
    let mut a = vec!["plan", scene.to_str().unwrap()];
    a.extend_from_slice(extra);
    run(&a, code).0
}

#[test]
fn unreadable_scenes_name_the_problem() {
    let cases = [
        ("models/none.xml", "no such file"),
        ("models", "is a directory"),
        ("tests/fixtures/not_xml.txt", "not well-formed XML"),
        ("tests/fixtures/not_mjcf.xml", "not an MJCF model"),
    ];
    for (path, want) in cases {
        let line = plan(&repo(path), &[], 2);
        assert!(line.contains(want), "{path}: {line}");
    }
    // A compile error carries MuJoCo's message and line number.
    let line = plan(&repo("tests/fixtures/bad_attribute.xml"), &[], 2);
    assert!(
        line.contains("problem reading attribute 'size'") && line.contains("line 3"),
        "{line}"
    );
}

#[test]
fn bad_metadata_names_the_key() {
    let d = tempfile::tempdir().unwrap();
    let p = d.path();
    let no_meta = pendulum_variant(
        p,
        "no_meta.xml",
        &[(r#"<text name="crrt_actuators" data="act_x act_z"/>"#, "")],
    );
    assert!(plan(&no_meta, &[], 2).contains("no `crrt_actuators` in <custom>"));
    let site = pendulum_variant(p, "site.xml", &[(r#"data="tip""#, r#"data="nose""#)]);
    assert!(plan(&site, &[], 2).contains("names site `nose`"));
    let act = pendulum_variant(
        p,
        "act.xml",
        &[(r#"data="act_x act_z""#, r#"data="act_x act_y""#)],
    );
    assert!(plan(&act, &[], 2).contains("names actuator `act_y`"));
    let geom = pendulum_variant(p, "geom.xml", &[(r#"data="shelf""#, r#"data="table""#)]);
    assert!(plan(&geom, &[], 2).contains("names geom `table`"));
    let count = pendulum_variant(
        p,
        "count.xml",
        &[(r#"data="-0.5 0.75""#, r#"data="-0.5 0.75 1""#)],
    );
    assert!(plan(&count, &[], 2).contains("`crrt_start` needs 2 value(s), found 3"));
    let inverted = pendulum_variant(
        p,
        "inv.xml",
        &[(r#"data="-0.8 0.6 1.5 1.8""#, r#"data="1.5 0.6 -0.8 1.8""#)],
    );
    assert!(plan(&inverted, &[], 2).contains("`crrt_bounds` is inverted"));
}

#[test]
fn impossible_starts_and_goals_say_which() {
    let d = tempfile::tempdir().unwrap();
    let in_shelf = pendulum_variant(
        d.path(),
        "s1.xml",
        &[(r#"data="-0.5 0.75""#, r#"data="0.6 0.7""#)],
    );
    assert!(plan(&in_shelf, &[], 2).contains("is inside an obstacle"));
    let in_c = pendulum_variant(
        d.path(),
        "s2.xml",
        &[(r#"data="-0.5 0.75""#, r#"data="0.6 1.1""#)],
    );
    let line = plan(&in_c, &[], 2);
    assert!(line.contains("pushes X_a to"), "{line}");
    let scene = repo("models/pendulum_shelf.xml");
    assert!(plan(&scene, &["--goal", "0.6,1.0"], 2).contains("lies on no obstacle surface"));
    assert!(plan(&scene, &["--goal", "5,0.8"], 2).contains("from every reachable actuated state"));
    assert!(plan(&scene, &["--goal-base", "0.6,0.6"], 2).contains("inside an obstacle"));
}

#[test]
fn bad_cli_values_are_rejected_by_name() {
    let s = repo("models/pendulum_shelf.xml");
    let s = s.to_str().unwrap();
    let cases: [(&[&str], &str); 11] = [
        (&["plan", s, "--tolerance", "nan"], "not finite"),
        (&["plan", s, "--tolerance", "inf"], "not finite"),
        (&["plan", s, "--time-limit", "-1"], "must be positive"),
        (&["plan", s, "--tolerance", "0"], "must be positive"),
        (&["plan", s, "--threads", "0"], "at least 1"),
        (&["bench", s, "--trials", "0"], "at least 1"),
        (&["plan", s, "--goal", "0.7"], "is not X,Z"),
        (&["plan", s, "--goal", "0.7,abc"], "is not a number"),
        (&["plan", s, "--method", "magic"], "magic"),
        (&["plan", s, "--robust", "100"], "64"),
        (
            &["plan", s, "--robust", "4", "--robust-pass", "0"],
            "fraction",
        ),
    ];
    for (args, want) in cases {
        let (line, _) = run(args, 2);
        assert!(line.contains(want), "{args:?}: {line}");
    }
}

#[test]
fn mujoco_failures_are_reported_not_fatal() {
    let d = tempfile::tempdir().unwrap();
    // Data that cannot be allocated: MuJoCo's compiler already fails to make an mjData.
    let huge = pendulum_variant(
        d.path(),
        "huge.xml",
        &[(
            r#"<size nconmax="20" njmax="60"/>"#,
            r#"<size nconmax="20" njmax="60" nuserdata="2000000000"/>"#,
        )],
    );
    assert!(plan(&huge, &[], 2).contains("cannot allocate"));
    // A stack that overflows only in contact: every rollout traps MuJoCo's fatal error.
    let stack = pendulum_variant(
        d.path(),
        "stack.xml",
        &[(
            r#"<size nconmax="20" njmax="60"/>"#,
            r#"<size nconmax="20" njmax="60" nstack="70"/>"#,
        )],
    );
    let line = plan(&stack, &[], 1);
    assert!(
        line.contains("failed inside MuJoCo") && line.contains("Stack overflow"),
        "{line}"
    );
    // Contact so stiff it diverges: instability is the reason for "no plan".
    let stiff = pendulum_variant(
        d.path(),
        "stiff.xml",
        &[(
            r#"rgba="0.8 0.3 0.3 1"/>"#,
            r#"rgba="0.8 0.3 0.3 1" solref="-1e12 -1"/>"#,
        )],
    );
    let line = plan(&stiff, &[], 1);
    assert!(
        line.contains("diverged") && line.contains("unstable"),
        "{line}"
    );
}

#[test]
fn a_tiny_time_limit_on_a_hard_goal_stops_in_time_and_says_how_far_it_got() {
    let scene = repo("models/ur5_paper_shelf.xml");
    let t = Instant::now();
    let line = plan(&scene, &["--goal", "0.66,0.2", "--time-limit", "0.3"], 1);
    let took = t.elapsed();
    assert!(
        line.contains("time limit of 0.3 s reached after") && line.contains("rollouts"),
        "{line}"
    );
    // The precise overshoot is measured by hand (see the README); here only: no hang.
    assert!(took < Duration::from_secs(10), "{took:?}");
}

#[test]
fn an_unwritable_out_is_refused_before_planning() {
    let d = tempfile::tempdir().unwrap();
    let file = d.path().join("file");
    std::fs::write(&file, "").unwrap();
    let bad = file.join("out");
    let scene = repo("models/pendulum_shelf.xml");
    let assert = Command::cargo_bin("contact-rrt")
        .unwrap()
        .args([
            "plan",
            scene.to_str().unwrap(),
            "--out",
            bad.to_str().unwrap(),
        ])
        .assert();
    let o = assert.get_output();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("is not a directory") && o.stdout.is_empty(),
        "{err}"
    );
}

#[test]
fn a_failed_plan_writes_complete_files_marked_unsuccessful() {
    let (line, tmp) = run(
        &[
            "plan",
            repo("models/pendulum_shelf.xml").to_str().unwrap(),
            "--method",
            "baseline",
        ],
        1,
    );
    assert!(line.starts_with("no plan: "), "{line}");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(tmp.path().join("out/plan.json")).unwrap())
            .unwrap();
    assert_eq!(json["success"], false);
    assert!(json["failure"]
        .as_str()
        .unwrap()
        .contains("but the tip ended"));
    let mut names: Vec<_> = std::fs::read_dir(tmp.path().join("out"))
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    names.sort();
    assert_eq!(
        names,
        ["manifest.json", "plan.json", "plan.svg", "trajectory.csv"],
        "plan.json, trajectory.csv, plan.svg, their manifest and no temporaries"
    );
}
