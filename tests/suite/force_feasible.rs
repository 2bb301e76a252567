//! Plans the robot flies as checked (issue 24, part 1): on a UR-like arm whose joint damping
//! (200 N·m·s/rad) makes a time law blind to force saturate the shoulder and elbow servos
//! (tests/scenes/ur_damped.xml), every verified plan, replayed in a fresh Data (reset,
//! `initial_qpos`, each row's ctrl, one `mj_step`), keeps every actuator's |force| below
//! its forcerange at every step, and the flown X_a within the scene's tolerance of the
//! commanded path (X_a of each row's joint targets by forward kinematics).
use crate::common;
use common::repo;
use contact_rrt::mujoco::Data;
use contact_rrt::planner::{plan, Method, PlanConfig};
use contact_rrt::world::geometry::Point;
use contact_rrt::world::scene::{Overrides, Scene};

/// Distance from `p` to the polyline `line`.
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

/// What the replay of a plan's ctrl rows measured.
struct Flown {
    /// Steps at which some actuator gave |force| >= 0.999 of its force limit.
    steps_at_limit: usize,
    /// Per actuator, the largest |force| / limit.
    peak: Vec<f64>,
    /// The largest distance from the flown X_a to the commanded path, m.
    deviation_m: f64,
}

fn replay(scene: &Scene, initial_qpos: &[f64], rows: &[Vec<f64>]) -> Flown {
    let model = &scene.model;
    let ik = scene.actuation.as_ik().expect("an arm");
    let limits: Vec<f64> = (0..model.nu())
        .map(|i| {
            let [lo, hi] = model.actuator_forcerange(i).expect("force-limited");
            lo.abs().min(hi.abs())
        })
        .collect();
    let (mut d, mut fk) = (Data::new(model).unwrap(), Data::new(model).unwrap());
    d.reset().unwrap();
    d.qpos_mut().copy_from_slice(initial_qpos);
    let mut flown = Flown {
        steps_at_limit: 0,
        peak: vec![0.0; model.nu()],
        deviation_m: 0.0,
    };
    let (mut path, mut commanded) = (Vec::new(), Vec::new());
    for r in rows {
        d.ctrl_mut().copy_from_slice(r);
        d.step().unwrap();
        let ratios: Vec<f64> = d
            .actuator_force()
            .iter()
            .zip(&limits)
            .map(|(f, l)| f.abs() / l)
            .collect();
        flown.steps_at_limit += usize::from(ratios.iter().any(|&x| x >= 0.999));
        for (p, x) in flown.peak.iter_mut().zip(ratios) {
            *p = p.max(x);
        }
        d.poses().unwrap();
        path.push(scene.actuation.measure::<2>(&d));
        fk.qpos_mut().copy_from_slice(d.qpos());
        for j in &ik.joints {
            fk.qpos_mut()[j.qpos] = r[j.actuator];
        }
        fk.kinematics().unwrap();
        commanded.push(scene.actuation.measure::<2>(&fk));
    }
    flown.deviation_m = path
        .iter()
        .map(|&p| distance_to_polyline(p, &commanded))
        .fold(0.0, f64::max);
    flown
}

#[test]
fn the_damped_arm_flies_its_plans_below_the_force_limits_and_on_the_commanded_path() {
    let scene = Scene::load(repo("tests/scenes/ur_damped.xml"), &Overrides::default()).unwrap();
    assert_eq!(scene.model.actuator_forcerange(1), Some([-150.0, 150.0]));
    for seed in 0..2 {
        let p = plan(
            &scene,
            &PlanConfig {
                method: Method::Underactuated,
                seed,
                threads: 2,
                ..PlanConfig::default()
            },
        )
        .unwrap();
        assert!(p.success, "seed {seed}: {:?}", p.failure);
        let rows: Vec<Vec<f64>> = p.trajectory.iter().map(|r| r.ctrl.clone()).collect();
        let f = replay(&scene, &p.initial_qpos, &rows);
        assert_eq!(
            f.steps_at_limit, 0,
            "seed {seed}: {} steps at a force limit (peaks {:?})",
            f.steps_at_limit, f.peak
        );
        // The law keeps 90% of the limit; the servos' own lag adds a little.
        assert!(
            f.peak.iter().all(|&x| x < 0.97),
            "seed {seed}: peak |force| / limit {:?}",
            f.peak
        );
        assert!(
            f.deviation_m <= scene.tolerance_m,
            "seed {seed}: the flown X_a left the commanded path by {} m (tolerance {} m)",
            f.deviation_m,
            scene.tolerance_m
        );
    }
}

/// The check above can fail: a plan timed blind to force (planned on a copy of the scene
/// whose actuators have no forcerange, so the time law keeps only the joint speed and
/// acceleration limits, as before issue 24), flown on the real arm, pins a servo at its
/// force limit and leaves the commanded path by more than the tolerance.
#[test]
fn a_plan_timed_blind_to_force_saturates_the_damped_arm_and_leaves_its_path() {
    let dir = tempfile::tempdir().unwrap();
    let unlimited = common::variant(
        "tests/scenes/ur_damped.xml",
        dir.path(),
        "ur_unlimited.xml",
        &[
            (
                r#"<position kp="3500" forcerange="-150 150"/>"#,
                r#"<position kp="3500"/>"#,
            ),
            (
                r#"<position kp="3000" forcerange="-28 28"/>"#,
                r#"<position kp="3000"/>"#,
            ),
        ],
    );
    let blind = Scene::load(&unlimited, &Overrides::default()).unwrap();
    assert_eq!(blind.model.actuator_forcerange(1), None);
    let real = Scene::load(repo("tests/scenes/ur_damped.xml"), &Overrides::default()).unwrap();
    let p = plan(
        &blind,
        &PlanConfig {
            method: Method::Underactuated,
            seed: 0,
            threads: 2,
            ..PlanConfig::default()
        },
    )
    .unwrap();
    assert!(p.success, "{:?}", p.failure);
    let rows: Vec<Vec<f64>> = p.trajectory.iter().map(|r| r.ctrl.clone()).collect();
    let f = replay(&real, &p.initial_qpos, &rows);
    assert!(f.steps_at_limit > 100, "peaks {:?}", f.peak);
    assert!(
        f.deviation_m > real.tolerance_m,
        "the flown X_a stayed within {} m of the commanded path",
        f.deviation_m
    );
}
