//! `--out` files through the real binary: runs racing into one directory, and runs killed
//! while writing, never leave a mixed set, a partial file under a final name, or a
//! temporary behind (see `contact_rrt::app::publish`).
use crate::common;
use common::repo;
use contact_rrt::app::publish::{self, fnv1a64};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

fn bin() -> PathBuf {
    assert_cmd::cargo::cargo_bin("contact-rrt")
}

fn spawn(args: &[&str], out: &Path) -> Child {
    Command::new(bin())
        .args(args)
        .arg("--out")
        .arg(out)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

fn spawn_plan(seed: u64, out: &Path) -> Child {
    let scene = repo("models/pendulum_shelf.xml");
    let seed = seed.to_string();
    spawn(
        &[
            "plan",
            scene.to_str().unwrap(),
            "--seed",
            &seed,
            "--threads",
            "1",
        ],
        out,
    )
}

fn names(dir: &Path) -> BTreeSet<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect()
}

fn set_of(names: &[&str]) -> BTreeSet<String> {
    names.iter().map(|s| s.to_string()).collect()
}

/// plan.json, trajectory.csv and plan.svg (in the manifest's order) are from one run;
/// returns its seed.
fn one_plan_run(contents: &[Vec<u8>]) -> u64 {
    let json: serde_json::Value = serde_json::from_slice(&contents[0]).unwrap();
    let csv = std::str::from_utf8(&contents[1]).unwrap();
    let svg = std::str::from_utf8(&contents[2]).unwrap();
    let seed = json["seed"].as_u64().unwrap();
    assert_eq!(
        csv.lines().count() - 1,
        json["sim_steps"].as_u64().unwrap() as usize,
        "trajectory.csv is not from the run of plan.json (seed {seed})"
    );
    assert!(
        svg.contains(&format!("(seed {seed})")),
        "plan.svg is not from seed {seed}"
    );
    seed
}

/// Checks the manifest against the files on disk by hand, then the plan set; returns the seed.
fn check_plan_dir(dir: &Path) -> u64 {
    assert_eq!(
        names(dir),
        set_of(&["manifest.json", "plan.json", "plan.svg", "trajectory.csv"]),
        "exactly one set and no temporaries"
    );
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("manifest.json")).unwrap()).unwrap();
    let files = m["files"].as_array().unwrap();
    let listed: Vec<&str> = files.iter().map(|f| f["name"].as_str().unwrap()).collect();
    assert_eq!(listed, ["plan.json", "trajectory.csv", "plan.svg"]);
    let mut contents = Vec::new();
    for f in files {
        let bytes = std::fs::read(dir.join(f["name"].as_str().unwrap())).unwrap();
        assert_eq!(f["bytes"].as_u64().unwrap(), bytes.len() as u64, "{f}");
        assert_eq!(
            f["fnv1a64"].as_str().unwrap(),
            format!("{:016x}", fnv1a64(&bytes)),
            "{f}"
        );
        contents.push(bytes);
    }
    one_plan_run(&contents)
}

#[test]
fn four_plans_racing_into_one_out_leave_the_set_of_one_run() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let done = AtomicBool::new(false);
    std::thread::scope(|sc| {
        // A reader following the documented rule (shared lock, manifest) while runs write.
        let reader = sc.spawn(|| {
            let mut seen = 0;
            while !done.load(Ordering::Relaxed) {
                if out.is_dir() {
                    if let Some((_, contents)) = publish::read_set(&out).unwrap() {
                        one_plan_run(&contents);
                        seen += 1;
                    }
                }
                std::thread::sleep(Duration::from_millis(1));
            }
            seen
        });
        // Stops the reader even if an assertion below fails (else the scope would hang).
        struct Stop<'a>(&'a AtomicBool);
        impl Drop for Stop<'_> {
            fn drop(&mut self) {
                self.0.store(true, Ordering::Relaxed);
            }
        }
        let stop = Stop(&done);
        let mut winners = BTreeSet::new();
        for round in 0..8 {
            let children: Vec<Child> = (0..4).map(|k| spawn_plan(k, &out)).collect();
            for (k, c) in children.into_iter().enumerate() {
                let o = c.wait_with_output().unwrap();
                assert_eq!(
                    o.status.code(),
                    Some(0),
                    "round {round}, seed {k}: {}",
                    String::from_utf8_lossy(&o.stderr)
                );
            }
            let seed = check_plan_dir(&out);
            assert!(seed < 4);
            winners.insert(seed);
        }
        drop(stop);
        let seen = reader.join().unwrap();
        println!("sets from seeds {winners:?}; the reader checked {seen} sets mid-race");
    });
}

