//! The default search, RRT-underactuated from the real state at p (issue 34): its contact
//! phase starts on arrival at p, from the state the whole-plan simulation reached there,
//! and is accepted on that simulation alone, which must lay the part in place gently.
use crate::common;
use common::cfg;
use contact_rrt::planner::{plan, Method};
use contact_rrt::world::geometry::dist;
use contact_rrt::world::scene::{Overrides, Scene};

/// The speed of the tip relative to X_a over the rows `i - 1 .. i + 1`, m/s: the part's
/// swing.
fn swing_speed(p: &contact_rrt::planner::Plan, i: usize) -> f64 {
    let (a, b) = (&p.trajectory[i - 1], &p.trajectory[i + 1]);
    let rel = |r: &contact_rrt::sim::Row| [r.tip[0] - r.base[0], r.tip[1] - r.base[1]];
    dist(rel(a), rel(b)) / (b.t - a.t)
}

#[test]
fn the_contact_phase_starts_on_arrival_and_lays_the_part_gently() {
    let scene = common::pendulum();
    let gentle = (15.0 * scene.part_weight_n()).max(2.0);
    let (mut ours, mut rest) = (Vec::new(), Vec::new());
    let mut moving_at_p = 0;
    for seed in 0..4 {
        let p = plan(&scene, &cfg(Method::Underactuated, seed, 2)).unwrap();
        assert!(p.success, "seed {seed}: {:?}", p.failure);
        let ph = p.stats.last_verify_phases;
        assert_eq!(
            ph.path + ph.dwell + ph.contact + ph.settle,
            p.trajectory.len(),
            "seed {seed}: the phases are the plan's rows"
        );
        // Gentle and on its path: the acceptance of the real-state search.
        assert!(
            p.flown.part_obstacle_peak_n <= gentle,
            "seed {seed}: {:?}",
            p.flown
        );
        assert!(p.flown.max_deviation_m <= scene.tolerance_m, "seed {seed}");
        if ph.dwell == 0 && swing_speed(&p, ph.path) > 0.01 {
            moving_at_p += 1;
        }
        ours.push(p.trajectory.len());
        let r = plan(&scene, &cfg(Method::UnderactuatedRest, seed, 2)).unwrap();
        assert!(r.success, "seed {seed}, rest at p: {:?}", r.failure);
        assert!(
            r.stats.last_verify_phases.dwell > 0,
            "the paper's rule waits at p"
        );
        rest.push(r.trajectory.len());
    }
    // Planned from a part still swinging at p, not waited for.
    assert!(
        moving_at_p >= 2,
        "{moving_at_p} of 4 plans left p with the part moving"
    );
    ours.sort();
    rest.sort();
    assert!(
        ours[1] + ours[2] < rest[1] + rest[2],
        "the median motion, steps: {ours:?} against the paper's rule {rest:?}"
    );
}

#[test]
fn a_lightly_damped_part_arrives_at_p_nearly_still() {
    // A light pendulum: damped ratio about 0.03, so a transit at the limits leaves it
    // swinging for many seconds unless shaped.
    let path = common::repo("tests/scenes/pendulum_light.xml");
    let scene = Scene::load(&path, &Overrides::default()).unwrap();
    assert!(
        scene.modes.iter().any(|m| m.zeta < 0.2),
        "the scene's modes: {:?}",
        scene.modes
    );
    let p = plan(&scene, &cfg(Method::Underactuated, 0, 2)).unwrap();
    assert!(p.success, "{:?}", p.failure);
    let ph = p.stats.last_verify_phases;
    if ph.dwell == 0 {
        // Shaped: the swing at p is a small part of the one the leg's peak speed would
        // leave (the tip's swing speed at p against X_a's peak speed).
        let v = swing_speed(&p, ph.path);
        assert!(
            v < 0.25 * p.flown.peak_speed_mps,
            "swing {v} m/s at p, X_a's peak {} m/s",
            p.flown.peak_speed_mps
        );
    }
}

