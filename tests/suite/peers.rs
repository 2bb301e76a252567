//! The peers beside RRT-underactuated (issue 26): each solves a goal with no wrong side,
//! each is deterministic at any thread count, and a plan built knot by knot is stepped by
//! the whole-plan simulation exactly as the peer predicted it.
use crate::common;
use common::{cfg, pendulum, repo};
use contact_rrt::mujoco::Data;
use contact_rrt::planner::peers::knots::{Knots, Reached, Worker};
use contact_rrt::planner::{plan, Failure, Method};
use contact_rrt::sim::Deadline;
use contact_rrt::world::scene::{Overrides, Scene};

fn free_goal() -> Scene {
    Scene::load(repo("tests/fixtures/free_goal.xml"), &Overrides::default()).expect("free_goal")
}

#[test]
fn every_peer_solves_a_goal_with_no_wrong_side() {
    let scene = free_goal();
    for m in Method::PEERS {
        let p = plan(&scene, &cfg(m, 0, 2)).unwrap();
        assert!(p.success, "{m:?}: {:?}", p.failure);
        let o = p.outcome.as_ref().unwrap();
        assert!(
            o.tip_error_m <= scene.tolerance_m,
            "{m:?}: {}",
            o.tip_error_m
        );
        assert_eq!(p.waypoints.last(), Some(&scene.goal_base), "{m:?}");
        assert_eq!(p.waypoints[0], scene.start, "{m:?}");
        assert!(p.stats.rollouts > 0 && p.stats.rollout_steps > 0, "{m:?}");
        assert_eq!(p.max_robot_contact_n(), 0.0, "{m:?}");
    }
}

#[test]
fn a_peer_plan_does_not_depend_on_the_thread_count() {
    let scene = pendulum();
    for m in Method::PEERS {
        let one = plan(&scene, &cfg(m, 2, 1)).unwrap();
        let three = plan(&scene, &cfg(m, 2, 3)).unwrap();
        assert_eq!(one.success, three.success, "{m:?}");
        assert_eq!(one.waypoints, three.waypoints, "{m:?}");
        assert_eq!(one.stats.rollouts, three.stats.rollouts, "{m:?}");
        assert_eq!(one.stats.rollout_steps, three.stats.rollout_steps, "{m:?}");
        assert_eq!(one.trajectory, three.trajectory, "{m:?}");
    }
}

#[test]
fn the_whole_plan_simulation_steps_a_knot_path_as_the_knots_predicted() {
    // Direct actuation: the leg-by-leg simulation from saved states is bit for bit the
    // whole path's, so the peer's own success check and the verification agree exactly.
    let scene = pendulum();
    let p = plan(&scene, &cfg(Method::PredictiveSampling, 1, 2)).unwrap();
    assert!(p.success, "{:?}", p.failure);
    let k = Knots {
        scene: &scene,
        deadline: Deadline::NONE,
    };
    let mut w = Worker::new(&scene).unwrap();
    let Reached::Node(start) = k.initial(&mut w).0 else {
        panic!("no initial state")
    };
    let n = p.waypoints.len();
    let (nodes, stop, _) = k.legs(&mut w, &start, &p.waypoints[1..n - 1]);
    assert!(stop.is_none());
    let (o, _) = k.finish(&mut w, nodes.last().unwrap());
    let v = p.outcome.as_ref().unwrap();
    assert_eq!(o.tip, v.tip);
    assert_eq!(o.base, v.base);
    assert_eq!(o.status, v.status);
}

#[test]
fn a_saved_state_goes_on_bit_for_bit() {
    let scene = pendulum();
    let mut a = Data::new(&scene.model).unwrap();
    scene.start_initial(&mut a).unwrap();
    a.ctrl_mut().copy_from_slice(&[0.3, 1.2]);
    for _ in 0..50 {
        a.step().unwrap();
    }
    let s = a.state();
    let mut b = Data::new(&scene.model).unwrap();
    b.set_state(&s).unwrap();
    for _ in 0..200 {
        a.step().unwrap();
        b.step().unwrap();
    }
    assert_eq!(a.qpos(), b.qpos());
    assert_eq!(a.qvel(), b.qvel());
    assert_eq!(a.time_s(), b.time_s());
    // A state of another model is refused.
    let ur = Scene::load(repo("models/ur5_paper_shelf.xml"), &Overrides::default()).unwrap();
    let mut c = Data::new(&ur.model).unwrap();
    assert!(c.set_state(&s).is_err());
}

#[test]
fn a_peer_out_of_time_says_so() {
    let scene = pendulum();
    let mut c = cfg(Method::KinoRrt, 0, 2);
    c.time_limit_s = 0.0;
    let p = plan(&scene, &c).unwrap();
    assert!(!p.success);
    assert!(
        matches!(p.failure, Some(Failure::PeerTimeLimit { .. })),
        "{:?}",
        p.failure
    );
    assert!(p
        .failure
        .unwrap()
        .to_string()
        .starts_with("time limit of 0 s reached"));
}

#[test]
fn method_names_and_groups_parse() {
    assert_eq!(Method::parse_list("mpc").unwrap().len(), 4);
    assert_eq!(
        Method::parse_list("kinodynamic").unwrap(),
        [Method::KinoRrt, Method::Sst]
    );
    assert_eq!(Method::parse_list("all").unwrap().len(), 9);
    assert_eq!(
        Method::parse_list("underactuated,cem-pinned,underactuated").unwrap(),
        [Method::Underactuated, Method::CemPinned]
    );
    let e = Method::parse_list("mcp").unwrap_err();
    assert!(e.contains("unknown method \"mcp\""), "{e}");
}
