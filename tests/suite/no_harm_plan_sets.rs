//! `render` and `keyframes` never harm what they are given: a plan is used only from a
//! complete set made on the scene given (or with `--force`), their outputs are never their
//! inputs, a file `keyframes` did not write is not replaced without `--force`, and the
//! keyframe scene is built with an XML parser, compiled by MuJoCo before it is written, and
//! the same when `keyframes` runs on its own output. Through the binary, on the real MuJoCo.
use crate::common;
use common::repo;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

/// The plans every test starts from, made once: `p0` and `p1` (seeds 0 and 1) on
/// `scene.xml` (the pendulum), `po` on `other.xml` (its friction changed), `pg` on
/// `g3.xml` (the 3-D gantry). Made in this directory, so plan.json's scene is the file name.
fn fixture() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("no_harm_plan_sets");
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::copy(repo("models/pendulum_shelf.xml"), dir.join("scene.xml")).unwrap();
        std::fs::copy(repo("models/gantry_pendulum_3d.xml"), dir.join("g3.xml")).unwrap();
        common::pendulum_variant(
            &dir,
            "other.xml",
            &[("friction=\"0.8 0.005", "friction=\"0.3 0.005")],
        );
        for (out, scene, seed) in [
            ("p0", "scene.xml", "0"),
            ("p1", "scene.xml", "1"),
            ("po", "other.xml", "0"),
            ("pg", "g3.xml", "0"),
        ] {
            let o = bin(&dir)
                .args([
                    "plan",
                    scene,
                    "--out",
                    out,
                    "--seed",
                    seed,
                    "--time-limit",
                    "10",
                ])
                .output()
                .unwrap();
            assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        }
        dir
    })
}

/// A fresh working directory with copies of the fixture's scenes and plans.
fn workdir() -> tempfile::TempDir {
    let tmp = tempfile::tempdir().unwrap();
    for e in std::fs::read_dir(fixture()).unwrap() {
        let e = e.unwrap();
        let to = tmp.path().join(e.file_name());
        if e.path().is_dir() {
            std::fs::create_dir(&to).unwrap();
            for f in std::fs::read_dir(e.path()).unwrap() {
                let f = f.unwrap();
                std::fs::copy(f.path(), to.join(f.file_name())).unwrap();
            }
        } else {
            std::fs::copy(e.path(), to).unwrap();
        }
    }
    tmp
}

fn bin(dir: &Path) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_contact-rrt"));
    c.current_dir(dir);
    c
}

/// Runs the binary in `dir` with `args`.
fn run(dir: &Path, args: &[&str]) -> Output {
    bin(dir).args(args).output().unwrap()
}

/// A small, fast render of `plan` on `scene` into `out`, plus `extra`.
fn render(dir: &Path, scene: &str, plan: &str, out: &str, extra: &[&str]) -> Output {
    let mut a = vec!["render", scene, plan, "--out", out];
    a.extend([
        "--size",
        "32x24",
        "--fps",
        "1",
        "--samples",
        "0",
        "--no-shadows",
        "--threads",
        "1",
    ]);
    a.extend(extra);
    run(dir, &a)
}

/// Exit 2, one line on stderr, containing every needle; returns the line.
fn refused(o: &Output, needles: &[&str]) -> String {
    let err = String::from_utf8_lossy(&o.stderr).trim().to_string();
    assert_eq!(o.status.code(), Some(2), "stderr: {err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    for n in needles {
        assert!(err.contains(n), "`{n}` not in: {err}");
    }
    err
}

fn ok(o: &Output) -> String {
    let out = String::from_utf8_lossy(&o.stdout).to_string();
    assert!(
        o.status.success(),
        "{}{out}",
        String::from_utf8_lossy(&o.stderr)
    );
    out
}

fn bytes(p: impl AsRef<Path>) -> Vec<u8> {
    std::fs::read(p).unwrap()
}

