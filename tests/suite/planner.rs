//! The planner end to end on the pendulum-and-shelf scene, every success checked by the
//! real MuJoCo.
use crate::common;
use common::{cfg, pendulum, repo};
use contact_rrt::app::report::{write_plan_files, PlanJson};
use contact_rrt::mujoco::Data;
use contact_rrt::planner::{plan, Method};
use contact_rrt::sim::Deadline;
use contact_rrt::world::region::Keepout;

#[test]
fn twenty_seeds_of_rrt_underactuated_all_succeed_in_the_whole_plan_simulation() {
    let scene = pendulum();
    for seed in 0..20 {
        let p = plan(&scene, &cfg(Method::Underactuated, seed, 2)).unwrap();
        assert!(p.success, "seed {seed}: {:?}", p.failure);
        let o = p.outcome.as_ref().unwrap();
        assert!(o.tip_error_m <= scene.tolerance_m && o.base_error_m <= scene.tolerance_m);
        // The verifying simulation's last row is the reported final state.
        let last = p.trajectory.last().unwrap();
        assert_eq!(last.tip, o.tip, "seed {seed}");
        assert!(p.stats.rollouts >= 1 && p.stats.verifications >= 1);
    }
}

#[test]
fn baseline_runs_and_is_far_below_rrt_underactuated() {
    let scene = pendulum();
    let mut base = 0;
    let mut under = 0;
    for seed in 0..20 {
        let b = plan(&scene, &cfg(Method::Baseline, seed, 1)).unwrap();
        assert_eq!(
            b.stats.verifications, 1,
            "the baseline simulates its one path"
        );
        let o = b
            .outcome
            .as_ref()
            .expect("the baseline reached X_a(g) and was simulated");
        assert!(
            o.base_error_m < scene.tolerance_m,
            "seed {seed}: base must reach X_a(g)"
        );
        if b.success {
            base += 1;
        } else {
            // It fails the way the paper says: same X_a(g), a different theta.
            assert!(o.tip_error_m > scene.tolerance_m);
        }
        under += plan(&scene, &cfg(Method::Underactuated, seed, 2))
            .unwrap()
            .success as usize;
    }
    println!("success over 20 seeds: RRT-underactuated {under}/20, RRT-baseline {base}/20");
    assert!(under >= base + 15, "underactuated {under}, baseline {base}");
}

