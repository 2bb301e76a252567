//! Replays saved plans (`plan.json` + `trajectory.csv` from `contact-rrt plan --out DIR`) in
//! a fresh MuJoCo and prints, per plan, what the robot was asked to do: the largest speed
//! and acceleration of the commanded reference (ctrl first and second differences per step:
//! m/s and m/s² for slide servos, rad/s and rad/s² per joint for an arm), the largest
//! actuated-joint speed of the simulated motion, and the largest |actuator force| of each
//! actuator. Works on the outputs of any version with this file format.
//!
//! `cargo run --release --example replay_stats -- SCENE DIR...`
use contact_rrt::mujoco::{Data, Model};

fn main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [scene, dirs @ ..] = args.as_slice() else {
        return Err("usage: replay_stats SCENE DIR...".into());
    };
    let model = Model::from_xml(scene).map_err(|e| e.to_string())?;
    let dt = model.timestep_s();
    let nu = model.nu();
    for dir in dirs {
        let json: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(format!("{dir}/plan.json")).map_err(|e| e.to_string())?,
        )
        .map_err(|e| e.to_string())?;
        if json["success"] != true {
            println!("{dir}: not a verified plan");
            continue;
        }
        let q0: Vec<f64> = json["initial_qpos"]
            .as_array()
            .ok_or("no initial_qpos")?
            .iter()
            .filter_map(|v| v.as_f64())
            .collect();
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
        let mut d = Data::new(&model).map_err(|e| e.to_string())?;
        d.reset().map_err(|e| e.to_string())?;
        d.qpos_mut().copy_from_slice(&q0);
        let arm = nu > 2;
        // Commanded reference, held at its first value before the start.
        let mut hist = vec![rows[0].clone(), rows[0].clone()];
        let (mut v, mut a) = (0.0f64, 0.0f64);
        let mut force = vec![0.0f64; nu];
        let mut joint_speed = 0.0f64;
        for r in &rows {
            hist.push(r.clone());
            let n = hist.len();
            let (p2, p1, p0) = (&hist[n - 1], &hist[n - 2], &hist[n - 3]);
            let d1: Vec<f64> = (0..nu).map(|i| (p2[i] - p1[i]) / dt).collect();
            let d2: Vec<f64> = (0..nu)
                .map(|i| (p2[i] - 2.0 * p1[i] + p0[i]) / (dt * dt))
                .collect();
            let size = |x: &[f64]| {
                if arm {
                    x.iter().fold(0.0f64, |m, v| m.max(v.abs()))
                } else {
                    x.iter().map(|v| v * v).sum::<f64>().sqrt()
                }
            };
            v = v.max(size(&d1));
            a = a.max(size(&d2));
            d.ctrl_mut().copy_from_slice(r);
            d.step().map_err(|e| e.to_string())?;
            for (m, f) in force.iter_mut().zip(d.actuator_force()) {
                *m = m.max(f.abs());
            }
            joint_speed = joint_speed.max(size(&d.qvel()[..nu.min(d.qvel().len())]));
        }
        let unit = if arm { "rad" } else { "m" };
        println!(
            "{dir}: commanded speed {v:.3} {unit}/s, acceleration {a:.3} {unit}/s², simulated actuated speed {joint_speed:.3} {unit}/s, max |force| per actuator {:?}",
            force.iter().map(|f| (f * 10.0).round() / 10.0).collect::<Vec<_>>()
        );
    }
    Ok(())
}