#[test]
fn keyframes_outputs_are_never_its_inputs() {
    let w = workdir();
    let d = w.path();
    let (scene, traj, manifest) = (
        bytes(d.join("scene.xml")),
        bytes(d.join("p0/trajectory.csv")),
        bytes(d.join("p0/manifest.json")),
    );
    let cases: &[(&[&str], &[&str])] = &[
        (
            &["--qpos", "p0/trajectory.csv"],
            &["--qpos p0/trajectory.csv", "input"],
        ),
        (
            &["--qpos", "scene.xml"],
            &["--qpos scene.xml", "the scene scene.xml"],
        ),
        (
            &["--out", "scene.xml", "--qpos", "q.csv"],
            &["--out scene.xml", "the scene"],
        ),
        (
            &["--qpos", "p0/manifest.json"],
            &["p0/manifest.json", "input"],
        ),
        (
            &["--qpos", "./p0/../p0/plan.json"],
            &["p0/plan.json", "input"],
        ),
        (
            &["--out", "same.xml", "--qpos", "same.xml"],
            &["--out same.xml and --qpos same.xml are the same file"],
        ),
    ];
    for (args, needles) in cases {
        let mut a = vec!["keyframes", "scene.xml", "p0"];
        a.extend(*args);
        refused(&run(d, &a), needles);
    }
    // A hard link to the scene is the scene.
    std::fs::hard_link(d.join("scene.xml"), d.join("hard.xml")).unwrap();
    refused(
        &run(
            d,
            &[
                "keyframes",
                "scene.xml",
                "p0",
                "--out",
                "hard.xml",
                "--qpos",
                "q.csv",
                "--force",
            ],
        ),
        &["--out hard.xml is the scene scene.xml"],
    );
    assert_eq!(bytes(d.join("scene.xml")), scene);
    assert_eq!(bytes(d.join("p0/trajectory.csv")), traj);
    assert_eq!(bytes(d.join("p0/manifest.json")), manifest);
    assert!(!d.join("same.xml").exists() && !d.join("q.csv").exists());
}

#[test]
fn keyframes_replaces_only_files_it_wrote_unless_forced() {
    let w = workdir();
    let d = w.path();
    std::fs::write(d.join("scene.keyframes.xml"), "my notes\n").unwrap();
    refused(
        &run(d, &["keyframes", "scene.xml", "p0", "--qpos", "q.csv"]),
        &[
            "scene.keyframes.xml exists and is not a scene written by keyframes",
            "--force",
        ],
    );
    assert_eq!(bytes(d.join("scene.keyframes.xml")), b"my notes\n");
    std::fs::write(d.join("mine.csv"), "a,b\n1,2\n").unwrap();
    refused(
        &run(
            d,
            &[
                "keyframes",
                "scene.xml",
                "p0",
                "--out",
                "k.xml",
                "--qpos",
                "mine.csv",
            ],
        ),
        &["mine.csv exists and is not a qpos.csv"],
    );
    assert_eq!(bytes(d.join("mine.csv")), b"a,b\n1,2\n");
    assert!(!d.join("k.xml").exists(), "nothing is written when refused");
    ok(&run(
        d,
        &["keyframes", "scene.xml", "p0", "--qpos", "q.csv", "--force"],
    ));
    let marker = contact_rrt::app::render::keyframes::MARKER;
    assert!(std::fs::read_to_string(d.join("scene.keyframes.xml"))
        .unwrap()
        .contains(marker));
    // Its own outputs it replaces without --force (from another plan: different keys).
    ok(&run(
        d,
        &[
            "keyframes",
            "scene.xml",
            "p1",
            "--out",
            "scene.keyframes.xml",
            "--qpos",
            "q.csv",
        ],
    ));
    ok(&run(
        d,
        &["keyframes", "scene.xml", "p0", "--qpos", "q.csv"],
    ));
}

