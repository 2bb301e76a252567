//! The actuated space of a scene: bounds, the obstacles O, and the contact region C (the
//! points X_a from which the underactuated part can reach an obstacle), all from exact 3-D
//! distances to the obstacles' solids.
use crate::world::geometry::{Aabb, Ball, Grid, Point};
use crate::world::shape::Solid;

/// Which set an RRT must stay out of.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Keepout {
    /// The contact region C: the part cannot touch any obstacle (RRT-underactuated).
    ContactRegion,
    /// The obstacles, kept off the carrier's own geoms only (the baseline, which ignores
    /// the part, and the contact phase, which enters C on purpose).
    Obstacles,
    /// The obstacles, kept off the carrier and off the part hanging in its rest posture
    /// ([`Region::part`]): the corridor inside C that the part can pass through (the
    /// contact phase's via points).
    Part,
}

/// The actuated space of one scene.
#[derive(Debug, Clone)]
pub struct Region<const D: usize = 2> {
    /// Workspace bounds of X_a.
    pub bounds: Aabb<D>,
    /// Obstacle solids.
    pub obstacles: Vec<Solid>,
    /// Reach of the underactuated part from the X_a point: C is every X_a within this
    /// distance of an obstacle, m.
    pub reach_m: f64,
    /// The actuated body as balls around the X_a point: O is where one meets an obstacle.
    pub carrier: Vec<Ball>,
    /// Where the actuation can reach (None: everywhere in bounds).
    pub reachable: Option<Grid<D>>,
    /// The part in its rest posture as balls around the X_a point (empty: unknown, and
    /// [`Keepout::Part`] is then [`Keepout::Obstacles`]).
    pub part: Vec<Ball>,
}

impl<const D: usize> Region<D> {
    /// The balls that must stay off the obstacles for a keep-out set.
    fn balls(&self, k: Keepout) -> Vec<Ball> {
        match k {
            // The part's reach, and the carrier's own geoms where they reach farther.
            Keepout::ContactRegion => {
                let mut b = vec![Ball {
                    offset: [0.0; 3],
                    radius: self.reach_m,
                }];
                b.extend(self.carrier.iter().copied());
                b
            }
            Keepout::Obstacles => self.carrier.clone(),
            Keepout::Part => {
                let mut b = self.carrier.clone();
                b.extend(self.part.iter().copied());
                b
            }
        }
    }

    /// Distance from the X_a point p to the nearest obstacle (in 3-D).
    pub fn obstacle_distance(&self, p: Point<D>) -> f64 {
        self.obstacles
            .iter()
            .map(|o| o.distance(p))
            .fold(f64::INFINITY, f64::min)
    }

    /// True if p is inside the workspace bounds and reachable.
    pub fn in_bounds(&self, p: Point<D>) -> bool {
        self.bounds.contains(p) && self.reachable.as_ref().is_none_or(|g| g.reachable(p))
    }

    /// The least distance from p to any actuated state the actuation can reach.
    pub fn distance_to_workspace(&self, p: Point<D>) -> f64 {
        match &self.reachable {
            None => self.bounds.dist_point(p),
            Some(g) => {
                let half = 0.5 * g.cell_m;
                (0..g.ok.len())
                    .filter(|&k| g.ok[k])
                    .map(|k| {
                        let c = g.center(g.cell(k));
                        Aabb {
                            min: c.map(|v| v - half),
                            max: c.map(|v| v + half),
                        }
                        .dist_point(p)
                    })
                    .fold(f64::INFINITY, f64::min)
            }
        }
    }

    /// True if every point of segment ab is reachable by the actuation.
    pub fn segment_reachable(&self, a: Point<D>, b: Point<D>) -> bool {
        self.reachable
            .as_ref()
            .is_none_or(|g| g.segment_reachable(a, b))
    }

    /// True if p is inside C.
    pub fn in_contact_region(&self, p: Point<D>) -> bool {
        self.obstacle_distance(p) <= self.reach_m
    }

    /// True if p is inside O (the actuated body itself would touch an obstacle).
    pub fn in_obstacle(&self, p: Point<D>) -> bool {
        !self.clear(p, p, Keepout::Obstacles)
    }

