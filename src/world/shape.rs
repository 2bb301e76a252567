//! Exact obstacle geometry: a MuJoCo geom as a parry3d shape at its world pose, and the
//! distances the planner needs from it, measured in 3-D (planar points at the plane's y).
//!
//! Boxes (any orientation), spheres, capsules, cylinders and planes (half-spaces) are exact;
//! a mesh is its convex hull (what MuJoCo collides with); an ellipsoid is a convex hull of
//! points on it, scaled out just enough to contain it (certified-conservative, a few tenths
//! of a per cent of its radii; see `ellipsoid_hull`). Anything else is refused by name.
use crate::mujoco::{Data, GeomType, Model};
use crate::world::geometry::Point;
use parry3d_f64::math::{Isometry, Point as P3, Vector};
use parry3d_f64::na::{Matrix3, Rotation3, Translation3, UnitQuaternion};
use parry3d_f64::query;
use parry3d_f64::shape::{Segment, SharedShape};

/// One obstacle's solid, posed in the world.
#[derive(Clone)]
pub struct Solid {
    shape: SharedShape,
    pose: Isometry<f64>,
    /// The world y of the plane of motion, where 2-D points are lifted to 3-D.
    plane_y: f64,
    /// The MuJoCo shape name ("box", "mesh", ...), for messages.
    pub kind: &'static str,
}

impl std::fmt::Debug for Solid {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Solid")
            .field("kind", &self.kind)
            .field("pose", &self.pose)
            .finish()
    }
}

/// The world point of `p`: a planar (x, z) point lifted to world y = `y`.
fn lift<const D: usize>(p: Point<D>, y: f64) -> P3<f64> {
    let w = crate::world::geometry::lift(p, y);
    P3::new(w[0], w[1], w[2])
}

impl Solid {
    /// The solid of `geom` at its pose in `data` (after kinematics), with 2-D points lifted
    /// to world y = `plane_y`. Errors name the unsupported shape.
    pub fn of_geom(model: &Model, data: &Data, geom: usize, plane_y: f64) -> Result<Solid, String> {
        let (shape, local) = local_shape(model, geom)?;
        Ok(Solid {
            pose: world_pose(data, geom, local),
            shape,
            plane_y,
            kind: model.geom_type(geom).name(),
        })
    }

    /// True if this solid and `other` overlap (GJK; a shared boundary counts).
    pub fn intersects(&self, other: &Solid) -> bool {
        query::intersection_test(&self.pose, &*self.shape, &other.pose, &*other.shape)
            // Every pair here is supported; an unsupported one counts as touching.
            .unwrap_or(true)
    }

    /// The same solid at `geom`'s pose in `data` now (for a geom that moves).
    pub fn moved_to(&self, data: &Data, geom: usize, local: Option<UnitQuaternion<f64>>) -> Solid {
        Solid {
            pose: world_pose(data, geom, local),
            ..self.clone()
        }
    }
    /// The solid's world position (its frame's origin), m.
    pub fn center(&self) -> [f64; 3] {
        let t = self.pose.translation.vector;
        [t.x, t.y, t.z]
    }

    /// The same solid moved by `d` in the world, m (an obstacle of a corrected model).
    pub fn translated(&self, d: [f64; 3]) -> Solid {
        let mut pose = self.pose;
        pose.translation.vector += Vector::new(d[0], d[1], d[2]);
        Solid {
            pose,
            ..self.clone()
        }
    }

    /// Distance from the X_a point p (a planar one at the plane's y) to the solid; 0 inside.
    pub fn distance<const D: usize>(&self, p: Point<D>) -> f64 {
        self.distance_3d(lift(p, self.plane_y))
    }

    /// The solid's axis-aligned world box (lower and upper corners); `None` for a plane
    /// (unbounded).
    pub fn world_box(&self) -> Option<([f64; 3], [f64; 3])> {
        let b = self.shape.compute_aabb(&self.pose);
        let (lo, hi) = (b.mins, b.maxs);
        let finite = |p: &P3<f64>| p.iter().all(|v| v.is_finite() && v.abs() < 1e6);
        (finite(&lo) && finite(&hi)).then(|| ([lo.x, lo.y, lo.z], [hi.x, hi.y, hi.z]))
    }

