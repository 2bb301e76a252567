//! The pure half of loading a scene: the `<custom>` metadata (texts and numbers) -> a
//! [`SceneSpec`], with every count, sign and order checked. No MuJoCo here, so it can be
//! fuzzed and a Rust caller can build a spec by hand.
use super::limits::MotionLimits;
use crate::world::actuation::ik;
use crate::world::geometry::{axis_name, Aabb, Point};
use crate::world::tip::{GeomEnd, TipSpec};
use crate::world::uncertainty::Uncertainty;
use std::collections::BTreeMap;

/// The planning keys [`Custom::of_model`] reads.
pub const KEYS: [&str; 22] = [
    "crrt_actuators",
    "crrt_tip_site",
    "crrt_tip_body",
    "crrt_tip_offset",
    "crrt_tip_geom",
    "crrt_tip_geom_end",
    "crrt_obstacles",
    "crrt_bounds",
    "crrt_start",
    "crrt_goal_tip",
    "crrt_goal_base",
    "crrt_tolerance",
    "crrt_max_speed",
    "crrt_max_accel",
    "crrt_max_dwell",
    "crrt_ik_site",
    "crrt_home",
    "crrt_max_settle",
    "crrt_max_joint_speed",
    "crrt_max_joint_accel",
    "crrt_uncertainty",
    "crrt_task_dims",
];

/// Metadata as MJCF's `<custom>` holds it: named texts and named number lists.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Custom {
    /// `<text name data>`.
    pub texts: BTreeMap<String, String>,
    /// `<numeric name data>`.
    pub numerics: BTreeMap<String, Vec<f64>>,
}

impl Custom {
    /// The planning keys of a compiled model.
    pub fn of_model(model: &crate::mujoco::Model) -> Custom {
        let mut c = Custom::default();
        for k in KEYS {
            if let Some(t) = model.text(k) {
                c.texts.insert(k.into(), t.into());
            }
            if let Some(v) = model.numeric(k) {
                c.numerics.insert(k.into(), v.to_vec());
            }
        }
        c
    }
}

/// An arm's IK actuation.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmSpec {
    /// The site whose position is X_a.
    pub site: String,
    /// One joint value per actuator: where the IK starts, whose orientation is held.
    pub home: Vec<f64>,
}

/// A planning problem by name, before it meets a model, with X_a of dimension D.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneSpec<const D: usize = 2> {
    /// Actuators driving X_a (direct: the D slide servos, any order; arm: its joints).
    pub actuators: Vec<String>,
    /// The point of the part that must reach the goal tip: a site, a body or a geom.
    pub tip: TipSpec,
    /// Obstacle geoms.
    pub obstacles: Vec<String>,
    /// Workspace bounds of X_a.
    pub bounds: Aabb<D>,
    /// X_a(init).
    pub start: Point<D>,
    /// Goal tip.
    pub goal_tip: Point<D>,
    /// X_a(g).
    pub goal_base: Point<D>,
    /// Success tolerance on tip and base, m.
    pub tolerance_m: f64,
    /// Speed, acceleration, dwell and settle limits (defaults where a key is absent).
    pub limits: MotionLimits,
    /// Arm actuation, if `crrt_ik_site` is given.
    pub arm: Option<ArmSpec>,
    /// What robust planning must tolerate (`crrt_uncertainty` over the defaults).
    pub uncertainty: Uncertainty,
}

/// Values the command line (or a caller) may put in place of the scene's own. Points have
/// the scene's dimension (2 or 3 values), checked when the scene is parsed.
#[derive(Debug, Clone, Default)]
pub struct Overrides {
    /// Goal tip, m.
    pub goal_tip: Option<Vec<f64>>,
    /// Actuated goal X_a(g), m.
    pub goal_base: Option<Vec<f64>>,
    /// Success tolerance, m.
    pub tolerance_m: Option<f64>,
    /// Start X_a(init), m.
    pub start: Option<Vec<f64>>,
    /// Longest dwell at a pseudo goal, s.
    pub max_dwell_s: Option<f64>,
    /// Uncertainty entries over the scene's `crrt_uncertainty` (same syntax).
    pub uncertainty: Option<String>,
}

/// What is wrong with the metadata.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SpecError {
    /// A required key is absent.
    #[error(
        "no `{key}` in <custom>; add it (README, \"Scene metadata\", lists the planning keys)"
    )]
    MissingKey {
        /// The key.
        key: &'static str,
    },
    /// A key has the wrong number of values.
    #[error("`{key}` needs {expected} value(s), found {found}")]
    WrongCount {
        /// The key.
        key: &'static str,
        /// Values it needs.
        expected: &'static str,
        /// Values it has.
        found: usize,
    },
    /// Anything else, described.
    #[error("{0}")]
    Invalid(String),
}