#[test]
fn runs_killed_while_writing_leave_whole_files_and_the_next_run_a_clean_set() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    // The trajectory length of each seed's plan, from runs of their own.
    let lengths: Vec<u64> = (0..4)
        .map(|k| {
            let d = tmp.path().join(format!("ref{k}"));
            assert!(spawn_plan(k, &d).wait().unwrap().success());
            let json: serde_json::Value =
                serde_json::from_str(&std::fs::read_to_string(d.join("plan.json")).unwrap())
                    .unwrap();
            json["sim_steps"].as_u64().unwrap()
        })
        .collect();
    assert!(spawn_plan(0, &out).wait().unwrap().success());
    assert_eq!(check_plan_dir(&out), 0);
    let mut killed = 0;
    for i in 0..16u64 {
        let mut c = spawn_plan(1 + i % 3, &out);
        std::thread::sleep(Duration::from_millis(4 * i));
        if c.try_wait().unwrap().is_none() {
            c.kill().unwrap(); // SIGKILL
            killed += 1;
        }
        let _ = c.wait();
        // Whatever sits under a final name is a whole file of some run.
        if let Ok(text) = std::fs::read_to_string(out.join("plan.json")) {
            let json: serde_json::Value = serde_json::from_str(&text).unwrap();
            assert!(json["sim_steps"].as_u64().unwrap() > 0);
        }
        if let Ok(csv) = std::fs::read_to_string(out.join("trajectory.csv")) {
            assert!(csv.ends_with('\n'));
            let rows = csv.lines().count() as u64 - 1;
            assert!(lengths.contains(&rows), "{rows} rows: no seed's plan");
        }
        if let Ok(svg) = std::fs::read_to_string(out.join("plan.svg")) {
            assert!(svg.trim_end().ends_with("</svg>"), "a partial plan.svg");
        }
        // The manifest, when present, names a complete set.
        if let Some((_, contents)) = publish::read_set(&out).unwrap() {
            one_plan_run(&contents);
        }
    }
    println!("{killed} of 16 runs killed");
    // The next run publishes a clean set and removes what killed runs left in staging.
    let o = spawn_plan(3, &out).wait_with_output().unwrap();
    assert!(o.status.success());
    assert_eq!(check_plan_dir(&out), 3);
}

#[test]
fn benches_racing_into_one_out_leave_the_set_of_one_run() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let scene = repo("models/pendulum_shelf.xml");
    for _ in 0..3 {
        let children: Vec<Child> = [10, 20, 30]
            .iter()
            .map(|s: &u64| {
                let seed = s.to_string();
                let args = [
                    "bench",
                    scene.to_str().unwrap(),
                    "--trials",
                    "1",
                    "--threads",
                    "1",
                    "--seed",
                    &seed,
                ];
                spawn(&args, &out)
            })
            .collect();
        for c in children {
            assert!(c.wait_with_output().unwrap().status.success());
        }
        assert_eq!(
            names(&out),
            set_of(&["bench.json", "manifest.json", "plan_time.svg", "table.md"])
        );
        let (m, contents) = publish::read_set(&out).unwrap().unwrap();
        let listed: Vec<&str> = m.files.iter().map(|f| f.name.as_str()).collect();
        assert_eq!(listed, ["table.md", "bench.json", "plan_time.svg"]);
        let table = std::str::from_utf8(&contents[0]).unwrap();
        let json: serde_json::Value = serde_json::from_slice(&contents[1]).unwrap();
        let seed = json["trials"][0]["seed"].as_u64().unwrap();
        assert!(
            table.contains(&format!("seed {seed}, ")),
            "table.md and bench.json of different runs (bench.json seed {seed})"
        );
    }
}

#[test]
fn a_huge_thread_count_plans_the_same_plan_on_at_most_64_workers() {
    let plan = |threads: &str| {
        let out = std::process::Command::new(bin())
            .args([
                "plan",
                "models/pendulum_shelf.xml",
                "--seed",
                "2",
                "--json",
                "--threads",
                threads,
            ])
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let mut v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        v.as_object_mut().unwrap().remove("timings");
        v.as_object_mut().unwrap().remove("threads");
        v
    };
    assert_eq!(plan("100000"), plan("1"));
}
