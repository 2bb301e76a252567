//! Simulates one actuated motion of a scene, to author its goal: the part at rest with X_a at
//! the first point, then X_a along the polyline at a speed, then held at the last point
//! until at rest. Prints where the tip came to rest, the final X_a, the strongest
//! robot-obstacle contact and the part's peak contact force on the obstacles. The numbers
//! the test scenes' goals come from (tests/scenes/). Points are "x,z" in a planar scene,
//! "x,y,z" in a 3-D one.
//!
//! `cargo run --release --example probe_motion -- SCENE "x0,z0;x1,z1;..." [SPEED_MPS]`
//! (or `"x0,y0,z0;..."` in 3-D)
use contact_rrt::mujoco::Data;
use contact_rrt::sim::Deadline;
use contact_rrt::sim::Sim;
use contact_rrt::with_scene;
use contact_rrt::world::rest::Rest;
use contact_rrt::world::scene::{AnyScene, Overrides, Scene};

fn main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [scene, path, rest @ ..] = args.as_slice() else {
        return Err(
            "usage: probe_motion SCENE \"x0,z0;x1,z1;...\" (or \"x0,y0,z0;...\") [SPEED_MPS]"
                .into(),
        );
    };
    let speed: f64 = match rest.first() {
        Some(s) => s
            .parse()
            .map_err(|_| format!("speed `{s}` is not a number"))?,
        None => 0.3,
    };
    let points = path
        .split(';')
        .map(|p| contact_rrt::app::args::point(p).map_err(|e| format!("point `{p}`: {e}")))
        .collect::<Result<Vec<_>, _>>()?;
    let any = AnyScene::load(scene, &Overrides::default()).map_err(|e| e.to_string())?;
    with_scene!(&any, s => probe(s, &points, speed))
}

fn probe<const D: usize>(scene: &Scene<D>, points: &[Vec<f64>], speed: f64) -> Result<(), String> {
    let points = points
        .iter()
        .map(|p| {
            <[f64; D]>::try_from(p.as_slice()).map_err(|_| format!("a point needs {D} coordinates"))
        })
        .collect::<Result<Vec<_>, _>>()?;
    let mut data = Data::new(&scene.model).map_err(|e| e.to_string())?;
    let mut sim = Sim::start(scene, &mut data, points[0], Deadline::NONE)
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
    let base: [f64; D] = scene.actuation.measure(sim.data);
    let fmt = |p: &[f64]| {
        let c: Vec<String> = p.iter().map(|v| format!("{v:.4}")).collect();
        format!("({})", c.join(", "))
    };
    println!(
        "t {t:.3} s, {}: tip {}, X_a {}",
        if at_rest { "at rest" } else { "NOT at rest" },
        fmt(&tip),
        fmt(&base)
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
