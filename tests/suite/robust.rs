//! Robust plans (real MuJoCo): perturbed model copies change exactly the fields they name,
//! ensemble members really differ, `--robust 0` is today's planner bit for bit, robust
//! plans are thread-count deterministic and survive what the nominal ones do not.
use crate::common;
use assert_cmd::Command;
use common::{pendulum, pendulum_variant, repo};
use contact_rrt::app::report::PlanJson;
use contact_rrt::mujoco::{Data, Field, ObjType};
use contact_rrt::planner::sampler::SamplerParams;
use contact_rrt::planner::{plan, Method, PlanConfig};
use contact_rrt::robust::{perturbed_model, replay_on, Ensemble, Member, Perturbation};
use contact_rrt::robust::{RobustConfig, Uncertainty};
use contact_rrt::sim::Deadline;
use contact_rrt::world::scene::Scene;
use rand::SeedableRng;

fn robust(k: usize) -> RobustConfig {
    RobustConfig {
        members: k,
        ..RobustConfig::default()
    }
}

/// plan.json without the timings (which are wall-clock).
fn json(scene: &Scene, cfg: &PlanConfig) -> String {
    let p = plan(scene, cfg).unwrap();
    let mut v = serde_json::to_value(PlanJson::new(scene, &p)).unwrap();
    v.as_object_mut().unwrap().remove("timings");
    serde_json::to_string_pretty(&v).unwrap()
}

#[test]
fn a_perturbed_copy_changes_exactly_the_named_fields() {
    let scene = pendulum();
    let nominal = &scene.model;
    let p = Perturbation {
        friction: 0.5,
        mass: 2.0,
        damping: 0.1,
        stiffness: 3.0,
        gain: 1.1,
        obstacle_shift_m: [0.01, -0.02],
        obstacle_shift_y_m: 0.0,
    };
    let m = perturbed_model(&scene, &p).unwrap();
    let body = nominal.id(ObjType::Body, "pendulum").unwrap();
    let cart = nominal.id(ObjType::Body, "base").unwrap();
    let theta = nominal.id(ObjType::Joint, "theta").unwrap();
    let x = nominal.id(ObjType::Joint, "x").unwrap();
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs().max(1.0);
    for (a, b) in m
        .field(Field::GeomFriction)
        .iter()
        .zip(nominal.field(Field::GeomFriction))
    {
        assert!(close(*a, 0.5 * b));
    }
    assert!(close(
        m.field(Field::BodyMass)[body],
        2.0 * nominal.field(Field::BodyMass)[body]
    ));
    // The robot is not the part: its mass and damping stay.
    assert_eq!(
        m.field(Field::BodyMass)[cart],
        nominal.field(Field::BodyMass)[cart]
    );
    let (dt, dx) = (nominal.joint_dof_adr(theta), nominal.joint_dof_adr(x));
    assert!(close(
        m.field(Field::DofDamping)[dt],
        0.1 * nominal.field(Field::DofDamping)[dt]
    ));
    assert_eq!(
        m.field(Field::DofDamping)[dx],
        nominal.field(Field::DofDamping)[dx]
    );
    for a in 0..nominal.nu() {
        let (g, g0) = (
            m.field(Field::ActuatorGainprm),
            nominal.field(Field::ActuatorGainprm),
        );
        let (b, b0) = (
            m.field(Field::ActuatorBiasprm),
            nominal.field(Field::ActuatorBiasprm),
        );
        assert!(close(g[10 * a], 1.1 * g0[10 * a]));
        assert!(close(b[10 * a + 1], 1.1 * b0[10 * a + 1]));
    }
    // Every obstacle moved by the shift in world x and z, nothing else moved.
    let (mut d0, mut d1) = (Data::new(nominal).unwrap(), Data::new(&m).unwrap());
    d0.kinematics().unwrap();
    d1.kinematics().unwrap();
    for g in 0..nominal.ngeom() {
        let (a, b) = (d0.geom_xpos(g), d1.geom_xpos(g));
        let want = if scene.obstacles.iter().any(|o| o.geom == g) {
            [a[0] + 0.01, a[1], a[2] - 0.02]
        } else {
            a
        };
        for k in 0..3 {
            assert!(
                (b[k] - want[k]).abs() < 1e-12,
                "geom {g}: {b:?} vs {want:?}"
            );
        }
    }
    // The nominal model is untouched.
    let again = Scene::load(repo("models/pendulum_shelf.xml"), &Default::default()).unwrap();
    assert_eq!(
        nominal.field(Field::GeomFriction),
        again.model.field(Field::GeomFriction)
    );
}

