//! Direct actuation: position servos on slide joints whose world axes are x and z (a planar
//! scene) or x, y and z (a gantry). X_a is the carrier body's world position, whatever the
//! bodies' offsets; which actuator drives which axis comes from the joints' axes, not from
//! the order of the names.
use super::joint::ActuatedJoint;
use crate::mujoco::{ActuatorLaw, Data, JointType, Model, ObjType};

/// How ctrl maps to the joint position a position servo holds at equilibrium:
/// `gain * ctrl + bias0 + bias1 * gear * q = 0`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Servo {
    gain: f64,
    bias0: f64,
    bias1: f64,
    gear: f64,
}

impl Servo {
    /// The servo law of actuator `id`, or why it is not a position servo.
    pub fn of(model: &Model, id: usize, name: &str) -> Result<Servo, String> {
        let ActuatorLaw {
            no_dynamics,
            fixed_gain,
            affine_bias,
            gain,
            bias,
            gear,
        } = model.actuator_law(id);
        let what = if fixed_gain && gain == 0.0 {
            Some("a servo with kp = 0 (it exerts no force, so it holds no position)")
        } else if !affine_bias || bias[1] == 0.0 {
            if bias[2] < 0.0 {
                Some("a velocity servo")
            } else {
                Some("a motor (force only, no position feedback)")
            }
        } else if !no_dynamics {
            Some("an actuator with activation dynamics")
        } else if !fixed_gain || gain <= 0.0 || bias[1] >= 0.0 || gear == 0.0 {
            Some("not a position servo (it needs kp > 0, bias -kp on the position, gear != 0)")
        } else {
            None
        };
        match what {
            Some(w) => Err(format!(
                "actuator `{name}` of `crrt_actuators` is {w}; X_a needs position actuators (<position joint=\"...\" kp=\"...\"/>)"
            )),
            None => Ok(Servo {
                gain,
                bias0: bias[0],
                bias1: bias[1],
                gear,
            }),
        }
    }

    /// True if ctrl is the joint position itself (a plain `<position>` with gear 1).
    pub fn is_identity(&self) -> bool {
        self.bias0 == 0.0 && self.bias1 == -self.gain && self.gear == 1.0
    }

    /// The ctrl that holds joint position q.
    pub fn ctrl_for(&self, q: f64) -> f64 {
        if self.is_identity() {
            q
        } else {
            -(self.bias0 + self.bias1 * self.gear * q) / self.gain
        }
    }
}

/// One axis of X_a: X_a\[k\] = offset + sign * q.
#[derive(Debug, Clone)]
pub struct Axis {
    /// The joint and its actuator.
    pub joint: ActuatedJoint,
    /// +1 or -1: the joint's axis along world x (or z).
    pub sign: f64,
    /// X_a\[k\] when the joint is at 0, m.
    pub offset: f64,
    /// The actuator's law.
    pub servo: Servo,
    /// Actuator name.
    pub actuator_name: String,
    /// Joint name.
    pub joint_name: String,
    /// Joint id.
    pub joint_id: usize,
    /// The world axis it moves along ("x", "y" or "z").
    pub axis: &'static str,
}

const AXES: [&str; 3] = ["x", "y", "z"];

impl Axis {
    /// The joint position that puts X_a\[k\] at v.
    pub fn q_for(&self, v: f64) -> f64 {
        (v - self.offset) * self.sign
    }

    /// Checks that the servo and the joint can hold X_a\[k\] = v; `what` names v for the
    /// message (e.g. "crrt_bounds x_max").
    pub fn check(&self, model: &Model, v: f64, what: &str) -> Result<(), String> {
        let q = self.q_for(v);
        let ctrl = self.servo.ctrl_for(q);
        let eps = 1e-9;
        if let Some([lo, hi]) = model.actuator_ctrlrange(self.joint.actuator) {
            if ctrl < lo - eps || ctrl > hi + eps {
                return Err(format!(
                    "{what} = {v} puts {axis} beyond actuator `{a}`'s ctrlrange {lo} .. {hi} (it needs ctrl {ctrl:.4}); widen the ctrlrange or move {what}",
                    axis = self.axis,
                    a = self.actuator_name
                ));
            }
        }
        if let Some([lo, hi]) = model.joint_range(self.joint_id) {
            if q < lo - eps || q > hi + eps {
                return Err(format!(
                    "{what} = {v} puts {axis} beyond joint `{j}`'s range {lo} .. {hi} (it needs {q:.4}); widen the range or move {what}",
                    axis = self.axis,
                    j = self.joint_name
                ));
            }
        }
        Ok(())
    }
}

fn depth(model: &Model, mut b: usize) -> usize {
    let mut n = 0;
    while b != 0 {
        b = model.body_parent(b);
        n += 1;
    }
    n
}

/// A slide joint driven by a position servo of `crrt_actuators`, not yet given its axis.
struct Slide<'n> {
    actuator: usize,
    name: &'n str,
    joint: usize,
    joint_name: String,
    servo: Servo,
}

/// The axes in coordinate order ((x, z) for two servos, (x, y, z) for three) and the
/// carrier body of two or three slide servos.
pub fn axes(model: &Model, actuators: &[(usize, &str)]) -> Result<(Vec<Axis>, usize), String> {
    let dims = actuators.len();
    let slides = slides(model, actuators, dims)?;
    let carrier = slides
        .iter()
        .map(|f| model.joint_body(f.joint))
        .max_by_key(|&b| depth(model, b))
        .expect("two or three actuators");
    check_chain(model, &slides, carrier, dims)?;
    let axes = order_by_world_axis(model, slides, carrier, dims)?;
    Ok((axes, carrier))
}

