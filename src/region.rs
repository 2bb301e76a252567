//! Geometry of the actuated space: bounds, the obstacles O, and the contact region C
//! (the obstacles' footprints grown by the reach of the underactuated part).
use crate::geometry::{Aabb, Point};
use crate::scene::Scene;

/// Which set an RRT must stay out of.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Keepout {
    /// The contact region C: the part cannot touch any obstacle (RRT-underactuated).
    ContactRegion,
    /// The obstacles grown by the carrier's own radius: only the actuated body is kept
    /// clear (the baseline, which ignores the part).
    Obstacles,
}

/// The actuated space of one scene.
#[derive(Debug, Clone)]
pub struct Region {
    /// Workspace bounds of X_a.
    pub bounds: Aabb,
    /// Obstacle footprints in the x-z plane.
    pub obstacles: Vec<Aabb>,
    /// Reach of the underactuated part: C is the footprints grown by this, m.
    pub reach_m: f64,
    /// Radius of the actuated body: O is the footprints grown by this, m.
    pub base_radius_m: f64,
}

impl Region {
    /// The region of a scene.
    pub fn of(scene: &Scene) -> Region {
        Region {
            bounds: scene.bounds,
            obstacles: scene.obstacles.iter().map(|o| o.footprint).collect(),
            reach_m: scene.reach_m,
            base_radius_m: scene.base_radius_m,
        }
    }

    fn margin(&self, k: Keepout) -> f64 {
        match k {
            Keepout::ContactRegion => self.reach_m,
            Keepout::Obstacles => self.base_radius_m,
        }
    }

    /// Distance from p to the nearest obstacle footprint.
    pub fn obstacle_distance(&self, p: Point) -> f64 {
        self.obstacles
            .iter()
            .map(|o| o.dist_point(p))
            .fold(f64::INFINITY, f64::min)
    }

    /// True if p is inside the workspace bounds.
    pub fn in_bounds(&self, p: Point) -> bool {
        self.bounds.contains(p)
    }

    /// True if p is in bounds and outside the keep-out set.
    pub fn point_free(&self, p: Point, k: Keepout) -> bool {
        self.in_bounds(p) && self.obstacle_distance(p) > self.margin(k)
    }

    /// True if p is inside C.
    pub fn in_contact_region(&self, p: Point) -> bool {
        self.obstacle_distance(p) <= self.reach_m
    }

    /// True if p is inside O (the actuated body itself would hit an obstacle).
    pub fn in_obstacle(&self, p: Point) -> bool {
        self.obstacle_distance(p) <= self.base_radius_m
    }

    /// True if the whole segment ab is in bounds (a box is convex, so the ends suffice)
    /// and keeps out of the set: the edge is checked exactly, not just its end points.
    pub fn segment_free(&self, a: Point, b: Point, k: Keepout) -> bool {
        let m = self.margin(k);
        self.in_bounds(a)
            && self.in_bounds(b)
            && self.obstacles.iter().all(|o| o.dist_segment(a, b) > m)
    }
}
