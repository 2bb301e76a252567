//! `bench --compare BASELINE.json`, the regression gate, through the real binary on the
//! pendulum (2 trials): a run passes against its own baseline; synthetic regressions, made
//! by editing a copy of the baseline (never by timing anything), exit 3 naming the row;
//! a baseline that is not a bench.json, or of an incompatible version, and bad thresholds
//! exit 2 with one line.
use crate::common;
use assert_cmd::Command;
use common::repo;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;
use std::time::Duration;

/// The baseline: `bench --out` of `method` on the pendulum, 2 trials, made once.
fn baseline(method: &str) -> PathBuf {
    static DIRS: OnceLock<tempfile::TempDir> = OnceLock::new();
    let tmp = DIRS.get_or_init(|| tempfile::tempdir().unwrap());
    let out = tmp.path().join(method);
    static LOCK: std::sync::Mutex<()> = std::sync::Mutex::new(());
    let _g = LOCK.lock().unwrap();
    if !out.join("bench.json").exists() {
        let (code, _, err) = bench(method, &["--out", out.to_str().unwrap()]);
        assert_eq!(code, 0, "{err}");
    }
    out.join("bench.json")
}

/// Runs `bench` of `method` on the pendulum (2 trials, 1 thread) with `args`: (exit code,
/// stdout, stderr).
fn bench(method: &str, args: &[&str]) -> (i32, String, String) {
    let out = Command::cargo_bin("contact-rrt")
        .unwrap()
        .arg("bench")
        .arg(repo("models/pendulum_shelf.xml"))
        .args(["--trials", "2", "--threads", "1", "--method", method])
        .args(args)
        .timeout(Duration::from_secs(120))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert!(!err.contains("panicked"), "{err}");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).to_string(),
        err,
    )
}

/// A copy of `from` in `dir`, edited by `edit`.
fn edited(from: &Path, dir: &Path, edit: impl FnOnce(&mut Value)) -> PathBuf {
    let mut v: Value = serde_json::from_str(&std::fs::read_to_string(from).unwrap()).unwrap();
    edit(&mut v);
    let p = dir.join("baseline.json");
    std::fs::write(&p, serde_json::to_string_pretty(&v).unwrap()).unwrap();
    p
}

/// Bench compared with `base` (and `args`): exit code, stdout, stderr.
fn gate(method: &str, base: &Path, args: &[&str]) -> (i32, String, String) {
    let mut a = vec!["--compare", base.to_str().unwrap()];
    a.extend_from_slice(args);
    bench(method, &a)
}

/// One `error: ` line on stderr naming `what`, exit 2.
fn bad_input((code, _, err): (i32, String, String), what: &str) {
    assert_eq!(code, 2, "{err}");
    let lines: Vec<&str> = err.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 1, "{err:?}");
    assert!(lines[0].starts_with("error: "), "{err}");
    assert!(lines[0].contains(what), "`{what}` not in {err}");
}

#[test]
fn a_run_passes_against_its_own_baseline_and_writes_gate_files() {
    let base = baseline("underactuated");
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("new");
    let out_s = out.to_str().unwrap();
    // Plan times are noisy: a generous --max-slowdown; successes and tip errors are exact.
    for _ in 0..2 {
        let (code, stdout, err) = gate(
            "underactuated",
            &base,
            &["--max-slowdown", "100", "--out", out_s],
        );
        assert_eq!(code, 0, "{stdout}\n{err}");
        assert!(
            stdout.contains("| pendulum_shelf.xml | RRT-underactuated |"),
            "{stdout}"
        );
        assert!(stdout.contains("| ok |"), "{stdout}");
        assert!(
            stdout.contains("no regression: 1 row within the limits"),
            "{stdout}"
        );
    }
    let g: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("gate.json")).unwrap()).unwrap();
    assert_eq!(g["regression"], false);
    assert_eq!(g["rows"][0]["success_drop"], 0.0);
    assert_eq!(g["rows"][0]["tip_error_rise_m"], 0.0);
    assert!(std::fs::read_to_string(out.join("gate.md"))
        .unwrap()
        .contains("| pendulum_shelf.xml |"));
    // Attached to the bench set: its manifest owns them.
    let m: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("manifest.json")).unwrap()).unwrap();
    let attached: Vec<&str> = m["attached"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["name"].as_str().unwrap())
        .collect();
    assert_eq!(attached, ["gate.md", "gate.json"]);
    // --json keeps stdout the bench report; the table goes to stderr.
    let (code, stdout, err) = gate("underactuated", &base, &["--max-slowdown", "100", "--json"]);
    assert_eq!(code, 0, "{err}");
    serde_json::from_str::<Value>(&stdout).expect("stdout is the bench JSON");
    assert!(err.contains("no regression"), "{err}");
}

/// Exit 3, the offending row and threshold named on stderr's last line.
fn regression((code, stdout, err): (i32, String, String), what: &str) {
    assert_eq!(code, 3, "{stdout}\n{err}");
    let last = err.lines().last().unwrap_or("");
    assert!(
        last.starts_with("regression against the baseline: pendulum_shelf.xml "),
        "{err}"
    );
    assert!(last.contains(what), "`{what}` not in {last}");
    assert!(stdout.contains(&format!("REGRESSION ({what})")), "{stdout}");
}

