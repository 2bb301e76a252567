//! The serial chain of bodies from the world to an arm's site: the site's pose and its 6-D
//! task Jacobian over the arm's joints, computed from qpos as MuJoCo's `mj_kinematics` does
//! for these bodies alone. The IK solves several times a step; MuJoCo 2.2 has no partial
//! kinematics, and its whole-model pass (with `mj_comPos`, which `mj_jacSite` needs) also
//! moves every body of the part the arm carries: on the UR5 scene that was a quarter of
//! the plan time. Geometry is read from the model at each call, so a chain stays right for
//! any copy of the model it was built on.
use super::joint::ActuatedJoint;
use crate::mujoco::{Data, JointType, Model};
use nalgebra::{Vector3, Vector6};

/// The chain of one site.
#[derive(Debug, Clone)]
pub struct Chain {
    /// Bodies from the world's child down to the site's body, in order.
    links: Vec<Link>,
    site: usize,
    /// The IK joints, in their order: how they enter the Jacobian.
    columns: Vec<Column>,
}

#[derive(Debug, Clone)]
struct Link {
    body: usize,
    mocap: Option<usize>,
    joints: Vec<ChainJoint>,
}

#[derive(Debug, Clone)]
struct ChainJoint {
    id: usize,
    kind: JointType,
    qpos: usize,
    /// Index among the IK's joints, whose value overrides qpos.
    ik: Option<usize>,
}

/// Where an IK joint's axis and anchor are kept in [`Frames`] (`None`: the joint is not on
/// the chain, so it does not move the site).
#[derive(Debug, Clone, Copy)]
struct Column {
    at: Option<usize>,
    slide: bool,
}

/// The site's pose and the world axes and anchors of the chain's joints, as computed by
/// [`Chain::pose`]; reused across calls so that a solve allocates once.
#[derive(Debug, Clone, Default)]
pub struct Frames {
    /// World position of the site.
    pub site_pos: [f64; 3],
    /// World orientation of the site (row-major 3x3).
    pub site_mat: [f64; 9],
    axes: Vec<[f64; 3]>,
    anchors: Vec<[f64; 3]>,
}

impl Chain {
    /// The chain from the world to `site`; `joints` are the IK's actuated joints.
    pub fn new(model: &Model, site: usize, joints: &[ActuatedJoint]) -> Chain {
        let mut bodies = Vec::new();
        let mut b = model.site_body(site);
        while b != 0 {
            bodies.push(b);
            b = model.body_parent(b);
        }
        bodies.reverse();
        let links: Vec<Link> = bodies
            .into_iter()
            .map(|body| Link {
                body,
                mocap: model.body_mocap(body),
                joints: model
                    .body_joints(body)
                    .map(|id| {
                        let qpos = model.joint_qpos_adr(id);
                        ChainJoint {
                            id,
                            kind: model.joint_type(id),
                            qpos,
                            ik: joints.iter().position(|j| j.qpos == qpos),
                        }
                    })
                    .collect(),
            })
            .collect();
        let mut at_of = vec![None; joints.len()];
        for (slot, j) in links.iter().flat_map(|l| &l.joints).enumerate() {
            if let Some(k) = j.ik {
                at_of[k] = Some(slot);
            }
        }
        let columns = at_of
            .into_iter()
            .zip(joints)
            .map(|(at, j)| Column {
                at,
                slide: model.joint_type(model.dof_joint(j.dof)) == JointType::Slide,
            })
            .collect();
        Chain {
            links,
            site,
            columns,
        }
    }

    /// Computes the site's pose into `out` for the state's qpos (and mocap poses) with the
    /// IK's joints at `q` (in their order); `data` is not changed.
    pub fn pose(&self, data: &Data, q: &[f64], out: &mut Frames) {
        let model = data.model();
        let qpos = data.qpos();
        out.axes.clear();
        out.anchors.clear();
        let (mut xpos, mut xquat, mut xmat) = ([0.0; 3], [1.0, 0.0, 0.0, 0.0], IDENTITY);
        for link in &self.links {
            // The same operations, in the same order, as mj_kinematics (MuJoCo 2.2).
            let free = link.joints.len() == 1 && link.joints[0].kind == JointType::Free;
            let (mut pos, mut quat);
            if free {
                let a = link.joints[0].qpos;
                pos = [qpos[a], qpos[a + 1], qpos[a + 2]];
                quat = normalized([qpos[a + 3], qpos[a + 4], qpos[a + 5], qpos[a + 6]]);
                out.axes.push([0.0, 0.0, 1.0]);
                out.anchors.push(pos);
            } else {
                let (bpos, bquat) = match link.mocap {
                    Some(m) => (data.mocap_pos(m), normalized(data.mocap_quat(m))),
                    None => (model.body_pos(link.body), model.body_quat(link.body)),
                };
                pos = add(xpos, rot_mat(&xmat, bpos));
                quat = mul_quat(xquat, bquat);
                for j in &link.joints {
                    let (jaxis, jpos) = (model.joint_axis(j.id), model.joint_pos(j.id));
                    let axis = rot_quat(quat, jaxis);
                    let anchor = add(rot_quat(quat, jpos), pos);
                    let value = |a: usize| match j.ik {
                        Some(k) => q[k],
                        None => qpos[a],
                    };
                    match j.kind {
                        JointType::Slide => {
                            let d = value(j.qpos) - model.qpos0(j.qpos);
                            pos = [
                                pos[0] + axis[0] * d,
                                pos[1] + axis[1] * d,
                                pos[2] + axis[2] * d,
                            ];
                        }
                        JointType::Hinge | JointType::Ball => {
                            let qloc = if j.kind == JointType::Ball {
                                let a = j.qpos;
                                normalized([qpos[a], qpos[a + 1], qpos[a + 2], qpos[a + 3]])
                            } else {
                                axis_angle(jaxis, value(j.qpos) - model.qpos0(j.qpos))
                            };
                            quat = mul_quat(quat, qloc);
                            let v = sub(anchor, pos);
                            let v1 = rot_quat(quat, jpos);
                            pos = [
                                pos[0] + (v[0] - v1[0]),
                                pos[1] + (v[1] - v1[1]),
                                pos[2] + (v[2] - v1[2]),
                            ];
                        }
                        // Free joints only come alone on a body (above).
                        JointType::Free => {}
                    }
                    out.axes.push(axis);
                    out.anchors.push(anchor);
                }
            }
            xquat = normalized(quat);
            xpos = pos;
            xmat = quat_to_mat(xquat);
        }
        // mj_local2Global for the site.
        out.site_pos = add(rot_mat(&xmat, model.site_pos(self.site)), xpos);
        out.site_mat = quat_to_mat(mul_quat(xquat, model.site_quat(self.site)));
    }

