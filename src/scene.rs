//! An MJCF file plus its planning metadata (MJCF `<custom>` fields) -> a validated [`Scene`].
//!
//! Keys (all in `<custom>`; documented in README.md, "Scene metadata"):
//! `crrt_actuators` (text: the two position actuators driving X_a = (x, z), in order),
//! `crrt_tip_site` (text), `crrt_obstacles` (text: geom names), `crrt_bounds`
//! (numeric: x_min z_min x_max z_max), `crrt_start` (x z), `crrt_goal_tip` (x z),
//! `crrt_goal_base` (x z), `crrt_tolerance` (m); optional `crrt_max_speed` (m/s) and
//! `crrt_max_accel` (m/s²). An arm adds `crrt_ik_site` (text: the site whose x, z is X_a)
//! and `crrt_home` (numeric: one joint value per actuator, where the IK starts and whose
//! site orientation is held); `crrt_actuators` then lists the arm's joint actuators.
use crate::actuation::Actuation;
use crate::geometry::{Aabb, Disc, Grid, Point};
use crate::mujoco::{self, Data, GeomType, Model, ObjType};
use crate::region::Region;
use std::path::{Path, PathBuf};

/// Why a scene could not be used.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// MuJoCo could not load or compile the file.
    #[error("cannot load {path}: {hint} (MuJoCo: {message})")]
    Load {
        /// Scene file.
        path: String,
        /// What is wrong, in the user's terms, and what to do.
        hint: &'static str,
        /// MuJoCo's own message (with the line number where it gives one).
        message: String,
    },
    /// MuJoCo failed while the scene was being prepared (allocation, first simulation).
    #[error("{path}: {source}")]
    Mujoco {
        /// Scene file.
        path: String,
        /// MuJoCo's error.
        source: mujoco::Error,
    },
    /// A required metadata key is absent.
    #[error("{path}: no `{key}` in <custom>; add it (README, \"Scene metadata\", lists the planning keys)")]
    MissingKey {
        /// Scene file.
        path: String,
        /// The missing key.
        key: &'static str,
    },
    /// A metadata key has the wrong number of values.
    #[error("{path}: `{key}` needs {expected} value(s), found {found}")]
    WrongCount {
        /// Scene file.
        path: String,
        /// The key.
        key: &'static str,
        /// Values it needs.
        expected: &'static str,
        /// Values it has.
        found: usize,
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
    /// Any other inconsistency, described.
    #[error("{path}: {message}")]
    Invalid {
        /// Scene file.
        path: String,
        /// What is wrong and how to fix it.
        message: String,
    },
}

/// Values the command line may put in place of the scene's own.
#[derive(Debug, Clone, Default)]
pub struct Overrides {
    /// Goal tip (x, z), m.
    pub goal_tip: Option<Point>,
    /// Actuated goal X_a(g), m.
    pub goal_base: Option<Point>,
    /// Success tolerance, m.
    pub tolerance_m: Option<f64>,
    /// Start X_a(init), m.
    pub start: Option<Point>,
}

/// A planning problem: the compiled model and everything the planner needs from it.
#[derive(Debug)]
pub struct Scene {
    /// The scene file.
    pub path: PathBuf,
    /// The compiled model (shared read-only by all rollout workers).
    pub model: Model,
    /// How X_a drives the model.
    pub actuation: Actuation,
    /// The tip site's id and name.
    pub tip_site: (usize, String),
    /// Obstacle geoms: ids, names, and footprints in the x-z plane.
    pub obstacles: Vec<Obstacle>,
    /// Workspace bounds of X_a.
    pub bounds: Aabb,
    /// X_a(init).
    pub start: Point,
    /// Goal tip position (x, z).
    pub goal_tip: Point,
    /// X_a(g).
    pub goal_base: Point,
    /// Success tolerance on tip and base, m.
    pub tolerance_m: f64,
    /// Speed limit of the actuated motion, m/s.
    pub max_speed_mps: f64,
    /// Acceleration limit of the actuated motion, m/s².
    pub max_accel_mps2: f64,
    /// Reach of the underactuated part from the actuated body at rest, m.
    pub reach_m: f64,
    /// The actuated body's own geoms as discs around X_a (kept off the obstacles).
    pub carrier_discs: Vec<Disc>,
    /// Where in the bounds the actuation can reach (IK); None: everywhere.
    pub reachable: Option<Grid>,
}

/// One obstacle geom and its x-z footprint.
#[derive(Debug, Clone)]
pub struct Obstacle {
    /// Geom id.
    pub geom: usize,
    /// Geom name.
    pub name: String,
    /// Footprint in the x-z plane.
    pub footprint: Aabb,
}

