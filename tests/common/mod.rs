//! Shared helpers of the integration tests.
#![allow(dead_code)]
use contact_rrt::scene::{Overrides, Scene};
use std::path::{Path, PathBuf};

/// A path inside the repository.
pub fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

/// The pendulum-and-shelf scene.
pub fn pendulum() -> Scene {
    Scene::load(repo("models/pendulum_shelf.xml"), &Overrides::default()).expect("pendulum scene")
}
