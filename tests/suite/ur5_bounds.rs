//! Issue 9, item 6: the UR5's reachability grid must not collapse when the bounds change.
//! tests/scenes/ur5_low_bounds.xml is the default UR5 scene with crrt_bounds' z_min lowered
//! from 0.25 to 0.15; before the fix its grid kept 68 of 1140 cells (none of them inside
//! the default bounds) and the start was refused as out of the arm's reach.
use crate::common;
use common::repo;
use contact_rrt::mujoco::{Data, ObjType};
use contact_rrt::planner::{plan, PlanConfig};
use contact_rrt::world::actuation::ik::{joint_limits, reachability_solved, Reach};
use contact_rrt::world::geometry::{Aabb, Grid};
use contact_rrt::world::scene::{Overrides, Scene};
use std::f64::consts::PI;

fn ur5() -> Scene {
    Scene::load(repo("models/ur5_paper_shelf.xml"), &Overrides::default()).expect("UR5 scene")
}

/// Loading checks the start: inside the bounds, on a reachable cell, clear of the shelf.
fn low_bounds() -> Scene {
    Scene::load(
        repo("tests/scenes/ur5_low_bounds.xml"),
        &Overrides::default(),
    )
    .expect("the low-bounds UR5 scene loads and accepts its start")
}

/// The scene's `crrt_bounds`.
fn bounds(s: &Scene) -> Aabb<2> {
    let b = s.model.numeric("crrt_bounds").expect("crrt_bounds");
    Aabb {
        min: [b[0], b[1]],
        max: [b[2], b[3]],
    }
}

/// The 2 cm grid and per-cell solutions of `s`'s arm over `bounds`, as the scene computes
/// them at load.
fn solved(s: &Scene, bounds: &Aabb<2>) -> Reach<2> {
    let ik = s.actuation.as_ik().expect("an arm");
    let mut data = Data::new(&s.model).unwrap();
    reachability_solved(ik, &mut data, bounds, 0.02).unwrap()
}

fn count(grid: &Grid<2>) -> usize {
    grid.ok.iter().filter(|&&o| o).count()
}

/// Reachable cells of `grid` whose centres lie inside `area`.
fn reachable_inside(grid: &Grid<2>, area: &Aabb<2>) -> usize {
    (0..grid.ok.len())
        .filter(|&k| grid.ok[k] && area.contains(grid.center(grid.cell(k))))
        .count()
}

#[test]
fn the_low_bounds_scene_is_the_default_scene_with_only_z_min_lowered() {
    let default = std::fs::read_to_string(repo("models/ur5_paper_shelf.xml")).unwrap();
    let low = std::fs::read_to_string(repo("tests/scenes/ur5_low_bounds.xml")).unwrap();
    // Drop the comment on top of the copy, then compare line by line.
    let body = &low[low.find("-->").unwrap() + 4..];
    let (a, b): (Vec<&str>, Vec<&str>) = (default.lines().collect(), body.lines().collect());
    assert_eq!(
        a.len(),
        b.len(),
        "the copy has drifted from the default scene"
    );
    let differ: Vec<(&str, &str)> = a.into_iter().zip(b).filter(|(x, y)| x != y).collect();
    assert_eq!(
        differ,
        [(
            r#"    <numeric name="crrt_bounds" data="0.1 0.25 0.85 0.75"/>"#,
            r#"    <numeric name="crrt_bounds" data="0.1 0.15 0.85 0.75"/>"#
        )]
    );
}

