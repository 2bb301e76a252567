//! Golden plans: one seed per default scene, `plan.json` (timings and the scene's path
//! aside) compared byte for byte with a stored copy, so that a bump of MuJoCo, rand, kiddo,
//! parry or nalgebra that changes plans cannot pass unnoticed. When a change is meant to
//! change plans, refresh the copies and review the diff:
//!
//! `GOLDEN_UPDATE=1 cargo test --release --test suite -- golden::`
use crate::common;
use common::repo;
use contact_rrt::app::report::PlanJson;
use contact_rrt::planner::{plan, PlanConfig};
use contact_rrt::world::scene::{Overrides, Scene};

fn check(scene_file: &str, seed: u64, golden: &str) {
    let scene = Scene::load(repo(scene_file), &Overrides::default()).unwrap();
    let p = plan(
        &scene,
        &PlanConfig {
            seed,
            threads: 2,
            ..PlanConfig::default()
        },
    )
    .unwrap();
    assert!(p.success, "{scene_file}: {:?}", p.failure);
    let mut v = serde_json::to_value(PlanJson::new(&scene, &p)).unwrap();
    let o = v.as_object_mut().unwrap();
    o.remove("timings");
    o.insert("scene".into(), scene_file.into());
    let got = serde_json::to_string_pretty(&v).unwrap() + "\n";
    let path = repo(&format!("tests/golden/{golden}"));
    if std::env::var_os("GOLDEN_UPDATE").is_some() {
        std::fs::write(&path, &got).unwrap();
        return;
    }
    let want = std::fs::read_to_string(&path).unwrap_or_else(|_| {
        panic!(
            "no {}; run GOLDEN_UPDATE=1 cargo test --release --test suite -- golden::",
            path.display()
        )
    });
    if got != want {
        let line = got
            .lines()
            .zip(want.lines())
            .position(|(a, b)| a != b)
            .unwrap_or(0);
        panic!(
            "{scene_file} seed {seed} no longer plans as {golden} (first difference at line {}: got {:?}, stored {:?}); if that is meant, run GOLDEN_UPDATE=1 cargo test --release --test suite -- golden:: and review the diff",
            line + 1,
            got.lines().nth(line),
            want.lines().nth(line)
        );
    }
}

#[test]
fn the_pendulum_plans_exactly_as_stored() {
    check("models/pendulum_shelf.xml", 0, "pendulum_shelf_seed0.json");
}

#[test]
fn the_ur5_plans_exactly_as_stored() {
    check(
        "models/ur5_paper_shelf.xml",
        0,
        "ur5_paper_shelf_seed0.json",
    );
}
