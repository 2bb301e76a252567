//! How a simulation ends: why it stopped early ([`Stop`]), its final [`Status`], and the
//! measured [`Outcome`] of a rollout or a whole-plan simulation.
use crate::mujoco;
use crate::world::geometry::{de, ser, Point};
use crate::world::scene::Touch;

/// Why a simulation stopped before its end.
#[derive(Debug, Clone)]
pub enum Stop {
    /// MuJoCo failed or the state diverged.
    Mujoco(mujoco::Error),
    /// The wall-clock deadline passed.
    TimeLimit,
    /// A robot geom touched an obstacle (rollouts stop at once).
    Touch(Touch),
    /// The part did not come to rest where it had to; why.
    NotAtRest(String),
}

impl From<mujoco::Error> for Stop {
    fn from(e: mujoco::Error) -> Stop {
        Stop::Mujoco(e)
    }
}
/// How a simulation ended.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// Came to rest at the end.
    Settled,
    /// Still moving when the settle time ran out (or with too little of it left to come to
    /// rest).
    StillMoving,
    /// The settle stopped early: the tip had come to a stop far from the goal (see
    /// [`crate::sim::decisive`]); where.
    StoppedAway(String),
    /// Diverged (NaN or MuJoCo's bad-qacc warnings); the reason.
    Unstable(String),
    /// MuJoCo raised an error; its message.
    Failed(String),
    /// Cut short by the time limit.
    TimeLimit,
    /// A robot geom touched an obstacle; which, how hard, when.
    RobotContact(String),
    /// The part did not come to rest where the plan waits for it; why.
    NotAtRest(String),
}

/// A rollout's MuJoCo steps by phase.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct RolloutPhases {
    /// Waiting for rest at p.
    pub dwell: usize,
    /// The contact phase's motion p -> g.
    pub contact: usize,
    /// The settle at g.
    pub settle: usize,
}

impl RolloutPhases {
    /// Every step counted as settle.
    pub fn settle_only(steps: usize) -> RolloutPhases {
        RolloutPhases {
            settle: steps,
            ..RolloutPhases::default()
        }
    }
}

impl std::ops::AddAssign for RolloutPhases {
    fn add_assign(&mut self, o: RolloutPhases) {
        self.dwell += o.dwell;
        self.contact += o.contact;
        self.settle += o.settle;
    }
}

/// The result of one rollout.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Outcome<const D: usize = 2> {
    /// Final tip.
    #[serde(serialize_with = "ser::point", deserialize_with = "de::point")]
    pub tip: Point<D>,
    /// Final X_a.
    #[serde(serialize_with = "ser::point", deserialize_with = "de::point")]
    pub base: Point<D>,
    /// Distance of the tip from the goal tip, m.
    pub tip_error_m: f64,
    /// Distance of X_a from X_a(g), m.
    pub base_error_m: f64,
    /// How it ended.
    pub status: Status,
    /// MuJoCo steps taken.
    pub steps: usize,
    /// The largest normal force between a robot geom and an obstacle, N (0: none touched).
    pub robot_contact_n: f64,
    /// Tip error when the commanded motion ended, m: the top of the funnel (NaN where
    /// there is no such moment, infinite if the run stopped before it).
    pub arrival_tip_error_m: f64,
    /// Time from the end of the commanded motion until at rest, s (NaN: not measured).
    pub settle_s: f64,
    /// Steps of the wait for rest at p before the motion (0 if none).
    pub dwell_steps: usize,
    /// Steps by phase (a run stopped early counts its steps in the phase it stopped in;
    /// whole-plan runs count everything as settle).
    pub phases: RolloutPhases,
    /// The farthest X_a left the contact phase's commanded polyline, m, from the start
    /// of the motion on (0 where not watched: [`crate::sim::Sim::watch_path`]). A part
    /// struck into the obstacle knocks the carrier off its path.
    #[serde(default)]
    pub off_path_m: f64,
}

impl<const D: usize> Outcome<D> {
    /// True if X_a strayed farther than `tolerance_m` from its contact phase's path: the
    /// part was struck into place, not laid there ([`Outcome::off_path_m`]).
    pub fn struck(&self, tolerance_m: f64) -> bool {
        self.off_path_m > tolerance_m
    }

    /// A run that stopped early: no final state to measure.
    pub fn stopped(stop: Stop, steps: usize) -> Outcome<D> {
        Outcome {
            tip: [f64::NAN; D],
            base: [f64::NAN; D],
            tip_error_m: f64::INFINITY,
            base_error_m: f64::INFINITY,
            robot_contact_n: match &stop {
                Stop::Touch(t) => t.force_n,
                _ => 0.0,
            },
            status: failed_status(stop),
            steps,
            arrival_tip_error_m: f64::INFINITY,
            settle_s: f64::NAN,
            dwell_steps: 0,
            phases: RolloutPhases::settle_only(steps),
            off_path_m: 0.0,
        }
    }

    /// A rollout's risk in [0, 2]: how close to the tolerance its tip was at arrival or at
    /// the end, plus how much of the longest settle it needed to come to rest. Lower is
    /// more robust: the part is already in the funnel when the motion ends.
    pub fn risk(&self, tolerance_m: f64, max_settle_s: f64) -> f64 {
        let worst = self.arrival_tip_error_m.max(self.tip_error_m);
        (worst / tolerance_m).min(1.0) + (self.settle_s / max_settle_s).clamp(0.0, 1.0)
    }

    /// Tip and base both within `tolerance_m`, at rest, and stable.
    pub fn within(&self, tip_tolerance_m: f64, base_tolerance_m: f64) -> bool {
        self.status == Status::Settled
            && self.tip_error_m <= tip_tolerance_m
            && self.base_error_m <= base_tolerance_m
    }
}
#[cfg(test)]
impl<const D: usize> Outcome<D> {
    /// An outcome for unit tests of the pure code above the simulator: at the origin, one
    /// step, no contact, the errors, arrival error and settle time given.
    pub(crate) fn measured(
        status: Status,
        tip_error_m: f64,
        base_error_m: f64,
        arrival_tip_error_m: f64,
        settle_s: f64,
    ) -> Outcome<D> {
        Outcome {
            tip: [0.0; D],
            base: [0.0; D],
            tip_error_m,
            base_error_m,
            status,
            steps: 1,
            robot_contact_n: 0.0,
            arrival_tip_error_m,
            settle_s,
            dwell_steps: 0,
            phases: RolloutPhases::default(),
            off_path_m: 0.0,
        }
    }
}

/// Maps a simulation error to a final status.
pub fn failed_status(e: Stop) -> Status {
    match e {
        Stop::Mujoco(e @ mujoco::Error::Unstable { .. }) => Status::Unstable(e.to_string()),
        Stop::Mujoco(other) => Status::Failed(other.to_string()),
        Stop::TimeLimit => Status::TimeLimit,
        // Rollouts only say that a robot geom touched; the whole-plan simulation names it.
        Stop::Touch(t) => Status::RobotContact(format!(
            "a robot geom touched an obstacle with {:.1} N",
            t.force_n
        )),
        Stop::NotAtRest(why) => Status::NotAtRest(why),
    }
}
