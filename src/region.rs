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

/// A disc of the actuated body, at a fixed offset from X_a in the x-z plane (the body
/// keeps its orientation: slide joints, or IK holding it).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Disc {
    /// Offset from X_a (x, z), m.
    pub offset: Point,
    /// Radius, m.
    pub radius: f64,
}

/// Which cells of the workspace the actuation can reach (an arm's IK); see
/// [`crate::actuation::Actuation::reachability`].
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    /// Lower corner of cell (0, 0).
    pub min: Point,
    /// Cell size, m.
    pub cell_m: f64,
    /// Cells along x.
    pub nx: usize,
    /// Cells along z.
    pub nz: usize,
    /// Reachable, row-major (z rows of x cells).
    pub ok: Vec<bool>,
}

impl Grid {
    /// Centre of a cell.
    pub fn center(&self, ix: usize, iz: usize) -> Point {
        [
            self.min[0] + (ix as f64 + 0.5) * self.cell_m,
            self.min[1] + (iz as f64 + 0.5) * self.cell_m,
        ]
    }

    /// True if the cell holding p is reachable (false outside the grid).
    pub fn reachable(&self, p: Point) -> bool {
        let ix = ((p[0] - self.min[0]) / self.cell_m).floor();
        let iz = ((p[1] - self.min[1]) / self.cell_m).floor();
        if ix < 0.0 || iz < 0.0 || ix >= self.nx as f64 || iz >= self.nz as f64 {
            return false;
        }
        self.ok[iz as usize * self.nx + ix as usize]
    }

    /// True if every point of segment ab (sampled at a quarter cell) is reachable.
    pub fn segment_reachable(&self, a: Point, b: Point) -> bool {
        let n = (crate::geometry::dist(a, b) / (0.25 * self.cell_m)).ceil() as usize;
        (0..=n).all(|k| self.reachable(crate::geometry::lerp(a, b, k as f64 / n.max(1) as f64)))
    }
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
    /// The region of a scene.
    pub fn of(scene: &Scene) -> Region {
        Region {
            bounds: scene.bounds,
            obstacles: scene.obstacles.iter().map(|o| o.footprint).collect(),
            reach_m: scene.reach_m,
            carrier: scene.carrier_discs.clone(),
            reachable: scene.reachable.clone(),
        }
    }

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
