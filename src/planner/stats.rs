//! What a search did, counted: rollouts, batches, whole-plan simulations, MuJoCo steps.
use super::verify::VerifyPhases;
use crate::sim::{Outcome, RolloutPhases, Status};

/// A plan's counters.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct PlanStats {
    /// Rollouts simulated.
    pub rollouts: usize,
    /// Rollouts that touched an obstacle with a robot geom (and were discarded).
    pub rollouts_robot_contact: usize,
    /// MuJoCo steps over all rollouts.
    pub rollout_steps: usize,
    /// Those steps by phase.
    pub rollout_phases: RolloutPhases,
    /// MuJoCo steps over all whole-plan simulations kept (the nominal ones).
    pub verify_steps: usize,
    /// Those steps by phase.
    pub verify_phases: VerifyPhases,
    /// The phases of the latest whole-plan simulation (the plan's, if it verified): its
    /// `dwell` is the plan's wait at p.
    pub last_verify_phases: VerifyPhases,
    /// Rollout batches simulated.
    pub batches: usize,
    /// Whole-plan simulations run.
    pub verifications: usize,
    /// RRT iterations over all attempts.
    pub rrt_iterations: usize,
    /// Contact phases tried again from the state a whole-plan simulation reached at p
    /// (the real-state search's refinements), and their MuJoCo steps.
    #[serde(default)]
    pub retries: usize,
    /// Those steps.
    #[serde(default)]
    pub retry_steps: usize,
    /// Whether the real-state search ran out of whole-plan simulations and the plan is
    /// the paper's rest-at-p search's, run after it (these counts are of both).
    #[serde(default)]
    pub rest_fallback: bool,
}

impl PlanStats {
    /// Adds the counts of an `earlier` search of the same plan (all but the last
    /// simulation's phases, which stay this search's).
    pub fn absorb(&mut self, earlier: &PlanStats) {
        self.rollouts += earlier.rollouts;
        self.rollouts_robot_contact += earlier.rollouts_robot_contact;
        self.rollout_steps += earlier.rollout_steps;
        self.rollout_phases += earlier.rollout_phases;
        self.verify_steps += earlier.verify_steps;
        self.verify_phases += earlier.verify_phases;
        self.batches += earlier.batches;
        self.verifications += earlier.verifications;
        self.rrt_iterations += earlier.rrt_iterations;
        self.retries += earlier.retries;
        self.retry_steps += earlier.retry_steps;
    }

    /// Counts a finished part of a batch.
    pub fn count_rollouts<const D: usize>(&mut self, outcomes: &[Outcome<D>]) {
        self.rollouts += outcomes.len();
        self.rollout_steps += outcomes.iter().map(|o| o.steps).sum::<usize>();
        for o in outcomes {
            self.rollout_phases += o.phases;
        }
        self.rollouts_robot_contact += outcomes
            .iter()
            .filter(|o| matches!(o.status, Status::RobotContact(_)))
            .count();
    }
}
