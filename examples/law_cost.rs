//! What the force check costs the time law of an arm: times `Scene::law` on a scene's
//! polyline (start -> pseudo goal -> X_a(g) of a verified plan, or the given points), on
//! the scene as written and on a copy whose actuators have no forcerange (the law then
//! checks only joint speed and acceleration), interleaved.
//!
//! `cargo run --release --example law_cost -- SCENE [ROUNDS] [DIMS]` (DIMS 3 for a 3-D
//! task)
use contact_rrt::planner::{plan, PlanConfig};
use contact_rrt::world::scene::{Overrides, Scene};
use std::time::Instant;

fn main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let file = args.first().ok_or("usage: law_cost SCENE [ROUNDS]")?;
    let rounds: usize = args.get(1).and_then(|r| r.parse().ok()).unwrap_or(20);
    let xml = std::fs::read_to_string(file).map_err(|e| e.to_string())?;
    let stripped = regex_free_strip(&xml);
    let tmp = std::env::temp_dir().join("law_cost_unlimited.xml");
    std::fs::write(&tmp, stripped).map_err(|e| e.to_string())?;
    if args.get(2).is_some_and(|d| d == "3") {
        run::<3>(file, &tmp, rounds)
    } else {
        run::<2>(file, &tmp, rounds)
    }
}

fn run<const D: usize>(file: &str, tmp: &std::path::Path, rounds: usize) -> Result<(), String> {
    let limited = Scene::<D>::open(file, &Overrides::default()).map_err(|e| e.to_string())?;
    let unlimited = Scene::<D>::open(tmp, &Overrides::default()).map_err(|e| e.to_string())?;
    println!(
        "force-limited: {} / {}",
        limited.actuation.force_limited(&limited.model),
        unlimited.actuation.force_limited(&unlimited.model)
    );
    let p = plan(&limited, &PlanConfig::default()).map_err(|e| e.to_string())?;
    let mut points = vec![limited.start];
    points.extend(p.waypoints.iter().copied());
    let (v, a) = (limited.limits.max_speed_mps, limited.limits.max_accel_mps2);
    let (mut t_lim, mut t_unl) = (0.0, 0.0);
    for _ in 0..rounds {
        for (scene, t) in [(&limited, &mut t_lim), (&unlimited, &mut t_unl)] {
            let t0 = Instant::now();
            let law = scene.law(points.clone(), v, a).map_err(|e| e.to_string())?;
            *t += t0.elapsed().as_secs_f64();
            std::hint::black_box(law);
        }
    }
    let n = rounds as f64;
    println!(
        "{} points: law {:.2} ms with the force check, {:.2} ms without; plan time {:.1} ms",
        points.len(),
        1e3 * t_lim / n,
        1e3 * t_unl / n,
        1e3 * p.timings.total_s
    );
    Ok(())
}

/// The scene with every `forcerange="..."` attribute removed.
fn regex_free_strip(xml: &str) -> String {
    let mut out = String::with_capacity(xml.len());
    let mut rest = xml;
    while let Some(i) = rest.find(" forcerange=\"") {
        out.push_str(&rest[..i]);
        let after = &rest[i + " forcerange=\"".len()..];
        rest = &after[after.find('"').map_or(after.len(), |j| j + 1)..];
    }
    out.push_str(rest);
    out
}
