//! Plane geometry in the actuated (x, z) space: points, segments, axis-aligned boxes, the
//! actuated body's balls and the reachability grid. Obstacles are in [`crate::shape`].

/// A point of the actuated space (x, z), metres.
pub type Point = [f64; 2];

/// Euclidean distance between two points.
pub fn dist(a: Point, b: Point) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// `a + t (b - a)`.
pub fn lerp(a: Point, b: Point, t: f64) -> Point {
    [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]
}

/// An axis-aligned box in the x-z plane.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Aabb {
    /// Lower corner (x, z).
    pub min: Point,
    /// Upper corner (x, z).
    pub max: Point,
}

impl Aabb {
    /// True if `p` lies inside or on the box.
    pub fn contains(&self, p: Point) -> bool {
        (0..2).all(|i| p[i] >= self.min[i] && p[i] <= self.max[i])
    }

    /// Distance from a point to the box (0 inside).
    pub fn dist_point(&self, p: Point) -> f64 {
        let dx = (self.min[0] - p[0]).max(0.0).max(p[0] - self.max[0]);
        let dz = (self.min[1] - p[1]).max(0.0).max(p[1] - self.max[1]);
        dx.hypot(dz)
    }

    /// Signed distance to the box's boundary: positive outside, negative inside.
    pub fn signed_distance(&self, p: Point) -> f64 {
        if self.contains(p) {
            -(p[0] - self.min[0])
                .min(self.max[0] - p[0])
                .min(p[1] - self.min[1])
                .min(self.max[1] - p[1])
        } else {
            self.dist_point(p)
        }
    }

    /// The four corners.
    pub fn corners(&self) -> [Point; 4] {
        [
            self.min,
            [self.max[0], self.min[1]],
            self.max,
            [self.min[0], self.max[1]],
        ]
    }

    /// True if segment ab meets the box (Liang-Barsky clipping).
    pub fn intersects_segment(&self, a: Point, b: Point) -> bool {
        let (mut t0, mut t1) = (0.0f64, 1.0f64);
        for i in 0..2 {
            let d = b[i] - a[i];
            if d.abs() < 1e-15 {
                if a[i] < self.min[i] || a[i] > self.max[i] {
                    return false;
                }
                continue;
            }
            let (mut lo, mut hi) = ((self.min[i] - a[i]) / d, (self.max[i] - a[i]) / d);
            if lo > hi {
                std::mem::swap(&mut lo, &mut hi);
            }
            t0 = t0.max(lo);
            t1 = t1.min(hi);
            if t0 > t1 {
                return false;
            }
        }
        true
    }

    /// Exact distance from segment ab to the box: 0 if they meet, else the least of the
    /// endpoint-to-box and corner-to-segment distances (exact for a convex box in 2-D).
    pub fn dist_segment(&self, a: Point, b: Point) -> f64 {
        if self.intersects_segment(a, b) {
            return 0.0;
        }
        let ends = self.dist_point(a).min(self.dist_point(b));
        self.corners()
            .iter()
            .map(|&c| dist_point_segment(c, a, b))
            .fold(ends, f64::min)
    }
}

/// Distance from point p to segment ab.
pub fn dist_point_segment(p: Point, a: Point, b: Point) -> f64 {
    let ab = [b[0] - a[0], b[1] - a[1]];
    let len2 = ab[0] * ab[0] + ab[1] * ab[1];
    let t = if len2 == 0.0 {
        0.0
    } else {
        (((p[0] - a[0]) * ab[0] + (p[1] - a[1]) * ab[1]) / len2).clamp(0.0, 1.0)
    };
    dist(p, lerp(a, b, t))
}

/// A ball of the actuated body, at a fixed 3-D offset from the X_a point (the body keeps
/// its orientation: slide joints, or IK holding it).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Ball {
    /// Offset from the X_a point (x, y, z), m.
    pub offset: [f64; 3],
    /// Radius, m.
    pub radius: f64,
}

/// Which cells of the workspace the actuation can reach (an arm's IK); see
/// `crate::actuation::Actuation::reachability`.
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
        let n = (dist(a, b) / (0.25 * self.cell_m)).ceil() as usize;
        (0..=n).all(|k| self.reachable(lerp(a, b, k as f64 / n.max(1) as f64)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segment_distance_is_exact_for_a_unit_box() {
        let b = Aabb {
            min: [0.0, 0.0],
            max: [1.0, 1.0],
        };
        assert_eq!(b.dist_segment([-1.0, 0.5], [2.0, 0.5]), 0.0);
        assert!((b.dist_segment([-1.0, 2.0], [2.0, 2.0]) - 1.0).abs() < 1e-12);
        // Passing a corner diagonally: the corner is the nearest point.
        let d = b.dist_segment([2.5, 0.0], [1.0, 1.5]);
        assert!((d - 0.5 / 2f64.sqrt()).abs() < 1e-12, "{d}");
        assert!(!b.intersects_segment([1.1, -1.0], [1.1, 2.0]));
    }
}