#[test]
fn lowering_z_min_keeps_the_reach_inside_the_default_bounds() {
    let (default, low) = (ur5(), low_bounds());
    let (db, lb) = (bounds(&default), bounds(&low));
    assert_eq!(lb.min, [0.1, 0.15]);
    let (dg, lg) = (solved(&default, &db).grid, solved(&low, &lb).grid);
    // The grids the scenes computed at load.
    let mut data = Data::new(&low.model).unwrap();
    let at_load = low.actuation.reachability(&mut data, &lb, 0.02).unwrap();
    assert_eq!(at_load.as_ref(), Some(&lg));
    // Today: 875 of 950 cells in the default bounds; 1050 of 1140 with z_min 0.15, 875 of
    // them inside the default bounds (the same cells: z_min moved by a whole 5 cells).
    let in_default = count(&dg);
    assert!(
        in_default > 850,
        "default grid: {in_default}/{}",
        dg.ok.len()
    );
    let kept = reachable_inside(&lg, &db);
    assert!(
        kept >= in_default,
        "z_min 0.15 keeps {kept} reachable cells inside the default bounds, the default scene has {in_default}"
    );
    assert!(count(&lg) > kept + 100, "the added rows: {}", count(&lg));
    assert!(lg.reachable(low.start));
    // Lower still, on the default scene's arm: z_min 0.05 (a whole 10 cells lower).
    let lower = solved(
        &default,
        &Aabb {
            min: [0.1, 0.05],
            max: db.max,
        },
    );
    let kept = reachable_inside(&lower.grid, &db);
    assert!(
        kept >= in_default,
        "z_min 0.05 keeps {kept} of {in_default}"
    );
}

#[test]
fn the_low_bounds_scene_plans_with_seed_0() {
    let s = low_bounds();
    let p = plan(
        &s,
        &PlanConfig {
            threads: 2,
            ..PlanConfig::default()
        },
    )
    .unwrap();
    assert!(p.success, "{:?}", p.failure);
    let o = p.outcome.unwrap();
    assert!(o.tip_error_m <= s.tolerance_m && o.base_error_m <= s.tolerance_m);
}

#[test]
fn every_reachable_cells_solution_is_within_the_joint_ranges_and_reaches_its_centre() {
    let s = low_bounds();
    let ik = s.actuation.as_ik().unwrap();
    let r = solved(&s, &bounds(&s));
    // The ranges the IK keeps: every arm joint is limited, the elbow (the joint that used
    // to fold past its limit) to +-pi like its actuator's ctrlrange.
    let ranges: Vec<[f64; 2]> = ik
        .joints
        .iter()
        .map(|j| joint_limits(&s.model, j).expect("limited"))
        .collect();
    let elbow = s.model.id(ObjType::Actuator, "elbow").unwrap();
    let k = ik.joints.iter().position(|j| j.actuator == elbow).unwrap();
    assert_eq!(s.model.actuator_ctrlrange(elbow), Some(ranges[k]));
    let [lo, hi] = ranges[k];
    assert!(
        (lo + PI).abs() < 1e-3 && (hi - PI).abs() < 1e-3,
        "{lo} {hi}"
    );
    let site = s.model.id(ObjType::Site, "grip").unwrap();
    let mut d = Data::new(&s.model).unwrap();
    let g = &r.grid;
    let [nx, nz] = g.n;
    for iz in 0..nz {
        for ix in 0..nx {
            let i = g.index([ix, iz]);
            assert_eq!(g.ok[i], r.solutions[i].is_some(), "cell ({ix}, {iz})");
            let Some(q) = &r.solutions[i] else { continue };
            assert_eq!(q.len(), ik.joints.len());
            for (k, (&v, [lo, hi])) in q.iter().zip(&ranges).enumerate() {
                assert!(
                    (*lo..=*hi).contains(&v),
                    "cell ({ix}, {iz}): joint {k} at {v} outside [{lo}, {hi}]"
                );
            }
            for (j, &v) in ik.joints.iter().zip(q) {
                d.qpos_mut()[j.qpos] = v;
            }
            d.kinematics().unwrap();
            let p = d.site_xpos(site);
            let c = g.center([ix, iz]);
            assert!(
                (p[0] - c[0]).abs() < 1e-4
                    && (p[1] - ik.y).abs() < 1e-4
                    && (p[2] - c[1]).abs() < 1e-4,
                "cell ({ix}, {iz}): the solution puts the grip at {p:?}, not {c:?}"
            );
        }
    }
}
