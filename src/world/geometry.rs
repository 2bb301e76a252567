//! Geometry of the actuated space X_a, generic in its dimension D: points, segments,
//! axis-aligned boxes, the actuated body's balls and the reachability grid. A planar scene
//! (D = 2) moves in world (x, z) at a fixed y; a spatial one (D = 3) in world (x, y, z).
//! Obstacles are in [`crate::world::shape`].

/// A point of the actuated space, metres: (x, z) for D = 2, (x, y, z) for D = 3.
pub type Point<const D: usize> = [f64; D];

/// The world axis (0 = x, 1 = y, 2 = z) of coordinate `i` of a D-dimensional point.
pub const fn world_axis<const D: usize>(i: usize) -> usize {
    if D == 2 {
        2 * i
    } else {
        i
    }
}

/// The name of coordinate `i` ("x", "y" or "z").
pub const fn axis_name<const D: usize>(i: usize) -> &'static str {
    ["x", "y", "z"][world_axis::<D>(i)]
}

/// The world point of `p`; a planar point is lifted to world y = `plane_y`.
pub fn lift<const D: usize>(p: Point<D>, plane_y: f64) -> [f64; 3] {
    let mut w = [0.0, plane_y, 0.0];
    for (i, &v) in p.iter().enumerate() {
        w[world_axis::<D>(i)] = v;
    }
    w
}

/// The point of the actuated space at world point `w` (a planar scene drops y).
pub fn project<const D: usize>(w: [f64; 3]) -> Point<D> {
    std::array::from_fn(|i| w[world_axis::<D>(i)])
}

/// Euclidean length of a vector.
pub fn norm<const D: usize>(v: Point<D>) -> f64 {
    if D == 2 {
        // hypot, as planar plans have always been measured (bit for bit).
        v[0].hypot(v[1])
    } else {
        v.iter().map(|x| x * x).sum::<f64>().sqrt()
    }
}

/// Euclidean distance between two points.
pub fn dist<const D: usize>(a: Point<D>, b: Point<D>) -> f64 {
    norm(sub(a, b))
}

/// `a - b`.
pub fn sub<const D: usize>(a: Point<D>, b: Point<D>) -> Point<D> {
    std::array::from_fn(|i| a[i] - b[i])
}

/// The unit vector from `a` towards `b` (zero if they coincide).
pub fn unit<const D: usize>(a: Point<D>, b: Point<D>) -> Point<D> {
    let d = sub(b, a);
    let n = norm(d);
    if n == 0.0 {
        return [0.0; D];
    }
    d.map(|x| x / n)
}

/// `a x b`.
pub fn cross(a: Point<3>, b: Point<3>) -> Point<3> {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// `a + t (b - a)`.
pub fn lerp<const D: usize>(a: Point<D>, b: Point<D>, t: f64) -> Point<D> {
    std::array::from_fn(|i| a[i] + t * (b[i] - a[i]))
}

/// "(0.300, 1.180)": a point for messages, three decimals.
pub fn fmt_point<const D: usize>(p: Point<D>) -> String {
    let c: Vec<String> = p.iter().map(|v| format!("{v:.3}")).collect();
    format!("({})", c.join(", "))
}

/// An axis-aligned box in the actuated space.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Aabb<const D: usize> {
    /// Lower corner.
    pub min: Point<D>,
    /// Upper corner.
    pub max: Point<D>,
}

impl<const D: usize> serde::Serialize for Aabb<D> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let mut st = s.serialize_struct("Aabb", 2)?;
        st.serialize_field("min", &self.min[..])?;
        st.serialize_field("max", &self.max[..])?;
        st.end()
    }
}

impl<const D: usize> Aabb<D> {
    /// A point drawn uniformly in the box, one coordinate after the other.
    pub fn sample<R: rand::Rng>(&self, rng: &mut R) -> Point<D> {
        let mut p = [0.0; D];
        for (i, v) in p.iter_mut().enumerate() {
            *v = rng.gen_range(self.min[i]..=self.max[i]);
        }
        p
    }

    /// True if `p` lies inside or on the box.
    pub fn contains(&self, p: Point<D>) -> bool {
        (0..D).all(|i| p[i] >= self.min[i] && p[i] <= self.max[i])
    }

