//! "Nothing a user types hangs, crashes or destroys a file": the bounds on what a flag or a
//! scene may ask for, through the real binary. Each case once panicked (a time limit that
//! overflowed `Instant + Duration`), aborted (a reachability grid of 10^12 cells), or never
//! ended (a zero timestep, a FIFO as a file, a huge model under a short time limit, keys
//! every 10^-12 s); now each ends in time with one line and exit code 2 (or 1: the time
//! limit reached while loading is "no plan within the limits", as during planning).
use crate::common;
use assert_cmd::Command;
use clap::Parser;
use common::{pendulum_variant, repo, variant};
use contact_rrt::app::cli::common::Common;
use contact_rrt::planner::Method;
use proptest::prelude::*;
use std::path::Path;
use std::time::{Duration, Instant};

/// Runs the binary (killed after 60 s: a hang fails the test instead of blocking it) and
/// returns (exit code, stderr, how long it took).
fn run(args: &[&str]) -> (Option<i32>, String, Duration) {
    let t = Instant::now();
    let out = Command::new(env!("CARGO_BIN_EXE_contact-rrt"))
        .args(args)
        .timeout(Duration::from_secs(60))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    (out.status.code(), stderr, t.elapsed())
}

/// Runs `args`, which must exit with `code` and one line on stderr containing each of
/// `want`; returns the line.
fn expect(args: &[&str], code: i32, want: &[&str]) -> String {
    let (rc, stderr, took) = run(args);
    assert_eq!(rc, Some(code), "{args:?} ({took:?}): {stderr}");
    assert!(
        !stderr.contains("panicked") && !stderr.contains("Press Enter"),
        "{stderr}"
    );
    let lines: Vec<&str> = stderr.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 1, "{args:?}: {stderr:?}");
    for w in want {
        assert!(lines[0].contains(w), "{args:?}: `{w}` not in {}", lines[0]);
    }
    lines[0].to_string()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn time_limits_beyond_the_cap_are_refused_at_parse() {
    let scene = repo("models/pendulum_shelf.xml");
    for cmd in ["plan", "bench", "robustness"] {
        for v in ["1e19", "1e308", "1000001"] {
            let args = [cmd, s(&scene), "--time-limit", v];
            expect(&args, 2, &["--time-limit", "more than the 1000000 s"]);
        }
        for v in ["inf", "nan", "0", "-0"] {
            expect(&[cmd, s(&scene), "--time-limit", v], 2, &["--time-limit"]);
        }
    }
}

#[test]
fn trials_and_seeds_are_bounded() {
    let scene = repo("models/pendulum_shelf.xml");
    let huge = "18446744073709551615";
    expect(
        &["bench", s(&scene), "--trials", huge],
        2,
        &["--trials", "100000"],
    );
    expect(
        &["robustness", s(&scene), "--seeds", huge],
        2,
        &["--seeds", "100000"],
    );
}

/// The planning flags, on their own.
#[derive(Parser)]
struct Flags {
    #[command(flatten)]
    common: Common,
}

/// Numbers as a user may type them: any float or integer, and the edge cases by name.
fn number() -> impl Strategy<Value = String> {
    prop_oneof![
        any::<f64>().prop_map(|v| v.to_string()),
        any::<u64>().prop_map(|v| v.to_string()),
        any::<i64>().prop_map(|v| v.to_string()),
        (-400i32..400).prop_map(|e| format!("1e{e}")),
        prop::sample::select(vec![
            "nan",
            "NaN",
            "inf",
            "-inf",
            "-0",
            "0",
            "1e308",
            "-1e308",
            "1e19",
            "18446744073709551616",
            "99999999999999999999999",
            "",
        ])
        .prop_map(String::from),
    ]
}

/// Every numeric flag of `plan` (points as two numbers).
const NUMERIC: [&str; 11] = [
    "--seed",
    "--threads",
    "--tolerance",
    "--max-dwell",
    "--max-verifications",
    "--time-limit",
    "--robust",
    "--robust-pass",
    "--arrival-tolerance",
    "--goal",
    "--goal-base",
];

