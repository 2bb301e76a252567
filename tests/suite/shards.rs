//! Job arrays through the real binary: `bench --shard I/N` and `robustness --shard I/N`
//! run slices of the seeds, and `merge` of all the shards' `--out` sets gives what the
//! unsharded run gives (timings apart); shards that do not make one run are refused.
use crate::common;
use common::repo;
use contact_rrt::app::publish;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bin() -> PathBuf {
    assert_cmd::cargo::cargo_bin("contact-rrt")
}

fn run(args: &[&str]) -> Output {
    Command::new(bin()).args(args).output().unwrap()
}

/// Runs `args` and checks it exits 0.
fn ok(args: &[&str]) {
    let o = run(args);
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// Runs `args`, checks it exits 2 with one line of stderr containing `needle`.
fn refused(args: &[&str], needle: &str) {
    let o = run(args);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(err.contains(needle), "{args:?}: {err:?} lacks {needle:?}");
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// The JSON of `dir`'s set file `name`, timing fields removed.
fn untimed(dir: &Path, name: &str) -> Value {
    let (manifest, contents) = publish::read_set(dir).unwrap().expect("a complete set");
    let i = manifest.files.iter().position(|f| f.name == name).unwrap();
    let mut v: Value = serde_json::from_slice(&contents[i]).unwrap();
    strip(&mut v);
    v
}

fn strip(v: &mut Value) {
    const TIMED: [&str; 7] = [
        "time_s",
        "timings",
        "mean_time_s",
        "median_time_s",
        "p90_time_s",
        "median_phase_s",
        "rollout_steps_per_s",
    ];
    match v {
        Value::Object(m) => {
            m.retain(|k, _| !TIMED.contains(&k.as_str()));
            m.values_mut().for_each(strip);
        }
        Value::Array(a) => a.iter_mut().for_each(strip),
        _ => {}
    }
}

/// The names of `dir`'s set and its command.
fn set_names(dir: &Path) -> (String, Vec<String>) {
    let (m, _) = publish::read_set(dir).unwrap().unwrap();
    (m.command, m.files.into_iter().map(|f| f.name).collect())
}

const BENCH: [&str; 8] = [
    "--trials",
    "3",
    "--method",
    "underactuated",
    "--threads",
    "1",
    "--time-limit",
    "20",
];

#[test]
fn three_bench_shards_merged_are_the_unsharded_run() {
    let t = tempfile::tempdir().unwrap();
    let scene = repo("models/pendulum_shelf.xml");
    let full = t.path().join("full");
    let mut args = vec!["bench", s(&scene)];
    args.extend(BENCH);
    ok(&[&args[..], &["--out", s(&full)]].concat());
    let shards: Vec<PathBuf> = (0..3).map(|i| t.path().join(format!("s{i}"))).collect();
    for (i, dir) in shards.iter().enumerate() {
        let shard = format!("{i}/3");
        ok(&[&args[..], &["--shard", &shard, "--out", s(dir)]].concat());
        let json = untimed(dir, "bench.json");
        assert_eq!(json["shard"]["index"], i);
        assert_eq!(json["trials"].as_array().unwrap().len(), 1);
        assert_eq!(json["trials"][0]["seed"], i);
    }
    // Any order of the shards; the set is bench's.
    let merged = t.path().join("merged");
    ok(&[
        "merge",
        s(&shards[2]),
        s(&shards[0]),
        s(&shards[1]),
        "--out",
        s(&merged),
    ]);
    assert_eq!(set_names(&merged), set_names(&full));
    let (a, b) = (untimed(&full, "bench.json"), untimed(&merged, "bench.json"));
    assert!(b.get("shard").is_none());
    assert_eq!(a, b);
    let trials = a["trials"].as_array().unwrap();
    assert_eq!(trials.len(), 3);
    assert!(trials[0]["rollout_steps"].as_u64().unwrap() > 0);

    // A missing shard, a shard twice, an unsharded set, another run, --out an input.
    refused(
        &["merge", s(&shards[0]), s(&shards[1])],
        "missing shard 2/3",
    );
    refused(
        &["merge", s(&shards[0]), s(&shards[1]), s(&shards[1])],
        "shard 1/3 is given twice",
    );
    refused(
        &["merge", s(&shards[0]), s(&shards[1]), s(&full)],
        "not a shard's set",
    );
    let other = t.path().join("other");
    let mut four = args.clone();
    four[3] = "4";
    ok(&[&four[..], &["--shard", "2/3", "--out", s(&other)]].concat());
    refused(
        &["merge", s(&shards[0]), s(&shards[1]), s(&other)],
        "another run",
    );
    refused(
        &[
            "merge",
            s(&shards[0]),
            s(&shards[1]),
            s(&shards[2]),
            "--out",
            s(&shards[1]),
        ],
        "one of the shards",
    );
    refused(&["merge", s(&t.path().join("none"))], "not a directory");
    std::fs::create_dir(t.path().join("empty")).unwrap();
    refused(
        &["merge", s(&t.path().join("empty"))],
        "no complete output set",
    );
}

#[test]
fn robustness_shards_merged_are_the_unsharded_run() {
    let t = tempfile::tempdir().unwrap();
    let scene = repo("models/pendulum_shelf.xml");
    let args = [
        "robustness",
        s(&scene),
        "--seeds",
        "3",
        "--robust",
        "2",
        "--threads",
        "1",
        "--time-limit",
        "20",
    ];
    let full = t.path().join("full");
    ok(&[&args[..], &["--out", s(&full)]].concat());
    let shards: Vec<PathBuf> = (0..2).map(|i| t.path().join(format!("s{i}"))).collect();
    for (i, dir) in shards.iter().enumerate() {
        let shard = format!("{i}/2");
        ok(&[&args[..], &["--shard", &shard, "--out", s(dir)]].concat());
    }
    let merged = t.path().join("merged");
    ok(&["merge", s(&shards[1]), s(&shards[0]), "--out", s(&merged)]);
    assert_eq!(set_names(&merged), set_names(&full));
    let (a, b) = (
        untimed(&full, "robustness.json"),
        untimed(&merged, "robustness.json"),
    );
    assert_eq!(a, b);
    assert_eq!(a[1]["plans"].as_array().unwrap().len(), 3);
}

#[test]
fn bad_shards_are_one_line_and_exit_2() {
    let scene = repo("models/pendulum_shelf.xml");
    for bad in ["3/3", "0/0", "1", "-1/2", "a/3", "1/2/3"] {
        refused(&["bench", s(&scene), "--shard", bad], "--shard");
        refused(&["robustness", s(&scene), "--shard", bad], "--shard");
    }
}