#[test]
fn ensemble_members_differ_in_parameters_and_in_where_a_plan_ends() {
    let scene = pendulum();
    let p = plan(
        &scene,
        &PlanConfig {
            seed: 1,
            threads: 2,
            ..PlanConfig::default()
        },
    )
    .unwrap();
    assert!(p.success, "{:?}", p.failure);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
    let e = Ensemble::draw(&scene, &Uncertainty::default(), 4, &mut rng).unwrap();
    let params: Vec<Perturbation> = e.members.iter().map(|m| m.perturbation).collect();
    for i in 0..params.len() {
        for j in 0..i {
            assert!(
                params[i].friction != params[j].friction && params[i].damping != params[j].damping
            );
        }
    }
    let tips: Vec<[f64; 2]> = replay_on(&scene, &e.members, &p.trajectory, 2, Deadline::NONE)
        .unwrap()
        .iter()
        .map(|o| o.tip)
        .collect();
    for i in 0..tips.len() {
        for j in 0..i {
            assert_ne!(
                tips[i], tips[j],
                "members {i} and {j} end in the same place"
            );
        }
    }
    // The nominal model, replayed the same way, ends exactly where the plan did.
    let nominal = vec![Member {
        perturbation: Perturbation::default(),
        model: perturbed_model(&scene, &Perturbation::default()).unwrap(),
    }];
    let o = &replay_on(&scene, &nominal, &p.trajectory, 1, Deadline::NONE).unwrap()[0];
    assert!((o.tip_error_m - p.outcome.as_ref().unwrap().tip_error_m).abs() < 1e-3);
}

#[test]
fn robust_zero_is_the_nominal_planner_bit_for_bit() {
    let scene = pendulum();
    let base = PlanConfig {
        seed: 4,
        threads: 2,
        ..PlanConfig::default()
    };
    let with_zero = PlanConfig {
        robust: RobustConfig {
            members: 0,
            uncertainty: Uncertainty::default()
                .with("friction 0.9 1.1", "t")
                .unwrap(),
            pass_fraction: 0.5,
            arrival_tolerance_m: Some(0.001),
        },
        ..base.clone()
    };
    let a = json(&scene, &base);
    assert_eq!(a, json(&scene, &with_zero));
    assert!(!a.contains("\"robust\""));
}

#[test]
fn robust_plans_do_not_depend_on_the_thread_count() {
    let scene = pendulum();
    let cfg = |threads| PlanConfig {
        seed: 2,
        threads,
        robust: robust(4),
        ..PlanConfig::default()
    };
    let one = json(&scene, &cfg(1));
    assert!(
        one.contains("\"robust\"") && one.contains("\"success\": true"),
        "{one}"
    );
    assert_eq!(one, json(&scene, &cfg(2)));
    assert_eq!(one, json(&scene, &cfg(3)));
}

#[test]
fn the_robust_nominal_way_to_p_run_beside_the_rollout_is_the_one_run_after_it() {
    // With an ensemble the robust check's nominal way to p and wait there run beside
    // candidate 0's rollout: the plan is the one that runs them in the check.
    let scene = pendulum();
    for seed in 0..3 {
        let cfg = |threads, ahead| PlanConfig {
            seed,
            threads,
            ahead,
            robust: robust(4),
            ..PlanConfig::default()
        };
        let after = json(&scene, &cfg(1, false));
        assert!(after.contains("\"success\": true"), "seed {seed}: {after}");
        for threads in [1, 2, 3] {
            assert_eq!(json(&scene, &cfg(threads, true)), after, "seed {seed}");
        }
    }
}