proptest! {
    /// Parsing any value of any numeric flag, and turning what parses into the planner's
    /// configuration, the scene overrides and the deadline, never panics.
    #[test]
    fn no_numeric_flag_value_panics(flag in 0..NUMERIC.len(), a in number(), b in number()) {
        let name = NUMERIC[flag];
        let value = if name.starts_with("--goal") { format!("{a},{b}") } else { a };
        let arg = format!("{name}={value}");
        if let Ok(f) = Flags::try_parse_from(["plan", arg.as_str()]) {
            let cfg = f.common.config(Method::Underactuated);
            let _ = f.common.overrides();
            let now = Instant::now();
            let deadline = f.common.deadline(now);
            prop_assert!(cfg.time_limit_s > 0.0 && cfg.time_limit_s <= 1e6);
            prop_assert!(deadline >= now);
        }
    }
}

#[test]
fn numeric_flag_values_through_the_binary_never_panic() {
    // A scene that fails right after the flags are checked: only parsing and validation run.
    let scene = repo("tests/fixtures/not_mjcf.xml");
    for flag in NUMERIC {
        for v in ["nan", "1e308", "-0", "18446744073709551616", "1e-320"] {
            let value = if flag.starts_with("--goal") {
                format!("{v},{v}")
            } else {
                v.to_string()
            };
            let arg = format!("{flag}={value}");
            let (rc, stderr, _) = run(&["plan", s(&scene), &arg]);
            assert!(matches!(rc, Some(0..=2)), "{arg}: {rc:?} {stderr}");
            assert!(!stderr.contains("panicked"), "{arg}: {stderr}");
        }
    }
}

#[test]
fn an_arm_whose_bounds_make_a_huge_reach_grid_is_refused_before_allocating() {
    let d = tempfile::tempdir().unwrap();
    let flat = variant(
        "models/ur5_paper_shelf.xml",
        d.path(),
        "wide.xml",
        &[(
            r#"data="0.1 0.25 0.85 0.75""#,
            r#"data="-1e4 -1e4 1e4 1e4""#,
        )],
    );
    let spatial = variant(
        "models/ur5_paper_shelf_3d.xml",
        d.path(),
        "wide3.xml",
        &[(
            r#"data="0.2 -0.3 0.25 0.74 0.3 0.5""#,
            r#"data="-5 -5 -5 5 5 5""#,
        )],
    );
    for scene in [flat, spatial] {
        let t = Instant::now();
        expect(
            &["plan", s(&scene)],
            2,
            &[
                "`crrt_bounds` spans",
                "reachability grid",
                "1000000 allowed",
            ],
        );
        assert!(t.elapsed() < Duration::from_secs(10), "{:?}", t.elapsed());
    }
}

