//! Cartesian actuation of an arm: a site's (x, z) in the arm's plane with its y and
//! orientation held, reached by damped least-squares IK on MuJoCo's site Jacobian.
use super::ActuatedJoint;
use crate::geometry::{Aabb, Grid, Point};
use crate::mujoco::{self, Data};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

/// Cartesian actuation through inverse kinematics.
#[derive(Debug, Clone)]
pub struct Ik {
    /// The site whose (x, z) is X_a.
    pub site: usize,
    /// The arm's joints, in the order of `crrt_actuators`.
    pub joints: Vec<ActuatedJoint>,
    /// Joint values the IK starts from when placing (`crrt_home`).
    pub home: Vec<f64>,
    /// The site's y, held (the arm's plane).
    pub y: f64,
    /// The site's orientation, held (row-major 3x3), taken at `home`.
    pub rotation: [f64; 9],
    /// Damping of the least squares (m). Default 0.02.
    pub lambda: f64,
}

/// Which cells of `bounds` the IK can reach: a grid of `cell_m` cells
/// whose centres the IK reaches (residual under 0.1 mm / 1 mrad) at a healthy distance
/// from singularities (smallest singular value of the Jacobian at least 0.05), solved
/// cell to cell along a serpentine so that each solve starts from its neighbour's
/// configuration.
pub fn reachability(ik: &Ik, data: &mut Data, bounds: &Aabb, cell_m: f64) -> mujoco::Result<Grid> {
    let nx = ((bounds.max[0] - bounds.min[0]) / cell_m).ceil().max(1.0) as usize;
    let nz = ((bounds.max[1] - bounds.min[1]) / cell_m).ceil().max(1.0) as usize;
    let mut grid = Grid {
        min: bounds.min,
        cell_m,
        nx,
        nz,
        ok: vec![false; nx * nz],
    };
    data.reset()?;
    for (j, &q) in ik.joints.iter().zip(&ik.home) {
        data.ctrl_mut()[j.actuator] = q;
    }
    for iz in 0..nz {
        for k in 0..nx {
            let ix = if iz % 2 == 0 { k } else { nx - 1 - k };
            let r = solve_ik(ik, data, grid.center(ix, iz), 60, 1e-10)?;
            let within_limits = ik.joints.iter().all(|j| {
                let q = data.ctrl()[j.actuator];
                data.model()
                    .actuator_ctrlrange(j.actuator)
                    .is_none_or(|[lo, hi]| q >= lo && q <= hi)
            });
            grid.ok[iz * nx + ix] =
                r.error < 1e-4 && within_limits && sigma_min_at_targets(ik, data)? >= 0.05;
        }
    }
    Ok(grid)
}

/// How well an IK solve ended.
#[derive(Debug, Clone, Copy)]
pub(super) struct IkResidual {
    /// Norm of the last 6-D task error (m and rad).
    pub(super) error: f64,
}

/// The 6 x n task Jacobian (site position and rotation over the arm's dofs) from MuJoCo's
/// 3 x nv site Jacobians.
pub(super) fn task_jacobian(ik: &Ik, jacp: &[f64], jacr: &[f64], nv: usize) -> DMatrix<f64> {
    DMatrix::from_fn(6, ik.joints.len(), |row, col| {
        let dof = ik.joints[col].dof;
        if row < 3 {
            jacp[row * nv + dof]
        } else {
            jacr[(row - 3) * nv + dof]
        }
    })
}

/// Smallest singular value of the task Jacobian at the joint targets in `data.ctrl`.
fn sigma_min_at_targets(ik: &Ik, data: &mut Data) -> mujoco::Result<f64> {
    let saved: Vec<f64> = ik.joints.iter().map(|j| data.qpos()[j.qpos]).collect();
    for j in &ik.joints {
        let q = data.ctrl()[j.actuator];
        data.qpos_mut()[j.qpos] = q;
    }
    let r = data.kinematics();
    let (mut jacp, mut jacr) = (Vec::new(), Vec::new());
    let r = r.and_then(|_| data.jac_site(ik.site, &mut jacp, &mut jacr));
    for (j, &v) in ik.joints.iter().zip(&saved) {
        data.qpos_mut()[j.qpos] = v;
    }
    r?;
    Ok(task_jacobian(ik, &jacp, &jacr, data.model().nv())
        .singular_values()
        .min())
}

/// Damped least squares on the 6-D task (site position with y held, orientation held),
/// starting from the joint targets in `data.ctrl` and leaving the solution there. The
/// state's qpos is restored afterwards.
pub(super) fn solve_ik(
    ik: &Ik,
    data: &mut Data,
    target: Point,
    iterations: usize,
    tol: f64,
) -> mujoco::Result<IkResidual> {
    let saved: Vec<f64> = ik.joints.iter().map(|j| data.qpos()[j.qpos]).collect();
    let mut q: Vec<f64> = ik.joints.iter().map(|j| data.ctrl()[j.actuator]).collect();
    let want_p = Vector3::new(target[0], ik.y, target[1]);
    let want_r = Matrix3::from_row_slice(&ik.rotation);
    let (mut jacp, mut jacr) = (Vec::new(), Vec::new());
    let nv = data.model().nv();
    let mut result = Ok(IkResidual {
        error: f64::INFINITY,
    });
    for _ in 0..iterations {
        for (j, &v) in ik.joints.iter().zip(&q) {
            data.qpos_mut()[j.qpos] = v;
        }
        if let Err(e) = data.kinematics() {
            result = Err(e);
            break;
        }
        let p = data.site_xpos(ik.site);
        let r = Matrix3::from_row_slice(&data.site_xmat(ik.site));
        let e_p = want_p - Vector3::new(p[0], p[1], p[2]);
        // Orientation error: half the sum of column cross products (small-angle axis).
        let e_r = 0.5
            * (0..3)
                .map(|c| r.column(c).cross(&want_r.column(c)))
                .sum::<Vector3<f64>>();
        let err = DVector::from_iterator(6, e_p.iter().chain(e_r.iter()).copied());
        if let Ok(r) = &mut result {
            r.error = err.norm();
        }
        if err.norm() < tol {
            break;
        }
        if let Err(e) = data.jac_site(ik.site, &mut jacp, &mut jacr) {
            result = Err(e);
            break;
        }
        let jac = task_jacobian(ik, &jacp, &jacr, nv);
        let jjt = &jac * jac.transpose() + DMatrix::identity(6, 6) * (ik.lambda * ik.lambda);
        let Some(y) = jjt.cholesky().map(|c| c.solve(&err)) else {
            break;
        };
        let dq = jac.transpose() * y;
        for (qi, d) in q.iter_mut().zip(dq.iter()) {
            *qi += d;
        }
    }
    for (j, &v) in ik.joints.iter().zip(&saved) {
        data.qpos_mut()[j.qpos] = v;
    }
    for (j, &v) in ik.joints.iter().zip(&q) {
        data.ctrl_mut()[j.actuator] = v;
    }
    result
}