impl Scene {
    /// Loads and validates a scene file.
    pub fn load(path: impl AsRef<Path>, over: &Overrides) -> Result<Scene, SceneError> {
        let path = path.as_ref();
        let p = path.display().to_string();
        let model = Model::from_xml(path).map_err(|e| load_error(path, e))?;
        let mj = |source| SceneError::Mujoco {
            path: p.clone(),
            source,
        };
        let meta = Meta {
            model: &model,
            path: &p,
        };

        let actuators = meta.names("crrt_actuators", ObjType::Actuator, "actuator")?;
        let named: Vec<(usize, &str)> = actuators.iter().map(|(i, n)| (*i, n.as_str())).collect();
        let mut actuation = if model.text("crrt_ik_site").is_some() {
            let site = meta.names("crrt_ik_site", ObjType::Site, "site")?;
            if site.len() != 1 {
                return Err(meta.count("crrt_ik_site", "1", site.len()));
            }
            let home = model
                .numeric("crrt_home")
                .ok_or_else(|| meta.missing("crrt_home"))?
                .to_vec();
            Actuation::ik(&model, site[0].0, &named, &home)
        } else {
            if named.len() != 2 {
                return Err(SceneError::WrongCount {
                    path: p,
                    key: "crrt_actuators",
                    expected: "2 (the x and z actuators; or add crrt_ik_site for an arm)",
                    found: named.len(),
                });
            }
            Actuation::direct(&model, [named[0], named[1]])
        }
        .map_err(|message| SceneError::Invalid {
            path: p.clone(),
            message,
        })?;
        let tip = meta.names("crrt_tip_site", ObjType::Site, "site")?;
        if tip.len() != 1 {
            return Err(meta.count("crrt_tip_site", "1", tip.len()));
        }
        let obstacle_names = meta.names("crrt_obstacles", ObjType::Geom, "geom")?;
        if obstacle_names.is_empty() {
            return Err(meta.count("crrt_obstacles", "at least 1", 0));
        }
        let b = meta.numbers("crrt_bounds", 4)?;
        let bounds = Aabb {
            min: [b[0], b[1]],
            max: [b[2], b[3]],
        };
        if !(bounds.min[0] < bounds.max[0] && bounds.min[1] < bounds.max[1]) {
            return Err(meta.invalid(format!(
                "`crrt_bounds` is inverted or empty: x {}..{}, z {}..{} (write x_min z_min x_max z_max)",
                b[0], b[2], b[1], b[3]
            )));
        }
        let start = over
            .start
            .map(Ok)
            .unwrap_or_else(|| meta.point("crrt_start"))?;
        let goal_tip = over
            .goal_tip
            .map(Ok)
            .unwrap_or_else(|| meta.point("crrt_goal_tip"))?;
        let goal_base = over
            .goal_base
            .map(Ok)
            .unwrap_or_else(|| meta.point("crrt_goal_base"))?;
        let tolerance_m = match over.tolerance_m {
            Some(t) => t,
            None => meta.numbers("crrt_tolerance", 1)?[0],
        };
        if tolerance_m.is_nan() || tolerance_m <= 0.0 {
            return Err(meta.invalid(format!("tolerance must be positive, got {tolerance_m}")));
        }
        let max_speed_mps = meta.optional("crrt_max_speed", 0.8)?;
        let max_accel_mps2 = meta.optional("crrt_max_accel", 3.0)?;

        // Where an arm reaches, then the geometry at the start: obstacle footprints, and the
        // carrier's discs, which must be clear of the obstacles before anything is simulated.
        let mut data = Data::new(&model).map_err(mj)?;
        let reachable = actuation
            .reachability(&mut data, &bounds, 0.02)
            .map_err(mj)?;
        actuation.place(&mut data, start).map_err(mj)?;
        let obstacles = obstacle_names
            .into_iter()
            .map(|(geom, name)| {
                let footprint = footprint(&model, &data, geom)
                    .ok_or_else(|| meta.invalid(format!("obstacle geom `{name}` is a plane or unsupported shape; use boxes, spheres, capsules or cylinders")))?;
                Ok(Obstacle { geom, name, footprint })
            })
            .collect::<Result<Vec<_>, SceneError>>()?;
        let (_, carrier_discs) = actuation.reach(&model, &data);
        let region = Region {
            bounds,
            obstacles: obstacles.iter().map(|o| o.footprint).collect(),
            reach_m: 0.0,
            carrier: carrier_discs,
            reachable: reachable.clone(),
        };
        let bad_start = |why: &str| {
            meta.invalid(format!(
                "the start X_a = ({:.3}, {:.3}) is {why}; move it (crrt_start)",
                start[0], start[1]
            ))
        };
        if !bounds.contains(start) {
            return Err(bad_start("outside crrt_bounds"));
        }
        if !region.in_bounds(start) {
            return Err(bad_start("out of the arm's reach"));
        }
        if region.in_obstacle(start) {
            return Err(bad_start("inside an obstacle"));
        }
        // The part's rest posture, and its reach at rest.
        if !actuation
            .settle_rest(&mut data, start, 0.01, 5.0)
            .map_err(mj)?
        {
            return Err(meta.invalid(format!(
                "the underactuated part does not come to rest within 5 s at the start ({:.3}, {:.3})",
                start[0], start[1]
            )));
        }
        let (reach_m, carrier_discs) = actuation.reach(&model, &data);
        drop(data);
        if reach_m <= 0.0 {
            return Err(
                meta.invalid("the actuated body carries no underactuated part with geoms".into())
            );
        }

        Ok(Scene {
            path: path.to_path_buf(),
            tip_site: (tip[0].0, tip[0].1.clone()),
            model,
            actuation,
            obstacles,
            bounds,
            start,
            goal_tip,
            goal_base,
            tolerance_m,
            max_speed_mps,
            max_accel_mps2,
            reach_m,
            carrier_discs,
            reachable,
        })
    }

