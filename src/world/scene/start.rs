//! Plans from any state (issue 35): a measured qpos and qvel replace the scene's idealised
//! start, X_a at `crrt_start` with the part at rest. The part may be moving and X_a
//! anywhere inside the bounds, C included (a start inside C first moves out of it, as at
//! load). The state is checked as a robot's measurement must be: its lengths, finite
//! values, the joints' ranges, and no robot geom in an obstacle.
use super::{Escape, Scene, SceneError};
use crate::mujoco::{self, Data};
use crate::world::geometry::fmt_point;

/// A measured state of the whole model.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StartState {
    /// Generalized positions, the model's nq.
    pub qpos: Vec<f64>,
    /// Generalized velocities, the model's nv.
    pub qvel: Vec<f64>,
}

/// Slack on a joint's range: a measurement at the limit is inside it.
const RANGE_SLACK: f64 = 1e-9;

impl<const D: usize> Scene<D> {
    /// A copy of the scene (its model copied), for planning from another state.
    pub fn try_clone(&self) -> mujoco::Result<Scene<D>> {
        Ok(Scene {
            path: self.path.clone(),
            model: self.model.try_clone_named()?,
            actuation: self.actuation.clone(),
            tip: self.tip.clone(),
            obstacles: self.obstacles.clone(),
            region: self.region.clone(),
            start: self.start,
            initial_qpos: self.initial_qpos.clone(),
            initial_qvel: self.initial_qvel.clone(),
            measured_start: self.measured_start,
            escape: self.escape,
            goal_tip: self.goal_tip,
            goal_base: self.goal_base,
            tolerance_m: self.tolerance_m,
            limits: self.limits,
            plane_y: self.plane_y,
            contacts: self.contacts.clone(),
            uncertainty: self.uncertainty,
            modes: self.modes.clone(),
        })
    }

    /// Plans start from `state` from now on: X_a where it puts the robot, every whole-plan
    /// simulation from it. Refused, with what is wrong, if it does not fit the model, is
    /// not finite, puts a joint outside its range or X_a outside the bounds, has a robot
    /// geom touching an obstacle, or starts inside C with no way out of it.
    pub fn set_start_state(&mut self, state: &StartState) -> Result<(), SceneError> {
        let path = self.path.display().to_string();
        let invalid = |message: String| SceneError::Invalid {
            path: path.clone(),
            message,
        };
        self.check_state(state).map_err(invalid)?;
        let mj = |error| SceneError::Mujoco {
            path: path.clone(),
            error,
        };
        let mut data = Data::new(&self.model).map_err(mj)?;
        data.reset().map_err(mj)?;
        data.qpos_mut().copy_from_slice(&state.qpos);
        data.qvel_mut().copy_from_slice(&state.qvel);
        data.forward().map_err(mj)?;
        let at = self.actuation.measure::<D>(&data);
        if !self.region.in_bounds(at) {
            return Err(invalid(format!(
                "the start state puts X_a at {}, outside crrt_bounds",
                fmt_point(at)
            )));
        }
        if let Some(t) = self.contacts.touch(&data) {
            return Err(invalid(format!(
                "in the start state the robot touches an obstacle ({})",
                self.describe_touch(&t)
            )));
        }
        drop(data);
        self.start = at;
        self.initial_qpos = state.qpos.clone();
        self.initial_qvel = state.qvel.clone();
        self.measured_start = true;
        self.escape = None;
        if self.region.in_contact_region(at) {
            self.leave_contact_region().map_err(|e| match e {
                Escape::Mujoco(error) => mj(error),
                Escape::None(why) => invalid(why.replace("(crrt_start)", "(the start state)")),
            })?;
        }
        Ok(())
    }

    /// What is wrong with `state` on its own: lengths, values, joint ranges.
    fn check_state(&self, state: &StartState) -> Result<(), String> {
        let m = &self.model;
        for (name, v, n, of) in [
            ("qpos", &state.qpos, m.nq(), "nq"),
            ("qvel", &state.qvel, m.nv(), "nv"),
        ] {
            if v.len() != n {
                return Err(format!(
                    "the start state's {name} has {} values; the model's {of} is {n}",
                    v.len()
                ));
            }
            if let Some(i) = v.iter().position(|x| !x.is_finite()) {
                return Err(format!("the start state's {name}[{i}] is {}", v[i]));
            }
        }
        for j in 0..m.njnt() {
            let Some([lo, hi]) = m.joint_range(j) else {
                continue;
            };
            if !matches!(
                m.joint_type(j),
                mujoco::JointType::Hinge | mujoco::JointType::Slide
            ) {
                continue;
            }
            let q = state.qpos[m.joint_qpos_adr(j)];
            if q < lo - RANGE_SLACK || q > hi + RANGE_SLACK {
                let name = m
                    .name(mujoco::ObjType::Joint, j)
                    .filter(|n| !n.is_empty())
                    .map_or_else(|| format!("{j}"), |n| format!("`{n}`"));
                return Err(format!(
                    "the start state puts joint {name} at {q}, outside its range [{lo}, {hi}]"
                ));
            }
        }
        Ok(())
    }
}