#[test]
fn a_polished_end_lays_the_tip_closer_within_the_base_tolerance() {
    let scene = common::pendulum();
    let (mut polished, mut plain) = (0.0, 0.0);
    for seed in 0..4 {
        let p = plan(&scene, &cfg(Method::Underactuated, seed, 2)).unwrap();
        let mut c = cfg(Method::Underactuated, seed, 2);
        c.real_state.polish = false;
        let q = plan(&scene, &c).unwrap();
        assert!(p.success && q.success, "seed {seed}");
        let (o, oq) = (p.outcome.as_ref().unwrap(), q.outcome.as_ref().unwrap());
        // The unpolished plan ends at X_a(g); a polished one at most half the tolerance
        // off it, its base still within the tolerance.
        assert_eq!(q.candidate.as_ref().unwrap().g, scene.goal_base);
        let g = p.candidate.as_ref().unwrap().g;
        assert!(dist(g, scene.goal_base) <= 0.5 * scene.tolerance_m + 1e-12);
        assert!(
            o.base_error_m <= scene.tolerance_m,
            "seed {seed}: {}",
            o.base_error_m
        );
        assert!(o.tip_error_m <= oq.tip_error_m, "seed {seed}");
        // Its commanded path ends where it flew.
        assert_eq!(*p.waypoints.last().unwrap(), g);
        polished += o.tip_error_m;
        plain += oq.tip_error_m;
    }
    // The pendulum's tip cannot reach the goal with X_a at g (7-10 mm off).
    assert!(plain / 4.0 > 0.007, "{plain}");
    assert!(
        polished < 0.85 * plain,
        "mean tip error {polished} against {plain} (sums)"
    );
}

#[test]
fn the_way_to_p_turns_its_corners_at_speed_outside_c_and_is_measured_on_its_curve() {
    use contact_rrt::world::region::Keepout;
    let scene = common::pendulum();
    let (v, a) = (scene.limits.max_speed_mps, scene.limits.max_accel_mps2);
    let dt = scene.model.timestep_s();
    let mut saved_s = 0.0;
    for seed in 0..4 {
        let p = plan(&scene, &cfg(Method::Underactuated, seed, 2)).unwrap();
        assert!(p.success, "seed {seed}: {:?}", p.failure);
        let c = p.candidate.as_ref().unwrap();
        let end = p.waypoints.iter().position(|w| *w == c.p).unwrap();
        let path = p.waypoints[..=end].to_vec();
        let blended = scene.blended_law(path.clone()).unwrap();
        let stops = scene.law(path.clone(), v, a).unwrap();
        // The whole-plan simulation flew the blended law to p.
        let steps = p.stats.last_verify_phases.path;
        assert_eq!(
            steps,
            (blended.duration_s() / dt).ceil() as usize,
            "seed {seed}"
        );
        // Its command never entered C, corners cut and all.
        let n = (blended.duration_s() / dt).ceil() as usize;
        for k in 1..=n {
            let (q0, q1) = (blended.at((k - 1) as f64 * dt), blended.at(k as f64 * dt));
            assert!(
                scene.region.segment_free(q0, q1, Keepout::ContactRegion),
                "seed {seed}: the command enters C at {:.3} s",
                k as f64 * dt
            );
        }
        // Measured on the curve it was commanded along, X_a stays within millimetres;
        // against the waypoints' corners it would be centimetres off.
        assert!(
            p.flown.max_deviation_m < 0.005,
            "seed {seed}: {}",
            p.flown.max_deviation_m
        );
        saved_s += stops.duration_s() - blended.duration_s();
    }
    // Every RRT path of these seeds has a corner; a whole blend saves a ramp (0.27 s).
    assert!(saved_s > 4.0 * 0.2, "saved {saved_s} s over 4 seeds");
}
