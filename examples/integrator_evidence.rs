//! Evidence for a scene's integrator choice: plans seeds on the scene as written, then
//! replays each verified plan's controls open loop on the same scene compiled with another
//! integrator, and prints how far the final tips move and whether the plan still lands.
//!
//! `cargo run --release --example integrator_evidence -- models/ur5_paper_shelf.xml implicit 20`
use contact_rrt::mujoco::{Data, Model};
use contact_rrt::planner::{plan, PlanConfig};
use contact_rrt::sim::rollout::replay;
use contact_rrt::sim::Deadline;
use contact_rrt::world::geometry::dist;
use contact_rrt::world::scene::{Overrides, Scene};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let (path, other, seeds) = match args.as_slice() {
        [_, p, i, n] => (p.clone(), i.clone(), n.parse::<u64>().expect("N seeds")),
        _ => {
            eprintln!("usage: integrator_evidence SCENE INTEGRATOR N");
            std::process::exit(2);
        }
    };
    let scene = Scene::load(&path, &Overrides::default()).expect("the scene loads");
    let xml = std::fs::read_to_string(&path).expect("the scene reads");
    let from = regex_free_integrator(&xml);
    let variant = xml.replace(&from, &format!("integrator=\"{other}\""));
    let dir = tempfile::tempdir().expect("a temporary directory");
    let vpath = dir.path().join("variant.xml");
    std::fs::write(&vpath, variant).expect("the variant writes");
    let model = Model::from_xml(&vpath).expect("the variant loads");
    let tol = scene.tolerance_m;
    let (mut landed, mut worst, mut sum, mut n) = (0, 0.0f64, 0.0, 0);
    for seed in 0..seeds {
        let p = plan(
            &scene,
            &PlanConfig {
                seed,
                threads: 2,
                ..PlanConfig::default()
            },
        )
        .expect("plans");
        let Some(o) = p.outcome.as_ref().filter(|_| p.success) else {
            continue;
        };
        let mut data = Data::new(&model).expect("a Data");
        let r = replay(&scene, &mut data, &p.trajectory, Deadline::NONE);
        let moved = dist(r.tip, o.tip);
        worst = worst.max(moved);
        sum += moved;
        n += 1;
        landed += usize::from(r.within(tol, tol));
        println!(
            "seed {seed}: tip moved {:.2} mm, {:?}, error {:.4} m",
            moved * 1e3,
            r.status,
            r.tip_error_m
        );
    }
    println!(
        "{n} verified plans replayed with integrator=\"{other}\" (was {from}): {landed} land within {tol} m; final tip moved {:.2} mm on average, at most {:.2} mm",
        1e3 * sum / n.max(1) as f64,
        1e3 * worst
    );
}

/// The `integrator="..."` attribute as written in the scene.
fn regex_free_integrator(xml: &str) -> String {
    let start = xml
        .find("integrator=\"")
        .expect("the scene names its integrator");
    let end = xml[start + 12..].find('"').expect("a closing quote") + start + 13;
    xml[start..end].to_string()
}
