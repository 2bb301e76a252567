//! The crate's one notion of "at rest": every |qvel| below a speed for a hold time.
use serde::Serialize;

/// When a simulated state counts as at rest.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Rest {
    /// Every |qvel| below this (m/s or rad/s). Default 0.01.
    pub speed: f64,
    /// For this long, s. Default 0.1.
    pub hold_s: f64,
}

impl Default for Rest {
    fn default() -> Self {
        Rest {
            speed: 0.01,
            hold_s: 0.1,
        }
    }
}

impl Rest {
    /// Calm rather than at rest: every |qvel| below 0.2 for 0.1 s (a pendulum swinging
    /// under about 3 degrees).
    pub fn calm() -> Rest {
        Rest {
            speed: 0.2,
            hold_s: 0.1,
        }
    }

    /// A watch for a simulation with timestep `dt`.
    pub fn watch(&self, dt: f64) -> RestWatch {
        RestWatch {
            speed: self.speed,
            need: (self.hold_s / dt).ceil().max(1.0) as usize,
            calm: 0,
        }
    }
}

/// Counts calm steps; see [`Rest`].
#[derive(Debug, Clone)]
pub struct RestWatch {
    speed: f64,
    need: usize,
    calm: usize,
}

impl RestWatch {
    /// Feeds the velocities after one step; true once the state has been calm long enough.
    pub fn update(&mut self, qvel: &[f64]) -> bool {
        let moving = qvel.iter().any(|v| v.abs() > self.speed);
        self.calm = if moving { 0 } else { self.calm + 1 };
        self.calm >= self.need
    }

    /// Calm steps still needed to be at rest (if every step from now on is calm).
    pub fn steps_to_rest(&self) -> usize {
        self.need.saturating_sub(self.calm)
    }

    /// The largest |qvel| component, for messages.
    pub fn fastest(qvel: &[f64]) -> f64 {
        qvel.iter().fold(0.0f64, |m, v| m.max(v.abs()))
    }
}