#[test]
fn robust_plans_survive_low_damping_where_nominal_ones_fail() {
    // The case: hinge damping x0.1 leaves the pendulum swinging when a plan timed
    // for nominal damping leaves the pseudo goal. Both planners roll batches out in the
    // order drawn: with the trail order, nominal plans already land on this member on
    // seeds 0..29 (they arrive with the pendulum nearly at rest), which hides the problem.
    let scene = pendulum();
    let low = vec![Member {
        perturbation: Perturbation {
            damping: 0.1,
            ..Perturbation::default()
        },
        model: perturbed_model(
            &scene,
            &Perturbation {
                damping: 0.1,
                ..Perturbation::default()
            },
        )
        .unwrap(),
    }];
    let tol = scene.tolerance_m;
    let (mut nominal_fails, mut robust_fails) = (0, 0);
    for seed in 0..30 {
        for (k, fails) in [(0, &mut nominal_fails), (4, &mut robust_fails)] {
            let p = plan(
                &scene,
                &PlanConfig {
                    // The paper's rule for the nominal plans: they arrive with the
                    // pendulum nearly at rest (the real-state search's, planned from a
                    // swinging part, all land on this member).
                    method: Method::UnderactuatedRest,
                    seed,
                    threads: 2,
                    robust: robust(k),
                    sampler: SamplerParams {
                        trail_first: false,
                        ..SamplerParams::default()
                    },
                    ..PlanConfig::default()
                },
            )
            .unwrap();
            assert!(p.success, "seed {seed} robust {k}: {:?}", p.failure);
            let o = &replay_on(&scene, &low, &p.trajectory, 1, Deadline::NONE).unwrap()[0];
            *fails += usize::from(!o.within(tol, tol));
        }
    }
    assert!(
        nominal_fails > 0,
        "the nominal planner no longer shows the problem"
    );
    assert_eq!(robust_fails, 0);
}

#[test]
fn robust_reports_its_ensemble_in_plan_json() {
    let scene = pendulum();
    let p = plan(
        &scene,
        &PlanConfig {
            seed: 0,
            threads: 2,
            robust: robust(3),
            ..PlanConfig::default()
        },
    )
    .unwrap();
    assert!(p.success, "{:?}", p.failure);
    let v = serde_json::to_value(PlanJson::new(&scene, &p)).unwrap();
    let r = &v["robust"];
    let members = r["members"].as_array().unwrap();
    assert_eq!(members.len(), 3);
    for m in members {
        assert!(m["within"].as_bool().unwrap());
        assert!(m["tip_error_m"].as_f64().unwrap() <= scene.tolerance_m);
        assert!(m["perturbation"]["friction"].as_f64().is_some());
    }
    assert_eq!(r["fraction_within"].as_f64(), Some(1.0));
    // The wait at p is timed for the slowest member, never shorter than the nominal one.
    let (nominal, dwell) = (
        r["nominal_dwell_s"].as_f64().unwrap(),
        r["dwell_s"].as_f64().unwrap(),
    );
    assert!(nominal > 0.0 && dwell >= nominal, "{nominal} {dwell}");
    assert_eq!(r["config"]["members"].as_u64(), Some(3));
}

