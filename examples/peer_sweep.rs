//! The peers' tuning sweep (docs/benchmarks.md, "The peers"): one peer on one scene over
//! seeds 0..N, once per parameter setting, each a JSON patch of `PlanConfig::peers`
//! (`mpc.samples=32,mpc.sigma=0.05`); prints success, median and p90 plan time and median
//! MuJoCo steps per setting.
//!
//! cargo run --release --example peer_sweep -- SCENE METHOD SEEDS TIME_LIMIT_S SETTING...
use contact_rrt::app::bench;
use contact_rrt::planner::{Method, PlanConfig};
use contact_rrt::with_scene;
use contact_rrt::world::scene::{AnyScene, Overrides};
use serde_json::Value;

fn patched(setting: &str) -> contact_rrt::planner::peers::PeerParams {
    let mut v = serde_json::to_value(contact_rrt::planner::peers::PeerParams::default()).unwrap();
    for kv in setting
        .split(',')
        .filter(|s| !s.is_empty() && *s != "default")
    {
        let (key, val) = kv.split_once('=').expect("key=value");
        let mut at = &mut v;
        for part in key.split('.') {
            at = at
                .get_mut(part)
                .unwrap_or_else(|| panic!("no parameter {key}"));
        }
        *at = serde_json::from_str::<Value>(val).expect("a JSON value");
    }
    serde_json::from_value(v).expect("parameters")
}

fn main() {
    let a: Vec<String> = std::env::args().skip(1).collect();
    assert!(a.len() >= 5, "SCENE METHOD SEEDS TIME_LIMIT_S SETTING...");
    let scene = AnyScene::load(&a[0], &Overrides::default()).expect("scene");
    let method = Method::parse_list(&a[1]).expect("method")[0];
    let seeds: Vec<u64> = (0..a[2].parse::<u64>().unwrap()).collect();
    let limit: f64 = a[3].parse().unwrap();
    println!(
        "| setting | success | median (ms) | p90 (ms) | median steps/plan |\n|---|---|---|---|---|"
    );
    for setting in &a[4..] {
        let cfg = PlanConfig {
            threads: 2,
            time_limit_s: limit,
            peers: patched(setting),
            ..PlanConfig::default()
        };
        let r = with_scene!(&scene, s => bench::run(s, &[method], &seeds, &cfg, || ())).unwrap();
        let s = &r.summary[0];
        println!(
            "| {setting} | {}/{} | {:.0} | {:.0} | {:.2e} |",
            s.successes,
            s.total,
            1e3 * s.median_time_s,
            1e3 * s.p90_time_s,
            s.median_steps
        );
    }
}