    /// The actuated space of this scene.
    pub fn region(&self) -> Region {
        Region {
            bounds: self.bounds,
            obstacles: self.obstacles.iter().map(|o| o.footprint).collect(),
            reach_m: self.reach_m,
            carrier: self.carrier_discs.clone(),
            reachable: self.reachable.clone(),
        }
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

    /// The tip's (x, z) in a Data.
    pub fn tip(&self, data: &Data) -> Point {
        let p = data.site_xpos(self.tip_site.0);
        [p[0], p[2]]
    }
}

/// A load failure in the user's terms: what is wrong and what to do, then MuJoCo's words.
fn load_error(path: &Path, e: mujoco::Error) -> SceneError {
    let message = match e {
        mujoco::Error::Load { message, .. } => message,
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
        "MuJoCo cannot allocate the model's data; lower <size nstack> / <size nuserdata>"
    } else {
        "the MJCF does not compile; fix the element MuJoCo names"
    };
    SceneError::Load {
        path: path.display().to_string(),
        hint,
        message,
    }
}

/// The x-z footprint of a geom (its world bounding box projected on the plane).
fn footprint(model: &Model, data: &Data, geom: usize) -> Option<Aabb> {
    let c = data.geom_xpos(geom);
    let half: [f64; 2] = match model.geom_type(geom) {
        GeomType::Box => {
            let s = model.geom_size(geom);
            let r = data.geom_xmat(geom);
            // Half extent along world axis i: sum_j |R_ij| s_j.
            let ext = |i: usize| (0..3).map(|j| r[3 * i + j].abs() * s[j]).sum::<f64>();
            [ext(0), ext(2)]
        }
        GeomType::Sphere | GeomType::Capsule | GeomType::Cylinder => {
            let r = model.geom_rbound(geom);
            [r, r]
        }
        GeomType::Plane | GeomType::Other => return None,
    };
    Some(Aabb {
        min: [c[0] - half[0], c[2] - half[1]],
        max: [c[0] + half[0], c[2] + half[1]],
    })
}

/// Reads and checks metadata fields, with errors naming the file and key.
struct Meta<'a> {
    model: &'a Model,
    path: &'a str,
}

impl Meta<'_> {
    fn invalid(&self, message: String) -> SceneError {
        SceneError::Invalid {
            path: self.path.into(),
            message,
        }
    }
    fn count(&self, key: &'static str, expected: &'static str, found: usize) -> SceneError {
        SceneError::WrongCount {
            path: self.path.into(),
            key,
            expected,
            found,
        }
    }
    fn missing(&self, key: &'static str) -> SceneError {
        SceneError::MissingKey {
            path: self.path.into(),
            key,
        }
    }
    fn names(
        &self,
        key: &'static str,
        kind: ObjType,
        what: &'static str,
    ) -> Result<Vec<(usize, String)>, SceneError> {
        let text = self.model.text(key).ok_or_else(|| self.missing(key))?;
        text.split_whitespace()
            .map(|n| {
                self.model
                    .id(kind, n)
                    .map(|id| (id, n.to_string()))
                    .ok_or_else(|| SceneError::UnknownName {
                        path: self.path.into(),
                        key,
                        kind: what,
                        name: n.into(),
                    })
            })
            .collect()
    }
    fn numbers(&self, key: &'static str, n: usize) -> Result<Vec<f64>, SceneError> {
        let v = self.model.numeric(key).ok_or_else(|| self.missing(key))?;
        if v.len() != n {
            let expected = match n {
                1 => "1",
                2 => "2",
                _ => "4",
            };
            return Err(self.count(key, expected, v.len()));
        }
        if let Some(bad) = v.iter().find(|x| !x.is_finite()) {
            return Err(self.invalid(format!("`{key}` holds a non-finite value {bad}")));
        }
        Ok(v.to_vec())
    }
    fn point(&self, key: &'static str) -> Result<Point, SceneError> {
        let v = self.numbers(key, 2)?;
        Ok([v[0], v[1]])
    }
    fn optional(&self, key: &'static str, default: f64) -> Result<f64, SceneError> {
        if self.model.numeric(key).is_none() {
            return Ok(default);
        }
        let v = self.numbers(key, 1)?[0];
        if v > 0.0 {
            Ok(v)
        } else {
            Err(self.invalid(format!("`{key}` must be positive, got {v}")))
        }
    }
}