#[test]
fn replaying_trajectory_csv_lands_the_tip_where_plan_json_says() {
    let scene = pendulum();
    let p = plan(&scene, &cfg(Method::Underactuated, 7, 2)).unwrap();
    assert!(p.success);
    let dir = tempfile::tempdir().unwrap();
    write_plan_files(dir.path(), &scene, &p).unwrap();
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("plan.json")).unwrap())
            .unwrap();
    let csv = std::fs::read_to_string(dir.path().join("trajectory.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header, ["step", "t", "act_x", "act_z", "tip_x", "tip_z"]);

    // A fresh model, as any MuJoCo client would: reset, set initial_qpos, replay ctrl.
    let model = contact_rrt::mujoco::Model::from_xml(repo("models/pendulum_shelf.xml")).unwrap();
    let mut d = Data::new(&model).unwrap();
    d.reset().unwrap();
    let q0 = common::numbers(&json["initial_qpos"]);
    d.qpos_mut().copy_from_slice(&q0);
    let tip = model.id(contact_rrt::mujoco::ObjType::Site, "tip").unwrap();
    let mut rows = 0;
    let mut last_csv_tip = [0.0; 2];
    for line in lines {
        let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        d.ctrl_mut().copy_from_slice(&v[2..4]);
        d.step().unwrap();
        last_csv_tip = [v[4], v[5]];
        rows += 1;
    }
    assert_eq!(rows, json["sim_steps"].as_u64().unwrap() as usize);
    // The CSV's tip is the state after each step: its poses, not mj_step's stale ones.
    d.kinematics().unwrap();
    let x = d.site_xpos(tip);
    let final_tip = json["final_tip"].as_array().unwrap();
    assert_eq!([x[0], x[2]], last_csv_tip);
    assert_eq!(x[0], final_tip[0].as_f64().unwrap());
    assert_eq!(x[2], final_tip[1].as_f64().unwrap());
}

#[test]
fn the_plan_does_not_depend_on_the_thread_count() {
    let scene = pendulum();
    for seed in [3, 11] {
        let a = plan(&scene, &cfg(Method::Underactuated, seed, 1)).unwrap();
        let b = plan(&scene, &cfg(Method::Underactuated, seed, 2)).unwrap();
        let strip = |p: &contact_rrt::planner::Plan| {
            let mut v = serde_json::to_value(PlanJson::new(&scene, p)).unwrap();
            v.as_object_mut().unwrap().remove("timings");
            v.to_string()
        };
        assert_eq!(strip(&a), strip(&b), "seed {seed}");
        assert_eq!(a.trajectory, b.trajectory);
    }
}

#[test]
fn every_rrt_edge_stays_outside_the_contact_region() {
    let scene = pendulum();
    let region = &scene.region;
    // C is derived from the model: the shelf grown by the pendulum's reach (0.5 m rod).
    assert!(
        (scene.reach_m() - 0.5).abs() < 1e-9,
        "reach {}",
        scene.reach_m()
    );
    for seed in 0..5 {
        let p = plan(&scene, &cfg(Method::Underactuated, seed, 2)).unwrap();
        let edges: Vec<_> = p.tree.edges().collect();
        assert!(!edges.is_empty() || p.waypoints.len() == 2);
        let path = &p.waypoints[..p.waypoints.len() - 1]; // the last leg p -> g enters C on purpose
        let path_edges = path.windows(2).map(|w| (w[0], w[1]));
        for (a, b) in edges.into_iter().chain(path_edges) {
            assert!(region.segment_free(a, b, Keepout::ContactRegion));
            // And independently of the exact test: dense samples along the edge.
            for k in 0..=100 {
                let q = contact_rrt::world::geometry::lerp(a, b, k as f64 / 100.0);
                assert!(
                    region.obstacle_distance(q) > scene.reach_m(),
                    "seed {seed}: {q:?} in C"
                );
            }
        }
        let c = p.candidate.unwrap();
        assert!(!region.in_contact_region(c.p));
    }
}

#[test]
fn a_batch_stops_at_its_first_accepted_candidate_whatever_the_thread_count() {
    use contact_rrt::planner::sampler::{Sampler, SamplerParams};
    use contact_rrt::sim::batch::{rollout_batch, rollout_batch_until};
    use contact_rrt::sim::RolloutParams;
    use rand::SeedableRng;
    let scene = pendulum();
    let rp = RolloutParams::default();
    let tol = scene.tolerance_m;
    let accept = |o: &contact_rrt::sim::Outcome| o.within(tol, tol);
    let mut cut_late = 0;
    for seed in 0..6 {
        let mut sampler = Sampler::new(SamplerParams::default(), scene.goal_base);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let batch = sampler.next_batch(&scene.region, &mut rng).unwrap();
        let whole = rollout_batch(&scene, &batch, &rp, 2, Deadline::NONE).unwrap();
        let first = whole.iter().position(accept);
        cut_late += first.is_some_and(|i| i > 0) as usize;
        for threads in [1, 2, 3] {
            let cut =
                rollout_batch_until(&scene, &batch, &rp, threads, Deadline::NONE, &accept).unwrap();
            let done = cut.iter().take_while(|o| o.is_some()).count();
            assert!(
                cut[done..].iter().all(|o| o.is_none()),
                "a gap in the prefix"
            );
            assert_eq!(
                done,
                first.map_or(batch.len(), |i| i + 1),
                "seed {seed}, threads {threads}"
            );
            for (a, b) in cut.iter().flatten().zip(&whole) {
                assert_eq!(a, b, "seed {seed}, threads {threads}: a rollout differs");
            }
        }
    }
    assert!(
        cut_late > 0,
        "no batch had its first acceptance past index 0"
    );
}

#[test]
fn work_beside_the_first_rollout_is_returned_only_when_it_may_be_of_use() {
    use contact_rrt::planner::sampler::{Sampler, SamplerParams};
    use contact_rrt::sim::batch::{rollout_batch_beside, rollout_batch_until, HOPELESS_ARRIVAL};
    use contact_rrt::sim::RolloutParams;
    use rand::SeedableRng;
    let scene = pendulum();
    let rp = RolloutParams::default();
    let tol = scene.tolerance_m;
    let accept = |o: &contact_rrt::sim::Outcome| o.within(tol, tol);
    let (mut kept, mut given_up) = (0, 0);
    for seed in 0..8 {
        let mut sampler = Sampler::new(SamplerParams::default(), scene.goal_base);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let batch = sampler.next_batch(&scene.region, &mut rng).unwrap();
        let plain = rollout_batch_until(&scene, &batch, &rp, 1, Deadline::NONE, &accept).unwrap();
        // The work beside: a fixed number of polls, stopping at the first that sees the flag.
        let beside = |signals: &contact_rrt::sim::batch::Signals<'_>| {
            for _ in 0..20_000 {
                if (signals.cancelled)() {
                    break;
                }
                std::hint::spin_loop();
            }
            ((signals.cancelled)(), (signals.rejected)())
        };
        for threads in [1, 2, 3] {
            let (out, side) = rollout_batch_beside(
                &scene,
                &batch,
                &rp,
                threads,
                Deadline::NONE,
                &accept,
                Some(&beside),
            )
            .unwrap();
            assert_eq!(
                out, plain,
                "seed {seed}, threads {threads}: outcomes differ"
            );
            let (gave_up, rejected) = side.expect("the job beside candidate 0 always runs");
            let first = plain[0].as_ref().unwrap();
            let hopeless = first.arrival_tip_error_m > HOPELESS_ARRIVAL * tol;
            // Accepted: told to give up only if it arrived hopeless. Rejected: told so by the
            // end of the batch.
            if accept(first) {
                // An accepted candidate 0 is never reported rejected.
                assert!(!rejected, "seed {seed}, threads {threads}");
                if threads == 1 {
                    assert_eq!(gave_up, hopeless, "seed {seed}");
                } else if !hopeless {
                    assert!(!gave_up, "seed {seed}, threads {threads}");
                }
                kept += usize::from(!hopeless);
            } else if threads == 1 {
                // Serially, candidate 0 has finished before the job beside starts.
                assert!(gave_up && rejected, "seed {seed}");
                given_up += 1;
            }
        }
    }
    assert!(kept > 0 && given_up > 0, "kept {kept}, given up {given_up}");
}