    /// True if no ball of the keep-out set, swept along ab, meets an obstacle (exact:
    /// segment-to-solid distances).
    fn clear(&self, a: Point<D>, b: Point<D>, k: Keepout) -> bool {
        let balls = self.balls(k);
        // Many balls (the part's): one ball round them all clears an obstacle far away.
        let bound = (balls.len() > 4).then(|| enclosing(&balls));
        self.obstacles.iter().all(|o| {
            bound.is_some_and(|e| o.distance_segment(a, b, e.offset) > e.radius)
                || balls
                    .iter()
                    .all(|ball| o.distance_segment(a, b, ball.offset) > ball.radius)
        })
    }

    /// True if the whole segment ab is in bounds (a box is convex, so the ends suffice),
    /// reachable, and keeps out of the set: the edge is checked exactly against the
    /// obstacles, not just at its end points.
    pub fn segment_free(&self, a: Point<D>, b: Point<D>, k: Keepout) -> bool {
        self.in_bounds(a)
            && self.in_bounds(b)
            && self.segment_reachable(a, b)
            && self.clear(a, b, k)
    }

    /// True if every leg of the polyline is free for the keep-out set.
    pub fn path_free(&self, points: &[Point<D>], k: Keepout) -> bool {
        points.windows(2).all(|w| self.segment_free(w[0], w[1], k))
    }

    /// The cells of a grid over the bounds (at most [`MAX_FLOOD_CELLS`] of them) reached
    /// from `from` outside C: a flood fill over the cells' centres, neighbour to neighbour
    /// along the axes, each step a free segment ([`Keepout::ContactRegion`]). A point
    /// outside C whose cell's centre is outside C too but was not reached lies in a pocket
    /// that no path from `from` outside C enters ([`Region::in_pocket`]).
    pub fn reached_outside_c(&self, from: Point<D>) -> Grid<D> {
        let b = &self.bounds;
        let volume: f64 = (0..D).map(|k| b.max[k] - b.min[k]).product();
        let cell = (volume / MAX_FLOOD_CELLS as f64)
            .powf(1.0 / D as f64)
            .max(0.05);
        let mut grid = Grid::covering(b, cell);
        let free = |a, c| self.segment_free(a, c, Keepout::ContactRegion);
        let mut queue = std::collections::VecDeque::new();
        // The first step goes from `from` itself to its cell's centre or a neighbour's.
        let start = grid.cell_clamped(from);
        for c in std::iter::once(start).chain(grid.neighbours(start)) {
            let k = grid.index(c);
            if !grid.ok[k] && free(from, grid.center(c)) {
                grid.ok[k] = true;
                queue.push_back(c);
            }
        }
        while let Some(c) = queue.pop_front() {
            for n in grid.neighbours(c) {
                let k = grid.index(n);
                if !grid.ok[k] && free(grid.center(c), grid.center(n)) {
                    grid.ok[k] = true;
                    queue.push_back(n);
                }
            }
        }
        grid
    }

    /// True if p lies in a pocket outside C that `reached` (of
    /// [`Region::reached_outside_c`]) shows no path enters: its cell was not reached though
    /// the cell's centre is outside C (a cell on C's edge is given the benefit of the doubt).
    pub fn in_pocket(&self, reached: &Grid<D>, p: Point<D>) -> bool {
        let c = reached.cell_clamped(p);
        let centre = reached.center(c);
        !reached.ok[reached.index(c)] && self.segment_free(centre, centre, Keepout::ContactRegion)
    }
}

/// The most cells of [`Region::reached_outside_c`]'s grid.
pub const MAX_FLOOD_CELLS: usize = 20_000;

/// A ball enclosing `balls` (about their centroid; not the least one).
fn enclosing(balls: &[Ball]) -> Ball {
    let n = balls.len() as f64;
    let c: [f64; 3] = std::array::from_fn(|k| balls.iter().map(|b| b.offset[k]).sum::<f64>() / n);
    let radius = balls
        .iter()
        .map(|b| {
            let d = (0..3).map(|k| (b.offset[k] - c[k]).powi(2)).sum::<f64>();
            d.sqrt() + b.radius
        })
        .fold(0.0, f64::max);
    Ball { offset: c, radius }
}
