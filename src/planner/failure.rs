//! Why there is no plan, as types: a [`Failure`] names how the search ended, the last
//! [`Problem`] it met and what the best rollouts got to ([`Best`]); their `Display` is the
//! one-line message `plan.json` and the summary print.
use crate::sim::{Outcome, Status};
use std::fmt;

/// Why a planner returned no plan.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Failure {
    /// The deadline passed between two batches.
    TimeLimit {
        /// The limit, s.
        limit_s: f64,
        /// Rollouts simulated.
        rollouts: usize,
        /// Batches simulated.
        batches: usize,
        /// What the best rollouts got to.
        best: Best,
        /// The last problem met.
        problem: Problem,
    },
    /// The rollout cap (`--max-rollouts`) was reached.
    RolloutCap {
        /// The cap.
        cap: usize,
        /// Rollouts simulated.
        rollouts: usize,
        /// Batches simulated.
        batches: usize,
        /// What the best rollouts got to.
        best: Best,
        /// The last problem met.
        problem: Problem,
    },
    /// The caller's cancel flag was set ([`PlanConfig::cancel`](crate::planner::PlanConfig)).
    Cancelled {
        /// Rollouts simulated.
        rollouts: usize,
        /// Batches simulated.
        batches: usize,
    },
    /// The sampler found no pseudo goal to try.
    NoPseudoGoal,
    /// MuJoCo raised an error on every candidate of a batch.
    MujocoFailed {
        /// The batch's size.
        batch: usize,
        /// The first candidate's error.
        message: String,
    },
    /// Batches or verifications ran out.
    Exhausted {
        /// Rollouts simulated.
        rollouts: usize,
        /// Batches simulated.
        batches: usize,
        /// Whole-plan simulations run.
        verifications: usize,
        /// What the best rollouts got to.
        best: Best,
        /// The tolerance, m.
        tolerance_m: f64,
        /// The last problem met.
        problem: Problem,
        /// With an ensemble: what to change (empty if nothing to say).
        hint: Option<RobustHint>,
    },
    /// The baseline's RRT found no path to X_a(g); the RRT's message.
    BaselineRrt(String),
    /// The deadline passed during the baseline's whole-plan simulation.
    BaselineTimeLimit {
        /// The limit, s.
        limit_s: f64,
        /// Steps simulated.
        steps: usize,
    },
    /// The baseline's (or a peer's) simulated plan missed; why, in words (see [`miss`]).
    BaselineMissed(String),
    /// A peer's search reached the deadline.
    PeerTimeLimit {
        /// The limit, s.
        limit_s: f64,
        /// Rollouts simulated.
        rollouts: usize,
        /// The closest the tip came to the goal tip in any state reached, m.
        best_tip_m: f64,
    },
    /// A peer's search gave up.
    PeerGaveUp {
        /// Rollouts simulated.
        rollouts: usize,
        /// Why, in words.
        why: String,
    },
}

impl fmt::Display for Failure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Failure::TimeLimit {
                limit_s,
                rollouts,
                batches,
                best,
                problem,
            } => write!(
                f,
                "time limit of {limit_s} s reached after {rollouts} rollouts in {batches} batches ({best}){problem}"
            ),
            Failure::RolloutCap {
                cap,
                rollouts,
                batches,
                best,
                problem,
            } => write!(
                f,
                "rollout cap of {cap} (--max-rollouts) reached after {rollouts} rollouts in {batches} batches ({best}){problem}; raise --max-rollouts, or drop it to search until the time limit"
            ),
            Failure::Cancelled { rollouts, batches } => write!(
                f,
                "stopped on request after {rollouts} rollouts in {batches} batches"
            ),
            Failure::NoPseudoGoal => f.write_str("no pseudo goal can be sampled: the band just outside the contact region C lies outside crrt_bounds, or every contact phase from it drives the robot into an obstacle"),
            Failure::MujocoFailed { batch, message } => write!(
                f,
                "every rollout of a batch of {batch} failed inside MuJoCo: {message}"
            ),
            Failure::Exhausted {
                rollouts,
                batches,
                verifications,
                best,
                tolerance_m,
                problem,
                hint,
            } => {
                write!(
                    f,
                    "no verified plan after {rollouts} rollouts in {batches} batches and {verifications} whole-plan simulations ({best}, tolerance {tolerance_m} m){problem}"
                )?;
                match hint {
                    Some(h) => write!(f, "{h}"),
                    None => Ok(()),
                }
            }
            Failure::BaselineRrt(e) => write!(f, "RRT to the actuated goal failed: {e}"),
            Failure::BaselineTimeLimit { limit_s, steps } => write!(
                f,
                "time limit of {limit_s} s reached during the whole-plan simulation ({steps} of its steps done)"
            ),
            Failure::BaselineMissed(why) => write!(f, "the simulated plan missed: {why}"),
            Failure::PeerTimeLimit {
                limit_s,
                rollouts,
                best_tip_m,
            } => write!(
                f,
                "time limit of {limit_s} s reached after {rollouts} rollouts (closest tip {best_tip_m:.3} m from the goal tip)"
            ),
            Failure::PeerGaveUp { rollouts, why } => {
                write!(f, "{why}, after {rollouts} rollouts")
            }
        }
    }
}

