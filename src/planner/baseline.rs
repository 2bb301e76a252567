//! The paper's baseline: RRT over X_a alone from the start straight to X_a(g), ignoring the
//! part, then one simulation of the whole plan.
use super::failure::{miss, Failure};
use super::plan::{Plan, PlanConfig, PlanError};
use super::rrt;
use super::streams::{stream, RRT_STREAM};
use super::verify::verify;
use crate::sim::Deadline;
use crate::sim::Status;
use crate::world::region::Keepout;
use crate::world::scene::Scene;
use std::time::Instant;

/// Plans with the baseline, stopping at `deadline`.
pub fn plan<const D: usize>(
    scene: &Scene<D>,
    cfg: &PlanConfig,
    deadline: Deadline,
) -> Result<Plan<D>, PlanError> {
    let region = &scene.region;
    let mut plan = Plan::empty(cfg);
    let mut rng = stream(cfg.seed, RRT_STREAM);
    let free = |a, b| region.segment_free(a, b, Keepout::Obstacles);
    let t = Instant::now();
    let path = rrt::plan(
        scene.start,
        scene.goal_base,
        &region.bounds,
        &free,
        &cfg.rrt,
        &mut rng,
        deadline,
    );
    plan.timings.rrt_s = t.elapsed().as_secs_f64();
    let path = match path {
        Ok(p) => p,
        Err(e) => {
            plan.failure = Some(Failure::BaselineRrt(e.to_string()));
            return Ok(plan);
        }
    };
    plan.stats.rrt_iterations = path.iterations;
    verify_path(&mut plan, scene, cfg, path.waypoints, path.tree, deadline)?;
    Ok(plan)
}

/// Simulates `path` whole (no candidate: the settle at X_a(g) ends it) and keeps it as
/// the plan's, with the failure if it missed: the baseline's end, and the peers'.
pub(super) fn verify_path<const D: usize>(
    plan: &mut Plan<D>,
    scene: &Scene<D>,
    cfg: &PlanConfig,
    path: Vec<crate::world::geometry::Point<D>>,
    tree: super::rrt::Tree<D>,
    deadline: Deadline,
) -> Result<(), PlanError> {
    let t = Instant::now();
    let verified = verify(scene, &path, None, deadline)?;
    plan.timings.verify_s = t.elapsed().as_secs_f64();
    plan.record(path, tree, verified, scene.tolerance_m);
    let o = plan.recorded_outcome();
    if o.status == Status::TimeLimit {
        plan.failure = Some(Failure::BaselineTimeLimit {
            limit_s: cfg.time_limit_s,
            steps: plan.trajectory.len(),
        });
    } else if !plan.success {
        plan.failure = Some(Failure::BaselineMissed(miss(o, scene.tolerance_m)));
    }
    Ok(())
}
