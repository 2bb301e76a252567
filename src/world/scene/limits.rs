//! How fast the robot may move and how long the planner waits for the part: one set of
//! limits, read from the metadata into a [`super::SceneSpec`] and carried unchanged into
//! the [`super::Scene`].

/// The motion limits of a scene. [`Default`] holds the values a scene without the keys
/// gets.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotionLimits {
    /// Speed limit of the actuated motion X_a, m/s (`crrt_max_speed`, default 0.8).
    pub max_speed_mps: f64,
    /// Acceleration limit of X_a, m/s² (`crrt_max_accel`, default 3).
    pub max_accel_mps2: f64,
    /// Longest wait for the part to come to rest at a pseudo goal, s (`crrt_max_dwell`,
    /// default 20).
    pub max_dwell_s: f64,
    /// Longest settle at the goal after the motion, s (`crrt_max_settle`, default 4).
    pub max_settle_s: f64,
    /// Arms: joint speed limit, rad/s (`crrt_max_joint_speed`, default π: the UR5
    /// datasheet's 180 degrees/s).
    pub max_joint_speed_radps: f64,
    /// Arms: joint acceleration limit, rad/s² (`crrt_max_joint_accel`, default π;
    /// datasheets give none).
    pub max_joint_accel_radps2: f64,
}

impl Default for MotionLimits {
    fn default() -> MotionLimits {
        MotionLimits {
            max_speed_mps: 0.8,
            max_accel_mps2: 3.0,
            max_dwell_s: 20.0,
            max_settle_s: 4.0,
            max_joint_speed_radps: std::f64::consts::PI,
            max_joint_accel_radps2: std::f64::consts::PI,
        }
    }
}

impl MotionLimits {
    /// Arms: (joint speed, joint acceleration) limits, (rad/s, rad/s²).
    pub fn joint(&self) -> (f64, f64) {
        (self.max_joint_speed_radps, self.max_joint_accel_radps2)
    }
}
