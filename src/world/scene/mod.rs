//! An MJCF file plus its planning metadata -> a validated [`Scene`], in two steps: the pure
//! [`spec`] (metadata -> [`SceneSpec`]) and [`Scene::build`] (a spec against a compiled
//! model: names resolved, actuation checked, obstacles measured, the initial state
//! simulated and, for a start inside C, a move out of it found by simulation).
//!
//! Keys are documented in docs/scene-format.md.
use crate::mujoco::{self, Data, Model, ObjType};
use crate::world::actuation::Actuation;
use crate::world::geometry::{fmt_point, project, Aabb, Point};
use crate::world::region::{Keepout, Region};
use crate::world::rest::Rest;
use crate::world::schedule::Schedule;
use crate::world::shape::Solid;
use crate::world::tip::Tip;
use crate::world::uncertainty::Uncertainty;
use std::path::{Path, PathBuf};

pub mod blend;
mod build;
pub mod limits;
mod modes;
pub mod spec;
mod start;
mod world_file;
pub use limits::MotionLimits;
pub use spec::{dimension, ArmSpec, Custom, Overrides, SceneSpec, SpecError};
pub use start::StartState;

/// Why a scene could not be used.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// MuJoCo could not load or compile the file.
    #[error("cannot load {path}: {hint} (MuJoCo: {message})")]
    Load {
        /// Scene file.
        path: String,
        /// What is wrong, in the user's terms, and what to do.
        hint: String,
        /// MuJoCo's own message (with the line number where it gives one).
        message: String,
    },
    /// MuJoCo failed while the scene was being prepared (allocation, first simulation).
    #[error("{path}: {error}")]
    Mujoco {
        /// Scene file.
        path: String,
        /// MuJoCo's error.
        error: mujoco::Error,
    },
    /// The metadata is incomplete or inconsistent.
    #[error("{path}: {error}")]
    Spec {
        /// Scene file.
        path: String,
        /// What is wrong.
        error: SpecError,
    },
    /// A metadata key names an object the model does not have.
    #[error("{path}: `{key}` names {kind} `{name}`, which the model does not have")]
    UnknownName {
        /// Scene file.
        path: String,
        /// The key.
        key: &'static str,
        /// Object kind.
        kind: &'static str,
        /// The missing name.
        name: String,
    },
    /// The spec does not fit the model, described.
    #[error("{path}: {message}")]
    Invalid {
        /// Scene file.
        path: String,
        /// What is wrong and how to fix it.
        message: String,
    },
}

/// What a geom is to the planner.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GeomRole {
    /// A listed obstacle.
    Obstacle,
    /// The robot: moves, and is not the underactuated part. Must never touch an obstacle.
    Robot,
    /// The underactuated part: touches obstacles on purpose.
    Part,
    /// Static scenery that is not a listed obstacle (the robot must not touch it either).
    Other,
}

/// A robot geom touching an obstacle.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Touch {
    /// The robot's geom.
    pub robot_geom: usize,
    /// The obstacle geom (or other static geom) touched.
    pub obstacle_geom: usize,
    /// True if that geom is listed in `crrt_obstacles`.
    pub listed: bool,
    /// True if MuJoCo does not collide the two (found geometrically; no force).
    pub unseen: bool,
    /// Normal force, N.
    pub force_n: f64,
    /// Simulated time, s.
    pub t: f64,
}

/// Which geoms are robot and obstacle, to find robot-obstacle contacts in a simulation.
#[derive(Debug, Clone)]
pub struct ContactWatch {
    roles: Vec<GeomRole>,
    /// Robot geoms MuJoCo never collides with some obstacle ([`Model::geoms_collide`]), checked
    /// geometrically instead.
    unseen: Vec<Unseen>,
}

/// A robot geom MuJoCo does not collide with some obstacles, and those obstacles' solids.
#[derive(Debug, Clone)]
struct Unseen {
    geom: usize,
    solid: Solid,
    local: Option<parry3d_f64::na::UnitQuaternion<f64>>,
    obstacles: Vec<(usize, Solid)>,
}

impl ContactWatch {
    /// The role of each geom.
    pub fn roles(&self) -> &[GeomRole] {
        &self.roles
    }