/// The dimension of X_a that the metadata asks for: the number of slide actuators (2 or 3),
/// or an arm's `crrt_task_dims` (`xz`, the default, or `xyz`).
pub fn dimension(c: &Custom) -> Result<usize, SpecError> {
    if c.texts.contains_key("crrt_ik_site") {
        return match c.texts.get("crrt_task_dims").map(|t| t.trim()) {
            None | Some("xz") => Ok(2),
            Some("xyz") => Ok(3),
            Some(other) => Err(SpecError::Invalid(format!(
                "`crrt_task_dims` is `{other}`; write xz (the arm's plane, y held) or xyz"
            ))),
        };
    }
    if c.texts.contains_key("crrt_task_dims") {
        return Err(SpecError::Invalid(
            "`crrt_task_dims` is for arms (crrt_ik_site); slide actuators set the dimension by their number".into(),
        ));
    }
    match names(c, "crrt_actuators")?.len() {
        n @ (2 | 3) => Ok(n),
        found => Err(SpecError::WrongCount {
            key: "crrt_actuators",
            expected:
                "2 or 3 (the x and z actuators, or x, y and z; or add crrt_ik_site for an arm)",
            found,
        }),
    }
}

/// An override point checked against the scene's dimension.
fn override_point<const D: usize>(v: &[f64], what: &str) -> Result<Point<D>, SpecError> {
    let names: Vec<&str> = (0..D).map(axis_name::<D>).collect();
    <[f64; D]>::try_from(v).map_err(|_| {
        SpecError::Invalid(format!(
            "{what} needs {D} numbers ({}) for this scene, found {}",
            names.join(","),
            v.len()
        ))
    })
}

impl<const D: usize> SceneSpec<D> {
    /// Reads and checks the metadata, then applies the overrides. The metadata must ask
    /// for dimension D ([`dimension`]). The checks run in a fixed order (the first error
    /// is the one reported): dimension, arm, actuators, obstacles, bounds, tolerance,
    /// dwell, uncertainty, tip site, points, the other limits.
    pub fn parse(c: &Custom, over: &Overrides) -> Result<SceneSpec<D>, SpecError> {
        check_dimension::<D>(c)?;
        let arm = arm_spec(c)?;
        let actuators = names(c, "crrt_actuators")?;
        if let Some(a) = &arm {
            check_home_finite(a)?;
        }
        let obstacles = obstacle_names(c)?;
        let bounds = read_bounds::<D>(c)?;
        if arm.is_some() {
            check_reach_grid(&bounds)?;
        }
        let tolerance_m = read_tolerance(c, over)?;
        let max_dwell_s = match over.max_dwell_s {
            Some(v) => v,
            None => optional(c, "crrt_max_dwell", MotionLimits::default().max_dwell_s)?,
        };
        let uncertainty = read_uncertainty(c, over)?;
        let tip = tip_spec(c)?;
        let point = |key| numbers(c, key, D).map(|v| std::array::from_fn(|i| v[i]));
        let given = |v: &Option<Vec<f64>>, what| v.as_deref().map(|v| override_point::<D>(v, what));
        let start = given(&over.start, "the start").unwrap_or_else(|| point("crrt_start"))?;
        let goal_tip = given(&over.goal_tip, "--goal").unwrap_or_else(|| point("crrt_goal_tip"))?;
        let goal_base =
            given(&over.goal_base, "--goal-base").unwrap_or_else(|| point("crrt_goal_base"))?;
        let limits = read_limits(c, max_dwell_s)?;
        Ok(SceneSpec {
            actuators,
            tip,
            obstacles,
            bounds,
            start,
            goal_tip,
            goal_base,
            tolerance_m,
            limits,
            arm,
            uncertainty,
        })
    }
}

