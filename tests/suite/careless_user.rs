//! The careless user's battery (issue 36), through the real binary and the library: inputs
//! that carry an output's name, `--force` on them, seeds at the end of u64, baselines and
//! shards that say nothing or contradict themselves, cancel flags, and what the plan
//! summary tells a newcomer. Each case failed before the fix it guards. The Python half is
//! `python/tests/test_careless.py`. The start states of `plan --start`, `--start-key` and
//! `--from --at` (bad states, a start file named as an output) are in `start_state.rs`
//! and `python/tests/test_start.py`.
use crate::common;
use assert_cmd::Command;
use common::{pendulum, repo};
use contact_rrt::app::{bench, heldout};
use contact_rrt::planner::{Method, PlanConfig};
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

/// `contact-rrt args...`: exit code, stdout, stderr.
fn run(args: &[&str]) -> (i32, String, String) {
    let out = Command::cargo_bin("contact-rrt")
        .unwrap()
        .args(args)
        .timeout(Duration::from_secs(300))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert!(
        !err.contains("panicked") && !err.contains("Press Enter"),
        "{args:?}: {err}"
    );
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).to_string(),
        err,
    )
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Exit 2, one `error:` line naming `what`.
fn refused((code, out, err): (i32, String, String), what: &str) {
    assert_eq!(code, 2, "{out}\n{err}");
    let lines: Vec<&str> = err.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 1, "{err}");
    assert!(lines[0].starts_with("error: "), "{err}");
    assert!(lines[0].contains(what), "`{what}` not in {err}");
}

#[test]
fn a_scene_named_like_an_output_is_never_written_over_even_with_force() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("out");
    std::fs::create_dir(&dir).unwrap();
    let xml = std::fs::read(repo("models/pendulum_shelf.xml")).unwrap();
    // The scene under each name the plan and bench sets write.
    for (command, name) in [
        ("plan", "plan.json"),
        ("plan", "trajectory.csv"),
        ("plan", "plan.svg"),
        ("bench", "bench.json"),
        ("bench", "table.md"),
    ] {
        let scene = dir.join(name);
        std::fs::write(&scene, &xml).unwrap();
        let mut args = vec![command, s(&scene), "--out", s(&dir), "--force"];
        if command == "bench" {
            args.extend(["--trials", "1", "--method", "underactuated"]);
        }
        refused(run(&args), "is an input of");
        assert_eq!(std::fs::read(&scene).unwrap(), xml, "{name} was changed");
        std::fs::remove_file(&scene).unwrap();
    }
}

#[test]
fn a_file_the_scene_includes_is_never_written_over() {
    // The scene's body in an include named plan.svg: refused when the set is published,
    // after planning (the include is found by loading the scene), with --force too.
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("out");
    std::fs::create_dir(&dir).unwrap();
    let xml = std::fs::read_to_string(repo("models/pendulum_shelf.xml")).unwrap();
    let (head, rest) = xml.split_once("<worldbody>").unwrap();
    let (body, tail) = rest.split_once("</worldbody>").unwrap();
    let part = format!("<mujoco><worldbody>{body}</worldbody></mujoco>\n");
    std::fs::write(dir.join("plan.svg"), &part).unwrap();
    let scene = tmp.path().join("scene.xml");
    std::fs::write(
        &scene,
        format!("{head}<include file=\"out/plan.svg\"/>{tail}"),
    )
    .unwrap();
    refused(
        run(&["plan", s(&scene), "--out", s(&dir), "--force"]),
        "is an input of `plan`",
    );
    assert_eq!(std::fs::read_to_string(dir.join("plan.svg")).unwrap(), part);
}

#[test]
fn the_compare_baseline_is_an_input_of_bench() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("base");
    let scene = repo("models/pendulum_shelf.xml");
    let base = ["bench", s(&scene), "--trials", "1", "--threads", "1"];
    let (code, _, err) =
        run(&[&base[..], &["--method", "underactuated", "--out", s(&dir)]].concat());
    assert_eq!(code, 0, "{err}");
    let baseline = dir.join("bench.json");
    let before = std::fs::read(&baseline).unwrap();
    let args = [
        &base[..],
        &["--method", "underactuated", "--out", s(&dir), "--force"],
        &["--compare", s(&baseline), "--max-slowdown", "100"],
    ]
    .concat();
    refused(run(&args), "is an input of `bench`");
    assert_eq!(std::fs::read(&baseline).unwrap(), before);
}

