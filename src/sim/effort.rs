//! What the actuators gave during a recorded run: per actuator the peak |force| against
//! its limit and the steps spent at the limit, measured on MuJoCo's `actuator_force`
//! after every step of the whole-plan simulation.
use crate::mujoco::{Data, Model};

/// A force counts as at the limit within this fraction of it (MuJoCo clamps to exactly
/// the limit; the slack absorbs rounding).
const AT_LIMIT: f64 = 0.999;

/// One actuator's effort over a run.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ActuatorEffort {
    /// The force it can give, [lo, hi] (None: unlimited).
    #[serde(rename = "force_limits")]
    pub limits: Option<[f64; 2]>,
    /// The largest |force|.
    pub peak_force: f64,
    /// The largest force / limit on its side (None: unlimited).
    #[serde(rename = "peak_force_ratio")]
    pub peak_ratio: Option<f64>,
    /// Steps with the force at the limit.
    pub steps_at_limit: usize,
    /// Simulated time of the first step at the limit, s.
    pub first_at_limit_s: Option<f64>,
}

/// Every actuator's effort over a run, in actuator order, and how hard the part met the
/// obstacles.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Effort {
    /// Per actuator.
    pub actuators: Vec<ActuatorEffort>,
    /// The largest part-obstacle normal contact force of the run, N.
    pub part_obstacle_peak_n: f64,
    /// Simulated time of it, s.
    pub part_obstacle_peak_at_s: f64,
}

impl Effort {
    /// Nothing measured yet, with `model`'s limits.
    pub fn new(model: &Model) -> Effort {
        let actuators = (0..model.nu())
            .map(|a| ActuatorEffort {
                limits: model.actuator_force_limits(a),
                peak_force: 0.0,
                peak_ratio: None,
                steps_at_limit: 0,
                first_at_limit_s: None,
            })
            .collect();
        Effort {
            actuators,
            part_obstacle_peak_n: 0.0,
            part_obstacle_peak_at_s: 0.0,
        }
    }

    /// Counts the part-obstacle contact force `force_n` of the step just taken, at `t`.
    pub fn update_part_force(&mut self, force_n: f64, t: f64) {
        if force_n > self.part_obstacle_peak_n {
            self.part_obstacle_peak_n = force_n;
            self.part_obstacle_peak_at_s = t;
        }
    }

    /// Counts the forces of the step just taken.
    pub fn update(&mut self, data: &Data) {
        let t = data.time_s();
        for (a, &f) in self.actuators.iter_mut().zip(data.actuator_force()) {
            a.peak_force = a.peak_force.max(f.abs());
            let Some([lo, hi]) = a.limits else { continue };
            let ratio = if f >= 0.0 && hi > 0.0 {
                f / hi
            } else if f < 0.0 && lo < 0.0 {
                f / lo
            } else {
                continue;
            };
            a.peak_ratio = Some(a.peak_ratio.map_or(ratio, |r| r.max(ratio)));
            if ratio >= AT_LIMIT {
                a.steps_at_limit += 1;
                a.first_at_limit_s.get_or_insert(t);
            }
        }
    }

    /// Steps at the limit, summed over the actuators.
    pub fn steps_at_limit(&self) -> usize {
        self.actuators.iter().map(|a| a.steps_at_limit).sum()
    }
}
