//! User scenes (tests/scenes/): every family plans or is refused as it should, with real
//! MuJoCo; every tree edge, contact-phase leg and verified trajectory keeps the carrier off
//! the obstacles; no verified plan has a robot-obstacle contact.
use crate::common;
use assert_cmd::Command;
use common::{pendulum_variant, repo};
use contact_rrt::mujoco::{Data, Model};
use contact_rrt::planner::{plan, Method, Plan, PlanConfig};
use contact_rrt::sim::Deadline;
use contact_rrt::sim::{rollout, Candidate, RolloutParams, Sim, Status};
use contact_rrt::world::geometry::{lerp, Point};
use contact_rrt::world::region::Keepout;
use contact_rrt::world::scene::{Custom, Overrides, Scene, SceneSpec};

const FEASIBLE: [&str; 14] = [
    "body_offset",
    "capsule_beam",
    "cubby",
    "double_pendulum",
    "ellipsoid_mound",
    "floor_plane",
    "mesh_wedge",
    "rope_dwell",
    "round_bar",
    "sphere_boulder",
    "start_in_c",
    "tilted_ramp",
    "two_obstacles",
    "zx_order",
];

fn load(name: &str, over: &Overrides) -> Scene {
    Scene::load(repo(&format!("tests/scenes/{name}.xml")), over)
        .unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn cfg(seed: u64) -> PlanConfig {
    PlanConfig {
        method: Method::Underactuated,
        seed,
        threads: 2,
        ..PlanConfig::default()
    }
}

/// The carrier stays off every obstacle along `path` (exact check, then dense samples).
fn assert_carrier_clear(scene: &Scene, name: &str, path: &[Point<2>], what: &str) {
    let region = &scene.region;
    for w in path.windows(2) {
        assert!(
            region.segment_free(w[0], w[1], Keepout::Obstacles),
            "{name}: {what} leg {:?} -> {:?} hits an obstacle",
            w[0],
            w[1]
        );
        for k in 0..=50 {
            let q = lerp(w[0], w[1], k as f64 / 50.0);
            assert!(!region.in_obstacle(q), "{name}: {what} at {q:?}");
        }
    }
}

fn check_plan(scene: &Scene, name: &str, p: &Plan) {
    let o = p.outcome.as_ref().unwrap();
    assert!(p.success, "{name}: {:?}", p.failure);
    assert!(o.tip_error_m <= scene.tolerance_m, "{name}");
    assert_eq!(
        p.max_robot_contact_n(),
        0.0,
        "{name}: a verified plan touched"
    );
    // The RRT tree keeps out of C.
    for (a, b) in p.tree.edges() {
        assert!(
            scene.region.segment_free(a, b, Keepout::ContactRegion),
            "{name}: tree edge {a:?} -> {b:?} enters C"
        );
    }
    let c = p.candidate.as_ref().unwrap();
    assert!(!scene.region.in_contact_region(c.p), "{name}: p inside C");
    // The whole actuated path, contact phase and escape included, keeps the carrier clear.
    assert_carrier_clear(scene, name, &p.waypoints, "planned path");
    // So does the simulated base, every step of the verifying simulation.
    for r in &p.trajectory {
        assert!(
            scene.region.obstacle_distance(r.base) > 0.0,
            "{name}: simulated base inside an obstacle at t = {}",
            r.t
        );
    }
}

#[test]
fn every_feasible_scene_plans_with_three_seeds_and_the_robot_never_touches() {
    for name in FEASIBLE {
        let scene = load(name, &Overrides::default());
        for seed in 0..3 {
            let p = plan(&scene, &cfg(seed)).unwrap();
            check_plan(&scene, name, &p);
        }
    }
}

#[test]
fn the_cubby_needs_a_via_point_and_gets_one() {
    let scene = load("cubby", &Overrides::default());
    for seed in 0..3 {
        let p = plan(&scene, &cfg(seed)).unwrap();
        check_plan(&scene, "cubby", &p);
        let c = p.candidate.unwrap();
        assert!(!c.via.is_empty(), "seed {seed}: a straight contact phase");
    }
}

#[test]
fn a_swinging_rope_is_waited_for() {
    let scene = load("rope_dwell", &Overrides::default());
    assert_eq!(scene.limits.max_dwell_s, 30.0);
    let p = plan(&scene, &cfg(0)).unwrap();
    check_plan(&scene, "rope_dwell", &p);
    // With a 4 s dwell the rope still swings when p -> g starts: the plan goes on from
    // there (tests/suite/swinging_part.rs).
}

#[test]
fn a_start_inside_c_first_moves_out_and_the_plan_includes_the_move() {
    let scene = load("start_in_c", &Overrides::default());
    assert!(scene.region.in_contact_region(scene.start));
    let e = scene.escape.expect("an escape point");
    assert!(!scene.region.in_contact_region(e));
    let p = plan(&scene, &cfg(0)).unwrap();
    check_plan(&scene, "start_in_c", &p);
    assert_eq!(p.waypoints[0], scene.start);
    assert_eq!(p.waypoints[1], e);
}

#[test]
fn offsets_and_actuator_order_change_nothing_physical() {
    let base = common::pendulum();
    let want = plan(&base, &cfg(0)).unwrap();
    let want_tip = want.outcome.unwrap().tip;
    for name in ["zx_order", "body_offset"] {
        let scene = load(name, &Overrides::default());
        assert_eq!(scene.goal_base, base.goal_base);
        let p = plan(&scene, &cfg(0)).unwrap();
        check_plan(&scene, name, &p);
        let tip = p.outcome.unwrap().tip;
        assert!(
            (tip[0] - want_tip[0]).abs() < 1e-6 && (tip[1] - want_tip[1]).abs() < 1e-6,
            "{name}: {tip:?} vs the default scene's {want_tip:?}"
        );
    }
}

#[test]
fn round_and_tilted_obstacles_are_measured_exactly() {
    // The goal tip of the round bar lies within millimetres of its true surface, where the
    // old bounding box put it 0.27 m away.
    let bar = load("round_bar", &Overrides::default());
    let d = bar.obstacles[0].solid.signed_distance(bar.goal_tip).abs();
    assert!(d < 0.02, "round bar: {d}");
    let ramp = load("tilted_ramp", &Overrides::default());
    let d = ramp.obstacles[0].solid.signed_distance(ramp.goal_tip).abs();
    assert!(d < 0.02, "ramp: {d}");
    // Kinds are reported as MuJoCo names them.
    let kinds: Vec<_> = [
        "mesh_wedge",
        "ellipsoid_mound",
        "floor_plane",
        "capsule_beam",
    ]
    .iter()
    .map(|n| load(n, &Overrides::default()).obstacles[0].solid.kind)
    .collect();
    assert_eq!(kinds, ["mesh", "ellipsoid", "plane", "capsule"]);
}

#[test]
fn a_rollout_that_drives_the_base_into_the_shelf_is_a_robot_contact() {
    let scene = common::pendulum();
    let model = &scene.model;
    let mut data = Data::new(model).unwrap();
    // Bypass the sampler: drive the base sideways into the shelf's left face.
    let c = Candidate {
        p: [0.2, 0.65],
        via: vec![],
        g: [0.5, 0.65],
        speed_mps: 0.3,
    };
    let o = rollout::rollout(
        &scene,
        &mut data,
        &c,
        &RolloutParams::default(),
        Deadline::NONE,
    );
    assert!(
        matches!(o.status, Status::RobotContact(_)),
        "{:?}",
        o.status
    );
    assert!(o.robot_contact_n > 0.0);
    // The whole-plan simulation runs on through the contact and names it.
    let mut data = Data::new(model).unwrap();
    let mut sim = Sim::start(&scene, &mut data, c.p, Deadline::NONE)
        .unwrap()
        .recorded();
    let _ = sim.follow(&c.contact_phase_law(&scene).unwrap());
    let o = sim.conclude(Ok(true));
    let Status::RobotContact(why) = &o.status else {
        panic!("{:?}", o.status)
    };
    assert!(
        why.contains("robot geom `base` touched obstacle `shelf` with")
            && why.contains(" N at t = "),
        "{why}"
    );
}

#[test]
fn a_tolerance_just_above_the_error_floor_plans() {
    // Every default-scene plan ends about 8 mm from the goal tip; 12 mm must plan.
    let scene = Scene::load(
        repo("models/pendulum_shelf.xml"),
        &Overrides {
            tolerance_m: Some(0.012),
            ..Overrides::default()
        },
    )
    .unwrap();
    for seed in 0..5 {
        let p = plan(&scene, &cfg(seed)).unwrap();
        assert!(p.success, "seed {seed}: {:?}", p.failure);
        assert!(p.accept_margin_m < 0.012);
    }
}

#[test]
fn a_scene_builds_from_a_model_and_a_spec_without_custom_keys() {
    let path = repo("models/pendulum_shelf.xml");
    let model = Model::from_xml(&path).unwrap();
    let mut spec = SceneSpec::<2>::parse(&Custom::of_model(&model), &Overrides::default()).unwrap();
    spec.tolerance_m = 0.02;
    let scene = Scene::build(path.clone(), model, spec).unwrap();
    assert_eq!(scene.tolerance_m, 0.02);
    let p = plan(&scene, &cfg(1)).unwrap();
    assert!(p.success, "{:?}", p.failure);
}

/// `contact-rrt plan SCENE` on a refused scene: exit 2 and the message.
fn refused(name: &str) -> String {
    let out = Command::cargo_bin("contact-rrt")
        .unwrap()
        .args(["plan"])
        .arg(repo(&format!("tests/scenes/refused/{name}.xml")))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr).trim().to_string();
    assert_eq!(out.status.code(), Some(2), "{name}: {err}");
    assert_eq!(err.lines().count(), 1, "{name}: {err}");
    err
}

