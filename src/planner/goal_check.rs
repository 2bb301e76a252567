//! The goal, checked before any planning: a tip on an obstacle's surface that the part can
//! reach from an X_a(g) the robot can hold, inside the bounds and out of every obstacle.
use super::plan::{Method, PlanError};
use crate::world::region::Region;
use crate::world::scene::Scene;

/// Rejects goals no plan can serve, saying which and why. (Starts are checked when the
/// scene loads; a start inside C gets a move out of it there.)
pub fn validate<const D: usize>(
    scene: &Scene<D>,
    region: &Region<D>,
    _method: Method,
) -> Result<(), PlanError> {
    let (tip, base, reach) = (scene.goal_tip, scene.goal_base, region.reach_m);
    let fmt = crate::world::geometry::fmt_point::<D>;
    let far = region.distance_to_workspace(tip);
    if far > reach {
        return Err(PlanError::BadGoal(format!(
            "the goal tip {} is {far:.3} m from every reachable actuated state, but the part reaches only {reach:.3} m; move the goal (--goal) closer",
            fmt(tip)
        )));
    }
    let surface = scene
        .obstacles
        .iter()
        .map(|o| (o.solid.signed_distance(tip).abs(), o.name.as_str()))
        .min_by(|a, b| a.0.total_cmp(&b.0));
    if let Some((d, name)) = surface {
        if d > scene.tolerance_m {
            return Err(PlanError::BadGoal(format!(
                "the goal tip {} lies on no obstacle surface (the nearest, `{name}`, is {d:.3} m away; tolerance {} m); put it on an obstacle's surface (--goal)",
                fmt(tip),
                scene.tolerance_m
            )));
        }
    }
    scene
        .actuation
        .check_holds(&scene.model, base, "X_a(g)", "")
        .map_err(|e| PlanError::BadGoal(format!("{e} (crrt_goal_base / --goal-base)")))?;
    if !region.bounds.contains(base) {
        return Err(PlanError::BadGoal(format!(
            "X_a(g) = {} is outside crrt_bounds; change --goal-base",
            fmt(base)
        )));
    }
    if !region.in_bounds(base) {
        return Err(PlanError::BadGoal(format!(
            "X_a(g) = {} is out of the arm's reach; change --goal-base",
            fmt(base)
        )));
    }
    if region.in_obstacle(base) {
        return Err(PlanError::BadGoal(format!(
            "X_a(g) = {} puts the actuated body inside an obstacle; change --goal-base",
            fmt(base)
        )));
    }
    let gap = crate::world::geometry::dist(tip, base);
    if gap > reach + scene.tolerance_m {
        return Err(PlanError::BadGoal(format!(
            "the goal tip {} is {gap:.3} m from X_a(g) = {}, but the part reaches only {reach:.3} m; change --goal or --goal-base",
            fmt(tip),
            fmt(base)
        )));
    }
    Ok(())
}