    /// The largest normal force between a part geom and a listed obstacle in `data`'s
    /// contacts, N (0: none touches): how hard the part meets the obstacle it is laid on.
    pub fn part_force_n(&self, data: &Data) -> f64 {
        let mut worst: f64 = 0.0;
        for (i, c) in data.contacts().enumerate() {
            let pair = (self.roles[c.geom1], self.roles[c.geom2]);
            if matches!(
                pair,
                (GeomRole::Part, GeomRole::Obstacle) | (GeomRole::Obstacle, GeomRole::Part)
            ) {
                worst = worst.max(data.contact_normal_force(i));
            }
        }
        worst
    }

    /// A robot geom that MuJoCo does not collide with an obstacle but that overlaps it now
    /// (poses of `data`, which must be current: after kinematics).
    pub fn unseen_touch(&self, data: &Data) -> Option<Touch> {
        for u in &self.unseen {
            let now = u.solid.moved_to(data, u.geom, u.local);
            for (g, o) in &u.obstacles {
                if now.intersects(o) {
                    return Some(Touch {
                        robot_geom: u.geom,
                        obstacle_geom: *g,
                        listed: true,
                        unseen: true,
                        force_n: 0.0,
                        t: data.time_s(),
                    });
                }
            }
        }
        None
    }

    /// The same watch with every obstacle's solid moved by `d`, m.
    pub fn translated(&self, d: [f64; 3]) -> ContactWatch {
        let mut w = self.clone();
        for u in &mut w.unseen {
            for (_, o) in &mut u.obstacles {
                *o = o.translated(d);
            }
        }
        w
    }

    /// The strongest robot-obstacle contact in `data` now, if any.
    pub fn touch(&self, data: &Data) -> Option<Touch> {
        let mut worst: Option<Touch> = None;
        for (i, c) in data.contacts().enumerate() {
            // The robot may touch nothing static: listed obstacles or other scenery.
            let pair = (self.roles[c.geom1], self.roles[c.geom2]);
            let (robot, obstacle) = match pair {
                (GeomRole::Robot, GeomRole::Obstacle | GeomRole::Other) => (c.geom1, c.geom2),
                (GeomRole::Obstacle | GeomRole::Other, GeomRole::Robot) => (c.geom2, c.geom1),
                _ => continue,
            };
            let force_n = data.contact_normal_force(i);
            if worst.is_none_or(|w| force_n > w.force_n) {
                worst = Some(Touch {
                    robot_geom: robot,
                    obstacle_geom: obstacle,
                    listed: self.roles[obstacle] == GeomRole::Obstacle,
                    unseen: false,
                    force_n,
                    t: data.time_s(),
                });
            }
        }
        worst
    }
}

/// A planning problem: the compiled model and everything the planner needs from it.
#[derive(Debug)]
pub struct Scene<const D: usize = 2> {
    /// The scene file.
    pub path: PathBuf,
    /// The compiled model (shared read-only by all rollout workers).
    pub model: Model,
    /// How X_a drives the model.
    pub actuation: Actuation,
    /// The point of the part that must reach the goal tip (a site, body or geom).
    pub tip: Tip,
    /// Obstacle geoms.
    pub obstacles: Vec<Obstacle>,
    /// The actuated space: bounds, obstacles, C, the carrier's balls, reachability.
    pub region: Region<D>,
    /// X_a(init).
    pub start: Point<D>,
    /// qpos of the initial state: X_a at the start, the part at rest there (from the
    /// model's reference pose), or a measured state ([`Scene::set_start_state`]); every
    /// whole-plan simulation starts from it.
    pub initial_qpos: Vec<f64>,
    /// qvel of the initial state: zeros, or a measured state's.
    pub initial_qvel: Vec<f64>,
    /// Whether the initial state is a measured one, set whole (qpos and qvel), rather
    /// than X_a placed at the start with the part at rest.
    pub measured_start: bool,
    /// For a start inside C: the point outside C the robot first moves to (straight, then
    /// waiting for rest), found by simulation at load.
    pub escape: Option<Point<D>>,
    /// Goal tip position.
    pub goal_tip: Point<D>,
    /// X_a(g).
    pub goal_base: Point<D>,
    /// Success tolerance on tip and base, m.
    pub tolerance_m: f64,
    /// Speed, acceleration, dwell, settle and joint limits, as the spec gives them.
    pub limits: MotionLimits,
    /// The world y of the plane of motion (the X_a point's y at the start).
    pub plane_y: f64,
    /// Robot and obstacle geoms, for contact checks.
    pub contacts: ContactWatch,
    /// What robust planning must tolerate (`crrt_uncertainty`).
    pub uncertainty: Uncertainty,
    /// The part's swing modes as the carrier's horizontal motion excites them, identified
    /// by simulation at load (`modes.rs`; none for a part that shows no swing): what a
    /// swing-free transit's shaper is made for.
    pub modes: Vec<crate::world::shaping::Mode>,
}

