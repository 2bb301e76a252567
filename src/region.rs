//! Geometry of the actuated space: bounds, the obstacles O, and the contact region C
//! (the obstacles' footprints grown by the reach of the underactuated part).
use crate::geometry::{Aabb, Disc, Grid, Point};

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
    /// The actuated body as discs: O is where one of them meets an obstacle footprint.
    pub carrier: Vec<Disc>,
    /// Where the actuation can reach (None: everywhere in bounds).
    pub reachable: Option<Grid>,
}

impl Region {
    /// The discs that must stay off the obstacles for a keep-out set.
    fn discs(&self, k: Keepout) -> Vec<Disc> {
        match k {
            Keepout::ContactRegion => vec![Disc {
                offset: [0.0, 0.0],
                radius: self.reach_m,
            }],
            Keepout::Obstacles => self.carrier.clone(),
        }
    }

    /// Distance from p to the nearest obstacle footprint.
    pub fn obstacle_distance(&self, p: Point) -> f64 {
        self.obstacles
            .iter()
            .map(|o| o.dist_point(p))
            .fold(f64::INFINITY, f64::min)
    }

    /// True if p is inside the workspace bounds and reachable.
    pub fn in_bounds(&self, p: Point) -> bool {
        self.bounds.contains(p) && self.reachable.as_ref().is_none_or(|g| g.reachable(p))
    }

    /// The least distance from p to any actuated state the actuation can reach.
    pub fn distance_to_workspace(&self, p: Point) -> f64 {
        match &self.reachable {
            None => self.bounds.dist_point(p),
            Some(g) => {
                let half = 0.5 * g.cell_m;
                (0..g.nz)
                    .flat_map(|iz| (0..g.nx).map(move |ix| (ix, iz)))
                    .filter(|&(ix, iz)| g.ok[iz * g.nx + ix])
                    .map(|(ix, iz)| {
                        let c = g.center(ix, iz);
                        Aabb {
                            min: [c[0] - half, c[1] - half],
                            max: [c[0] + half, c[1] + half],
                        }
                        .dist_point(p)
                    })
                    .fold(f64::INFINITY, f64::min)
            }
        }
    }

    /// True if every point of segment ab is reachable by the actuation.
    pub fn segment_reachable(&self, a: Point, b: Point) -> bool {
        self.reachable
            .as_ref()
            .is_none_or(|g| g.segment_reachable(a, b))
    }

    /// True if p is inside C.
    pub fn in_contact_region(&self, p: Point) -> bool {
        self.obstacle_distance(p) <= self.reach_m
    }

    /// True if p is inside O (the actuated body itself would hit an obstacle).
    pub fn in_obstacle(&self, p: Point) -> bool {
        self.carrier
            .iter()
            .any(|d| self.obstacle_distance(shift(p, d.offset)) <= d.radius)
    }

    /// True if the whole segment ab is in bounds (a box is convex, so the ends suffice),
    /// reachable, and keeps out of the set: the edge is checked exactly against the
    /// obstacles, not just at its end points.
    pub fn segment_free(&self, a: Point, b: Point, k: Keepout) -> bool {
        self.in_bounds(a)
            && self.in_bounds(b)
            && self
                .reachable
                .as_ref()
                .is_none_or(|g| g.segment_reachable(a, b))
            && self.discs(k).iter().all(|d| {
                let (a, b) = (shift(a, d.offset), shift(b, d.offset));
                self.obstacles
                    .iter()
                    .all(|o| o.dist_segment(a, b) > d.radius)
            })
    }
}

fn shift(p: Point, by: Point) -> Point {
    [p[0] + by[0], p[1] + by[1]]
}