#[test]
fn seeds_past_u64_are_refused_not_wrapped() {
    let scene = repo("models/pendulum_shelf.xml");
    let max = u64::MAX.to_string();
    refused(
        run(&["bench", s(&scene), "--seed", &max, "--trials", "2"]),
        "--seed 18446744073709551615 with --trials 2 runs past the largest seed",
    );
    refused(
        run(&["robustness", s(&scene), "--seed", &max, "--seeds", "3"]),
        "with --seeds 3 runs past the largest seed",
    );
    // The last seed itself is a seed: one trial of it runs.
    let (code, out, err) = run(&[
        "bench",
        s(&scene),
        "--seed",
        &max,
        "--trials",
        "1",
        "--method",
        "baseline",
        "--threads",
        "1",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("1 trial per method and scene, seed 18446744073709551615, 1 thread"),
        "{out}"
    );
}

#[test]
fn an_empty_shard_prints_no_nan_and_is_no_baseline() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("empty");
    let scene = repo("models/pendulum_shelf.xml");
    // 2 trials in 3 shards: shard 2 holds none.
    let (code, out, err) = run(&[
        "bench",
        s(&scene),
        "--trials",
        "2",
        "--shard",
        "2/3",
        "--threads",
        "1",
        "--out",
        s(&dir),
    ]);
    assert_eq!(code, 0, "{err}");
    for bad in ["NaN", "-0.0", "inf"] {
        assert!(!out.contains(bad), "`{bad}` in {out}");
        let table = std::fs::read_to_string(dir.join("table.md")).unwrap();
        assert!(!table.contains(bad), "`{bad}` in table.md");
    }
    assert!(out.contains("the 0 of index i"), "{out}");
    // Its bench.json is this version's: not "incompatible", but empty.
    refused(
        run(&[
            "bench",
            s(&scene),
            "--trials",
            "1",
            "--compare",
            s(&dir.join("bench.json")),
        ]),
        "holds no trials",
    );
}

/// An edit of a bench.json.
type Edit = fn(&mut serde_json::Value);

#[test]
fn a_baseline_that_contradicts_its_trials_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("base");
    let scene = repo("models/pendulum_shelf.xml");
    let (code, _, err) = run(&[
        "bench",
        s(&scene),
        "--trials",
        "2",
        "--threads",
        "1",
        "--method",
        "underactuated",
        "--out",
        s(&dir),
    ]);
    assert_eq!(code, 0, "{err}");
    let text = std::fs::read_to_string(dir.join("bench.json")).unwrap();
    let good: serde_json::Value = serde_json::from_str(&text).unwrap();
    let edits: [(&str, Edit); 3] = [
        ("0 of 2 successes, but the trials hold 2 of 2", |v| {
            v["summary"][0]["successes"] = 0.into()
        }),
        ("2 of 3 successes, but the trials hold 2 of 2", |v| {
            v["summary"][0]["total"] = 3.into()
        }),
        ("a median plan time of 1000 s", |v| {
            v["summary"][0]["median_time_s"] = 1000.0.into()
        }),
    ];
    for (what, edit) in edits {
        let mut v = good.clone();
        edit(&mut v);
        let p = tmp.path().join("edited.json");
        std::fs::write(&p, serde_json::to_string(&v).unwrap()).unwrap();
        refused(
            run(&["bench", s(&scene), "--trials", "1", "--compare", s(&p)]),
            what,
        );
    }
}

#[test]
fn a_cancel_flag_stops_bench_and_robustness_between_items() {
    static FLAG: AtomicBool = AtomicBool::new(false);
    let scene = pendulum();
    let cfg = PlanConfig {
        threads: 1,
        cancel: Some(&FLAG),
        ..PlanConfig::default()
    };
    let methods = [Method::Baseline, Method::Underactuated];
    // Set by the first trial's progress: no later trial, of any method, starts.
    FLAG.store(false, Ordering::Relaxed);
    let r = bench::run(&scene, &methods, &[0, 1, 2, 3], &cfg, || {
        FLAG.store(true, Ordering::Relaxed)
    })
    .unwrap();
    assert_eq!(r.trials.len(), 1);
    // Set before: nothing runs.
    let r = bench::run(&scene, &methods, &[0, 1], &cfg, || {}).unwrap();
    assert!(r.trials.is_empty());
    let modes = heldout::run(&scene, &cfg, &[0, 1, 2], 2, None, || {}).unwrap();
    assert!(modes.iter().all(|m| m.plans.is_empty()), "{modes:?}");
    // Set after the first seed: the other seeds are not planned.
    FLAG.store(false, Ordering::Relaxed);
    let modes = heldout::run(&scene, &cfg, &[0, 1, 2], 2, None, || {
        FLAG.store(true, Ordering::Relaxed)
    })
    .unwrap();
    assert!(modes.iter().all(|m| m.plans.len() == 1), "{modes:?}");
    FLAG.store(false, Ordering::Relaxed);
}

#[test]
fn the_plan_summary_says_where_the_files_went_and_counts_in_words() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("out");
    let scene = repo("models/pendulum_shelf.xml");
    let (code, out, err) = run(&["plan", s(&scene), "--out", s(&dir), "--threads", "2"]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains(&format!(
            "wrote plan.json, trajectory.csv, plan.svg, manifest.json into {}",
            dir.display()
        )),
        "{out}"
    );
    for bad in [
        "1 rollouts",
        "1 batches",
        "simulation(s)",
        "1 threads",
        "verify 0.0",
    ] {
        assert!(!out.contains(bad), "`{bad}` in {out}");
    }
    // The whole-plan simulation is timed whole, wherever it ran.
    let line = out.lines().find(|l| l.trim().starts_with("time ")).unwrap();
    let sim: f64 = line
        .split("whole-plan simulation ")
        .nth(1)
        .and_then(|t| t.split([' ', ',']).next())
        .and_then(|t| t.parse().ok())
        .unwrap_or_else(|| panic!("no simulation time in {line}"));
    assert!(sim > 0.0, "{line}");
}