/// Keys in the scene's model, by MuJoCo.
fn nkey(path: &Path) -> usize {
    contact_rrt::mujoco::Model::from_xml(path)
        .unwrap_or_else(|e| panic!("{e}"))
        .nkey()
}

#[test]
fn keyframes_on_its_own_output_gives_the_same_file_and_keeps_the_rest() {
    let w = workdir();
    let d = w.path();
    // A scene with keys of its own and comments.
    let xml = std::fs::read_to_string(d.join("scene.xml")).unwrap().replace(
        "  <actuator>",
        "  <!-- my keys -->\n  <keyframe>\n    <key name=\"home\" qpos=\"0 1 0\"/>\n  </keyframe>\n\n  <actuator>",
    );
    std::fs::write(d.join("keys.xml"), &xml).unwrap();
    let first = ok(&run(d, &["keyframes", "keys.xml", "p0", "--qpos", "q.csv"]));
    let n: usize = first
        .split(" (")
        .nth(1)
        .unwrap()
        .split(' ')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    let a = d.join("keys.keyframes.xml");
    assert_eq!(nkey(&a), n + 1);
    ok(&run(
        d,
        &[
            "keyframes",
            "keys.keyframes.xml",
            "p0",
            "--out",
            "b.xml",
            "--qpos",
            "q2.csv",
        ],
    ));
    assert_eq!(bytes(d.join("b.xml")), bytes(&a), "not idempotent");
    assert_eq!(bytes(d.join("q2.csv")), bytes(d.join("q.csv")));
    // Everything of the scene but the keys and the marker is as it was.
    let text = std::fs::read_to_string(&a).unwrap();
    let kept: String = text
        .lines()
        .filter(|l| {
            !l.contains("crrt_plan_step") && !l.contains("written by contact-rrt keyframes")
        })
        .map(|l| format!("{l}\n"))
        .collect();
    assert_eq!(kept, xml);
    // Run again on the output with another plan: its keys replace the old ones.
    ok(&run(
        d,
        &[
            "keyframes",
            "b.xml",
            "p1",
            "--out",
            "c.xml",
            "--qpos",
            "q3.csv",
        ],
    ));
    let c = std::fs::read_to_string(d.join("c.xml")).unwrap();
    assert_eq!(c.matches("<key ").count(), nkey(&d.join("c.xml")));
    assert_eq!(c.matches("home").count(), 1);
}

#[test]
fn a_closing_keyframe_tag_in_an_attribute_stays_there() {
    let w = workdir();
    let d = w.path();
    common::variant(
        "models/pendulum_shelf.xml",
        d,
        "attr.xml",
        &[(
            "<text name=\"crrt_tip_site\" data=\"tip\"/>",
            "<text name=\"crrt_tip_site\" data=\"tip\"/>\n    <text name=\"note\" data=\"</keyframe> <keyframe>\"/>",
        )],
    );
    ok(&run(d, &["keyframes", "attr.xml", "p0", "--qpos", "q.csv"]));
    let out = std::fs::read_to_string(d.join("attr.keyframes.xml")).unwrap();
    assert!(
        out.contains("<text name=\"note\" data=\"</keyframe> <keyframe>\"/>\n"),
        "{out}"
    );
    assert_eq!(
        out.matches("<key ").count(),
        nkey(&d.join("attr.keyframes.xml"))
    );
}

#[test]
fn a_keyframe_scene_mujoco_rejects_is_not_written() {
    let w = workdir();
    let d = w.path();
    // An included file already holds a key named like ours: the result repeats a name.
    std::fs::write(
        d.join("old_keys.xml"),
        "<mujoco>\n  <keyframe>\n    <key name=\"crrt_plan_step0\" qpos=\"-0.5 0.75 0\"/>\n  </keyframe>\n</mujoco>\n",
    )
    .unwrap();
    common::variant(
        "models/pendulum_shelf.xml",
        d,
        "inc.xml",
        &[(
            "  <actuator>",
            "  <include file=\"old_keys.xml\"/>\n\n  <actuator>",
        )],
    );
    let err = refused(
        &run(d, &["keyframes", "inc.xml", "p0", "--qpos", "q.csv"]),
        &["does not compile", "repeated name"],
    );
    assert!(err.contains("MuJoCo"), "{err}");
    assert!(!d.join("inc.keyframes.xml").exists() && !d.join("q.csv").exists());
    let left: Vec<_> = std::fs::read_dir(d)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().starts_with(".contact-rrt-"))
        .collect();
    assert!(left.is_empty(), "temporaries left: {left:?}");
}