/// Each actuator as a position servo on a slide joint.
fn slides<'n>(
    model: &Model,
    actuators: &[(usize, &'n str)],
    dims: usize,
) -> Result<Vec<Slide<'n>>, String> {
    let plane = if dims == 2 { "x and z" } else { "x, y and z" };
    let mut found = Vec::new();
    for &(id, name) in actuators {
        let servo = Servo::of(model, id, name)?;
        let joint = model.actuator_joint(id).ok_or_else(|| {
            format!("actuator `{name}` of `crrt_actuators` does not drive a joint")
        })?;
        let jname = model
            .name(ObjType::Joint, joint)
            .unwrap_or("(unnamed)")
            .to_string();
        let kind = model.joint_type(joint);
        if kind != JointType::Slide {
            return Err(format!(
                "actuator `{name}` of `crrt_actuators` drives joint `{jname}`, a {} joint; X_a needs slide joints along {plane} (or crrt_ik_site for an arm)",
                kind.name()
            ));
        }
        found.push(Slide {
            actuator: id,
            name,
            joint,
            joint_name: jname,
            servo,
        });
    }
    Ok(found)
}

/// True if `joint` moves `carrier` (lies on the chain from the world to it).
fn moves(model: &Model, carrier: usize, joint: usize) -> bool {
    let mut b = carrier;
    while b != 0 {
        if model.body_joints(b).contains(&joint) {
            return true;
        }
        b = model.body_parent(b);
    }
    false
}

/// Every joint between the world and the carrier must be one of the slides, and every
/// slide one of them, or X_a would not be set by the slides alone.
fn check_chain(model: &Model, found: &[Slide], carrier: usize, dims: usize) -> Result<(), String> {
    let mut b = carrier;
    let mut seen = 0;
    while b != 0 {
        for j in model.body_joints(b) {
            seen += usize::from(found.iter().any(|f| f.joint == j));
            if !found.iter().any(|f| f.joint == j) {
                return Err(format!(
                    "body `{}` carries X_a but also moves on joint `{}`, which no actuator of `crrt_actuators` drives",
                    model.name(ObjType::Body, b).unwrap_or("(unnamed)"),
                    model.name(ObjType::Joint, j).unwrap_or("(unnamed)")
                ));
            }
        }
        b = model.body_parent(b);
    }
    if seen < found.len() {
        let off = found
            .iter()
            .find(|f| !moves(model, carrier, f.joint))
            .expect("one joint is off the chain");
        return Err(format!(
            "slide joint `{}` (actuator `{}`) does not move body `{}`, which carries X_a; {} slides must lie on the chain from the world to the carrier",
            off.joint_name,
            off.name,
            model.name(ObjType::Body, carrier).unwrap_or("(unnamed)"),
            if dims == 2 { "both" } else { "all three" }
        ));
    }
    Ok(())
}

/// The slides as axes of X_a in coordinate order, with signs and offsets from the model's
/// kinematics with every slide at 0: each exactly along a world axis of X_a, no two along
/// the same.
fn order_by_world_axis(
    model: &Model,
    found: Vec<Slide>,
    carrier: usize,
    dims: usize,
) -> Result<Vec<Axis>, String> {
    // World axes of X_a's coordinates: x and z in a plane, or all three.
    let world: &[usize] = if dims == 2 { &[0, 2] } else { &[0, 1, 2] };
    let mut data = Data::new(model).map_err(|e| e.to_string())?;
    data.reset().map_err(|e| e.to_string())?;
    for f in &found {
        data.qpos_mut()[model.joint_qpos_adr(f.joint)] = 0.0;
    }
    data.kinematics().map_err(|e| e.to_string())?;
    let origin = data.body_xpos(carrier);
    let mut slots: Vec<Option<Axis>> = vec![None; dims];
    for f in found {
        let Slide {
            actuator: id,
            name,
            joint,
            joint_name: jname,
            servo,
        } = f;
        let a = data.joint_xaxis(joint);
        // Exactly along an axis: X_a is read as offset + sign * q, with no cross-axis term.
        let along = |w: usize| (0..3).all(|i| i == w || a[i].abs() < 1e-9);
        let Some(k) = world.iter().position(|&w| along(w)) else {
            let which = if dims == 2 {
                "neither x nor z; align the joint's axis with x or z"
            } else {
                "not along x, y or z; align the joint's axis with one of them"
            };
            return Err(format!(
                "actuator `{name}` drives slide joint `{jname}` along world ({:.3}, {:.3}, {:.3}), which is {which}",
                a[0], a[1], a[2]
            ));
        };
        let w = world[k];
        if slots[k].is_some() {
            return Err(if dims == 2 {
                format!(
                    "both actuators of `crrt_actuators` drive world {}; one must drive x and the other z",
                    AXES[w]
                )
            } else {
                format!(
                    "two actuators of `crrt_actuators` drive world {}; each must drive another of x, y and z",
                    AXES[w]
                )
            });
        }
        slots[k] = Some(Axis {
            joint: ActuatedJoint {
                actuator: id,
                qpos: model.joint_qpos_adr(joint),
                dof: model.joint_dof_adr(joint),
            },
            sign: a[w].signum(),
            offset: origin[w],
            servo,
            actuator_name: name.to_string(),
            joint_name: jname,
            joint_id: joint,
            axis: AXES[w],
        });
    }
    // As many actuators as slots, on distinct axes: every slot is filled.
    Ok(slots.into_iter().flatten().collect())
}
