//! A part that will not rest does not block the plan (issue 24): lightly damped ropes,
//! chains and pendulums (tests/scenes/*_light.xml, chain_board.xml) plan with the default
//! limits; the carrier's damping hold calms a swinging pendulum within the motion limits;
//! a part still moving at crrt_max_dwell goes on to its contact phase and the whole-plan
//! simulation decides. Real MuJoCo.
use crate::common;
use common::repo;
use contact_rrt::mujoco::Data;
use contact_rrt::planner::{plan, Method, Plan, PlanConfig};
use contact_rrt::sim::{Deadline, Sim};
use contact_rrt::world::damping::ActiveDamping;
use contact_rrt::world::rest::{Rest, RestWatch};
use contact_rrt::world::scene::{Overrides, Scene};

fn load(name: &str, over: &Overrides) -> Scene {
    Scene::load(repo(&format!("tests/scenes/{name}.xml")), over)
        .unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn plan_seed(scene: &Scene, seed: u64) -> Plan {
    plan(
        scene,
        &PlanConfig {
            // The paper's rule, whose wait at p these scenes test (the default's
            // shaped transit: tests/suite/real_state.rs).
            method: Method::UnderactuatedRest,
            seed,
            threads: 2,
            ..PlanConfig::default()
        },
    )
    .unwrap()
}

/// The plan verified with no robot contact, and waited at p (steps of its simulation).
fn assert_verified(name: &str, seed: u64, p: &Plan) -> usize {
    assert!(p.success, "{name} seed {seed}: {:?}", p.failure);
    let o = p.outcome.as_ref().unwrap();
    assert_eq!(p.max_robot_contact_n(), 0.0, "{name} seed {seed}");
    assert!(
        o.tip_error_m <= 0.03,
        "{name} seed {seed}: {}",
        o.tip_error_m
    );
    let dwell = p.stats.last_verify_phases.dwell;
    assert!(dwell > 0, "{name} seed {seed}: no wait at p");
    dwell
}

#[test]
fn a_lightly_damped_rope_and_chain_plan_with_the_default_dwell() {
    // Before issue 24 both failed every seed: "the part was still moving ... after waiting
    // the longest dwell of 20 s at the pseudo goal".
    for name in ["rope_light", "chain_board"] {
        let scene = load(name, &Overrides::default());
        assert_eq!(scene.limits.max_dwell_s, 20.0, "{name}: default limits");
        for seed in 0..2 {
            let p = plan_seed(&scene, seed);
            let dwell = assert_verified(name, seed, &p);
            let dt = scene.model.timestep_s();
            // The plan never waits much past crrt_max_dwell (the carrier's way back to p
            // after damping takes about a second).
            assert!(
                dwell as f64 * dt < 22.0,
                "{name} seed {seed}: {dwell} steps"
            );
        }
    }
}

#[test]
fn a_pendulum_with_a_tenth_of_the_damping_plans() {
    let scene = load("pendulum_light", &Overrides::default());
    for seed in 0..3 {
        assert_verified("pendulum_light", seed, &plan_seed(&scene, seed));
    }
}

/// The pendulum of pendulum_light.xml at rest at `p`, its hinge kicked to 1 rad/s.
fn kicked<'a, 'm>(scene: &'a Scene, data: &'a mut Data<'m>, p: [f64; 2]) -> Sim<'a, 'm, 2> {
    let sim = Sim::start(scene, data, p, Deadline::NONE)
        .unwrap()
        .recorded();
    let n = sim.data.qvel().len();
    sim.data.qvel_mut()[n - 1] = 1.0;
    sim
}

#[test]
fn the_carrier_calms_a_swinging_pendulum_within_the_motion_limits() {
    let scene = load("pendulum_light", &Overrides::default());
    let p = [1.4, 0.8];
    assert!(!scene.region.in_contact_region(p));
    let rest = Rest::default();
    // Held still, the pendulum swings on for 15 s.
    let mut data = Data::new(&scene.model).unwrap();
    let mut held = kicked(&scene, &mut data, p);
    assert!(!held.hold_until_rest(p, 15.0, &rest).unwrap());
    // Damped by the carrier, it is at rest within 15 s.
    let mut data = Data::new(&scene.model).unwrap();
    let mut damped = kicked(&scene, &mut data, p);
    let rule = ActiveDamping::default();
    let calm = damped.damp_until_rest(p, 15.0, &rest, &rule).unwrap();
    let left = RestWatch::fastest(damped.data.qvel());
    assert!(calm, "still {left} after 15 s");
    let steps = damped.steps;
    let dt = scene.model.timestep_s();
    assert!(steps as f64 * dt < 16.0, "{steps} steps");
    // The commanded X_a (ctrl is X_a here) keeps the speed and acceleration limits, stays
    // outside C, and ends back at p.
    let rows = damped.into_rows().unwrap();
    let at: Vec<[f64; 2]> = rows.iter().map(|r| [r.ctrl[0], r.ctrl[1]]).collect();
    let lim = &scene.limits;
    let mut moved: f64 = 0.0;
    for w in at.windows(3) {
        let v = ((w[2][0] - w[1][0]).hypot(w[2][1] - w[1][1])) / dt;
        let a = (w[2][0] - 2.0 * w[1][0] + w[0][0]).hypot(w[2][1] - 2.0 * w[1][1] + w[0][1])
            / (dt * dt);
        assert!(v <= lim.max_speed_mps * (1.0 + 1e-6), "speed {v}");
        assert!(a <= lim.max_accel_mps2 * (1.0 + 1e-6), "acceleration {a}");
        assert!(
            !scene.region.in_contact_region(w[2]),
            "into C at {:?}",
            w[2]
        );
        moved = moved.max((w[2][0] - p[0]).abs());
    }
    assert!(moved > 1e-3, "the carrier never moved ({moved} m)");
    let last = at.last().unwrap();
    assert!((last[0] - p[0]).abs() < 1e-8 && last[1] == p[1], "{last:?}");
}

#[test]
fn a_rope_still_swinging_at_a_short_dwell_goes_on_and_the_simulation_decides() {
    // rope_dwell.xml swings 10 - 15 s; with a 4 s dwell the plan no longer stops at p: the
    // contact phase starts from the rope's state there and the settle decides.
    let short = load(
        "rope_dwell",
        &Overrides {
            max_dwell_s: Some(4.0),
            ..Overrides::default()
        },
    );
    let p = plan_seed(&short, 0);
    if let Some(f) = &p.failure {
        let f = f.to_string();
        assert!(!f.contains("raise crrt_max_dwell"), "{f}");
    }
    // Its simulation ran past p: the contact phase and the settle were simulated.
    let ph = p.stats.last_verify_phases;
    assert!(ph.dwell as f64 * short.model.timestep_s() <= 4.0 + 1e-9);
    assert!(ph.contact > 0 && ph.settle > 0, "{ph:?}");
}
