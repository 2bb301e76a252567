//! `plan --trace`: where a plan's time goes, as a Chrome trace in the plan's set, through
//! the real binary.
use crate::common;
use common::repo;
use std::collections::BTreeMap;
use std::process::Command;

fn bin() -> std::path::PathBuf {
    assert_cmd::cargo::cargo_bin("contact-rrt")
}

/// Each span name's count of begin events, and the names of the threads that ran one.
fn spans(trace: &serde_json::Value) -> (BTreeMap<String, usize>, Vec<String>) {
    let events = trace
        .as_array()
        .expect("a Chrome trace is an array of events");
    let mut counts = BTreeMap::new();
    let mut threads = Vec::new();
    for e in events {
        match e["ph"].as_str() {
            Some("B") => {
                *counts
                    .entry(e["name"].as_str().unwrap().to_string())
                    .or_default() += 1
            }
            Some("M") => threads.push(e["args"]["name"].as_str().unwrap().to_string()),
            _ => {}
        }
    }
    (counts, threads)
}

/// Fails the test with the command's stderr unless it exited 0.
fn succeeded(run: &std::process::Output) {
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
}

/// `plan` on the pendulum (seed 3, 2 threads) into `out`, traced or not.
fn plan_into(out: &std::path::Path, trace: bool) {
    let scene = repo("models/pendulum_shelf.xml");
    let mut cmd = Command::new(bin());
    cmd.args([
        "plan",
        scene.to_str().unwrap(),
        "--seed",
        "3",
        "--threads",
        "2",
    ])
    .arg("--out")
    .arg(out);
    if trace {
        cmd.arg("--trace");
    }
    let run = cmd.output().unwrap();
    succeeded(&run);
}

#[test]
fn a_traced_plan_records_its_phases_on_every_thread_and_plans_the_same() {
    let dir = tempfile::tempdir().unwrap();
    let (traced, plain) = (dir.path().join("traced"), dir.path().join("plain"));
    plan_into(&plain, false);
    // The worker runs a job unless the OS kept it off its core until the planner's thread
    // had taken them all (other tests share the cores): a few tries.
    let mut tries = 0;
    let counts = loop {
        tries += 1;
        plan_into(&traced, true);
        let trace: serde_json::Value =
            serde_json::from_slice(&std::fs::read(traced.join("trace.json")).unwrap()).unwrap();
        let (counts, threads) = spans(&trace);
        assert!(threads.iter().any(|t| t == "main"), "{threads:?}");
        if threads.iter().any(|t| t.starts_with("contact-rrt-")) {
            break counts;
        }
        assert!(
            tries < 5,
            "no worker ran a job in {tries} traced plans: {threads:?}"
        );
    };
    for name in [
        "plan",
        "batch",
        "map",
        "job",
        "rollout",
        "rrt",
        "verify: path and wait at p",
        "verify: contact phase and settle",
    ] {
        assert!(
            counts.get(name).is_some_and(|&n| n >= 1),
            "no `{name}` span: {counts:?}"
        );
    }
    assert_eq!(counts["plan"], 1);
    // The trace is one more file of the set; the plan is the untraced one's.
    let manifest = std::fs::read_to_string(traced.join("manifest.json")).unwrap();
    assert!(manifest.contains("\"trace.json\""), "{manifest}");
    assert_eq!(
        std::fs::read(traced.join("trajectory.csv")).unwrap(),
        std::fs::read(plain.join("trajectory.csv")).unwrap()
    );
    draws_as_a_timeline(&traced.join("trace.json"), &dir.path().join("timeline.svg"));
}

/// benches/python/timeline.py draws the trace with a lane per thread, and bounds the plan's
/// time on more threads no higher than on one (skipped without python3).
fn draws_as_a_timeline(trace: &std::path::Path, svg: &std::path::Path) {
    let script = repo("benches/python/timeline.py");
    let Ok(run) = Command::new("python3")
        .arg(&script)
        .arg(trace)
        .arg(svg)
        .output()
    else {
        return;
    };
    succeeded(&run);
    let drawn = std::fs::read_to_string(svg).unwrap();
    assert!(
        drawn.starts_with("<svg") && drawn.contains(">main</text>"),
        "{drawn}"
    );
    assert!(drawn.contains(">contact-rrt-0</text>"), "{drawn}");
    let run = Command::new("python3")
        .arg(&script)
        .arg("--predict")
        .arg(trace)
        .args(["1", "2", "8"])
        .output()
        .unwrap();
    succeeded(&run);
    let table = String::from_utf8(run.stdout).unwrap();
    let bound = |n: &str| -> f64 {
        let row = table
            .lines()
            .find(|l| l.starts_with(&format!("| {n} |")))
            .unwrap();
        row.split('|').nth(2).unwrap().trim().parse().unwrap()
    };
    assert!(
        bound("8") <= bound("2") && bound("2") <= bound("1"),
        "{table}"
    );
}

#[test]
fn trace_needs_an_output_directory() {
    let scene = repo("models/pendulum_shelf.xml");
    let run = Command::new(bin())
        .args(["plan", scene.to_str().unwrap(), "--trace"])
        .output()
        .unwrap();
    assert_eq!(run.status.code(), Some(2));
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(err.contains("--out"), "{err}");
}

#[test]
fn a_robust_plan_runs_its_nominal_way_to_p_beside_the_first_rollout_once() {
    let dir = tempfile::tempdir().unwrap();
    let scene = repo("models/pendulum_shelf.xml");
    let run = Command::new(bin())
        .args([
            "plan",
            scene.to_str().unwrap(),
            "--seed",
            "1003",
            "--robust",
            "4",
        ])
        .args(["--threads", "1", "--trace", "--out"])
        .arg(dir.path())
        .output()
        .unwrap();
    succeeded(&run);
    let trace: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("trace.json")).unwrap()).unwrap();
    let (counts, _) = spans(&trace);
    // Accepted at its first check: one way to p, run in the batch beside candidate 0, and
    // each member's way behind it in the check.
    assert_eq!(counts.get("beside"), Some(&1), "{counts:?}");
    assert_eq!(counts.get("verify: path"), Some(&1), "{counts:?}");
    assert_eq!(counts.get("verify: wait at p"), Some(&1), "{counts:?}");
    assert_eq!(
        counts.get("member: path and wait at p"),
        Some(&4),
        "{counts:?}"
    );
    assert_eq!(counts.get("member rollout"), None, "{counts:?}");
}
