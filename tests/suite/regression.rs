//! CI regression gate: a short bench through the real binary. RRT-underactuated must stay
//! at 10/10 verified plans and the baseline far below it. The table goes to the log.
use crate::common;
use assert_cmd::Command;
use std::io::Write;

fn bench(format_json: bool) -> std::process::Output {
    let mut cmd = Command::cargo_bin("contact-rrt").unwrap();
    cmd.args([
        "bench",
        "--trials",
        "10",
        "--method",
        "both",
        "--threads",
        "2",
    ])
    .arg(common::repo("models/pendulum_shelf.xml"));
    if format_json {
        cmd.arg("--json");
    }
    cmd.output().unwrap()
}

#[test]
fn short_bench_keeps_underactuated_at_10_of_10_and_the_baseline_far_below() {
    let out = bench(true);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let successes = |method: &str| {
        report["summary"]
            .as_array()
            .unwrap()
            .iter()
            .find(|s| s["method"] == method)
            .map(|s| s["successes"].as_u64().unwrap())
            .unwrap()
    };
    let (under, base) = (successes("underactuated"), successes("baseline"));
    assert_eq!(report["trials"].as_array().unwrap().len(), 20);

    // The Markdown table in the CI log (written past the test harness's capture).
    let table = bench(false);
    let mut err = std::io::stderr();
    writeln!(
        err,
        "\nregression bench (cargo test --release, 2 threads):\n{}",
        String::from_utf8_lossy(&table.stdout)
    )
    .unwrap();

    assert_eq!(under, 10, "RRT-underactuated dropped below 10/10");
    assert!(
        base <= 3,
        "the baseline is no longer far below RRT-underactuated: {base}/10"
    );
}