/// Cosine between where candidate `c`'s last leg comes from (seen from g) and where the
/// part should lie (the goal tip, seen from g): the sampler's trail score, recomputed.
fn trail_cos<const D: usize>(
    scene: &contact_rrt::world::scene::Scene<D>,
    c: &contact_rrt::sim::Candidate<D>,
) -> f64 {
    let g = scene.goal_base;
    let from = c.via.last().copied().unwrap_or(c.p);
    let a: Vec<f64> = (0..D).map(|k| from[k] - g[k]).collect();
    let b: Vec<f64> = (0..D).map(|k| scene.goal_tip[k] - g[k]).collect();
    let dot: f64 = a.iter().zip(&b).map(|(x, y)| x * y).sum();
    let n = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
    dot / (n(&a) * n(&b))
}

#[test]
fn first_batches_try_candidates_that_trail_the_part_into_place_first() {
    use contact_rrt::planner::sampler::{Sampler, SamplerParams};
    use contact_rrt::sim::batch::rollout_batch;
    use contact_rrt::sim::RolloutParams;
    use contact_rrt::world::scene::{Overrides, Scene};
    use rand::SeedableRng;
    let pendulum = pendulum();
    let ur5 = Scene::load(repo("models/ur5_paper_shelf.xml"), &Overrides::default()).unwrap();
    let rp = RolloutParams::default();
    for (scene, seeds) in [(&pendulum, 8u64), (&ur5, 4)] {
        let tol = scene.tolerance_m;
        let params = || {
            let mut p = SamplerParams::default();
            p.speed_range_mps = p.speed_range_mps.map(|v| v.min(scene.limits.max_speed_mps));
            p
        };
        let (mut first_ordered, mut first_drawn) = (0, 0);
        for seed in 0..seeds {
            let batch = |trail: bool, first: bool| {
                let mut p = params();
                p.trail_first = first;
                let mut s = Sampler::new(p, scene.goal_base);
                if trail {
                    s = s.with_trail(scene.goal_tip);
                }
                let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
                s.next_batch(&scene.region, &mut rng).unwrap()
            };
            let ordered = batch(true, true);
            let drawn = batch(false, true);
            // Switched off, or without a goal direction, the batch is the one drawn.
            assert_eq!(batch(true, false), drawn, "seed {seed}");
            assert_eq!(batch(true, true), ordered, "seed {seed}: not reproducible");
            assert_eq!(ordered.len(), drawn.len());
            // Nothing is learned yet: every candidate is uniform, best trailing first.
            let cos: Vec<f64> = ordered.iter().map(|c| trail_cos(scene, c)).collect();
            assert!(
                cos.windows(2).all(|w| w[0] >= w[1]),
                "seed {seed}: not in trail order {cos:?}"
            );
            for c in &ordered {
                assert!(!scene.region.in_contact_region(c.p), "seed {seed}: p in C");
            }
            // The point of the order: the first candidate lands more often.
            let lands = |b: &[contact_rrt::sim::Candidate]| {
                let o = rollout_batch(scene, &b[..1], &rp, 1, Deadline::NONE).unwrap();
                usize::from(o[0].within(tol, tol))
            };
            first_ordered += lands(&ordered);
            first_drawn += lands(&drawn);
        }
        eprintln!("first candidates landed: {first_ordered} in trail order, {first_drawn} drawn, of {seeds}");
        assert!(
            first_ordered > first_drawn && first_ordered * 4 >= 3 * seeds as usize,
            "first candidates landed: {first_ordered} in trail order, {first_drawn} drawn"
        );
    }
}