    /// Distance from a point to the box (0 inside).
    pub fn dist_point(&self, p: Point<D>) -> f64 {
        norm::<D>(std::array::from_fn(|i| {
            (self.min[i] - p[i]).max(0.0).max(p[i] - self.max[i])
        }))
    }

    /// Signed distance to the box's boundary: positive outside, negative inside.
    pub fn signed_distance(&self, p: Point<D>) -> f64 {
        if self.contains(p) {
            -(0..D)
                .map(|i| (p[i] - self.min[i]).min(self.max[i] - p[i]))
                .fold(f64::INFINITY, f64::min)
        } else {
            self.dist_point(p)
        }
    }

    /// True if segment ab meets the box (Liang-Barsky clipping).
    pub fn intersects_segment(&self, a: Point<D>, b: Point<D>) -> bool {
        let (mut t0, mut t1) = (0.0f64, 1.0f64);
        for i in 0..D {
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
}

/// Distance from p to the polyline `points` (to its one point if it has one; 0 if none).
pub fn dist_point_polyline<const D: usize>(p: Point<D>, points: &[Point<D>]) -> f64 {
    match points {
        [] => 0.0,
        [only] => dist(p, *only),
        _ => points
            .windows(2)
            .map(|w| dist_point_segment(p, w[0], w[1]))
            .fold(f64::INFINITY, f64::min),
    }
}

/// [`dist_point_polyline`] for a dense polyline (a sampled curve): squared distances
/// compared, one root taken, so that a curve of many chords costs little per point.
pub fn dist_point_curve<const D: usize>(p: Point<D>, points: &[Point<D>]) -> f64 {
    let sq = |a: Point<D>, b: Point<D>| {
        let q = lerp(a, b, nearest_on_segment(p, a, b));
        (0..D).map(|i| (p[i] - q[i]).powi(2)).sum::<f64>()
    };
    match points {
        [] => 0.0,
        [only] => dist(p, *only),
        _ => points
            .windows(2)
            .map(|w| sq(w[0], w[1]))
            .fold(f64::INFINITY, f64::min)
            .sqrt(),
    }
}

/// Distance from point p to segment ab.
pub fn dist_point_segment<const D: usize>(p: Point<D>, a: Point<D>, b: Point<D>) -> f64 {
    dist(p, lerp(a, b, nearest_on_segment(p, a, b)))
}

/// Where on segment ab (0 at a, 1 at b) the point nearest p lies.
fn nearest_on_segment<const D: usize>(p: Point<D>, a: Point<D>, b: Point<D>) -> f64 {
    let ab = sub(b, a);
    let len2: f64 = ab.iter().map(|x| x * x).sum();
    if len2 == 0.0 {
        0.0
    } else {
        ((0..D).map(|i| (p[i] - a[i]) * ab[i]).sum::<f64>() / len2).clamp(0.0, 1.0)
    }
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
/// `crate::world::actuation::Actuation::reachability`.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid<const D: usize> {
    /// Lower corner of cell (0, ..., 0).
    pub min: Point<D>,
    /// Cell size, m.
    pub cell_m: f64,
    /// Cells along each axis.
    pub n: [usize; D],
    /// Reachable, by [`Grid::index`] (the first axis varies fastest).
    pub ok: Vec<bool>,
}

impl<const D: usize> Grid<D> {
    /// An all-unreachable grid of `cell_m` cells covering `bounds`.
    pub fn covering(bounds: &Aabb<D>, cell_m: f64) -> Grid<D> {
        let n = std::array::from_fn(|i| {
            ((bounds.max[i] - bounds.min[i]) / cell_m).ceil().max(1.0) as usize
        });
        Grid {
            min: bounds.min,
            cell_m,
            n,
            ok: vec![false; n.iter().product()],
        }
    }

    /// The flat index of a cell.
    pub fn index(&self, cell: [usize; D]) -> usize {
        let mut k = 0;
        for i in (0..D).rev() {
            k = k * self.n[i] + cell[i];
        }
        k
    }

    /// The cell of a flat index.
    pub fn cell(&self, mut k: usize) -> [usize; D] {
        std::array::from_fn(|i| {
            let c = k % self.n[i];
            k /= self.n[i];
            c
        })
    }

    /// Centre of a cell.
    pub fn center(&self, cell: [usize; D]) -> Point<D> {
        std::array::from_fn(|i| self.min[i] + (cell[i] as f64 + 0.5) * self.cell_m)
    }

    /// The cell holding p, clamped into the grid.
    pub fn cell_clamped(&self, p: Point<D>) -> [usize; D] {
        std::array::from_fn(|i| {
            let c = ((p[i] - self.min[i]) / self.cell_m).floor().max(0.0) as usize;
            c.min(self.n[i] - 1)
        })
    }

    /// The cells next to `c` along each axis, inside the grid.
    pub fn neighbours(&self, c: [usize; D]) -> Vec<[usize; D]> {
        let mut out = Vec::with_capacity(2 * D);
        for i in 0..D {
            if c[i] > 0 {
                let mut n = c;
                n[i] -= 1;
                out.push(n);
            }
            if c[i] + 1 < self.n[i] {
                let mut n = c;
                n[i] += 1;
                out.push(n);
            }
        }
        out
    }

    /// True if the cell holding p is reachable (false outside the grid).
    pub fn reachable(&self, p: Point<D>) -> bool {
        let mut cell = [0; D];
        for i in 0..D {
            let c = ((p[i] - self.min[i]) / self.cell_m).floor();
            if c < 0.0 || c >= self.n[i] as f64 {
                return false;
            }
            cell[i] = c as usize;
        }
        self.ok[self.index(cell)]
    }

    /// True if every point of segment ab (sampled at a quarter cell) is reachable.
    pub fn segment_reachable(&self, a: Point<D>, b: Point<D>) -> bool {
        let n = (dist(a, b) / (0.25 * self.cell_m)).ceil() as usize;
        (0..=n).all(|k| self.reachable(lerp(a, b, k as f64 / n.max(1) as f64)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_curve_distance_is_the_polyline_distance() {
        let curve: Vec<Point<3>> = (0..40)
            .map(|k| {
                let t = k as f64 * 0.1;
                [t.cos(), t.sin(), 0.1 * t]
            })
            .collect();
        for k in 0..200 {
            let t = k as f64 * 0.023;
            let p = [1.3 * t.sin(), 0.7 * t.cos(), 0.3 * t - 0.5];
            let (a, b) = (dist_point_curve(p, &curve), dist_point_polyline(p, &curve));
            assert!((a - b).abs() < 1e-12, "{a} against {b} at {p:?}");
        }
        assert_eq!(dist_point_curve([1.0, 2.0], &[[1.0, 1.0]]), 1.0);
        assert_eq!(dist_point_curve([1.0, 2.0], &[]), 0.0);
    }

    #[test]
    fn segments_clip_boxes_in_two_and_three_dimensions() {
        let b = Aabb {
            min: [0.0, 0.0],
            max: [1.0, 1.0],
        };
        assert!(b.intersects_segment([-1.0, 0.5], [2.0, 0.5]));
        assert!(!b.intersects_segment([1.1, -1.0], [1.1, 2.0]));
        assert!((b.dist_point([2.0, 2.0]) - 2f64.sqrt()).abs() < 1e-12);
        let c = Aabb {
            min: [0.0; 3],
            max: [1.0; 3],
        };
        assert!(c.intersects_segment([-1.0, 0.5, 0.5], [2.0, 0.5, 0.5]));
        assert!(!c.intersects_segment([-1.0, 1.5, 0.5], [2.0, 1.5, 0.5]));
        assert!((c.dist_point([2.0, 2.0, 2.0]) - 3f64.sqrt()).abs() < 1e-12);
        assert_eq!(c.signed_distance([0.5, 0.25, 0.5]), -0.25);
    }

    #[test]
    fn planar_points_live_in_world_x_and_z() {
        assert_eq!(lift([1.0, 2.0], 0.5), [1.0, 0.5, 2.0]);
        assert_eq!(project::<2>([1.0, 0.5, 2.0]), [1.0, 2.0]);
        assert_eq!(lift([1.0, 2.0, 3.0], 0.5), [1.0, 2.0, 3.0]);
        assert_eq!(axis_name::<2>(1), "z");
        assert_eq!(axis_name::<3>(1), "y");
    }

    #[test]
    fn grid_indices_round_trip() {
        let g = Grid::covering(
            &Aabb {
                min: [0.0; 3],
                max: [0.3, 0.2, 0.1],
            },
            0.1,
        );
        assert_eq!(g.n, [3, 2, 1]);
        for k in 0..g.ok.len() {
            assert_eq!(g.index(g.cell(k)), k);
        }
        // The first axis varies fastest, as the planar grid's rows of x cells always did.
        assert_eq!(g.index([1, 1, 0]), 4);
    }

    #[test]
    fn box_samples_stay_inside_fill_it_and_repeat_per_seed() {
        use rand::SeedableRng;
        use rand_chacha::ChaCha8Rng;
        let b = Aabb {
            min: [-0.3, 1.0, 0.5],
            max: [0.2, 1.5, 0.5], // flat in z
        };
        let draw = |seed: u64| {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            (0..2000).map(|_| b.sample(&mut rng)).collect::<Vec<_>>()
        };
        let pts = draw(11);
        assert!(pts.iter().all(|&p| b.contains(p)));
        assert!(pts.iter().all(|p| p[2] == 0.5));
        // Both halves of each free axis are hit, about evenly.
        for i in 0..2 {
            let mid = 0.5 * (b.min[i] + b.max[i]);
            let low = pts.iter().filter(|p| p[i] < mid).count();
            assert!((800..1200).contains(&low), "axis {i}: {low} of 2000 low");
        }
        assert_eq!(pts, draw(11));
        assert_ne!(pts, draw(12));
        assert!(pts.iter().zip(draw(12)).all(|(a, b)| *a != b));
    }

    #[test]
    fn point_to_segment_distances_use_the_nearest_point_of_the_segment() {
        let (a, b) = ([0.0, 0.0], [2.0, 0.0]);
        assert!((dist_point_segment([1.0, 0.5], a, b) - 0.5).abs() < 1e-12);
        assert!((dist_point_segment([3.0, 0.0], a, b) - 1.0).abs() < 1e-12);
        assert!((dist_point_segment([-3.0, 4.0], a, b) - 5.0).abs() < 1e-12);
        assert_eq!(dist_point_segment([1.5, 0.0], a, b), 0.0);
        // A point-sized segment is a point.
        assert!((dist_point_segment([3.0, 4.0], a, a) - 5.0).abs() < 1e-12);
        let d3 = dist_point_segment([1.0, 1.0, 1.0], [0.0; 3], [0.0, 0.0, 2.0]);
        assert!((d3 - 2f64.sqrt()).abs() < 1e-12);
        assert!((dist([1.0, 2.0, 2.0], [0.0; 3]) - 3.0).abs() < 1e-12);
        assert_eq!(lerp([0.0, 2.0], [4.0, 4.0], 0.25), [1.0, 2.5]);
        assert_eq!(cross([1.0, 0.0, 0.0], [0.0, 1.0, 0.0]), [0.0, 0.0, 1.0]);
        assert_eq!(fmt_point([0.3, 1.18]), "(0.300, 1.180)");
    }

    #[test]
    fn signed_box_distance_is_negative_inside_zero_on_the_boundary_positive_outside() {
        let b = Aabb {
            min: [0.0, 0.0],
            max: [2.0, 1.0],
        };
        assert_eq!(b.signed_distance([1.0, 0.5]), -0.5);
        assert_eq!(b.signed_distance([0.25, 0.5]), -0.25);
        assert_eq!(b.signed_distance([2.0, 0.5]), 0.0);
        assert!((b.signed_distance([3.0, 0.5]) - 1.0).abs() < 1e-12);
        assert!((b.signed_distance([-3.0, 5.0]) - 5.0).abs() < 1e-12);
        // A segment touching a corner meets the box; one passing it does not.
        assert!(b.intersects_segment([1.0, 2.0], [3.0, 0.0]));
        assert!(!b.intersects_segment([1.5, 2.0], [3.0, 0.5]));
        // Segments wholly inside, and lying along an edge.
        assert!(b.intersects_segment([0.5, 0.5], [1.5, 0.6]));
        assert!(b.intersects_segment([0.0, -1.0], [0.0, 2.0]));
    }

    #[test]
    fn the_grid_marks_cells_and_segments_through_an_unreachable_cell_fail() {
        let bounds = Aabb {
            min: [0.0, 0.0],
            max: [0.3, 0.3],
        };
        let mut g = Grid::covering(&bounds, 0.1);
        assert_eq!(g.n, [3, 3]);
        assert!(!g.reachable([0.05, 0.05]), "a new grid reaches nothing");
        g.ok.iter_mut().for_each(|c| *c = true);
        let centre = g.index([1, 1]);
        g.ok[centre] = false;
        assert!(g.reachable([0.05, 0.15]));
        assert!(!g.reachable([0.15, 0.15]));
        assert!(!g.reachable([-0.01, 0.05]) && !g.reachable([0.05, 0.31]));
        assert_eq!(g.center([2, 0]), [0.25, 0.05]);
        // Along the bottom row: fine; across the middle: blocked.
        assert!(g.segment_reachable([0.02, 0.05], [0.28, 0.05]));
        assert!(!g.segment_reachable([0.02, 0.15], [0.28, 0.15]));
        assert!(!g.segment_reachable([0.05, 0.05], [0.25, 0.25]));
        // Around the hole through the corners is fine.
        assert!(g.segment_reachable([0.05, 0.05], [0.05, 0.25]));
    }
}

/// Serializers for points, whatever D (serde implements arrays only for fixed lengths): a
/// point is a JSON array of its D coordinates.
pub mod ser {
    use super::Point;
    use serde::Serializer;

    /// One point.
    pub fn point<S: Serializer, const D: usize>(p: &Point<D>, s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(p.iter())
    }

    /// A list of points.
    pub fn points<S: Serializer, const D: usize>(v: &[Point<D>], s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(v.iter().map(|p| &p[..]))
    }

    /// An optional point (`null` if absent).
    pub fn opt_point<S: Serializer, const D: usize>(
        p: &Option<Point<D>>,
        s: S,
    ) -> Result<S::Ok, S::Error> {
        match p {
            Some(p) => s.collect_seq(p.iter()),
            None => s.serialize_none(),
        }
    }

    /// A list of segments (pairs of points).
    pub fn segments<S: Serializer, const D: usize>(
        v: &[[Point<D>; 2]],
        s: S,
    ) -> Result<S::Ok, S::Error> {
        s.collect_seq(v.iter().map(|[a, b]| [&a[..], &b[..]]))
    }
}

/// Deserializers matching [`ser`]: a point is read back from a sequence of exactly D
/// numbers (any other length is an error).
pub mod de {
    use super::Point;
    use serde::de::Error;
    use serde::{Deserialize, Deserializer};

    fn to_point<E: Error, const D: usize>(v: Vec<f64>) -> Result<Point<D>, E> {
        let n = v.len();
        v.try_into()
            .map_err(|_| E::custom(format!("a point of {n} coordinates, not {D}")))
    }

    /// One point.
    pub fn point<'de, De: Deserializer<'de>, const D: usize>(d: De) -> Result<Point<D>, De::Error> {
        to_point(Vec::<f64>::deserialize(d)?)
    }

    /// A list of points.
    pub fn points<'de, De: Deserializer<'de>, const D: usize>(
        d: De,
    ) -> Result<Vec<Point<D>>, De::Error> {
        Vec::<Vec<f64>>::deserialize(d)?
            .into_iter()
            .map(to_point)
            .collect()
    }

    /// An optional point.
    pub fn opt_point<'de, De: Deserializer<'de>, const D: usize>(
        d: De,
    ) -> Result<Option<Point<D>>, De::Error> {
        Option::<Vec<f64>>::deserialize(d)?
            .map(to_point)
            .transpose()
    }

    /// A list of segments.
    pub fn segments<'de, De: Deserializer<'de>, const D: usize>(
        d: De,
    ) -> Result<Vec<[Point<D>; 2]>, De::Error> {
        Vec::<[Vec<f64>; 2]>::deserialize(d)?
            .into_iter()
            .map(|[a, b]| Ok([to_point(a)?, to_point(b)?]))
            .collect()
    }
}