/// The last thing that went wrong before the search ended, as the message's tail
/// (`"; ..."`, empty for [`Problem::None`]).
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Problem {
    /// Nothing went wrong beyond the failure itself.
    #[default]
    None,
    /// Every rollout of the last batch diverged; the first reason.
    Diverged(String),
    /// The RRT to a pseudo goal failed; its message.
    RrtFailed(String),
    /// The last candidate's rollout missed on too many ensemble members.
    MembersMissed {
        /// Members it landed on.
        pass: usize,
        /// Members simulated.
        ran: usize,
        /// Members needed.
        needed: usize,
        /// Ensemble size.
        members: usize,
        /// The first member that missed and why.
        first_miss: String,
    },
    /// The verified plan, replayed on the ensemble, missed on too many members.
    ReplaysMissed {
        /// Members it landed on.
        pass: usize,
        /// Members replayed.
        ran: usize,
        /// Members needed.
        needed: usize,
        /// Ensemble size.
        members: usize,
        /// The first member that missed and why.
        first_miss: String,
    },
    /// The whole-plan simulation missed; why, in words.
    WholePlanMissed(String),
}

impl fmt::Display for Problem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Problem::None => Ok(()),
            Problem::Diverged(r) => write!(f, "; every rollout of the last batch diverged: {r}"),
            Problem::RrtFailed(e) => write!(f, "; RRT to the pseudo goal failed: {e}"),
            Problem::MembersMissed {
                pass,
                ran,
                needed,
                members,
                first_miss,
            } => write!(
                f,
                "; the last candidate's rollout landed within tolerance on {pass} of the {ran} perturbed models tried ({needed} of {members} needed; {first_miss})"
            ),
            Problem::ReplaysMissed {
                pass,
                ran,
                needed,
                members,
                first_miss,
            } => write!(
                f,
                "; the verified plan landed within tolerance on {pass} of the {ran} perturbed models tried ({needed} of {members} needed; {first_miss})"
            ),
            Problem::WholePlanMissed(why) => write!(f, "; the whole-plan simulation missed: {why}"),
        }
    }
}

/// What to change when an ensemble rejected candidates or plans.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RobustHint {
    /// The members no candidate landed on, by their parameters.
    pub never_landed: Vec<String>,
}

impl fmt::Display for RobustHint {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(";")?;
        if !self.never_landed.is_empty() {
            write!(
                f,
                " no candidate landed on: {};",
                self.never_landed.join(" | ")
            )?;
        }
        f.write_str(
            " narrow crrt_uncertainty (or --uncertainty), lower --robust-pass, or plan with --robust 0",
        )
    }
}

/// What the best rollouts got to, for a failure message.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Best {
    /// Lowest tip error among rollouts that settled with the base at X_a(g).
    pub tip_m: Option<f64>,
    /// Lowest base error among rollouts that finished.
    pub base_m: Option<f64>,
    /// Rollouts that touched an obstacle with the robot.
    pub touched: usize,
    /// Rollouts in all.
    pub seen: usize,
}

impl Best {
    /// Takes one rollout into account.
    pub fn see<const D: usize>(&mut self, o: &Outcome<D>, tol: f64) {
        self.seen += 1;
        if matches!(o.status, Status::RobotContact(_)) {
            self.touched += 1;
        }
        if o.base_error_m.is_finite() {
            self.base_m = Some(
                self.base_m
                    .map_or(o.base_error_m, |b| b.min(o.base_error_m)),
            );
        }
        if o.status == Status::Settled && o.base_error_m <= tol {
            self.tip_m = Some(self.tip_m.map_or(o.tip_error_m, |b| b.min(o.tip_error_m)));
        }
    }
}

impl fmt::Display for Best {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let touched = if self.touched > 0 {
            format!(
                "; {} of {} rollouts drove the robot into an obstacle or other static geom",
                self.touched, self.seen
            )
        } else {
            String::new()
        };
        match (self.tip_m, self.base_m) {
            (Some(t), _) => write!(f, "best rollout tip error {t:.3} m{touched}"),
            (None, Some(b)) => write!(
                f,
                "no rollout settled with the base at X_a(g) (closest base error {b:.3} m){touched}"
            ),
            (None, None) => write!(f, "no rollout finished{touched}"),
        }
    }
}

