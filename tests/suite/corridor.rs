//! The contact phase's corridor (issue 34, item 5) and the scenes that needed it: the part
//! at rest as balls around X_a, the keep-out that sweeps them (`Keepout::Part`), the
//! rollouts' screen for a part struck off its path, and the hard scenes of
//! tests/scenes/hard/ planned with real MuJoCo.
use crate::common::{self, repo};
use contact_rrt::mujoco::Data;
use contact_rrt::planner::{plan, Method};
use contact_rrt::sim::{rollout, Candidate, Deadline, RolloutParams, Status};
use contact_rrt::with_scene;
use contact_rrt::world::region::Keepout;
use contact_rrt::world::scene::{AnyScene, Overrides, Scene};

fn cubby() -> Scene {
    Scene::load(repo("tests/scenes/cubby.xml"), &Overrides::default()).unwrap()
}

#[test]
fn the_pendulum_at_rest_is_covered_by_its_balls_and_nothing_else() {
    let scene = common::pendulum();
    let balls = &scene.region.part;
    assert!(!balls.is_empty());
    // The rod hangs from X_a to 0.48 m below it, of radius 0.02 m: the rod's cross-section
    // at every point of its axis lies inside a ball, and no ball reaches past its ends.
    for k in 0..=48 {
        let z = -0.01 * k as f64;
        let covered = balls.iter().any(|b| {
            let d2 = b.offset[0].powi(2) + b.offset[1].powi(2) + (b.offset[2] - z).powi(2);
            d2 + 0.02f64.powi(2) <= b.radius.powi(2) + 1e-12
        });
        assert!(covered, "the rod's axis at z {z} is not covered");
    }
    for b in balls {
        assert!(
            b.offset[0].abs() < 1e-6 && b.offset[1].abs() < 1e-6,
            "{b:?}"
        );
        assert!(
            b.offset[2] <= 1e-9 && b.offset[2] - b.radius >= -0.48 - 0.05,
            "{b:?}"
        );
    }
}

#[test]
fn the_corridor_keeps_the_hanging_part_off_the_cubby_floor() {
    let scene = cubby();
    let r = &scene.region;
    // Inside the cubby at z 1.165 the pendulum hangs clear of its floor (top 0.6); at
    // z 1.0 the carrier is clear but the pendulum would be in the floor.
    let band = [1.25, 1.165];
    let low = [1.25, 1.0];
    assert!(r.segment_free(band, band, Keepout::Part));
    assert!(r.segment_free(low, low, Keepout::Obstacles));
    assert!(!r.segment_free(low, low, Keepout::Part));
    // Through the opening at the band's height, not from below it.
    assert!(r.segment_free([-0.25, 1.165], band, Keepout::Part));
    assert!(!r.segment_free([-0.25, 0.8], band, Keepout::Part));
}

#[test]
fn a_rollout_that_strikes_the_part_is_seen_off_its_path() {
    let scene = cubby();
    let mut data = Data::new(&scene.model).unwrap();
    let tol = scene.tolerance_m;
    let run = |c: &Candidate<2>, data: &mut Data| {
        rollout::rollout(&scene, data, c, &RolloutParams::default(), Deadline::NONE)
    };
    // Through the opening at the band's height, back down-left (the search's plan, seed
    // 0).
    let gentle = Candidate {
        p: [-0.29, 1.5],
        via: vec![[0.31, 1.17], [1.43, 1.13]],
        g: scene.goal_base,
        speed_mps: 0.45,
    };
    let o = run(&gentle, &mut data);
    assert_eq!(o.status, Status::Settled);
    assert!(o.tip_error_m < tol, "{o:?}");
    assert!(
        o.off_path_m < 0.01,
        "the laid part strayed {} m",
        o.off_path_m
    );
    // In low and up: the tip lands, but the pendulum is driven into the floor and knocks
    // the carrier off its path (a rollout of the search, seed 1).
    let struck = Candidate {
        p: [-0.14, 0.92],
        via: vec![[1.31, 1.04]],
        g: scene.goal_base,
        speed_mps: 0.52,
    };
    let o = run(&struck, &mut data);
    assert!(o.tip_error_m < tol, "{o:?}");
    assert!(
        o.off_path_m > tol,
        "the struck part strayed only {} m",
        o.off_path_m
    );
}

