//! `plan.json`'s `flown`: the actuators' effort against their force limits and the path
//! flown against the commanded one, measured in the verifying simulation and checked here
//! against an independent replay of the plan in MuJoCo.
use crate::common;
use common::{cfg, pendulum_variant};
use contact_rrt::app::report::{summary, PlanJson};
use contact_rrt::mujoco::{Data, Model};
use contact_rrt::planner::{plan, Method};
use contact_rrt::sim::effort::Effort;
use contact_rrt::world::scene::{Overrides, Scene};

/// The pendulum with act_x limited to 60 N: its damping of 140 N·s/m alone asks 112 N
/// at the scene's 0.8 m/s.
const WEAK_X: (&str, &str) = (
    r#"<position name="act_x" joint="x" kp="5000" ctrlrange="-1 1.6"/>"#,
    r#"<position name="act_x" joint="x" kp="5000" ctrlrange="-1 1.6" forcerange="-60 60"/>"#,
);

#[test]
fn the_effort_is_the_replayed_plans_and_saturation_is_warned() {
    let dir = tempfile::tempdir().unwrap();
    let path = pendulum_variant(dir.path(), "weak_x.xml", &[WEAK_X]);
    let scene = Scene::load(&path, &Overrides::default()).unwrap();
    let p = plan(&scene, &cfg(Method::Underactuated, 0, 2)).unwrap();
    assert!(!p.trajectory.is_empty());
    // Replay the plan's controls open loop, as any client of trajectory.csv may.
    let model = Model::from_xml(&path).unwrap();
    let mut d = Data::new(&model).unwrap();
    d.reset().unwrap();
    d.qpos_mut().copy_from_slice(&p.initial_qpos);
    let (mut at_limit, mut peak) = (0, 0.0f64);
    for row in &p.trajectory {
        d.ctrl_mut().copy_from_slice(&row.ctrl);
        d.step().unwrap();
        let f = d.actuator_force()[0];
        peak = peak.max(f.abs());
        at_limit += usize::from(f.abs() >= 0.999 * 60.0);
    }
    let x = &p.flown.actuators[0];
    assert_eq!(x.limits, Some([-60.0, 60.0]));
    assert_eq!(x.steps_at_limit, at_limit);
    assert_eq!(x.peak_force, peak);
    assert_eq!(p.flown.actuators[1].limits, None);
    let text = summary(&scene, &p);
    assert_eq!(
        text.contains("warning: actuator `act_x` was at its force limit"),
        at_limit > 0,
        "{text}"
    );
    assert_eq!(
        text.contains("warning: X_a left the commanded path"),
        p.flown.max_deviation_m > scene.tolerance_m,
        "{text}"
    );
    let json = serde_json::to_value(PlanJson::new(&scene, &p)).unwrap();
    let a = &json["flown"]["actuators"][0];
    assert_eq!(a["name"], "act_x");
    assert_eq!(a["steps_at_limit"], at_limit);
}

#[test]
fn a_default_pendulum_plan_flies_its_path_within_the_tolerance() {
    let scene = common::pendulum();
    let p = plan(&scene, &cfg(Method::Underactuated, 0, 2)).unwrap();
    assert!(p.success);
    assert!(p.flown.actuators.iter().all(|a| a.limits.is_none()));
    assert!(p.flown.max_deviation_m < scene.tolerance_m, "{:?}", p.flown);
    // The contact phase is flown near its speed cap, not at the RRT path's.
    let cap = p.candidate.as_ref().unwrap().speed_mps;
    let v = p.flown.contact_peak_speed_mps;
    assert!(v > 0.5 * cap && v < 1.5 * cap, "{v} against a cap of {cap}");
    assert!(p.flown.peak_speed_mps <= 1.2 * scene.limits.max_speed_mps);
}