/// Why a simulated plan missed, in words.
pub fn miss<const D: usize>(o: &Outcome<D>, tol: f64) -> String {
    match &o.status {
        Status::RobotContact(why) => why.clone(),
        Status::NotAtRest(why) | Status::StoppedAway(why) => why.clone(),
        Status::TimeLimit => "the time limit cut the simulation short".into(),
        Status::Unstable(why) | Status::Failed(why) => why.clone(),
        Status::StillMoving => format!(
            "the part was still moving at the end of the settle (tip error {:.3} m, base error {:.3} m)",
            o.tip_error_m, o.base_error_m
        ),
        Status::Settled if o.base_error_m > tol => format!(
            "the base stopped {:.3} m from X_a(g) (tolerance {tol} m; tip error {:.3} m)",
            o.base_error_m, o.tip_error_m
        ),
        Status::Settled => format!(
            "the base reached X_a(g) but the tip ended {:.3} m from the goal tip (tolerance {tol} m)",
            o.tip_error_m
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn outcome(status: Status, tip_m: f64, base_m: f64) -> Outcome<2> {
        Outcome::measured(status, tip_m, base_m, f64::NAN, f64::NAN)
    }

    #[test]
    fn best_keeps_the_lowest_errors_and_counts_robot_contacts() {
        let mut b = Best::default();
        assert_eq!(b.to_string(), "no rollout finished");
        b.see(&outcome(Status::StillMoving, 0.2, 0.1), 0.03);
        assert_eq!(
            b.to_string(),
            "no rollout settled with the base at X_a(g) (closest base error 0.100 m)"
        );
        b.see(&outcome(Status::Settled, 0.05, 0.01), 0.03);
        b.see(&outcome(Status::Settled, 0.04, 0.05), 0.03); // base off: not a tip record
        b.see(
            &outcome(
                Status::RobotContact("x".into()),
                f64::INFINITY,
                f64::INFINITY,
            ),
            0.03,
        );
        assert_eq!(b.tip_m, Some(0.05));
        assert_eq!(b.base_m, Some(0.01));
        assert_eq!(
            b.to_string(),
            "best rollout tip error 0.050 m; 1 of 4 rollouts drove the robot into an obstacle or other static geom"
        );
    }

    #[test]
    fn failures_read_as_one_line_with_the_last_problem_and_the_hint() {
        let best = Best {
            tip_m: Some(0.041),
            ..Best::default()
        };
        let f = Failure::Exhausted {
            rollouts: 40,
            batches: 3,
            verifications: 2,
            best: best.clone(),
            tolerance_m: 0.03,
            problem: Problem::WholePlanMissed("it missed".into()),
            hint: Some(RobustHint {
                never_landed: vec!["friction x0.5".into(), "mass x2".into()],
            }),
        };
        assert_eq!(
            f.to_string(),
            "no verified plan after 40 rollouts in 3 batches and 2 whole-plan simulations (best rollout tip error 0.041 m, tolerance 0.03 m); the whole-plan simulation missed: it missed; no candidate landed on: friction x0.5 | mass x2; narrow crrt_uncertainty (or --uncertainty), lower --robust-pass, or plan with --robust 0"
        );
        let t = Failure::TimeLimit {
            limit_s: 2.5,
            rollouts: 8,
            batches: 1,
            best,
            problem: Problem::RrtFailed("no path".into()),
        };
        assert_eq!(
            t.to_string(),
            "time limit of 2.5 s reached after 8 rollouts in 1 batches (best rollout tip error 0.041 m); RRT to the pseudo goal failed: no path"
        );
        let hint = RobustHint {
            never_landed: vec![],
        };
        assert_eq!(
            hint.to_string(),
            "; narrow crrt_uncertainty (or --uncertainty), lower --robust-pass, or plan with --robust 0"
        );
    }

    #[test]
    fn a_miss_names_what_went_wrong() {
        let tol = 0.03;
        assert_eq!(
            miss(&outcome(Status::Settled, 0.05, 0.01), tol),
            "the base reached X_a(g) but the tip ended 0.050 m from the goal tip (tolerance 0.03 m)"
        );
        assert_eq!(
            miss(&outcome(Status::Settled, 0.05, 0.04), tol),
            "the base stopped 0.040 m from X_a(g) (tolerance 0.03 m; tip error 0.050 m)"
        );
        assert_eq!(
            miss(&outcome(Status::TimeLimit, 1.0, 1.0), tol),
            "the time limit cut the simulation short"
        );
        assert!(miss(&outcome(Status::StillMoving, 0.01, 0.0), tol).contains("still moving"));
    }
}
