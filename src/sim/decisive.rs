//! When a rollout's settle may stop before the part is at rest: once its outcome can no
//! longer change whether the candidate is accepted.
//!
//! A candidate is accepted only if the part comes to rest within `crrt_max_settle` with the
//! tip within tolerance. So the settle stops, rejected, when
//! - there are fewer steps left than the calm steps rest still needs (exact); or
//! - the tip has come to a stop far from the goal: it has moved slower than
//!   [`Decisive::tip_speed_mps`] for [`Decisive::hold_s`] while more than
//!   [`Decisive::far_tolerances`] tolerances away. This is judged from the rollout's own
//!   motion, not from a distance alone: a pendulum swinging 6 cm wide before it lands moves
//!   fast while it is far, and is left alone.
//!
//! The second rule is not a proof: a sound bound from energy and distance would have to
//! know the least potential energy the part can have with its tip at the goal, which
//! depends on what supports it, and bounds that ignore supports never fire on a strip lying
//! on the wrong part of a shelf. So it is measured instead:
//! - `tests/suite/decisive.rs` rolls out 1,200 candidates (refined batches of the pendulum,
//!   the double pendulum, the UR5 strip and a rope) with the rule and without it: no
//!   accepted rollout is touched, 303 rejected ones stop early.
//! - In per-step traces of 1,248 settles of those scenes, no accepted rollout met the rule
//!   at 0.02 or 0.03 m/s; at 0.04 m/s 5 of 250 accepted pendulum rollouts did, at 0.05 m/s
//!   9. The default keeps a factor of 2 below where it starts to err.
//!
//! A wrong rejection costs rollouts, never a wrong plan: success is still decided by the
//! whole-plan simulation. `--full-settles` turns the rule off.
use serde::Serialize;

/// The settle's early-rejection rule (see the module's comment).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Decisive {
    /// "Far": the tip more than this many tolerances from the goal tip. Default 5.
    pub far_tolerances: f64,
    /// "Come to a stop": the tip's mean speed over each check below this, m/s. Default
    /// 0.02 (twice the rest speed).
    pub tip_speed_mps: f64,
    /// For this long, s. Default 0.1 (the rest hold time).
    pub hold_s: f64,
    /// The tip is looked at every this many steps (a kinematics pass each). Default 10.
    pub check_every: usize,
}

impl Default for Decisive {
    fn default() -> Self {
        Decisive {
            far_tolerances: 5.0,
            tip_speed_mps: 0.02,
            hold_s: 0.1,
            check_every: 10,
        }
    }
}

impl Decisive {
    /// A watch for a settle with timestep `dt`, goal tip distance tolerance `tolerance_m`.
    pub fn watch(&self, dt: f64, tolerance_m: f64) -> StopWatch {
        let every = self.check_every.max(1);
        StopWatch {
            every,
            far_m: self.far_tolerances * tolerance_m,
            max_move_m: self.tip_speed_mps * every as f64 * dt,
            need: (self.hold_s / (every as f64 * dt)).ceil().max(1.0) as usize,
            slow: 0,
            last: Vec::new(),
        }
    }
}

/// Follows one settle; see [`Decisive`].
#[derive(Debug, Clone)]
pub struct StopWatch {
    every: usize,
    far_m: f64,
    max_move_m: f64,
    need: usize,
    slow: usize,
    /// The tip at the last check (empty before the first).
    last: Vec<f64>,
}

impl StopWatch {
    /// Whether to look at the tip after settle step `step` (counted from 1).
    pub fn due(&self, step: usize) -> bool {
        step.is_multiple_of(self.every)
    }

    /// Feeds the tip and its distance from the goal at a due step; true once the tip has
    /// stopped far from the goal.
    pub fn update(&mut self, tip: &[f64], error_m: f64) -> bool {
        let moved = if self.last.is_empty() {
            f64::INFINITY
        } else {
            let d2: f64 = self
                .last
                .iter()
                .zip(tip)
                .map(|(a, b)| (a - b) * (a - b))
                .sum();
            d2.sqrt()
        };
        self.slow = if error_m > self.far_m && moved < self.max_move_m {
            self.slow + 1
        } else {
            0
        };
        // Reused: no allocation per check on the rollout's hot path.
        self.last.clear();
        self.last.extend_from_slice(tip);
        self.slow >= self.need
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_tip_stopped_far_is_decided_and_a_moving_or_near_one_is_not() {
        let d = Decisive::default();
        // dt 2 ms, tolerance 3 cm: far is 15 cm; 10 steps a check; 5 slow checks after
        // the first make 0.1 s.
        let mut w = d.watch(0.002, 0.03);
        assert!(w.due(10) && !w.due(11));
        let still = [0.5, 0.2];
        // The first check has nothing to compare with.
        assert!(!w.update(&still, 0.2));
        for k in 0..5 {
            assert_eq!(w.update(&still, 0.2), k == 4, "check {k}");
        }
        // Moving at 0.05 m/s (1 mm a check) far away: never decided.
        let mut w = d.watch(0.002, 0.03);
        for k in 0..50 {
            assert!(!w.update(&[0.5 + 0.001 * k as f64, 0.2], 0.2));
        }
        // Still but near (10 cm): never decided.
        let mut w = d.watch(0.002, 0.03);
        for _ in 0..50 {
            assert!(!w.update(&still, 0.1));
        }
    }
}