#[test]
fn a_baseline_a_thousand_times_faster_is_a_slowdown() {
    let tmp = tempfile::tempdir().unwrap();
    // The summary and its trials edited alike: a baseline consistent with itself.
    let base = edited(&baseline("underactuated"), tmp.path(), |v| {
        let t = &mut v["summary"][0]["median_time_s"];
        *t = (t.as_f64().unwrap() / 1000.0).into();
        for t in v["trials"].as_array_mut().unwrap() {
            t["time_s"] = (t["time_s"].as_f64().unwrap() / 1000.0).into();
        }
    });
    regression(gate("underactuated", &base, &[]), "slowdown");
}

#[test]
fn lower_baseline_tip_errors_are_a_tip_error_rise() {
    let tmp = tempfile::tempdir().unwrap();
    let base = edited(&baseline("underactuated"), tmp.path(), |v| {
        for t in v["trials"].as_array_mut().unwrap() {
            t["tip_error_m"] = 0.0.into();
        }
    });
    let (code, stdout, err) = gate("underactuated", &base, &["--max-slowdown", "100"]);
    regression((code, stdout, err), "tip_error_rise");
    // A looser threshold lets it pass (the pendulum's tip error is about 0.0097 m).
    let (code, _, err) = gate(
        "underactuated",
        &base,
        &["--max-slowdown", "100", "--max-tip-error-rise", "0.05"],
    );
    assert_eq!(code, 0, "{err}");
}

#[test]
fn a_baseline_that_succeeded_where_the_run_fails_is_a_success_drop() {
    // RRT-baseline never lands on the pendulum: a baseline edited to 2/2 successes.
    let tmp = tempfile::tempdir().unwrap();
    let base = edited(&baseline("baseline"), tmp.path(), |v| {
        v["summary"][0]["successes"] = v["summary"][0]["total"].clone();
        for t in v["trials"].as_array_mut().unwrap() {
            t["success"] = true.into();
        }
    });
    let (code, stdout, err) = gate("baseline", &base, &["--max-slowdown", "100"]);
    regression((code, stdout.clone(), err), "success_drop");
    assert!(stdout.contains("| 100.0 **!** |"), "{stdout}");
}

#[test]
fn unmatched_rows_are_listed_and_pass_unless_asked() {
    let tmp = tempfile::tempdir().unwrap();
    let base = edited(&baseline("underactuated"), tmp.path(), |v| {
        let mut extra = v["summary"][0].clone();
        extra["method"] = "baseline".into();
        v["summary"].as_array_mut().unwrap().push(extra);
        let trials: Vec<Value> = v["trials"].as_array().unwrap().clone();
        for mut t in trials {
            t["method"] = "baseline".into();
            v["trials"].as_array_mut().unwrap().push(t);
        }
    });
    let (code, stdout, err) = gate("underactuated", &base, &["--max-slowdown", "100"]);
    assert_eq!(code, 0, "{err}");
    assert!(
        stdout.contains("Unmatched, in the baseline only: pendulum_shelf.xml RRT-baseline"),
        "{stdout}"
    );
    assert!(stdout.contains("do not fail the gate"), "{stdout}");
    let (code, _, err) = gate(
        "underactuated",
        &base,
        &["--max-slowdown", "100", "--fail-unmatched"],
    );
    assert_eq!(code, 3, "{err}");
    assert!(err.contains("1 unmatched row (--fail-unmatched)"), "{err}");
    // A baseline of other scenes compares nothing: bad input.
    let other = edited(&base, tmp.path(), |v| {
        v["scene"] = "models/other.xml".into()
    });
    bad_input(
        gate("underactuated", &other, &[]),
        "no scene and method of this run is in the baseline",
    );
}

#[test]
fn bad_baselines_and_thresholds_are_one_line_and_exit_2() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let base = baseline("underactuated");
    bad_input(
        gate("underactuated", &dir.join("none.json"), &[]),
        "cannot read",
    );
    let text = dir.join("text.json");
    std::fs::write(&text, "| method |").unwrap();
    bad_input(
        gate("underactuated", &text, &[]),
        "is not a bench.json (not JSON",
    );
    let manifest = base.with_file_name("manifest.json");
    bad_input(gate("underactuated", &manifest, &[]), "is not a bench.json");
    let old = edited(&base, dir, |v| {
        v.as_object_mut().unwrap().remove("trials");
    });
    bad_input(gate("underactuated", &old, &[]), "incompatible version");
    let old = edited(&base, dir, |v| {
        v["summary"][0]["median_time_s"] = "fast".into()
    });
    bad_input(gate("underactuated", &old, &[]), "incompatible version");
    // A summary its own trials contradict.
    let wrong = edited(&base, dir, |v| v["summary"][0]["successes"] = 0.into());
    bad_input(gate("underactuated", &wrong, &[]), "contradicts its trials");
    let base_s = base.to_str().unwrap();
    for (flag, value) in [
        ("--max-slowdown", "-1"),
        ("--max-success-drop", "nan"),
        ("--max-tip-error-rise", "inf"),
        ("--max-slowdown", "x"),
    ] {
        bad_input(
            bench("underactuated", &["--compare", base_s, flag, value]),
            flag,
        );
    }
    bad_input(
        bench("underactuated", &["--max-slowdown", "2"]),
        "--compare",
    );
}
