//! Shared helpers of the integration tests.
#![allow(dead_code)]
use contact_rrt::planner::{Method, PlanConfig};
use contact_rrt::world::scene::{Overrides, Scene};
use std::path::{Path, PathBuf};

/// A path inside the repository.
pub fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

/// The pendulum-and-shelf scene.
pub fn pendulum() -> Scene {
    Scene::load(repo("models/pendulum_shelf.xml"), &Overrides::default()).expect("pendulum scene")
}

/// The 3-D gantry scene.
pub fn gantry() -> Scene<3> {
    Scene::open(repo("models/gantry_pendulum_3d.xml"), &Overrides::default()).expect("gantry scene")
}

/// The pendulum-and-shelf scene with text edits (each must match), written to `dir/name`.
pub fn pendulum_variant(dir: &Path, name: &str, edits: &[(&str, &str)]) -> PathBuf {
    variant("models/pendulum_shelf.xml", dir, name, edits)
}

/// The scene `model` (a repository path) with text edits (each must match), written to
/// `dir/name`.
pub fn variant(model: &str, dir: &Path, name: &str, edits: &[(&str, &str)]) -> PathBuf {
    let mut xml = std::fs::read_to_string(repo(model)).unwrap();
    for (from, to) in edits {
        assert!(xml.contains(from), "fixture edit `{from}` matches nothing");
        xml = xml.replace(from, to);
    }
    let p = dir.join(name);
    std::fs::write(&p, xml).unwrap();
    p
}

/// A planner configuration: `method`, `seed`, `threads`, the rest default.
pub fn cfg(method: Method, seed: u64, threads: usize) -> PlanConfig {
    PlanConfig {
        method,
        seed,
        threads,
        ..PlanConfig::default()
    }
}

/// A JSON array of numbers (a point, or `initial_qpos`) as a vector.
pub fn numbers(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .expect("an array")
        .iter()
        .map(|x| x.as_f64().expect("a number"))
        .collect()
}

/// `dir/plan.json`.
pub fn plan_json(dir: &Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(dir.join("plan.json")).unwrap()).unwrap()
}

/// A JSON array of numbers as a vector (panics on anything else).
pub fn floats(v: &serde_json::Value) -> Vec<f64> {
    numbers(v)
}

/// Replays `dir`'s trajectory.csv on `model` from plan.json's initial qpos and qvel, as
/// docs/outputs.md tells any client to: the tip site's final position.
pub fn replayed_tip(model: &Path, dir: &Path) -> [f64; 3] {
    use contact_rrt::mujoco::{Data, Model, ObjType};
    let m = Model::from_xml(model).unwrap();
    let j = plan_json(dir);
    let mut d = Data::new(&m).unwrap();
    d.reset().unwrap();
    d.qpos_mut().copy_from_slice(&floats(&j["initial_qpos"]));
    d.qvel_mut().copy_from_slice(&floats(&j["initial_qvel"]));
    let csv = std::fs::read_to_string(dir.join("trajectory.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let names: Vec<String> = j["actuator_names"]
        .as_array()
        .unwrap()
        .iter()
        .map(|n| n.as_str().unwrap().to_string())
        .collect();
    let cols: Vec<usize> = names
        .iter()
        .map(|n| header.iter().position(|h| *h == n).unwrap())
        .collect();
    for line in csv.lines().skip(1) {
        let f: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        for (a, &c) in cols.iter().enumerate() {
            d.ctrl_mut()[a] = f[c];
        }
        d.step().unwrap();
    }
    d.poses().unwrap();
    let site = m
        .id(ObjType::Site, j["tip_site"].as_str().unwrap())
        .unwrap();
    d.site_xpos(site)
}

/// Asserts that a command's output `o` is bad input as the CLI reports it: exit 2, one
/// line on stderr containing `want`, and `out` (its --out) not created; `label` names the
/// case in failures.
pub fn assert_bad_input(o: &std::process::Output, want: &str, out: &Path, label: &str) {
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{label}: {err}");
    assert_eq!(err.trim().lines().count(), 1, "{label}: {err}");
    assert!(err.contains(want), "{label}: {err}");
    assert!(!out.exists(), "{label} wrote {}", out.display());
}