#[test]
fn uncertainty_comes_from_the_scene_and_bad_ranges_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let s = pendulum_variant(
        dir.path(),
        "u.xml",
        &[("\n  <custom>", "\n  <custom>\n    <text name=\"crrt_uncertainty\" data=\"friction 0.8 1.2 obstacle_mm 3\"/>")],
    );
    let scene = Scene::load(&s, &Default::default()).unwrap();
    assert_eq!(scene.uncertainty.friction, [0.8, 1.2]);
    assert_eq!(scene.uncertainty.obstacle_mm, 3.0);
    assert_eq!(scene.uncertainty.mass, Uncertainty::default().mass);
    let bad = pendulum_variant(
        dir.path(),
        "bad.xml",
        &[(
            "\n  <custom>",
            "\n  <custom>\n    <text name=\"crrt_uncertainty\" data=\"friction 2 1\"/>",
        )],
    );
    let out = Command::cargo_bin("contact-rrt")
        .unwrap()
        .args(["plan", bad.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("crrt_uncertainty") && err.contains("lo <= hi"),
        "{err}"
    );
    let out = Command::cargo_bin("contact-rrt")
        .unwrap()
        .args([
            "plan",
            s.to_str().unwrap(),
            "--robust",
            "2",
            "--uncertainty",
            "speed 1 2",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("--uncertainty") && err.contains("unknown parameter `speed`"),
        "{err}"
    );
    assert_eq!(err.trim().lines().count(), 1, "{err}");
}

#[test]
fn the_robustness_benchmark_replays_plans_on_the_held_out_grid() {
    let dir = tempfile::tempdir().unwrap();
    let out = Command::cargo_bin("contact-rrt")
        .unwrap()
        .args([
            "robustness",
            repo("models/pendulum_shelf.xml").to_str().unwrap(),
            "--seeds",
            "2",
            "--robust",
            "2",
            "--threads",
            "2",
            "--out",
        ])
        .arg(dir.path())
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let table = String::from_utf8_lossy(&out.stdout);
    assert!(
        table.contains("| pendulum_shelf.xml | nominal | 2/2 |"),
        "{table}"
    );
    assert!(
        table.contains("| pendulum_shelf.xml | robust 2 | 2/2 |"),
        "{table}"
    );
    assert!(table.contains("damping x0.1") && table.contains("obstacle z +10 mm"));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("robustness.json")).unwrap())
            .unwrap();
    assert_eq!(v[0]["pairs"].as_u64(), Some(2 * 17));
    assert_eq!(v[1]["cells"].as_array().unwrap().len(), 17);
}

#[test]
fn a_robust_ur5_plan_does_not_depend_on_the_thread_count() {
    let scene = Scene::load(repo("models/ur5_paper_shelf.xml"), &Default::default()).unwrap();
    let cfg = |threads| PlanConfig {
        seed: 1,
        threads,
        robust: robust(2),
        ..PlanConfig::default()
    };
    let one = json(&scene, &cfg(1));
    assert!(one.contains("\"success\": true"), "{one}");
    assert_eq!(one, json(&scene, &cfg(2)));
}

#[test]
fn member_rollouts_screen_candidates_only_after_a_plan_missed_on_the_members() {
    // Until a plan's replays miss, the replays decide alone: a plan accepted at its first
    // whole-plan check rolled nothing out on the members.
    let scene = pendulum();
    let mut first_time = 0;
    for seed in 0..6 {
        let p = plan(
            &scene,
            &PlanConfig {
                seed,
                threads: 2,
                robust: robust(4),
                ..PlanConfig::default()
            },
        )
        .unwrap();
        assert!(p.success, "seed {seed}: {:?}", p.failure);
        let v = serde_json::to_value(PlanJson::new(&scene, &p)).unwrap();
        let r = &v["robust"];
        let count = |k: &str| r[k].as_u64().unwrap();
        assert!(count("member_replays") >= 4, "seed {seed}: {r}");
        if count("rejected_whole_plans") == 0 {
            first_time += 1;
            assert_eq!(count("member_rollouts"), 0, "seed {seed}: {r}");
            assert_eq!(count("rejected_by_rollouts"), 0, "seed {seed}: {r}");
        }
    }
    assert!(first_time > 0, "no plan was accepted at its first check");
}

#[test]
fn an_ensemble_no_plan_serves_is_named_with_what_to_change() {
    // Obstacles 6 cm off, with a 3 cm tolerance: no open-loop plan lands in both worlds.
    let out = Command::cargo_bin("contact-rrt")
        .unwrap()
        .args([
            "plan",
            repo("models/pendulum_shelf.xml").to_str().unwrap(),
            "--robust",
            "2",
            "--uncertainty",
            "obstacle_mm 60",
            "--threads",
            "2",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(
        err.contains("no candidate landed on: ") && err.contains("60 mm"),
        "{err}"
    );
    assert!(err.contains("narrow crrt_uncertainty"), "{err}");
}
