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