/// The tip: exactly one of `crrt_tip_site`, `crrt_tip_body` (with `crrt_tip_offset`) and
/// `crrt_tip_geom` (with `crrt_tip_geom_end`).
fn tip_spec(c: &Custom) -> Result<TipSpec, SpecError> {
    let kinds = ["crrt_tip_site", "crrt_tip_body", "crrt_tip_geom"];
    let given: Vec<&str> = kinds
        .into_iter()
        .filter(|k| c.texts.contains_key(*k))
        .collect();
    for (detail, of) in [
        ("crrt_tip_offset", "crrt_tip_body"),
        ("crrt_tip_geom_end", "crrt_tip_geom"),
    ] {
        let present = c.texts.contains_key(detail) || c.numerics.contains_key(detail);
        if present && !given.contains(&of) {
            return Err(SpecError::Invalid(format!(
                "`{detail}` is given without `{of}`; it only applies to a {of} tip"
            )));
        }
    }
    match given.as_slice() {
        [] => Err(SpecError::MissingKey {
            key: "crrt_tip_site",
        }),
        ["crrt_tip_site"] => Ok(TipSpec::Site(one_name(c, "crrt_tip_site")?)),
        ["crrt_tip_body"] => {
            let offset = if c.numerics.contains_key("crrt_tip_offset") {
                let v = numbers(c, "crrt_tip_offset", 3)?;
                [v[0], v[1], v[2]]
            } else {
                [0.0; 3]
            };
            Ok(TipSpec::Body {
                name: one_name(c, "crrt_tip_body")?,
                offset,
            })
        }
        ["crrt_tip_geom"] => {
            let end = match c.texts.get("crrt_tip_geom_end") {
                None => GeomEnd::Center,
                Some(t) => GeomEnd::parse(t).ok_or_else(|| {
                    SpecError::Invalid(format!(
                        "`crrt_tip_geom_end` is `{t}`; write center, + or -"
                    ))
                })?,
            };
            Ok(TipSpec::Geom {
                name: one_name(c, "crrt_tip_geom")?,
                end,
            })
        }
        many => Err(SpecError::Invalid(format!(
            "the tip is named {} times ({}); give exactly one of crrt_tip_site, crrt_tip_body and crrt_tip_geom",
            many.len(),
            many.join(", ")
        ))),
    }
}

/// The metadata's dimension ([`dimension`]) must be D.
fn check_dimension<const D: usize>(c: &Custom) -> Result<(), SpecError> {
    let dims = dimension(c)?;
    if dims != D {
        return Err(SpecError::Invalid(format!(
            "the scene's X_a has {dims} dimensions, not {D}"
        )));
    }
    Ok(())
}

/// An arm's IK site and home, if `crrt_ik_site` is given (the home is checked later, after
/// the actuators are read).
fn arm_spec(c: &Custom) -> Result<Option<ArmSpec>, SpecError> {
    if !c.texts.contains_key("crrt_ik_site") {
        return Ok(None);
    }
    Ok(Some(ArmSpec {
        site: one_name(c, "crrt_ik_site")?,
        home: c
            .numerics
            .get("crrt_home")
            .ok_or(SpecError::MissingKey { key: "crrt_home" })?
            .clone(),
    }))
}

fn check_home_finite(a: &ArmSpec) -> Result<(), SpecError> {
    match a.home.iter().find(|v| !v.is_finite()) {
        Some(bad) => Err(SpecError::Invalid(format!(
            "`crrt_home` holds a non-finite value {bad}"
        ))),
        None => Ok(()),
    }
}

/// The obstacle geoms' names: at least one.
fn obstacle_names(c: &Custom) -> Result<Vec<String>, SpecError> {
    let obstacles = names(c, "crrt_obstacles")?;
    if obstacles.is_empty() {
        return Err(SpecError::WrongCount {
            key: "crrt_obstacles",
            expected: "at least 1",
            found: 0,
        });
    }
    Ok(obstacles)
}

/// `crrt_bounds`: 2D values, min before max on every axis.
/// An arm's reachability grid over `bounds` ([`ik::REACH_CELL_M`] cells) must fit in
/// [`ik::MAX_REACH_CELLS`]; checked before anything is allocated.
fn check_reach_grid<const D: usize>(bounds: &Aabb<D>) -> Result<(), SpecError> {
    let cells = ik::grid_cells(bounds, ik::REACH_CELL_M);
    if cells <= ik::MAX_REACH_CELLS {
        return Ok(());
    }
    Err(SpecError::Invalid(format!(
        "`crrt_bounds` spans {cells:.3e} cells of the arm's {} cm reachability grid, more than the {:.0} allowed; narrow crrt_bounds to where the arm reaches",
        ik::REACH_CELL_M * 100.0,
        ik::MAX_REACH_CELLS
    )))
}