    /// True if the ray from world point `from` along `dir` meets the solid within `max`
    /// lengths of `dir`.
    pub fn ray_hits(&self, from: [f64; 3], dir: [f64; 3], max: f64) -> bool {
        let ray = parry3d_f64::query::Ray::new(
            P3::new(from[0], from[1], from[2]),
            Vector::new(dir[0], dir[1], dir[2]),
        );
        self.shape.intersects_ray(&self.pose, &ray, max)
    }

    /// Distance from a world point to the solid; 0 inside.
    pub fn distance_3d(&self, p: P3<f64>) -> f64 {
        // (A point query, exact for every shape here.)
        self.shape.distance_to_point(&self.pose, &p, true)
    }

    /// Signed distance to the surface: positive outside, negative inside.
    pub fn signed_distance<const D: usize>(&self, p: Point<D>) -> f64 {
        self.signed_distance_3d(lift(p, self.plane_y))
    }

    /// Signed distance from a world point to the surface: positive outside, negative inside.
    pub fn signed_distance_3d(&self, q: P3<f64>) -> f64 {
        let proj = self.shape.project_point(&self.pose, &q, false);
        let d = (proj.point - q).norm();
        if proj.is_inside {
            -d
        } else {
            d
        }
    }

    /// Exact distance from the segment ab (lifted, then shifted by `offset` in 3-D) to the
    /// solid; 0 if they meet.
    pub fn distance_segment<const D: usize>(
        &self,
        a: Point<D>,
        b: Point<D>,
        offset: [f64; 3],
    ) -> f64 {
        let o = Vector::new(offset[0], offset[1], offset[2]);
        let (a, b) = (lift(a, self.plane_y) + o, lift(b, self.plane_y) + o);
        if (a - b).norm() < 1e-12 {
            return self.distance_3d(a);
        }
        let seg = Segment::new(a, b);
        query::distance(&Isometry::identity(), &seg, &self.pose, &*self.shape)
            // Every pair used here (segment against a convex shape or a half-space) is
            // supported; fall back to the conservative answer should that ever change.
            .unwrap_or(0.0)
    }
}

/// A geom's shape in its own frame, and the extra rotation parry's convention needs.
pub fn local_shape(
    model: &Model,
    geom: usize,
) -> Result<(SharedShape, Option<UnitQuaternion<f64>>), String> {
    let s = model.geom_size(geom);
    let kind = model.geom_type(geom);
    // parry's cylinder runs along its local y; MuJoCo's along z.
    let y_to_z = UnitQuaternion::from_axis_angle(&Vector::x_axis(), std::f64::consts::FRAC_PI_2);
    Ok(match kind {
        GeomType::Box => (SharedShape::cuboid(s[0], s[1], s[2]), None),
        GeomType::Sphere => (SharedShape::ball(s[0]), None),
        GeomType::Capsule => (SharedShape::capsule_z(s[1], s[0]), None),
        GeomType::Cylinder => (SharedShape::cylinder(s[1], s[0]), Some(y_to_z)),
        GeomType::Plane => (SharedShape::halfspace(Vector::z_axis()), None),
        GeomType::Ellipsoid => (ellipsoid_hull(s)?, None),
        GeomType::Mesh => {
            let verts = model
                .geom_mesh_vertices(geom)
                .ok_or("its mesh has no vertices")?;
            let pts: Vec<P3<f64>> = verts.iter().map(|v| P3::new(v[0], v[1], v[2])).collect();
            let hull = SharedShape::convex_hull(&pts)
                .ok_or("its mesh vertices span no volume (no convex hull)")?;
            (hull, None)
        }
        GeomType::Other(name) => {
            return Err(format!(
                "is a {name}, which the planner cannot measure; use a box, sphere, capsule, cylinder, ellipsoid, mesh or plane"
            ))
        }
    })
}

/// A geom's world pose in `data`, with parry's extra local rotation.
fn world_pose(data: &Data, geom: usize, local: Option<UnitQuaternion<f64>>) -> Isometry<f64> {
    let c = data.geom_xpos(geom);
    let r = Rotation3::from_matrix_unchecked(Matrix3::from_row_slice(&data.geom_xmat(geom)));
    let mut rot = UnitQuaternion::from_rotation_matrix(&r);
    if let Some(l) = local {
        rot *= l;
    }
    Isometry::from_parts(Translation3::new(c[0], c[1], c[2]), rot)
}