#[test]
fn render_and_keyframes_use_only_complete_sets() {
    let w = workdir();
    let d = w.path();
    // A run killed while publishing: no manifest, one seed's plan.json, another's trajectory.
    std::fs::remove_file(d.join("p0/manifest.json")).unwrap();
    std::fs::copy(d.join("p1/trajectory.csv"), d.join("p0/trajectory.csv")).unwrap();
    refused(
        &render(d, "scene.xml", "p0", "a.gif", &[]),
        &["p0 holds no complete plan set", "no manifest.json"],
    );
    refused(
        &run(
            d,
            &[
                "keyframes",
                "scene.xml",
                "p0",
                "--out",
                "k.xml",
                "--qpos",
                "k.csv",
            ],
        ),
        &["no complete plan set"],
    );
    // --force draws it, and says what is wrong.
    let o = ok(&render(d, "scene.xml", "p0", "a.gif", &["--force"]));
    assert!(
        o.contains("note: p0 holds no complete plan set") && o.contains("trajectory.csv has"),
        "{o}"
    );
    // A file the manifest lists is missing; a file does not match it; the manifest lists no
    // trajectory.csv.
    std::fs::remove_file(d.join("p1/plan.svg")).unwrap();
    refused(
        &render(d, "scene.xml", "p1", "b.gif", &[]),
        &["manifest.json lists plan.svg, which is missing"],
    );
    let po_json = d.join("po/plan.json");
    let mut json = bytes(&po_json);
    json.push(b'\n');
    std::fs::write(&po_json, json).unwrap();
    refused(
        &render(d, "other.xml", "po", "c.gif", &[]),
        &["plan.json does not match manifest.json"],
    );
    assert!(!d.join("b.gif").exists() && !d.join("c.gif").exists());
}

/// Rewrites the manifest of `dir` to match its files as they are now.
fn remanifest(dir: &Path) {
    let path = dir.join("manifest.json");
    let mut m: contact_rrt::app::publish::Manifest = serde_json::from_slice(&bytes(&path)).unwrap();
    for f in &mut m.files {
        let b = bytes(dir.join(&f.name));
        f.bytes = b.len() as u64;
        f.fnv1a64 = format!("{:016x}", contact_rrt::app::publish::fnv1a64(&b));
    }
    std::fs::write(path, serde_json::to_vec(&m).unwrap()).unwrap();
}

#[test]
fn a_set_whose_files_disagree_is_refused() {
    let w = workdir();
    let d = w.path();
    // A truncated trajectory.csv under a manifest that matches it.
    let t = std::fs::read_to_string(d.join("p0/trajectory.csv")).unwrap();
    let cut: String = t.lines().take(500).map(|l| format!("{l}\n")).collect();
    std::fs::write(d.join("p0/trajectory.csv"), cut).unwrap();
    remanifest(&d.join("p0"));
    refused(
        &render(d, "scene.xml", "p0", "a.gif", &[]),
        &["p0/trajectory.csv has 499 rows, plan.json's sim_steps says"],
    );
    refused(
        &run(
            d,
            &[
                "keyframes",
                "scene.xml",
                "p0",
                "--out",
                "k.xml",
                "--qpos",
                "k.csv",
            ],
        ),
        &["499 rows"],
    );
    // A plan.json whose final tip is not where its trajectory ends, under a matching
    // manifest: the replay tells.
    let mut json: serde_json::Value =
        serde_json::from_slice(&bytes(d.join("p1/plan.json"))).unwrap();
    json["final_tip"] = serde_json::json!([0.71, 0.8]);
    std::fs::write(
        d.join("p1/plan.json"),
        serde_json::to_vec_pretty(&json).unwrap(),
    )
    .unwrap();
    remanifest(&d.join("p1"));
    refused(
        &render(d, "scene.xml", "p1", "b.gif", &[]),
        &["from plan.json's final_tip (0.710000, 0.800000)"],
    );
    assert!(!d.join("a.gif").exists() && !d.join("k.xml").exists() && !d.join("b.gif").exists());
}

