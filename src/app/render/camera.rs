//! The camera of a rendered plan: a model camera by name, or `auto`, which frames the
//! workspace bounds (grown downwards by the part's reach), the obstacles and the robot,
//! from the side of the x-z plane of motion (a 3-D scene: from above, from a side where no
//! obstacle hides the goal).
use super::replay::{world, PlanFiles};
use crate::mujoco::{Camera, Data, GeomType, Renderer};
use crate::world::geometry::{lift, Aabb, Point};
use crate::world::scene::Scene;

/// Which camera renders the plan.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum CameraChoice {
    /// Frame the plan from the side (see the module documentation).
    Auto,
    /// A `<camera>` of the scene, by name.
    Named(String),
}

impl std::str::FromStr for CameraChoice {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.trim() {
            "" => Err("the camera name is empty (use `auto` or a <camera> name)".into()),
            "auto" => Ok(CameraChoice::Auto),
            name => Ok(CameraChoice::Named(name.to_string())),
        }
    }
}

/// Azimuth of the auto camera: MuJoCo's free camera at azimuth 90 looks along +y, so it
/// stands on the -y side of the plane of motion with world x to the right and z up.
pub const AUTO_AZIMUTH_DEG: f64 = 90.0;
/// Elevation of the auto camera: slightly from above, so that tops of shelves show.
pub const AUTO_ELEVATION_DEG: f64 = -8.0;

/// How far beyond the bounds (grown by the reach) the robot's own geoms still widen the
/// auto camera's view, m: an arm's links stand outside the workspace of X_a.
const ROBOT_SLACK_M: f64 = 0.5;

/// The camera for `choice`; `data` holds the plan's initial state (for the robot's pose).
pub fn resolve<const D: usize>(
    choice: &CameraChoice,
    scene: &Scene<D>,
    data: &Data,
    size: (usize, usize),
    plan: &PlanFiles,
) -> Result<(Camera, Aabb<2>), String> {
    if D == 3 {
        let (lo, hi) = plan_box(scene, plan);
        // What the camera shows: a square as wide as the box's diagonal (overlays scale
        // with it).
        let r = 0.5 * (0..3).map(|i| (hi[i] - lo[i]).powi(2)).sum::<f64>().sqrt();
        let (cx, cz) = (0.5 * (lo[0] + hi[0]), 0.5 * (lo[2] + hi[2]));
        let frame = Aabb {
            min: [cx - r, cz - r],
            max: [cx + r, cz + r],
        };
        if *choice == CameraChoice::Auto {
            return Ok((auto_3d(scene, lo, hi), frame));
        }
    }
    let frame = framed_region(scene, data);
    match choice {
        CameraChoice::Auto => Ok((auto(scene, &frame, size), frame)),
        CameraChoice::Named(name) => Renderer::camera_id(&scene.model, name)
            .map(|id| (Camera::Fixed(id), frame))
            .ok_or_else(|| {
                format!(
                    "the scene has no camera `{name}`; use --camera auto or the name of one of its <camera> elements"
                )
            }),
    }
}

/// The x-z region the auto camera frames: the bounds of X_a, grown below by the reach,
/// the obstacles' extents (clipped to the bounds grown by the reach on every side; planes
/// are left out) and the robot's geoms at the start (see [`ROBOT_SLACK_M`]).
pub fn framed_region<const D: usize>(scene: &Scene<D>, data: &Data) -> Aabb<2> {
    let b = xz(&scene.bounds());
    let r = scene.reach_m();
    let mut lo = [b.min[0], b.min[1] - r];
    let mut hi = b.max;
    let clip_lo = [b.min[0] - r, b.min[1] - r];
    let clip_hi = [b.max[0] + r, b.max[1] + r];
    let mut grow = |p: Point<2>, slack: f64| {
        let p = [
            p[0].clamp(clip_lo[0] - slack, clip_hi[0] + slack),
            p[1].clamp(clip_lo[1] - slack, clip_hi[1] + slack),
        ];
        for i in 0..2 {
            lo[i] = lo[i].min(p[i]);
            hi[i] = hi[i].max(p[i]);
        }
    };
    let m = &scene.model;
    for o in &scene.obstacles {
        for p in geom_extent(scene, data, o.geom) {
            grow(p, 0.0);
        }
    }
    // The robot (every geom that moves), by bounding spheres, within half a metre more.
    for g in 0..m.ngeom() {
        if m.geom_body(g) != 0 && m.geom_type(g) != GeomType::Plane {
            let p = data.geom_xpos(g);
            let rb = m.geom_rbound(g).min(1.0);
            grow([p[0] - rb, p[2] - rb], ROBOT_SLACK_M);
            grow([p[0] + rb, p[2] + rb], ROBOT_SLACK_M);
        }
    }
    Aabb { min: lo, max: hi }
}

/// The x-z corners of a geom's extent (boxes exactly, other shapes by their bounding
/// sphere); none for a plane.
fn geom_extent<const D: usize>(scene: &Scene<D>, data: &Data, geom: usize) -> Vec<Point<2>> {
    let m = &scene.model;
    let c = data.geom_xpos(geom);
    match m.geom_type(geom) {
        GeomType::Plane => vec![],
        GeomType::Box => {
            let s = m.geom_size(geom);
            let r = data.geom_xmat(geom);
            let mut v = Vec::new();
            for sx in [-1.0, 1.0] {
                for sy in [-1.0, 1.0] {
                    for sz in [-1.0, 1.0] {
                        let l = [sx * s[0], sy * s[1], sz * s[2]];
                        let w = |i: usize| {
                            c[i] + r[3 * i] * l[0] + r[3 * i + 1] * l[1] + r[3 * i + 2] * l[2]
                        };
                        v.push([w(0), w(2)]);
                    }
                }
            }
            v
        }
        _ => {
            let r = m.geom_rbound(geom);
            vec![[c[0] - r, c[2] - r], [c[0] + r, c[2] + r]]
        }
    }
}