#[test]
fn the_time_limit_covers_loading_the_scene() {
    // 30,000 named geoms keep MuJoCo's loader busy for seconds; the limit stops the wait.
    let d = tempfile::tempdir().unwrap();
    let geoms: String = (0..30_000)
        .map(|i| format!(r#"<geom name="g{i}" type="sphere" size="0.01" pos="3 3 {i}" contype="0" conaffinity="0"/>"#))
        .collect();
    let many = pendulum_variant(
        d.path(),
        "many.xml",
        &[("<worldbody>", &format!("<worldbody>{geoms}"))],
    );
    let t = Instant::now();
    let line = expect(
        &["plan", s(&many), "--time-limit", "0.3"],
        1,
        &[
            "time limit of 0.3 s reached while loading the scene",
            "many.xml",
        ],
    );
    assert!(t.elapsed() < Duration::from_secs(5), "{line}");
}

#[test]
fn a_timestep_that_cannot_be_simulated_is_refused_at_load() {
    let d = tempfile::tempdir().unwrap();
    for (name, dt) in [("zero.xml", "0"), ("neg.xml", "-0.001")] {
        let scene = pendulum_variant(
            d.path(),
            name,
            &[(r#"timestep="0.005""#, &format!(r#"timestep="{dt}""#))],
        );
        expect(&["plan", s(&scene)], 2, &["<option timestep>", "positive"]);
    }
    // Positive but so small that the wait for rest at load would take billions of steps.
    let tiny = pendulum_variant(
        d.path(),
        "tiny.xml",
        &[(r#"timestep="0.005""#, r#"timestep="1e-9""#)],
    );
    let t = Instant::now();
    expect(
        &["plan", s(&tiny)],
        2,
        &[
            "<option timestep> 0.000000001 s is too small",
            "2000000 allowed",
        ],
    );
    assert!(t.elapsed() < Duration::from_secs(5));
    // A huge dwell limit is cut to the steps allowed, not refused: the part rests at once.
    let scene = repo("models/pendulum_shelf.xml");
    let (rc, stderr, _) = run(&[
        "plan",
        s(&scene),
        "--max-dwell",
        "1e300",
        "--time-limit",
        "5",
    ]);
    assert_eq!(rc, Some(0), "{stderr}");
}

#[cfg(unix)]
fn mkfifo(p: &Path) {
    let ok = std::process::Command::new("mkfifo")
        .arg(p)
        .status()
        .unwrap();
    assert!(ok.success(), "mkfifo {}", p.display());
}

#[cfg(unix)]
#[test]
fn a_fifo_as_the_scene_an_include_or_a_mesh_is_refused_not_opened() {
    let d = tempfile::tempdir().unwrap();
    let fifo = d.path().join("scene.xml");
    mkfifo(&fifo);
    expect(
        &["plan", s(&fifo)],
        2,
        &["scene.xml", "FIFO", "not a regular file"],
    );

    mkfifo(&d.path().join("part.xml"));
    let include = pendulum_variant(
        d.path(),
        "include.xml",
        &[("<worldbody>", r#"<worldbody><include file="part.xml"/>"#)],
    );
    expect(
        &["plan", s(&include)],
        2,
        &[r#"include file="part.xml""#, "FIFO"],
    );

    std::fs::create_dir(d.path().join("meshes")).unwrap();
    mkfifo(&d.path().join("meshes/wedge.stl"));
    let mesh = pendulum_variant(
        d.path(),
        "mesh.xml",
        &[
            (
                r#"<compiler angle="radian""#,
                r#"<compiler meshdir="meshes" angle="radian""#,
            ),
            (
                "<worldbody>",
                r#"<asset><mesh name="w" file="wedge.stl"/></asset><worldbody>"#,
            ),
        ],
    );
    expect(
        &["plan", s(&mesh)],
        2,
        &[r#"mesh file="wedge.stl""#, "wedge.stl", "FIFO"],
    );
    // A missing include is still MuJoCo's own error.
    let missing = pendulum_variant(
        d.path(),
        "missing.xml",
        &[("<worldbody>", r#"<worldbody><include file="nowhere.xml"/>"#)],
    );
    expect(&["plan", s(&missing)], 2, &["nowhere.xml"]);
}

#[test]
fn keys_closer_than_a_timestep_are_refused() {
    let d = tempfile::tempdir().unwrap();
    let plan_dir = d.path().join("plan");
    let scene = repo("models/pendulum_shelf.xml");
    let (rc, stderr, _) = run(&["plan", s(&scene), "--out", s(&plan_dir)]);
    assert_eq!(rc, Some(0), "{stderr}");
    let (out, qpos) = (d.path().join("k.xml"), d.path().join("q.csv"));
    let base = [
        "keyframes",
        s(&scene),
        s(&plan_dir),
        "--out",
        s(&out),
        "--qpos",
        s(&qpos),
    ];
    let mut args = base.to_vec();
    args.extend(["--every", "1e-12"]);
    expect(&args, 2, &["--every", "<option timestep>"]);
    assert!(!out.exists() && !qpos.exists());
    let mut args = base.to_vec();
    args.extend(["--every", "0.005"]);
    let (rc, stderr, _) = run(&args);
    assert_eq!(rc, Some(0), "{stderr}");
}
