//! Replays saved plans of a planar scene (`plan.json` + `trajectory.csv` from `contact-rrt
//! plan --out DIR`) in a fresh MuJoCo (reset, `initial_qpos`, each row's ctrl, one
//! `mj_step`) and prints, per plan, one JSON line: success, plan time, the steps at which
//! some force-limited actuator gave |force| >= 0.999 of its limit, each such actuator's
//! peak |force| / limit, and the largest distance from the flown X_a (after each step) to
//! the commanded path (X_a of each row's ctrl, for an arm by the forward kinematics of
//! the joint targets; a polyline). Works on the outputs of any version with this format.
//!
//! `cargo run --release --example force_replay -- SCENE DIR...`
use contact_rrt::mujoco::Data;
use contact_rrt::world::geometry::Point;
use contact_rrt::world::scene::{Overrides, Scene};

fn main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [scene, dirs @ ..] = args.as_slice() else {
        return Err("usage: force_replay SCENE DIR...".into());
    };
    let scene = Scene::load(scene, &Overrides::default()).map_err(|e| e.to_string())?;
    for dir in dirs {
        let json: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(format!("{dir}/plan.json")).map_err(|e| e.to_string())?,
        )
        .map_err(|e| e.to_string())?;
        let total_s = json["timings"]["total_s"].as_f64().unwrap_or(f64::NAN);
        if json["success"] != true {
            println!("{{\"dir\": \"{dir}\", \"success\": false, \"plan_s\": {total_s}}}");
            continue;
        }
        let q0: Vec<f64> = json["initial_qpos"]
            .as_array()
            .ok_or("no initial_qpos")?
            .iter()
            .filter_map(|v| v.as_f64())
            .collect();
        let nu = scene.model.nu();
        let csv =
            std::fs::read_to_string(format!("{dir}/trajectory.csv")).map_err(|e| e.to_string())?;
        let rows: Vec<Vec<f64>> = csv
            .lines()
            .skip(1)
            .map(|l| {
                l.split(',')
                    .skip(2)
                    .take(nu)
                    .map(|x| x.parse().unwrap_or(f64::NAN))
                    .collect()
            })
            .collect();
        let r = replay(&scene, &q0, &rows).map_err(|e| e.to_string())?;
        println!(
            "{{\"dir\": \"{dir}\", \"success\": true, \"plan_s\": {total_s}, \"steps_at_limit\": {}, \"peak_force_ratio\": {:?}, \"max_path_deviation_m\": {:.4}, \"tolerance_m\": {}}}",
            r.steps_at_limit, r.peak, r.deviation_m, scene.tolerance_m
        );
    }
    Ok(())
}

struct Replay {
    steps_at_limit: usize,
    peak: Vec<f64>,
    deviation_m: f64,
}

fn replay(scene: &Scene, q0: &[f64], rows: &[Vec<f64>]) -> contact_rrt::mujoco::Result<Replay> {
    let model = &scene.model;
    let limits: Vec<Option<f64>> = (0..model.nu())
        .map(|i| {
            model
                .actuator_forcerange(i)
                .map(|[lo, hi]| lo.abs().min(hi.abs()))
        })
        .collect();
    let (mut d, mut fk) = (Data::new(model)?, Data::new(model)?);
    d.reset()?;
    d.qpos_mut().copy_from_slice(q0);
    let mut peak = vec![0.0f64; model.nu()];
    let (mut steps_at_limit, mut flown, mut commanded) = (0, Vec::new(), Vec::new());
    let arm = scene.actuation.as_ik();
    for r in rows {
        d.ctrl_mut().copy_from_slice(r);
        d.step()?;
        let mut at_limit = false;
        for (i, f) in d.actuator_force().iter().enumerate() {
            if let Some(l) = limits[i] {
                peak[i] = peak[i].max(f.abs() / l);
                at_limit |= f.abs() >= 0.999 * l;
            }
        }
        steps_at_limit += usize::from(at_limit);
        d.poses()?;
        flown.push(scene.actuation.measure::<2>(&d));
        // The commanded X_a: the arm at its joint targets (slide servos: their targets).
        fk.qpos_mut().copy_from_slice(d.qpos());
        match arm {
            Some(ik) => {
                for j in &ik.joints {
                    fk.qpos_mut()[j.qpos] = r[j.actuator];
                }
                fk.kinematics()?;
                commanded.push(scene.actuation.measure::<2>(&fk));
            }
            None => commanded.push(scene.actuation.measure::<2>(&d)),
        }
    }
    let deviation_m = flown
        .iter()
        .map(|p| distance_to_polyline(*p, &commanded))
        .fold(0.0, f64::max);
    Ok(Replay {
        steps_at_limit,
        peak: peak.iter().map(|p| (p * 1000.0).round() / 1000.0).collect(),
        deviation_m,
    })
}

fn distance_to_polyline(p: Point<2>, line: &[Point<2>]) -> f64 {
    line.windows(2)
        .map(|w| {
            let (a, b) = (w[0], w[1]);
            let ab = [b[0] - a[0], b[1] - a[1]];
            let l2 = ab[0] * ab[0] + ab[1] * ab[1];
            let t = if l2 > 0.0 {
                (((p[0] - a[0]) * ab[0] + (p[1] - a[1]) * ab[1]) / l2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            ((p[0] - a[0] - t * ab[0]).powi(2) + (p[1] - a[1] - t * ab[1]).powi(2)).sqrt()
        })
        .fold(f64::INFINITY, f64::min)
}
