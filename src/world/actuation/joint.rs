//! [`ActuatedJoint`]: where one actuated joint sits in the model.

/// One actuated joint: its position actuator and where it sits in qpos and qvel.
#[derive(Debug, Clone, Copy)]
pub struct ActuatedJoint {
    /// Actuator id (its ctrl is the joint target).
    pub actuator: usize,
    /// qpos address.
    pub qpos: usize,
    /// dof address.
    pub dof: usize,
}