/// One obstacle geom and its solid.
#[derive(Debug, Clone)]
pub struct Obstacle {
    /// Geom id.
    pub geom: usize,
    /// Geom name.
    pub name: String,
    /// The solid, at its world pose.
    pub solid: Solid,
}

/// A scene of either dimension, as loaded from a file whose metadata chooses it.
#[derive(Debug)]
pub enum AnyScene {
    /// X_a = (x, z).
    Planar(Scene<2>),
    /// X_a = (x, y, z).
    Spatial(Scene<3>),
}

impl AnyScene {
    /// Loads and validates a scene file of either dimension.
    pub fn load(path: impl AsRef<Path>, over: &Overrides) -> Result<AnyScene, SceneError> {
        let path = path.as_ref();
        let model = Model::from_xml(path).map_err(|e| load_error(path, e))?;
        let custom = Custom::of_model(&model);
        let dims = dimension(&custom).map_err(|error| SceneError::Spec {
            path: path.display().to_string(),
            error,
        })?;
        Ok(if dims == 3 {
            AnyScene::Spatial(Scene::parse_and_build(path, model, &custom, over)?)
        } else {
            AnyScene::Planar(Scene::parse_and_build(path, model, &custom, over)?)
        })
    }
}

impl From<Scene<2>> for AnyScene {
    fn from(s: Scene<2>) -> AnyScene {
        AnyScene::Planar(s)
    }
}

impl From<Scene<3>> for AnyScene {
    fn from(s: Scene<3>) -> AnyScene {
        AnyScene::Spatial(s)
    }
}

/// Runs `$body` with `$s` bound to the scene of an [`AnyScene`], whatever its dimension
/// (the body is compiled once per dimension).
#[macro_export]
macro_rules! with_scene {
    ($any:expr, $s:ident => $body:expr) => {
        match $any {
            $crate::world::scene::AnyScene::Planar($s) => $body,
            $crate::world::scene::AnyScene::Spatial($s) => $body,
        }
    };
}

impl Scene<2> {
    /// Loads and validates a planar scene file ([`AnyScene::load`] takes either kind).
    pub fn load(path: impl AsRef<Path>, over: &Overrides) -> Result<Scene<2>, SceneError> {
        Scene::open(path, over)
    }
}

impl<const D: usize> Scene<D> {
    /// Where paths outside C start: the start, or the point outside C it first moves to.
    pub fn outside_c_start(&self) -> Point<D> {
        self.escape.unwrap_or(self.start)
    }