#[test]
fn the_cubby_plans_within_its_first_batches_through_the_corridor() {
    let scene = cubby();
    for seed in 0..3 {
        let p = plan(&scene, &common::cfg(Method::Underactuated, seed, 2)).unwrap();
        assert!(p.success, "seed {seed}: {:?}", p.failure);
        let c = p.candidate.as_ref().unwrap();
        assert!(!c.via.is_empty(), "seed {seed}: a straight contact phase");
        // No straight phase can trail the part in: via points join from the first batch.
        assert!(
            p.stats.batches <= 3,
            "seed {seed}: {} batches",
            p.stats.batches
        );
        assert!(
            !p.stats.rest_fallback,
            "seed {seed}: the paper's rule was needed"
        );
    }
}

/// The hard scenes planned in the test suite: all but `rope_over_bar_tight.xml`, which
/// takes 5-17 s a plan (benched in docs/benchmarks.md, "The hard scenes").
const HARD: [&str; 6] = [
    "cabinet_lip",
    "cabinet_lip_deep",
    "chain_beam_3d",
    "chain_beam_3d_stops",
    "rope_over_bar",
    "rope_over_bar_low",
];

#[test]
fn every_hard_scene_plans_and_lands() {
    for name in HARD {
        let path = repo(&format!("tests/scenes/hard/{name}.xml"));
        let any = AnyScene::load(&path, &Overrides::default()).unwrap();
        with_scene!(&any, scene => {
            let p = plan(scene, &common::cfg(Method::Underactuated, 0, 2)).unwrap();
            assert!(p.success, "{name}: {:?}", p.failure);
            let o = p.outcome.as_ref().unwrap();
            assert!(o.tip_error_m <= scene.tolerance_m, "{name}: {o:?}");
            assert_eq!(p.max_robot_contact_n(), 0.0, "{name}: the robot touched");
        });
    }
}

#[test]
fn under_a_deep_lip_no_straight_phase_exists_and_via_points_go_round() {
    let scene = Scene::load(
        repo("tests/scenes/hard/cabinet_lip_deep.xml"),
        &Overrides::default(),
    )
    .unwrap();
    let p = plan(&scene, &common::cfg(Method::Underactuated, 0, 2)).unwrap();
    assert!(p.success, "{:?}", p.failure);
    let c = p.candidate.as_ref().unwrap();
    // From any p in the band the leg straight to g runs the carrier into the lip.
    assert!(
        !scene
            .region
            .segment_free(c.p, scene.goal_base, Keepout::Obstacles),
        "{c:?}"
    );
    assert!(!c.via.is_empty(), "{c:?}");
}

#[test]
fn a_pocket_outside_c_that_no_path_enters_is_found() {
    // Under the tight ceiling the part's reach closes C over the bar: the space beyond
    // the table outside C is a pocket the start's side cannot reach.
    let scene = Scene::load(
        repo("tests/scenes/hard/rope_over_bar_tight.xml"),
        &Overrides::default(),
    )
    .unwrap();
    let r = &scene.region;
    let reached = r.reached_outside_c(scene.start);
    let beyond = [1.45, 1.45];
    assert!(!r.in_contact_region(beyond));
    assert!(r.in_pocket(&reached, beyond));
    let near = [-0.7, 1.0];
    assert!(!r.in_contact_region(near));
    assert!(!r.in_pocket(&reached, near));
    // On the default pendulum every point outside C is reached.
    let pendulum = common::pendulum();
    let reached = pendulum.region.reached_outside_c(pendulum.start);
    for q in [[1.2, 1.2], [-0.5, 1.5], [1.4, 0.7]] {
        assert!(!pendulum.region.in_contact_region(q), "{q:?}");
        assert!(!pendulum.region.in_pocket(&reached, q), "{q:?}");
    }
}