/// The free camera that shows `frame` whole (with a margin) in a `size` frame.
/// The world x-z extent of X_a's bounds.
fn xz<const D: usize>(b: &Aabb<D>) -> Aabb<2> {
    Aabb {
        min: [b.min[0], b.min[D - 1]],
        max: [b.max[0], b.max[D - 1]],
    }
}

/// The world y the auto camera looks at: the plane of motion, or the middle of a 3-D
/// scene's bounds.
pub fn view_y<const D: usize>(scene: &Scene<D>) -> f64 {
    let b = scene.bounds();
    if D == 3 {
        0.5 * (b.min[1] + b.max[1])
    } else {
        scene.plane_y
    }
}

/// Elevation of the auto camera of a 3-D scene: from well above, to show depth.
pub const AUTO_3D_ELEVATION_DEG: f64 = -35.0;

/// The world box a 3-D plan's video frames: its path, the tip's trace, the goal tip and
/// the obstacles (clipped to the bounds grown by the part's reach).
fn plan_box<const D: usize>(scene: &Scene<D>, plan: &PlanFiles) -> ([f64; 3], [f64; 3]) {
    let b = scene.bounds();
    let r = scene.reach_m();
    let clip_lo = lift(b.min, 0.0).map(|v| v - r);
    let clip_hi = lift(b.max, 0.0).map(|v| v + r);
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    let mut grow = |p: [f64; 3]| {
        for i in 0..3 {
            let v = p[i].clamp(clip_lo[i], clip_hi[i]);
            lo[i] = lo[i].min(v);
            hi[i] = hi[i].max(v);
        }
    };
    let y = scene.plane_y;
    for p in plan
        .info
        .waypoints
        .iter()
        .chain(&plan.tip)
        .chain([&plan.info.goal_tip])
    {
        grow(world(p, y));
    }
    for o in &scene.obstacles {
        if let Some((a, c)) = o.solid.world_box() {
            grow(a);
            grow(c);
        }
    }
    (lo, hi)
}

/// The auto camera of a 3-D scene: from above at [`AUTO_3D_ELEVATION_DEG`], framing the
/// box `lo`..`hi`, from the first azimuth (the -y side first, then turning by 45 degrees)
/// whose lines of sight to (3 cm short of) the goal tip and to X_a(g) no obstacle crosses.
fn auto_3d<const D: usize>(scene: &Scene<D>, lo: [f64; 3], hi: [f64; 3]) -> Camera {
    let lookat: [f64; 3] = std::array::from_fn(|i| 0.5 * (lo[i] + hi[i]));
    let radius = 0.5 * (0..3).map(|i| (hi[i] - lo[i]).powi(2)).sum::<f64>().sqrt();
    let t = (0.5 * Renderer::fovy_deg(&scene.model)).to_radians().tan();
    let distance = 1.05 * radius / t;
    let el = AUTO_3D_ELEVATION_DEG.to_radians();
    let targets = [lift(scene.goal_tip, 0.0), lift(scene.goal_base, 0.0)];
    let clear = |az: f64| {
        let a = az.to_radians();
        let forward = [el.cos() * a.cos(), el.cos() * a.sin(), el.sin()];
        let eye: [f64; 3] = std::array::from_fn(|i| lookat[i] - distance * forward[i]);
        targets.iter().all(|&t| {
            // The goal tip lies on an obstacle: the sight line stops 3 cm short of it.
            let d = crate::world::geometry::dist(eye, t);
            let end = crate::world::geometry::lerp(eye, t, (1.0 - 0.03 / d).max(0.0));
            scene
                .obstacles
                .iter()
                .all(|o| o.solid.distance_segment(eye, end, [0.0; 3]) > 1e-3)
        })
    };
    let azimuth_deg = [90.0, 45.0, 135.0, 0.0, 180.0, 315.0, 225.0, 270.0]
        .into_iter()
        .find(|&az| clear(az))
        .unwrap_or(AUTO_AZIMUTH_DEG);
    Camera::Free {
        lookat,
        distance,
        azimuth_deg,
        elevation_deg: AUTO_3D_ELEVATION_DEG,
    }
}

fn auto<const D: usize>(scene: &Scene<D>, frame: &Aabb<2>, size: (usize, usize)) -> Camera {
    let margin = 1.08;
    let half_w = 0.5 * (frame.max[0] - frame.min[0]) * margin;
    let half_h = 0.5 * (frame.max[1] - frame.min[1]) * margin;
    let aspect = size.0 as f64 / size.1 as f64;
    let t = (0.5 * Renderer::fovy_deg(&scene.model)).to_radians().tan();
    // The nearest obstacle faces stand in front of the plane: step back by their depth.
    let depth = scene
        .obstacles
        .iter()
        .filter(|o| scene.model.geom_type(o.geom) != GeomType::Plane)
        .map(|o| scene.model.geom_rbound(o.geom).min(1.0))
        .fold(0.0, f64::max);
    let distance = (half_h / t).max(half_w / (t * aspect)) + 0.5 * depth;
    Camera::Free {
        lookat: [
            0.5 * (frame.min[0] + frame.max[0]),
            view_y(scene),
            0.5 * (frame.min[1] + frame.max[1]),
        ],
        distance,
        azimuth_deg: AUTO_AZIMUTH_DEG,
        elevation_deg: AUTO_ELEVATION_DEG,
    }
}
