//! Simulates one actuated motion of a scene, to author its goal: the part at rest with X_a at
//! the first point, then X_a along the polyline at a speed, then held at the last point
//! until at rest. Prints where the tip came to rest, the final X_a, the strongest
//! robot-obstacle contact and the part's peak contact force on the obstacles. The numbers the test scenes' goals come from (tests/scenes/).
//!
//! `cargo run --release --example probe_motion -- SCENE "x0,z0;x1,z1;..." [SPEED_MPS]`
use contact_rrt::mujoco::Data;
use contact_rrt::sim::Deadline;
use contact_rrt::sim::Sim;
use contact_rrt::world::rest::Rest;
use contact_rrt::world::scene::{Overrides, Scene};

fn main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [scene, path, rest @ ..] = args.as_slice() else {
        return Err("usage: probe_motion SCENE \"x0,z0;x1,z1;...\" [SPEED_MPS]".into());
    };
    let speed: f64 = match rest.first() {
        Some(s) => s
            .parse()
            .map_err(|_| format!("speed `{s}` is not a number"))?,
        None => 0.3,
    };
    let points = path
        .split(';')
        .map(|p| {
            contact_rrt::app::args::point(p)
                .and_then(|v| <[f64; 2]>::try_from(v).map_err(|_| "needs X,Z".to_string()))
                .map_err(|e| format!("point `{p}`: {e}"))
        })
        .collect::<Result<Vec<_>, _>>()?;
    let scene = Scene::load(scene, &Overrides::default()).map_err(|e| e.to_string())?;
    let mut data = Data::new(&scene.model).map_err(|e| e.to_string())?;
    let mut sim = Sim::start(&scene, &mut data, points[0], Deadline::NONE)
        .map_err(|e| e.to_string())?
        .recorded();
    let rest = Rest::default();
    let end = *points.last().expect("at least one point");
    let law = scene
        .law(points, speed, scene.limits.max_accel_mps2)
        .map_err(|e| e.to_string())?;
    let rested = sim
        .follow(&law)
        .and_then(|_| sim.hold_until_rest(end, 3.0 * scene.limits.max_dwell_s, &rest));
    let at_rest = matches!(rested, Ok(true));
    let t = sim.data.time_s();
    let tip = scene.tip(sim.data);
    let base: [f64; 2] = scene.actuation.measure(sim.data);
    println!(
        "t {t:.3} s, {}: tip ({:.4}, {:.4}), X_a ({:.4}, {:.4})",
        if at_rest { "at rest" } else { "NOT at rest" },
        tip[0],
        tip[1],
        base[0],
        base[1]
    );
    match sim.worst_touch {
        Some(touch) => println!("robot contact: {}", scene.describe_touch(&touch)),
        None => println!("robot contact: none"),
    }
    let effort = sim.take_effort();
    println!(
        "part-obstacle peak force {:.1} N at t {:.3} s",
        effort.part_obstacle_peak_n, effort.part_obstacle_peak_at_s
    );
    Ok(())
}