    /// The part's weight, N: its bodies' masses times gravity.
    pub fn part_weight_n(&self) -> f64 {
        let m = &self.model;
        let masses = m.field(crate::mujoco::Field::BodyMass);
        let mass: f64 = (1..m.nbody())
            .filter(|&b| self.actuation.in_part(m, b))
            .map(|b| masses[b])
            .sum();
        let g = m.gravity_mps2();
        mass * (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt()
    }

    /// The files the scene was read from: its MJCF file, the includes and the asset files
    /// it names. A command never writes over them (`publish::Claim::inputs`).
    pub fn inputs(&self) -> Vec<PathBuf> {
        let files = self.model.source_files();
        if files.is_empty() {
            vec![self.path.clone()]
        } else {
            files.to_vec()
        }
    }

    /// Loads and validates a scene file whose X_a has dimension D.
    pub fn open(path: impl AsRef<Path>, over: &Overrides) -> Result<Scene<D>, SceneError> {
        let path = path.as_ref();
        let model = Model::from_xml(path).map_err(|e| load_error(path, e))?;
        let custom = Custom::of_model(&model);
        Scene::parse_and_build(path, model, &custom, over)
    }

    fn parse_and_build(
        path: &Path,
        model: Model,
        custom: &Custom,
        over: &Overrides,
    ) -> Result<Scene<D>, SceneError> {
        let spec = SceneSpec::parse(custom, over).map_err(|error| SceneError::Spec {
            path: path.display().to_string(),
            error,
        })?;
        Scene::build(path.to_path_buf(), model, spec)
    }

    /// For a start inside C: tries straight moves out of C (16 directions in a plane, 26 in
    /// space; nearest first),
    /// simulating each from the initial state; keeps the first that leaves the part at
    /// rest outside C without the robot touching an obstacle, and takes the part's rest
    /// posture and reach from there.
    fn leave_contact_region(&mut self) -> Result<(), Escape> {
        let start = self.start;
        let margin = 0.05;
        let mut targets: Vec<(f64, Point<D>)> = escape_directions::<D>()
            .into_iter()
            .filter_map(|dir| {
                let mut r = 0.0;
                while r < 3.0 {
                    r += 0.01;
                    let e: Point<D> = std::array::from_fn(|i| start[i] + r * dir[i]);
                    if !self.region.in_bounds(e) {
                        return None;
                    }
                    if self.region.obstacle_distance(e) > self.region.reach_m + margin {
                        return self
                            .region
                            .segment_free(start, e, Keepout::Obstacles)
                            .then_some((r, e));
                    }
                }
                None
            })
            .collect();
        targets.sort_by(|a, b| a.0.total_cmp(&b.0));
        let model = &self.model;
        let mut data = Data::new(model).map_err(Escape::Mujoco)?;
        let mut last =
            String::from("no straight move out of C stays in bounds and off the obstacles");
        for &(_, e) in &targets {
            let out = self.simulate_escape(&mut data, e).map_err(Escape::Mujoco)?;
            match out {
                Err(why) => last = why,
                Ok(()) => {
                    let (reach, _) = self.actuation.reach(model, &data);
                    let reach = reach.max(self.region.reach_m);
                    if self.region.obstacle_distance(e) <= reach {
                        last = format!(
                            "the part's reach at rest after the move to {} puts it back in C",
                            fmt_point(e)
                        );
                        continue;
                    }
                    let q = data.qpos().to_vec();
                    self.actuation.set_rest_posture(&q);
                    self.region.reach_m = reach;
                    self.region.part = self.actuation.part_balls(model, &data);
                    self.escape = Some(e);
                    return Ok(());
                }
            }
        }
        Err(Escape::None(format!(
            "the start {} is inside the contact region C and no move out of it works ({} tried; last: {last}); move the start (crrt_start)",
            fmt_point(start),
            targets.len()
        )))
    }

    /// Simulates the escape to `e`: Ok(Err(why)) if it does not leave the part at rest with
    /// the robot clear; on Ok(Ok(())), `data` holds the state at rest at e.
    pub(super) fn simulate_escape(
        &self,
        data: &mut Data,
        e: Point<D>,
    ) -> mujoco::Result<Result<(), String>> {
        self.start_initial(data)?;
        let dt = self.model.timestep_s();
        let law = self.law(
            vec![self.start, e],
            self.limits.max_speed_mps,
            self.limits.max_accel_mps2,
        )?;
        let n = (law.duration_s() / dt).ceil() as usize;
        let mut watch = Rest::default().watch(dt);
        let hold = (self.limits.max_dwell_s / dt).ceil() as usize;
        for k in 0..n + hold {
            let target = if k < n { law.at(k as f64 * dt) } else { e };
            self.actuation.command(data, target)?;
            data.step()?;
            if let Some(t) = self.contacts.touch(data) {
                return Ok(Err(format!(
                    "the move to {} makes the robot touch an obstacle ({})",
                    fmt_point(e),
                    describe_touch(&self.model, &t)
                )));
            }
            if k >= n && watch.update(data.qvel()) {
                return Ok(Ok(()));
            }
        }
        Ok(Err(format!(
            "after the move to {} the part does not come to rest within {} s",
            fmt_point(e),
            self.limits.max_dwell_s
        )))
    }

    /// The time law along `points` at speed `v` and acceleration `a` (Cartesian limits on
    /// X_a); for an arm, each leg slowed further so that its joints keep the scene's joint
    /// speed and acceleration limits; for actuators with a `forcerange`, so that their
    /// force stays within 90% of it ([`Actuation::leg_limits`]).
    pub fn law(&self, points: Vec<Point<D>>, v: f64, a: f64) -> mujoco::Result<Schedule<D>> {
        if !self.actuation.is_arm() && !self.actuation.force_limited(&self.model) {
            return self.law_in(None, points, v, a);
        }
        let mut data = Data::new(&self.model)?;
        self.law_in(Some(&mut data), points, v, a)
    }

    /// [`Scene::law`], sampling an arm's joint path in `data` (which it resets) instead of
    /// a Data of its own; `None` is fine for direct actuation.
    pub fn law_in(
        &self,
        data: Option<&mut Data>,
        points: Vec<Point<D>>,
        v: f64,
        a: f64,
    ) -> mujoco::Result<Schedule<D>> {
        let limits = match data {
            Some(d) if self.actuation.is_arm() || self.actuation.force_limited(&self.model) => self
                .actuation
                .leg_limits(d, &points, v, a, self.limits.joint())?,
            _ => vec![(v, a); points.len().saturating_sub(1)],
        };
        Ok(Schedule::with_limits(points, &limits))
    }

    /// Resets `data` to the initial state: X_a exactly at the start, the part as it rests
    /// there, everything still; or the measured state, whole, the servos holding it.
    pub fn start_initial(&self, data: &mut Data) -> mujoco::Result<()> {
        if self.measured_start {
            data.reset()?;
            data.qpos_mut().copy_from_slice(&self.initial_qpos);
            data.qvel_mut().copy_from_slice(&self.initial_qvel);
            data.forward()?;
            self.actuation.hold(data, self.start)?;
            return data.forward();
        }
        self.actuation.place(data, self.start)?;
        let actuated = self.actuation.actuated_qpos();
        for (a, &v) in self.initial_qpos.iter().enumerate() {
            if !actuated.contains(&a) {
                data.qpos_mut()[a] = v;
            }
        }
        data.forward()
    }

    /// Workspace bounds of X_a.
    pub fn bounds(&self) -> Aabb<D> {
        self.region.bounds
    }

    /// Reach of the underactuated part, m.
    pub fn reach_m(&self) -> f64 {
        self.region.reach_m
    }

    /// Names of the model's actuators, in ctrl order.
    pub fn actuator_names(&self) -> Vec<String> {
        (0..self.model.nu())
            .map(|i| {
                self.model
                    .name(ObjType::Actuator, i)
                    .unwrap_or("")
                    .to_string()
            })
            .collect()
    }

    /// The tip in a Data ((x, z) for a planar scene).
    pub fn tip(&self, data: &Data) -> Point<D> {
        project(self.tip.position(data))
    }

    /// The part's pose as segments in X_a's coordinates: the X_a point to each top body of
    /// the part, each body to its children, and the tip's body to the tip.
    pub fn part_segments(&self, data: &Data) -> Vec<[Point<D>; 2]> {
        let m = &self.model;
        let xz = project::<D>;
        let carrier = self.actuation.carrier();
        let mut segs = Vec::new();
        for b in 1..m.nbody() {
            if !self.actuation.in_part(m, b) {
                continue;
            }
            let parent = m.body_parent(b);
            let from = if parent == carrier {
                xz(self.actuation.anchor(data))
            } else {
                xz(data.body_xpos(parent))
            };
            segs.push([from, xz(data.body_xpos(b))]);
        }
        let tb = self.tip.body();
        segs.push([xz(data.body_xpos(tb)), self.tip(data)]);
        segs
    }

    /// "robot geom `a` touched obstacle `b` with F N at t = T s".
    pub fn describe_touch(&self, t: &Touch) -> String {
        describe_touch(&self.model, t)
    }
}

/// Unit directions for the moves out of C: 16 around the plane, or the 26 towards a cube's
/// faces, edges and corners.
fn escape_directions<const D: usize>() -> Vec<Point<D>> {
    if D == 2 {
        return (0..16)
            .map(|k| {
                let a = std::f64::consts::PI * k as f64 / 8.0;
                let mut d = [0.0; D];
                d[0] = a.cos();
                d[1] = a.sin();
                d
            })
            .collect();
    }
    let mut dirs = Vec::new();
    for k in 0..3usize.pow(D as u32) {
        let v: Point<D> = std::array::from_fn(|i| (k / 3usize.pow(i as u32) % 3) as f64 - 1.0);
        let n = crate::world::geometry::norm(v);
        if n > 0.0 {
            dirs.push(v.map(|x| x / n));
        }
    }
    dirs
}

enum Escape {
    Mujoco(mujoco::Error),
    None(String),
}

fn describe_touch(model: &Model, t: &Touch) -> String {
    let name = |g: usize| {
        model
            .name(ObjType::Geom, g)
            .map(|n| format!("`{n}`"))
            .unwrap_or_else(|| format!("#{g}"))
    };
    if t.unseen {
        return format!(
            "robot geom {} passes through obstacle {} at t = {:.3} s (MuJoCo does not collide the two: no <pair> and contype/conaffinity bits that do not meet, an <exclude>, or collision=\"predefined\")",
            name(t.robot_geom),
            name(t.obstacle_geom),
            t.t
        );
    }
    format!(
        "robot geom {} touched {} {} with {:.1} N at t = {:.3} s",
        name(t.robot_geom),
        if t.listed {
            "obstacle"
        } else {
            "static geom (not in crrt_obstacles)"
        },
        name(t.obstacle_geom),
        t.force_n,
        t.t
    )
}

/// A load failure in the user's terms: what is wrong and what to do, then MuJoCo's words.
fn load_error(path: &Path, e: mujoco::Error) -> SceneError {
    let message = match e {
        mujoco::Error::Load { message, .. } => message,
        // Already in the user's terms (a file that is not a regular file, a bad timestep).
        mujoco::Error::Refused { message, .. } => {
            return SceneError::Invalid {
                path: path.display().to_string(),
                message,
            }
        }
        other => other.to_string(),
    };
    let hint = if path.is_dir() {
        "it is a directory; give the scene's .xml file"
    } else if !path.exists() {
        "no such file; check the path"
    } else if message.contains("XML parse error") {
        "the file is not well-formed XML"
    } else if message.contains("Unrecognized XML model type") {
        "the XML is not an MJCF model (its root element must be <mujoco>)"
    } else if message.contains("Stack overflow") {
        "MuJoCo's stack is too small for this model; raise <size nstack>"
    } else if message.contains("could not create mjData") || message.contains("allocate") {
        return SceneError::Load {
            path: path.display().to_string(),
            hint: oversized_buffers(path).unwrap_or_else(|| {
                "MuJoCo cannot allocate the model's data; lower <size nstack> / <size nuserdata>"
                    .into()
            }),
            message,
        };
    } else {
        "the MJCF does not compile; fix the element MuJoCo names"
    };
    SceneError::Load {
        path: path.display().to_string(),
        hint: hint.into(),
        message,
    }
}

/// Bytes of mjData each unit of a `<size>` attribute costs in MuJoCo 2.2: an mjContact
/// (about 0.5 kB) per nconmax; per njmax², the njmax × njmax arrays efc_AR (8 bytes) and
/// efc_AR_colind (4 bytes); a number per nstack and nuserdata.
const SIZE_COSTS: [(&str, bool, f64); 4] = [
    ("nconmax", false, 560.0),
    ("njmax", true, 12.0),
    ("nstack", false, 8.0),
    ("nuserdata", false, 8.0),
];

/// Data MuJoCo could not allocate: the `<size>` attribute of the scene file that asks
/// for the most memory, named if it asks for more than 1 GB.
fn oversized_buffers(path: &Path) -> Option<String> {
    use std::io::Read;
    let mut xml = String::new();
    std::fs::File::open(path)
        .ok()?
        .take(64 << 20)
        .read_to_string(&mut xml)
        .ok()?;
    let mut worst: Option<(f64, &str, f64)> = None;
    for element in xml.split("<size").skip(1) {
        let element = element.split('>').next().unwrap_or("");
        for (name, squared, cost) in SIZE_COSTS {
            let Some(n) = attribute(element, name).and_then(|v| v.trim().parse::<f64>().ok())
            else {
                continue;
            };
            let bytes = if squared { n * n * cost } else { n * cost };
            if bytes > 1e9 && worst.is_none_or(|(b, _, _)| bytes > b) {
                worst = Some((bytes, name, n));
            }
        }
    }
    let (bytes, name, n) = worst?;
    let squared = if name == "njmax" {
        " (MuJoCo 2.2 allocates njmax × njmax numbers)"
    } else {
        ""
    };
    Some(format!(
        "MuJoCo cannot allocate the model's data: <size {name}=\"{n}\"> asks for about {:.0} GB{squared}; lower {name}",
        bytes / 1e9
    ))
}

/// The value of attribute `name` in the text of one element's attributes.
fn attribute<'x>(element: &'x str, name: &str) -> Option<&'x str> {
    let mut rest = element;
    while let Some(i) = rest.find(name) {
        let before = rest[..i].chars().last();
        let after = rest[i + name.len()..].trim_start();
        rest = &rest[i + name.len()..];
        if before.is_some_and(|c| !c.is_whitespace()) {
            continue;
        }
        if let Some(v) = after.strip_prefix('=') {
            let v = v.trim_start();
            let quote = v.chars().next()?;
            if quote == '"' || quote == '\'' {
                return v[1..].split(quote).next();
            }
        }
    }
    None
}