fn read_bounds<const D: usize>(c: &Custom) -> Result<Aabb<D>, SpecError> {
    // A count that fits the other dimension says how the dimension is chosen.
    let b = numbers(c, "crrt_bounds", 2 * D).map_err(|e| match e {
        SpecError::WrongCount { found, .. } if found == 2 * (5 - D) => {
            SpecError::Invalid(if D == 2 {
                "`crrt_bounds` has 6 values, as a 3-D scene's, but this scene is planar (two slide actuators, or an arm without crrt_task_dims xyz); write x_min z_min x_max z_max, or make the scene 3-D".into()
            } else {
                "`crrt_bounds` has 4 values, as a planar scene's, but this scene is 3-D; write x_min y_min z_min x_max y_max z_max".into()
            })
        }
        other => other,
    })?;
    let bounds = Aabb {
        min: std::array::from_fn(|i| b[i]),
        max: std::array::from_fn(|i| b[D + i]),
    };
    if !(0..D).all(|i| bounds.min[i] < bounds.max[i]) {
        let axes: Vec<String> = (0..D)
            .map(|i| format!("{} {}..{}", axis_name::<D>(i), b[i], b[D + i]))
            .collect();
        let order: Vec<String> = ["min", "max"]
            .iter()
            .flat_map(|e| (0..D).map(move |i| format!("{}_{e}", axis_name::<D>(i))))
            .collect();
        return Err(SpecError::Invalid(format!(
            "`crrt_bounds` is inverted or empty: {} (write {})",
            axes.join(", "),
            order.join(" ")
        )));
    }
    Ok(bounds)
}

/// The success tolerance, the override's or `crrt_tolerance`: positive.
fn read_tolerance(c: &Custom, over: &Overrides) -> Result<f64, SpecError> {
    let tolerance_m = match over.tolerance_m {
        Some(t) => t,
        None => numbers(c, "crrt_tolerance", 1)?[0],
    };
    if tolerance_m.is_nan() || tolerance_m <= 0.0 {
        return Err(SpecError::Invalid(format!(
            "tolerance must be positive, got {tolerance_m}"
        )));
    }
    Ok(tolerance_m)
}

/// The defaults, then the scene's `crrt_uncertainty`, then the override's entries.
fn read_uncertainty(c: &Custom, over: &Overrides) -> Result<Uncertainty, SpecError> {
    let mut uncertainty = Uncertainty::default();
    if let Some(t) = c.texts.get("crrt_uncertainty") {
        uncertainty = uncertainty
            .with(t, "crrt_uncertainty")
            .map_err(SpecError::Invalid)?;
    }
    if let Some(t) = &over.uncertainty {
        uncertainty = uncertainty
            .with(t, "--uncertainty")
            .map_err(SpecError::Invalid)?;
    }
    Ok(uncertainty)
}

/// The motion limits, each key optional and positive; the dwell, read earlier (it comes
/// before the uncertainty in the order of checks), passed in.
fn read_limits(c: &Custom, max_dwell_s: f64) -> Result<MotionLimits, SpecError> {
    let d = MotionLimits::default();
    let max_speed_mps = optional(c, "crrt_max_speed", d.max_speed_mps)?;
    let max_accel_mps2 = optional(c, "crrt_max_accel", d.max_accel_mps2)?;
    let max_settle_s = optional(c, "crrt_max_settle", d.max_settle_s)?;
    let max_joint_speed_radps = optional(c, "crrt_max_joint_speed", d.max_joint_speed_radps)?;
    let max_joint_accel_radps2 = optional(c, "crrt_max_joint_accel", d.max_joint_accel_radps2)?;
    Ok(MotionLimits {
        max_speed_mps,
        max_accel_mps2,
        max_dwell_s,
        max_settle_s,
        max_joint_speed_radps,
        max_joint_accel_radps2,
    })
}

fn names(c: &Custom, key: &'static str) -> Result<Vec<String>, SpecError> {
    let t = c.texts.get(key).ok_or(SpecError::MissingKey { key })?;
    Ok(t.split_whitespace().map(str::to_string).collect())
}

fn one_name(c: &Custom, key: &'static str) -> Result<String, SpecError> {
    let mut n = names(c, key)?;
    if n.len() != 1 {
        return Err(SpecError::WrongCount {
            key,
            expected: "1",
            found: n.len(),
        });
    }
    Ok(n.remove(0))
}

fn numbers(c: &Custom, key: &'static str, n: usize) -> Result<Vec<f64>, SpecError> {
    let v = c.numerics.get(key).ok_or(SpecError::MissingKey { key })?;
    if v.len() != n {
        let expected = match n {
            1 => "1",
            2 => "2",
            3 => "3",
            4 => "4",
            _ => "6",
        };
        return Err(SpecError::WrongCount {
            key,
            expected,
            found: v.len(),
        });
    }
    if let Some(bad) = v.iter().find(|x| !x.is_finite()) {
        return Err(SpecError::Invalid(format!(
            "`{key}` holds a non-finite value {bad}"
        )));
    }
    Ok(v.clone())
}

fn optional(c: &Custom, key: &'static str, default: f64) -> Result<f64, SpecError> {
    if !c.numerics.contains_key(key) {
        return Ok(default);
    }
    let v = numbers(c, key, 1)?[0];
    if v > 0.0 {
        Ok(v)
    } else {
        Err(SpecError::Invalid(format!(
            "`{key}` must be positive, got {v}"
        )))
    }
}
