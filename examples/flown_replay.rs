//! How a published plan (any build's `plan --out DIR`) flies: replays trajectory.csv's
//! controls from plan.json's initial_qpos on the scene in this build's MuJoCo and prints,
//! per DIR, the steps at an actuator's force limit, the largest force / limit, and the
//! largest distance of X_a off the plan's waypoints, measured as `plan.json`'s `flown`
//! is (so plans of builds without that field can be compared with it). A plan whose way
//! to p turned its corners blended is measured against the waypoints' corners here, so it
//! reads up to a few centimetres off there.
//!
//! `cargo run --release --example flown_replay -- DIR...`
use contact_rrt::mujoco::Data;
use contact_rrt::planner::flown::Flown;
use contact_rrt::planner::verify::VerifyPhases;
use contact_rrt::sim::effort::Effort;
use contact_rrt::sim::Row;
use contact_rrt::with_scene;
use contact_rrt::world::scene::{AnyScene, Overrides, Scene};
use std::path::Path;

fn main() {
    for dir in std::env::args().skip(1) {
        let dir = Path::new(&dir);
        let json: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("plan.json")).unwrap()).unwrap();
        let scene = AnyScene::load(json["scene"].as_str().unwrap(), &Overrides::default())
            .expect("the plan's scene loads");
        let (at_limit, ratio, off) = with_scene!(&scene, s => {
            let f = fly(s, &json, dir);
            let ratio = f.actuators.iter().filter_map(|a| a.peak_ratio).fold(0.0f64, f64::max);
            (f.steps_at_limit(), ratio, f.max_deviation_m)
        });
        println!(
            "{} success={} steps_at_limit={at_limit} peak_force_ratio={ratio:.3} max_path_deviation_m={off:.4}",
            dir.display(),
            json["success"],
        );
    }
}

fn fly<const D: usize>(scene: &Scene<D>, json: &serde_json::Value, dir: &Path) -> Flown<D> {
    let numbers = |v: &serde_json::Value| -> Vec<f64> {
        v.as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect()
    };
    let waypoints: Vec<[f64; D]> = json["waypoints"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| numbers(p).try_into().unwrap())
        .collect();
    let csv = std::fs::read_to_string(dir.join("trajectory.csv")).unwrap();
    let nu = scene.actuator_names().len();
    let mut data = Data::new(&scene.model).unwrap();
    data.reset().unwrap();
    data.qpos_mut()
        .copy_from_slice(&numbers(&json["initial_qpos"]));
    let mut effort = Effort::new(&scene.model);
    let mut rows = Vec::new();
    for line in csv.lines().skip(1) {
        let ctrl: Vec<f64> = line
            .split(',')
            .skip(2)
            .take(nu)
            .map(|c| c.parse().unwrap())
            .collect();
        data.ctrl_mut().copy_from_slice(&ctrl);
        data.step().unwrap();
        effort.update(&data);
        data.poses().unwrap();
        let base = scene.actuation.measure(&data);
        rows.push(Row {
            t: data.time_s(),
            ctrl,
            tip: [0.0; D],
            base,
        });
    }
    // No phases: every row counts (an arm's wait at p holds p; no damping moves it).
    Flown::measure(&waypoints, None, &rows, VerifyPhases::default(), effort)
}
