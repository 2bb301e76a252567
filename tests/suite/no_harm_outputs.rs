//! The product writes over only what it wrote (docs/outputs.md, "What a command may
//! replace"), through the real binary: another command's set is refused, a new set
//! removes its predecessor's files, the staging cleanup keeps user directories, foreign
//! files need `--force`, suite labels are distinct, the lock wait and `plan --video` are
//! bounded, and a dangling `--out` is named.
use crate::common;
use common::repo;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

fn bin() -> PathBuf {
    PathBuf::from(env!("CARGO_BIN_EXE_contact-rrt"))
}

fn scene() -> String {
    repo("models/pendulum_shelf.xml")
        .to_str()
        .unwrap()
        .to_string()
}

fn run(args: &[&str]) -> Output {
    Command::new(bin())
        .args(args)
        .env("CONTACT_RRT_LOCK_WAIT_S", "0.5")
        .output()
        .unwrap()
}

/// Runs and checks the exit code; for 2, one `error: ` line on stderr, returned.
fn expect(args: &[&str], code: i32) -> String {
    let o = run(args);
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    assert_eq!(o.status.code(), Some(code), "{args:?}: {err}");
    assert!(!err.contains("panicked"), "{err}");
    if code == 2 {
        assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
        assert!(err.starts_with("error: "), "{err}");
    }
    err
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn plan_into(dir: &Path, extra: &[&str]) {
    let sc = scene();
    let mut a = vec!["plan", &sc, "--out", s(dir)];
    a.extend_from_slice(extra);
    expect(&a, 0);
}

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

fn manifest(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("manifest.json")).unwrap()).unwrap()
}

const SMALL: [&str; 4] = ["--size", "96x72", "--fps", "2"];

#[test]
fn another_commands_set_is_refused_and_the_plan_stays_readable() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path().join("p");
    plan_into(&p, &[]);
    assert_eq!(manifest(&p)["command"], "plan");
    let before = names(&p);
    let sc = scene();
    let mut render = vec!["render", &sc, s(&p), "--out", s(&p)];
    render.extend(SMALL);
    for args in [
        render.clone(),
        vec!["bench", &sc, "--trials", "1", "--method", "underactuated"]
            .into_iter()
            .chain(["--out", s(&p)])
            .collect(),
    ] {
        let e = expect(&args, 2);
        // render reads the plan from that directory: it is refused as an input, before
        // any set is looked at (no --force writes there); bench as another's set.
        let as_input = args[0] == "render" && e.contains("an input of this command");
        assert!(
            as_input || (e.contains(s(&p)) && e.contains("`plan`") && e.contains("--force")),
            "{e}"
        );
        assert_eq!(names(&p), before, "{args:?} changed the plan directory");
    }
    // A manifest of an older version (no "command") holding plan.json is a plan's.
    let mut m = manifest(&p);
    m.as_object_mut().unwrap().remove("command");
    std::fs::write(p.join("manifest.json"), m.to_string()).unwrap();
    let mut bench: Vec<&str> = vec!["bench", &sc, "--trials", "1", "--method", "underactuated"];
    bench.extend(["--out", s(&p)]);
    assert!(expect(&bench, 2).contains("`plan`"));
    let k = tmp.path().join("k.xml");
    expect(
        &[
            "keyframes",
            &sc,
            s(&p),
            "--out",
            s(&k),
            "--qpos",
            s(&tmp.path().join("q.csv")),
        ],
        0,
    );
    // --force replaces the set (never for render: the plan directory is its input).
    render.push("--force");
    expect(&render, 2);
    bench.push("--force");
    expect(&bench, 0);
    assert_eq!(manifest(&p)["command"], "bench");
    assert!(!p.join("plan.json").exists());
}

#[test]
fn a_new_set_removes_the_files_of_the_previous_one() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path().join("p");
    plan_into(&p, &[]);
    let sc = scene();
    let frames = p.join("frames");
    let frame_count = |fps: &str| {
        expect(
            &[
                "render",
                &sc,
                s(&p),
                "--out",
                s(&frames),
                "--size",
                "96x72",
                "--fps",
                fps,
                "--speed",
                "2",
            ],
            0,
        );
        names(&frames)
            .iter()
            .filter(|n| n.starts_with("frame_"))
            .count()
    };
    let many = frame_count("12");
    let few = frame_count("1");
    assert!(few < many / 4, "{few} frames after {many}");
    assert_eq!(
        names(&frames).len(),
        few + 1,
        "old frames stay: {:?}",
        names(&frames)
    );
    // A video and qpos.csv beside the plan belong to its set; a user's file does not.
    let mut gif = vec!["render", &sc, s(&p)];
    gif.extend(SMALL);
    expect(&gif, 0);
    expect(
        &[
            "keyframes",
            &sc,
            s(&p),
            "--out",
            s(&tmp.path().join("k.xml")),
        ],
        0,
    );
    std::fs::write(p.join("notes.txt"), "mine").unwrap();
    let attached = manifest(&p)["attached"].to_string();
    assert!(
        attached.contains("plan.gif") && attached.contains("qpos.csv"),
        "{attached}"
    );
    plan_into(&p, &["--seed", "1"]);
    assert_eq!(
        names(&p),
        [
            "frames",
            "manifest.json",
            "notes.txt",
            "plan.json",
            "plan.svg",
            "trajectory.csv"
        ]
    );
}