#[test]
fn scenes_that_cannot_be_planned_are_refused_by_name() {
    let cases = [
        (
            "motor_actuators",
            &["`act_x`", "is a motor", "position actuators"][..],
        ),
        ("hinge_not_slide", &["`act_x`", "joint `x`, a hinge joint"]),
        (
            "goal_outside_ctrlrange",
            &["X_a(g) x", "`act_x`'s ctrlrange -1 .. 0.36"],
        ),
        (
            "bounds_outside_ctrlrange",
            &["crrt_bounds x_max = 1.8", "`act_x`'s ctrlrange"],
        ),
        ("axis_not_xz", &["slide joint `x`", "neither x nor z"]),
        ("unsupported_obstacle", &["obstacle geom", "height field"]),
    ];
    for (name, wants) in cases {
        let err = refused(name);
        for w in wants {
            assert!(err.contains(w), "{name}: want {w:?} in {err}");
        }
    }
}

#[test]
fn bench_over_the_suite_prints_one_row_per_scene_and_creates_its_out_dir() {
    let tmp = tempfile::tempdir().unwrap();
    let out_dir = tmp.path().join("new").join("bench");
    let out = Command::cargo_bin("contact-rrt")
        .unwrap()
        .args([
            "bench",
            "--trials",
            "1",
            "--method",
            "underactuated",
            "--threads",
            "2",
        ])
        .arg(repo("tests/scenes"))
        .arg("--out")
        .arg(&out_dir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let table = String::from_utf8_lossy(&out.stdout);
    for name in FEASIBLE {
        let row = table
            .lines()
            .find(|l| l.starts_with(&format!("| {name}.xml |")))
            .unwrap_or_else(|| panic!("no row for {name}: {table}"));
        assert!(row.contains("| 1/1 |"), "{row}");
    }
    assert!(out_dir.join("table.md").exists() && out_dir.join("bench.json").exists());
    assert!(out_dir.join("plan_time_cubby.svg").exists());
}

#[test]
fn a_zero_contact_buffer_is_refused_because_mujoco_would_skip_every_contact() {
    let xml = std::fs::read_to_string(repo("models/pendulum_shelf.xml")).unwrap();
    let d = tempfile::tempdir().unwrap();
    let f = d.path().join("no_contacts.xml");
    std::fs::write(
        &f,
        xml.replace(
            r#"<size nconmax="20" njmax="60"/>"#,
            r#"<size nconmax="0" njmax="60"/>"#,
        ),
    )
    .unwrap();
    let e = Scene::load(&f, &Overrides::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("nconmax=\"0\"") && e.contains("skip every contact"),
        "{e}"
    );
}

#[test]
fn a_jointless_child_of_the_carrier_is_robot_not_part() {
    let d = tempfile::tempdir().unwrap();
    let f = pendulum_variant(
        d.path(),
        "finger.xml",
        &[(
            r#"<body name="pendulum" pos="0 0 0">"#,
            r#"<body name="tool"><geom name="finger" type="capsule" fromto="0.05 0 0 0.05 0 -0.37" size="0.01"/></body>
      <body name="pendulum" pos="0 0 0">"#,
        )],
    );
    let scene = Scene::load(&f, &Overrides::default()).unwrap();
    let finger = scene
        .model
        .id(contact_rrt::mujoco::ObjType::Geom, "finger")
        .unwrap();
    assert_eq!(
        scene.contacts.roles()[finger],
        contact_rrt::world::scene::GeomRole::Robot
    );
    // It moves with the carrier: one of its balls, not part of the reach (the rod's 0.5 m).
    assert_eq!(scene.region.carrier.len(), 2);
    assert!((scene.reach_m() - 0.5).abs() < 1e-9, "{}", scene.reach_m());
}

#[test]
fn the_robot_may_not_touch_static_geoms_that_are_not_listed_obstacles() {
    let d = tempfile::tempdir().unwrap();
    let f = pendulum_variant(
        d.path(),
        "post.xml",
        &[(
            r#"<body name="base" pos="0 0 0">"#,
            r#"<geom name="post" type="box" pos="0 0 1.4" size="0.05 0.05 0.05"/>
    <body name="base" pos="0 0 0">"#,
        )],
    );
    let scene = Scene::load(&f, &Overrides::default()).unwrap();
    let c = Candidate {
        p: [-0.4, 1.4],
        via: vec![],
        g: [0.0, 1.4],
        speed_mps: 0.3,
    };
    let mut data = Data::new(&scene.model).unwrap();
    let mut sim = Sim::start(&scene, &mut data, c.p, Deadline::NONE)
        .unwrap()
        .recorded();
    let _ = sim.follow(&c.contact_phase_law(&scene).unwrap());
    let o = sim.conclude(Ok(true));
    let Status::RobotContact(why) = &o.status else {
        panic!("{:?}", o.status)
    };
    assert!(
        why.contains("static geom (not in crrt_obstacles) `post`"),
        "{why}"
    );
}

#[test]
fn slides_off_the_carrier_chain_and_tilted_axes_are_refused() {
    let d = tempfile::tempdir().unwrap();
    let tilted = pendulum_variant(
        d.path(),
        "tilted.xml",
        &[(
            r#"axis="1 0 0" damping="140""#,
            r#"axis="1 0 0.001" damping="140""#,
        )],
    );
    let e = Scene::load(&tilted, &Overrides::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("neither x nor z"), "{e}");
    let sibling = pendulum_variant(
        d.path(),
        "sibling.xml",
        &[
            (
                r#"<joint name="x" type="slide" axis="1 0 0" damping="140" range="-1 1.6"/>"#,
                "",
            ),
            (
                r#"<body name="base" pos="0 0 0">"#,
                r#"<body name="xcar"><joint name="x" type="slide" axis="1 0 0" damping="140" range="-1 1.6"/><geom type="sphere" size="0.01" mass="0.1" contype="0" conaffinity="0"/></body>
    <body name="base" pos="0 0 0">"#,
            ),
        ],
    );
    let e = Scene::load(&sibling, &Overrides::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("slide joint `x`") && e.contains("does not move body `base`"),
        "{e}"
    );
}

/// The pendulum scene with an x carriage at a fixed height that carries a beam (`beam`
/// are its geom attributes) through the shelf whenever the base is above it; `edits` change
/// the scene further. Returns the plan's failure.
fn beam_plan_failure(beam: &str, edits: &[(&str, &str)]) -> String {
    let d = tempfile::tempdir().unwrap();
    let carriage = format!(
        r#"<body name="xcar" pos="0 0 0.7">
      <joint name="x" type="slide" axis="1 0 0" damping="140" range="-1 1.6"/>
      <geom name="beam" type="box" size="0.05 0.05 0.05" mass="1" {beam}/>
    <body name="base" pos="0 0 -0.7">"#
    );
    let mut all = vec![
        (
            r#"<body name="base" pos="0 0 0">
      <joint name="x" type="slide" axis="1 0 0" damping="140" range="-1 1.6"/>"#,
            carriage.as_str(),
        ),
        (
            "    </body>\n  </worldbody>",
            "    </body>\n    </body>\n  </worldbody>",
        ),
    ];
    all.extend_from_slice(edits);
    let f = pendulum_variant(d.path(), "gantry.xml", &all);
    let scene = Scene::load(&f, &Overrides::default()).unwrap();
    let p = plan(&scene, &cfg(0)).unwrap();
    assert!(!p.success, "a plan through the shelf verified");
    p.failure.unwrap().to_string()
}

#[test]
fn a_robot_geom_mujoco_does_not_collide_is_still_kept_out_of_obstacles() {
    // A visual-only beam (contype 0): no MuJoCo contact, yet the robot hits the shelf.
    let why = beam_plan_failure(r#"contype="0" conaffinity="0""#, &[]);
    assert!(
        why.contains("robot geom `beam` passes through obstacle `shelf`"),
        "{why}"
    );
}

#[test]
fn pairs_and_excludes_decide_which_robot_geoms_mujoco_does_not_collide() {
    // The beam's bits meet the shelf's, but MuJoCo still never collides the two: with
    // collision="predefined" and no <pair> of theirs, or with an <exclude> of their bodies.
    // (Its bits meet the rod's too: in the dynamic case an <exclude> keeps the two apart.)
    let predefined = [
        (
            r#"integrator="Euler""#,
            r#"integrator="Euler" collision="predefined""#,
        ),
        (
            "</worldbody>",
            r#"</worldbody>
  <contact>
    <pair geom1="shelf" geom2="base"/>
    <pair geom1="shelf" geom2="rod"/>
  </contact>"#,
        ),
    ];
    let exclude = [(
        "</worldbody>",
        r#"</worldbody>
  <contact><exclude body1="xcar" body2="pendulum"/><exclude body1="world" body2="xcar"/></contact>"#,
    )];
    for edits in [&predefined[..], &exclude[..]] {
        let why = beam_plan_failure("", edits);
        assert!(
            why.contains("robot geom `beam` passes through obstacle `shelf`"),
            "{why}"
        );
    }
}