    /// Column `k` of the task Jacobian (site position, then rotation, over IK joint `k`)
    /// at the pose `frames` holds: what MuJoCo's `mj_jacSite` gives for that dof.
    pub fn column(&self, frames: &Frames, k: usize) -> Vector6<f64> {
        let c = self.columns[k];
        let Some(at) = c.at else {
            return Vector6::zeros();
        };
        let axis = Vector3::from(frames.axes[at]);
        if c.slide {
            return Vector6::new(axis[0], axis[1], axis[2], 0.0, 0.0, 0.0);
        }
        let r = Vector3::from(sub(frames.site_pos, frames.anchors[at]));
        let v = axis.cross(&r);
        Vector6::new(v[0], v[1], v[2], axis[0], axis[1], axis[2])
    }
}

const IDENTITY: [f64; 9] = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];

fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// mju_rotVecMat: `mat` (row-major) times `v`.
fn rot_mat(mat: &[f64; 9], v: [f64; 3]) -> [f64; 3] {
    [
        mat[0] * v[0] + mat[1] * v[1] + mat[2] * v[2],
        mat[3] * v[0] + mat[4] * v[1] + mat[5] * v[2],
        mat[6] * v[0] + mat[7] * v[1] + mat[8] * v[2],
    ]
}

fn is_unit(q: [f64; 4]) -> bool {
    q == [1.0, 0.0, 0.0, 0.0]
}

/// mju_rotVecQuat.
fn rot_quat(q: [f64; 4], v: [f64; 3]) -> [f64; 3] {
    if is_unit(q) {
        return v;
    }
    let t = [
        q[0] * v[0] + q[2] * v[2] - q[3] * v[1],
        q[0] * v[1] + q[3] * v[0] - q[1] * v[2],
        q[0] * v[2] + q[1] * v[1] - q[2] * v[0],
    ];
    [
        v[0] + 2.0 * (q[2] * t[2] - q[3] * t[1]),
        v[1] + 2.0 * (q[3] * t[0] - q[1] * t[2]),
        v[2] + 2.0 * (q[1] * t[1] - q[2] * t[0]),
    ]
}

/// mju_mulQuat.
fn mul_quat(a: [f64; 4], b: [f64; 4]) -> [f64; 4] {
    [
        a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
        a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
        a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
        a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0],
    ]
}

/// mju_axisAngle2Quat.
fn axis_angle(axis: [f64; 3], angle: f64) -> [f64; 4] {
    if angle == 0.0 {
        return [1.0, 0.0, 0.0, 0.0];
    }
    let s = (angle * 0.5).sin();
    [(angle * 0.5).cos(), axis[0] * s, axis[1] * s, axis[2] * s]
}

/// mju_normalize4 (a quaternion too short to normalize becomes the identity).
fn normalized(q: [f64; 4]) -> [f64; 4] {
    let norm = (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]).sqrt();
    if norm < 1e-15 {
        return [1.0, 0.0, 0.0, 0.0];
    }
    let inv = 1.0 / norm;
    [q[0] * inv, q[1] * inv, q[2] * inv, q[3] * inv]
}

/// mju_quat2Mat (row-major).
fn quat_to_mat(q: [f64; 4]) -> [f64; 9] {
    if is_unit(q) {
        return IDENTITY;
    }
    let (q00, q01, q02, q03) = (q[0] * q[0], q[0] * q[1], q[0] * q[2], q[0] * q[3]);
    let (q11, q12, q13) = (q[1] * q[1], q[1] * q[2], q[1] * q[3]);
    let (q22, q23, q33) = (q[2] * q[2], q[2] * q[3], q[3] * q[3]);
    [
        q00 + q11 - q22 - q33,
        2.0 * (q12 - q03),
        2.0 * (q13 + q02),
        2.0 * (q12 + q03),
        q00 - q11 + q22 - q33,
        2.0 * (q23 - q01),
        2.0 * (q13 - q02),
        2.0 * (q23 + q01),
        q00 - q11 - q22 + q33,
    ]
}