/// A 1 kg slider on z held by a position servo limited to 5 N: holding it asks 9.81 N, so
/// once it has sagged 5 mm (kp 1000) every step is at the limit.
const SAGGING: &str = r#"<mujoco>
  <compiler autolimits="true"/>
  <option timestep="0.002"/>
  <worldbody>
    <body name="b"><joint name="z" type="slide" axis="0 0 1"/>
      <geom type="sphere" size="0.05" mass="1"/></body>
  </worldbody>
  <actuator><position name="hold" joint="z" kp="1000" forcerange="-5 5"/></actuator>
</mujoco>"#;

#[test]
fn a_servo_that_cannot_hold_its_load_is_at_the_limit_every_step() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("sagging.xml");
    std::fs::write(&path, SAGGING).unwrap();
    let model = Model::from_xml(&path).unwrap();
    let mut d = Data::new(&model).unwrap();
    let mut e = Effort::new(&model);
    let mut first = None;
    for _ in 0..100 {
        d.step().unwrap();
        e.update(&d);
        if first.is_none() && d.actuator_force()[0] == 5.0 {
            first = Some(d.time_s());
        }
    }
    let a = &e.actuators[0];
    assert_eq!(a.limits, Some([-5.0, 5.0]));
    assert_eq!(a.peak_ratio, Some(1.0));
    let first = first.expect("the servo reaches its limit");
    assert!(a.first_at_limit_s.unwrap() <= first);
    // From then on it stays there: the load never lets go.
    let after = ((0.2 - first) / 0.002).round() as usize + 1;
    assert!(a.steps_at_limit >= after && a.steps_at_limit < 100, "{a:?}");
}

/// The largest contact force between `part` and `obstacle` (geom ids) over an open-loop
/// replay of `p`'s controls.
fn replayed_part_force(model: &Model, p: &contact_rrt::Plan, part: usize, obstacle: usize) -> f64 {
    let mut d = Data::new(model).unwrap();
    d.reset().unwrap();
    d.qpos_mut().copy_from_slice(&p.initial_qpos);
    let mut peak = 0.0f64;
    for row in &p.trajectory {
        d.ctrl_mut().copy_from_slice(&row.ctrl);
        d.step().unwrap();
        let hits: Vec<usize> = d
            .contacts()
            .enumerate()
            .filter(|(_, c)| {
                (c.geom1, c.geom2) == (part, obstacle) || (c.geom1, c.geom2) == (obstacle, part)
            })
            .map(|(i, _)| i)
            .collect();
        for i in hits {
            peak = peak.max(d.contact_normal_force(i));
        }
    }
    peak
}

#[test]
fn the_part_obstacle_force_is_the_replayed_plans_and_shows_a_strike() {
    let path = common::repo("models/pendulum_shelf.xml");
    let scene = Scene::load(&path, &Overrides::default()).unwrap();
    let model = Model::from_xml(&path).unwrap();
    let geom = |n: &str| model.id(contact_rrt::mujoco::ObjType::Geom, n).unwrap();
    let (rod, shelf) = (geom("rod"), geom("shelf"));
    let ours = plan(&scene, &cfg(Method::Underactuated, 0, 2)).unwrap();
    assert!(ours.success);
    let f = ours.flown.part_obstacle_peak_n;
    assert_eq!(f, replayed_part_force(&model, &ours, rod, shelf));
    // Lying on the shelf the rod presses with about its weight, 0.2 kg x 9.81: more.
    assert!(f > 1.0, "{f}");
    let at = ours.flown.part_obstacle_peak_at_s;
    assert!(at > 0.0 && at <= ours.trajectory.last().unwrap().t, "{at}");
    // The baseline's pendulum hangs beside the shelf, and MPC's CEM plan of this seed
    // strikes it into the shelf: the column tells them apart.
    let cem = plan(&scene, &cfg(Method::Cem, 0, 2)).unwrap();
    assert!(cem.success);
    let g = cem.flown.part_obstacle_peak_n;
    assert_eq!(g, replayed_part_force(&model, &cem, rod, shelf));
    assert!(g > 2.0 * f, "CEM {g} N, ours {f} N");
    let json = serde_json::to_value(PlanJson::new(&scene, &ours)).unwrap();
    assert_eq!(json["flown"]["part_obstacle_peak_force_n"], f);
}