/// An ellipsoid of radii `r` as a convex polyhedron that contains it: the hull of a
/// latitude-longitude net on the unit sphere, scaled out so that the hull contains the unit
/// ball, then stretched by the radii (an affine map keeps the containment). The hull's
/// facets are the net's Delaunay triangles, whose circumscribed caps hold no net point, so
/// their angular radius is at most the net's covering radius, itself below the larger grid
/// step Δ: every facet plane lies at least cos Δ from the centre, and 1 / cos Δ suffices.
fn ellipsoid_hull(r: [f64; 3]) -> Result<SharedShape, String> {
    let (nlat, nlon) = (24, 48);
    let mut unit = vec![P3::new(0.0, 0.0, 1.0), P3::new(0.0, 0.0, -1.0)];
    for i in 1..nlat {
        let th = std::f64::consts::PI * i as f64 / nlat as f64;
        for j in 0..nlon {
            let ph = 2.0 * std::f64::consts::PI * j as f64 / nlon as f64;
            unit.push(P3::new(th.sin() * ph.cos(), th.sin() * ph.sin(), th.cos()));
        }
    }
    let step = (std::f64::consts::PI / nlat as f64).max(2.0 * std::f64::consts::PI / nlon as f64);
    let k = 1.0 / step.cos();
    let pts: Vec<P3<f64>> = unit
        .iter()
        .map(|p| P3::new(k * r[0] * p.x, k * r[1] * p.y, k * r[2] * p.z))
        .collect();
    SharedShape::convex_hull(&pts).ok_or_else(|| "its ellipsoid has a zero radius".to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn solid(shape: SharedShape, pose: Isometry<f64>) -> Solid {
        Solid {
            shape,
            pose,
            plane_y: 0.0,
            kind: "test",
        }
    }

    #[test]
    fn a_bar_along_y_is_round_in_the_plane() {
        // A cylinder of radius 0.05 whose axis is world y, at (0, 0, 1).
        let rot = UnitQuaternion::identity(); // parry's cylinder already runs along y
        let s = solid(
            SharedShape::cylinder(0.3, 0.05),
            Isometry::from_parts(Translation3::new(0.0, 0.0, 1.0), rot),
        );
        assert!((s.distance([0.0, 1.107]) - 0.057).abs() < 1e-9);
        let diag = 0.1 / 2f64.sqrt();
        assert!((s.distance([diag, 1.0 + diag]) - 0.05).abs() < 1e-9);
        assert!((s.signed_distance([0.0, 1.0]) + 0.05).abs() < 1e-9);
        // A segment passing 0.1 m above the bar's top.
        let d = s.distance_segment([-1.0, 1.15], [1.0, 1.15], [0.0; 3]);
        assert!((d - 0.1).abs() < 1e-6, "{d}");
    }

    #[test]
    fn the_ellipsoid_hull_contains_the_ellipsoid_and_hugs_it() {
        let r = [0.3, 0.1, 0.2];
        let s = solid(ellipsoid_hull(r).unwrap(), Isometry::identity());
        for k in 0..200 {
            let a = k as f64 * 0.0314;
            let p = [r[0] * a.cos(), r[2] * a.sin()];
            // On the ellipsoid: inside the hull, and the hull's surface is within 1% of it.
            assert!(s.signed_distance(p) <= 1e-12, "{p:?}");
            assert!(
                s.signed_distance(p) > -0.01 * 0.3,
                "{p:?} {}",
                s.signed_distance(p)
            );
        }
    }

    #[test]
    fn a_half_space_is_everything_below_its_plane() {
        let s = solid(
            SharedShape::halfspace(Vector::z_axis()),
            Isometry::identity(),
        );
        assert!((s.distance([5.0, 0.25]) - 0.25).abs() < 1e-12);
        assert_eq!(s.distance([5.0, -0.25]), 0.0);
        assert!((s.distance_segment([0.0, 1.0], [3.0, 0.5], [0.0; 3]) - 0.5).abs() < 1e-9);
    }
}