#[test]
fn the_staging_cleanup_keeps_directories_it_did_not_make() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path().join("p");
    let mine = p.join(".contact-rrt-mine.tmp");
    std::fs::create_dir_all(mine.join("sub")).unwrap();
    std::fs::write(mine.join("sub/data"), "precious").unwrap();
    // A dead run's staging directory: the marker and a staged file.
    let dead = p.join(".contact-rrt-1-0-00000000deadbeef.tmp");
    std::fs::create_dir(&dead).unwrap();
    std::fs::write(dead.join(".contact-rrt-stage"), "1-0").unwrap();
    std::fs::write(dead.join("plan.json"), "partial").unwrap();
    plan_into(&p, &[]);
    assert_eq!(
        std::fs::read_to_string(mine.join("sub/data")).unwrap(),
        "precious"
    );
    assert!(!dead.exists());
}

#[test]
fn files_a_command_did_not_write_need_force() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path().join("p");
    plan_into(&p, &[]);
    let sc = scene();
    let user = tmp.path().join("user.gif");
    std::fs::write(&user, "mine").unwrap();
    let mut gif = vec!["render", &sc, s(&p), "--out", s(&user)];
    gif.extend(SMALL);
    let e = expect(&gif, 2);
    assert!(e.contains("user.gif") && e.contains("--force"), "{e}");
    assert_eq!(std::fs::read_to_string(&user).unwrap(), "mine");
    gif.push("--force");
    expect(&gif, 0);
    gif.pop();
    expect(&gif, 0); // its own video (marked) is replaced without --force
                     // The plan directory's set is an input of render, not a place for its video's name.
    let e = expect(
        &[
            "render",
            &sc,
            s(&p),
            "--out",
            s(&repo("models/pendulum_shelf.xml")),
        ],
        2,
    );
    assert!(e.contains("an input of this command"), "{e}");
    let b = tmp.path().join("b");
    std::fs::create_dir(&b).unwrap();
    std::fs::write(b.join("table.md"), "mine").unwrap();
    let e = expect(
        &[
            "bench",
            &sc,
            "--trials",
            "1",
            "--method",
            "baseline",
            "--out",
            s(&b),
        ],
        2,
    );
    assert!(e.contains("table.md") && e.contains("--force"), "{e}");
    let k = tmp.path().join("k.xml");
    let q = tmp.path().join("q.csv");
    std::fs::write(&q, "mine").unwrap();
    let e = expect(
        &["keyframes", &sc, s(&p), "--out", s(&k), "--qpos", s(&q)],
        2,
    );
    assert!(e.contains("q.csv") && e.contains("--force"), "{e}");
    for input in [sc.clone(), s(&p.join("trajectory.csv")).to_string()] {
        let e = expect(
            &["keyframes", &sc, s(&p), "--out", s(&k), "--qpos", &input],
            2,
        );
        assert!(e.contains("an input of this command"), "{e}");
    }
    assert_eq!(std::fs::read_to_string(&q).unwrap(), "mine");
}

#[test]
fn a_suite_tells_scenes_of_one_file_name_apart_and_skips_keyframes_copies() {
    let tmp = tempfile::tempdir().unwrap();
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    for d in [&a, &b] {
        std::fs::create_dir(d).unwrap();
        std::fs::copy(
            repo("models/pendulum_shelf.xml"),
            d.join("pendulum_shelf.xml"),
        )
        .unwrap();
    }
    std::fs::copy(
        repo("models/pendulum_shelf.xml"),
        a.join("pendulum_shelf.keyframes.xml"),
    )
    .unwrap();
    let out = tmp.path().join("out");
    let o = run(&[
        "bench",
        s(&a),
        s(&b),
        "--trials",
        "1",
        "--method",
        "baseline",
        "--out",
        s(&out),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let table = String::from_utf8_lossy(&o.stdout);
    assert!(table.contains("| a/pendulum_shelf.xml |"), "{table}");
    assert!(table.contains("| b/pendulum_shelf.xml |"), "{table}");
    assert!(!table.contains("keyframes"), "{table}");
    assert_eq!(
        names(&out),
        [
            "bench.json",
            "manifest.json",
            "plan_time_a_pendulum_shelf.svg",
            "plan_time_b_pendulum_shelf.svg",
            "table.md"
        ]
    );
}

#[test]
fn a_held_lock_and_the_video_are_bounded() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path().join("p");
    std::fs::create_dir(&p).unwrap();
    let held = std::fs::File::open(&p).unwrap();
    held.lock().unwrap();
    let started = Instant::now();
    let sc = scene();
    let e = expect(&["plan", &sc, "--out", s(&p)], 2);
    assert!(started.elapsed() < Duration::from_secs(20));
    assert!(
        e.contains("locked") && e.contains(&format!("pid {}", std::process::id())),
        "{e}"
    );
    held.unlock().unwrap();
    // The video stops at the time limit; the plan is published whole either way.
    let started = Instant::now();
    let o = run(&[
        "plan",
        &sc,
        "--out",
        s(&p),
        "--time-limit",
        "1.5",
        "--video",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{err}");
    assert!(
        started.elapsed() < Duration::from_secs(12),
        "{:?}",
        started.elapsed()
    );
    assert!(
        err.contains("warning: ") && err.contains("--time-limit"),
        "{err}"
    );
    let (m, _) = contact_rrt::app::publish::read_set(&p).unwrap().unwrap();
    assert_eq!(m.files.len(), 3);
}

#[test]
fn a_dangling_out_symlink_is_named() {
    let tmp = tempfile::tempdir().unwrap();
    let link = tmp.path().join("link");
    std::os::unix::fs::symlink(tmp.path().join("nowhere"), &link).unwrap();
    let e = expect(&["plan", &scene(), "--out", s(&link)], 2);
    assert!(
        e.contains("dangling symlink") && e.contains("nowhere"),
        "{e}"
    );
}