#[test]
fn a_plan_made_on_another_scene_is_refused_unless_forced() {
    let w = workdir();
    let d = w.path();
    // Same bodies and names, other friction: only the replay tells.
    let err = refused(
        &render(d, "scene.xml", "po", "a.gif", &[]),
        &[
            "replaying po/trajectory.csv in scene.xml",
            "the plan was made on `other.xml`",
            "--force",
        ],
    );
    assert!(err.contains(" m from plan.json's final_tip"), "{err}");
    refused(
        &run(
            d,
            &[
                "keyframes",
                "scene.xml",
                "po",
                "--out",
                "k.xml",
                "--qpos",
                "k.csv",
            ],
        ),
        &["the plan was made on `other.xml`"],
    );
    assert!(!d.join("a.gif").exists() && !d.join("k.xml").exists() && !d.join("k.csv").exists());
    let o = ok(&render(d, "scene.xml", "po", "a.gif", &["--force"]));
    assert!(
        o.contains("note: replaying po/trajectory.csv") && o.contains("--force"),
        "{o}"
    );
    // Another obstacle.
    common::variant(
        "models/pendulum_shelf.xml",
        d,
        "ledge.xml",
        &[("\"shelf\"", "\"ledge\"")],
    );
    refused(
        &render(d, "ledge.xml", "p0", "b.gif", &[]),
        &["plan.json's obstacles [shelf (box)] are not the scene's [ledge (box)]"],
    );
    // A 3-D plan on a 2-D scene.
    refused(
        &render(d, "scene.xml", "pg", "c.gif", &[]),
        &["3 coordinates"],
    );
    refused(
        &run(
            d,
            &[
                "keyframes",
                "scene.xml",
                "pg",
                "--out",
                "k.xml",
                "--qpos",
                "k.csv",
            ],
        ),
        &["3 coordinates"],
    );
    // A plan moved with its scene (renamed, elsewhere) still renders, with no note.
    std::fs::create_dir(d.join("moved")).unwrap();
    std::fs::copy(d.join("scene.xml"), d.join("moved/renamed.xml")).unwrap();
    std::fs::rename(d.join("p0"), d.join("moved/plan")).unwrap();
    let o = ok(&render(d, "moved/renamed.xml", "moved/plan", "m.gif", &[]));
    assert!(!o.contains("note"), "{o}");
}

#[test]
fn render_out_is_never_an_input() {
    let w = workdir();
    let d = w.path();
    let scene = bytes(d.join("scene.xml"));
    refused(
        &render(d, "scene.xml", "p0", "p0", &[]),
        &["--out p0 is the plan directory p0"],
    );
    refused(
        &render(d, "scene.xml", "p0", "p0/plan.json", &["--force"]),
        &["--out p0/plan.json is the plan's p0/plan.json"],
    );
    refused(
        &render(d, "scene.xml", "p0", "scene.xml", &[]),
        &["--out scene.xml is the scene"],
    );
    assert_eq!(bytes(d.join("scene.xml")), scene);
    assert!(contact_rrt::app::publish::read_set(&d.join("p0"))
        .unwrap()
        .is_some());
    ok(&render(d, "scene.xml", "p0", "ok.gif", &[]));
}