/// plan.json without the timings (wall-clock) and trajectory.csv, of one plan.
fn plan_files<const D: usize>(
    scene: &contact_rrt::world::scene::Scene<D>,
    cfg: &contact_rrt::planner::PlanConfig,
) -> (String, Vec<u8>) {
    use contact_rrt::app::report::{write_trajectory_csv, PlanJson};
    let p = contact_rrt::planner::plan(scene, cfg).unwrap();
    let mut v = serde_json::to_value(PlanJson::new(scene, &p)).unwrap();
    v.as_object_mut().unwrap().remove("timings");
    let mut csv = Vec::new();
    write_trajectory_csv(&mut csv, scene, &p).unwrap();
    (serde_json::to_string_pretty(&v).unwrap(), csv)
}

#[test]
fn the_whole_plan_simulation_run_beside_the_rollout_is_the_one_run_after_it() {
    use contact_rrt::planner::Method;
    use contact_rrt::world::scene::{Overrides, Scene};
    // On the 3-D arm the first rollout outlasts the way to p, so the contact phase and
    // the settle run ahead too; on the pendulum only the way to p does.
    let arm = Scene::<3>::open(
        common::repo("models/ur5_paper_shelf_3d.xml"),
        &Overrides::default(),
    )
    .unwrap();
    let pendulum = pendulum();
    for seed in 0..3 {
        let cfg = |threads, ahead| contact_rrt::planner::PlanConfig {
            ahead,
            ..common::cfg(Method::Underactuated, seed, threads)
        };
        let after = plan_files(&arm, &cfg(1, false));
        assert!(after.0.contains("\"success\": true"), "seed {seed}");
        for threads in [1, 2, 3] {
            assert_eq!(
                plan_files(&arm, &cfg(threads, true)),
                after,
                "arm, seed {seed}"
            );
        }
        let after = plan_files(&pendulum, &cfg(1, false));
        for threads in [1, 2] {
            assert_eq!(
                plan_files(&pendulum, &cfg(threads, true)),
                after,
                "seed {seed}"
            );
        }
    }
}
