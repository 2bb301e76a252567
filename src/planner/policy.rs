//! What the search accepts, and how it checks a candidate: the [`Policy`] it is given, the
//! way MuJoCo MPC's robust planner wraps any ranked planner. [`Nominal`] trusts the one
//! model; [`EnsemblePolicy`] asks a candidate to land on most of an ensemble of perturbed
//! models (its rollout first, then the verified plan's open-loop replay).
use super::failure::{miss, Problem, RobustHint};
use super::plan::{PlanConfig, PlanError};
use super::streams::{stream, ENSEMBLE_STREAM};
use super::verify::{self, Started, Verified};
use super::verify_robust::{verify_robust, MemberRollout, RobustVerdict};
use crate::mujoco;
use crate::robust::{Ensemble, RobustReport, Screen};
use crate::sim::Deadline;
use crate::sim::{Candidate, Outcome, RolloutParams, Status};
use crate::world::geometry::Point;
use crate::world::scene::Scene;

/// How the search accepts candidates and plans.
pub trait Policy<const D: usize>: Sync {
    /// True if acceptance rests on an ensemble: a batch cut at a candidate the ensemble
    /// rejects resumes after it, the sampler learns from arrival errors too, and nothing
    /// runs ahead of a rollout.
    fn robust(&self) -> bool;

    /// Whether a rollout within tolerance may be accepted.
    fn admits(&self, o: &Outcome<D>) -> bool;

    /// Candidates within tolerance that [`Policy::admits`] turned away.
    fn note_turned_away(&mut self, _n: usize) {}

    /// The ranking key of an accepted rollout, lower first.
    fn rank_key(&self, scene: &Scene<D>, o: &Outcome<D>) -> f64;

    /// How the whole-plan simulation reaches p. Without the wait at p (the real-state
    /// search, [`super::real_state`]) the search also draws fast candidates ordered by
    /// their motion and flies simplified paths. Default: the paper's rest at p.
    fn approach(&self) -> verify::Approach {
        verify::Approach::rest()
    }

    /// Simulates the whole plan through `path` and the candidate `c` (whose rollout is
    /// `outcome`; an ensemble replaces it with its worst member's, for the sampler to
    /// learn from). `started` is that simulation, or its first part, if it ran already. A candidate
    /// rejected before the whole-plan simulation ends is `Err(why)`.
    fn verify<'s>(
        &mut self,
        scene: &'s Scene<D>,
        c: &Candidate<D>,
        outcome: &mut Outcome<D>,
        path: &[Point<D>],
        started: Option<mujoco::Result<Started<'s, D>>>,
        deadline: Deadline,
    ) -> Result<Result<Verified<D>, Problem>, PlanError>;

    /// After the verified plan met the tolerance: `Ok` keeps it, `Err(why)` rejects it.
    fn accept_plan(&mut self, tolerance_m: f64) -> Result<(), Problem>;

    /// What to report in `plan.json` (None: nominal).
    fn report(&self) -> Option<RobustReport>;

    /// What to change, when the search ends without a plan.
    fn hint(&self) -> Option<RobustHint>;
}

/// The paper's acceptance: the nominal rollout lands, the nominal whole plan lands.
#[derive(Debug, Clone, Copy, Default)]
pub struct Nominal;

impl<const D: usize> Policy<D> for Nominal {
    fn robust(&self) -> bool {
        false
    }

    fn admits(&self, _o: &Outcome<D>) -> bool {
        true
    }

    fn rank_key(&self, _scene: &Scene<D>, o: &Outcome<D>) -> f64 {
        o.tip_error_m
    }

    fn verify<'s>(
        &mut self,
        scene: &'s Scene<D>,
        c: &Candidate<D>,
        _outcome: &mut Outcome<D>,
        path: &[Point<D>],
        started: Option<mujoco::Result<Started<'s, D>>>,
        deadline: Deadline,
    ) -> Result<Result<Verified<D>, Problem>, PlanError> {
        Ok(Ok(match started.transpose()? {
            Some(Started::Prefix(p)) => verify::complete(scene, p, Some(c), deadline),
            Some(Started::Whole(v)) => v,
            // Made only for an ensemble.
            Some(Started::RobustToP(_)) | None => verify::verify(scene, path, Some(c), deadline)?,
        }))
    }

    fn accept_plan(&mut self, _tolerance_m: f64) -> Result<(), Problem> {
        Ok(())
    }

    fn report(&self) -> Option<RobustReport> {
        None
    }

    fn hint(&self) -> Option<RobustHint> {
        None
    }
}

/// Robust acceptance over an ensemble of perturbed models, drawn once from the seed: a
/// candidate's rollout must arrive in the funnel (the tip within the arrival tolerance
/// when the motion ends) and land on enough members; the verified plan, replayed open
/// loop, must land on enough members too.
pub struct EnsemblePolicy<'c, const D: usize> {
    ensemble: Ensemble,
    params: &'c RolloutParams,
    threads: usize,
    /// Members that must land.
    needed: usize,
    /// The funnel's width, m.
    arrival_tolerance_m: f64,
    /// Misses per member so far: checks run the likeliest to fail first.
    misses: Vec<usize>,
    /// Candidates are rolled out on the members before their whole plan is checked: from
    /// the first plan whose replays missed on. Until then the replays decide alone, as
    /// they would have: on held-out seeds (pendulum 1000-1029, UR5 strip 1000-1007) the
    /// member rollouts, a fifth of a robust plan's work, never rejected a candidate.
    screening: bool,
    /// The last verified plan's replays on the members (None: the nominal failed).
    replays: Option<Vec<Outcome<D>>>,
    report: RobustReport,
}

impl<'c, const D: usize> EnsemblePolicy<'c, D> {
    /// Draws the ensemble for `scene` from `cfg`'s seed.
    pub fn new(scene: &Scene<D>, cfg: &'c PlanConfig) -> Result<EnsemblePolicy<'c, D>, PlanError> {
        let mut rng = stream(cfg.seed, ENSEMBLE_STREAM);
        let ensemble =
            Ensemble::draw(scene, &cfg.robust.uncertainty, cfg.robust.members, &mut rng)?;
        let report = RobustReport {
            config: Some(cfg.robust.clone()),
            member_rollout_passes: ensemble
                .members
                .iter()
                .map(|m| (m.perturbation, 0))
                .collect(),
            ..RobustReport::default()
        };
        Ok(EnsemblePolicy {
            needed: cfg.robust.needed(ensemble.len()),
            arrival_tolerance_m: cfg.robust.arrival_tolerance_m.unwrap_or(scene.tolerance_m),
            misses: vec![0; ensemble.len()],
            screening: false,
            ensemble,
            params: &cfg.rollout,
            threads: cfg.threads,
            replays: None,
            report,
        })
    }

    /// A member landed: settled within tolerance, in the funnel at arrival (NaN:
    /// unmeasured).
    fn lands(&self, o: &Outcome<D>, tol: f64) -> bool {
        lands(o, tol, self.arrival_tolerance_m)
    }

    /// Counts the candidate's member rollouts and folds the worst into `outcome`.
    fn count_members(
        &mut self,
        members: &[Option<Outcome<D>>],
        outcome: &mut Outcome<D>,
        tol: f64,
    ) {
        let mut worst = outcome.clone();
        for (k, o) in members.iter().enumerate() {
            let Some(o) = o else { continue };
            self.report.member_rollouts += 1;
            self.report.member_steps += o.steps;
            if self.lands(o, tol) {
                self.report.member_rollout_passes[k].1 += 1;
            } else {
                self.misses[k] += 1;
            }
            worst.tip_error_m = worst.tip_error_m.max(o.tip_error_m);
            worst.base_error_m = worst.base_error_m.max(o.base_error_m);
            if o.status != Status::Settled {
                worst.status = o.status.clone();
            }
        }
        // The sampler learns from the worst member, not from the nominal luck.
        *outcome = worst;
    }

    /// Why the candidate's member rollouts reject it.
    fn members_missed(&self, members: &[Option<Outcome<D>>], tol: f64) -> Problem {
        let ran = members.iter().flatten().count();
        let pass = members
            .iter()
            .flatten()
            .filter(|o| self.lands(o, tol))
            .count();
        Problem::MembersMissed {
            pass,
            ran,
            needed: self.needed,
            members: self.ensemble.len(),
            first_miss: self.first_miss(members.iter().map(Option::as_ref), tol),
        }
    }

    /// "<member's parameters>: <why it missed>" for the first member in `outcomes` (by
    /// member index; `None`: not simulated) that did not land.
    fn first_miss<'o>(
        &self,
        outcomes: impl Iterator<Item = Option<&'o Outcome<D>>>,
        tol: f64,
    ) -> String {
        self.ensemble
            .members
            .iter()
            .zip(outcomes)
            .find_map(|(m, o)| {
                o.filter(|o| !self.lands(o, tol))
                    .map(|o| format!("{}: {}", m.perturbation.label(), miss(o, tol)))
            })
            .unwrap_or_default()
    }
}

impl<const D: usize> Policy<D> for EnsemblePolicy<'_, D> {
    fn robust(&self) -> bool {
        true
    }

    fn admits(&self, o: &Outcome<D>) -> bool {
        o.arrival_tip_error_m <= self.arrival_tolerance_m
    }

    fn note_turned_away(&mut self, n: usize) {
        self.report.rejected_by_arrival += n;
    }

    /// By risk: arrival and settle, so that the part is in the funnel when the motion ends.
    fn rank_key(&self, scene: &Scene<D>, o: &Outcome<D>) -> f64 {
        o.risk(scene.tolerance_m, scene.limits.max_settle_s)
    }

    /// The candidate's rollout on the members (once screening), beside the whole-plan
    /// simulation, whose wait at p is timed for the slowest member ([`verify_robust`]).
    fn verify<'s>(
        &mut self,
        scene: &'s Scene<D>,
        c: &Candidate<D>,
        outcome: &mut Outcome<D>,
        path: &[Point<D>],
        started: Option<mujoco::Result<Started<'s, D>>>,
        deadline: Deadline,
    ) -> Result<Result<Verified<D>, Problem>, PlanError> {
        let started = match started.transpose()? {
            Some(Started::RobustToP(s)) => Some(s),
            _ => None,
        };
        let tol = scene.tolerance_m;
        let law = c.contact_phase_law(scene)?;
        let order = if self.screening {
            likeliest_misses_first(&self.misses)
        } else {
            Vec::new()
        };
        let screen = Screen {
            order: &order,
            allowed_misses: self.ensemble.len() - self.needed,
            tolerance_m: tol,
            arrival_tolerance_m: self.arrival_tolerance_m,
            threads: self.threads,
        };
        let job = MemberRollout {
            candidate: c,
            law: &law,
            dwell_steps: outcome.dwell_steps,
            params: self.params,
        };
        let verdict = verify_robust(scene, &self.ensemble, path, job, screen, started, deadline)?;
        let (members, verified) = match verdict {
            RobustVerdict::Rejected { member_rollouts } => {
                self.replays = None;
                (member_rollouts, None)
            }
            RobustVerdict::Simulated {
                verified,
                member_rollouts,
                replays,
                nominal_dwell_s,
                dwell_s,
            } => {
                self.replays = replays;
                self.report.nominal_dwell_s = nominal_dwell_s;
                self.report.dwell_s = dwell_s;
                (member_rollouts, Some(*verified))
            }
        };
        self.count_members(&members, outcome, tol);
        match verified {
            Some(v) => Ok(Ok(v)),
            None => {
                self.report.rejected_by_rollouts += 1;
                Ok(Err(self.members_missed(&members, tol)))
            }
        }
    }

    /// The verified plan, replayed open loop on every member, lands on enough of them.
    fn accept_plan(&mut self, tol: f64) -> Result<(), Problem> {
        let replays = self.replays.take().expect("a nominal success is replayed");
        let arrival = self.arrival_tolerance_m;
        self.report
            .record(&self.ensemble, &replays, &|o| lands(o, tol, arrival));
        let pass = replays.iter().filter(|o| self.lands(o, tol)).count();
        if pass >= self.needed {
            return Ok(());
        }
        for (k, o) in replays.iter().enumerate() {
            if !lands(o, tol, arrival) {
                self.misses[k] += 1;
            }
        }
        self.report.rejected_whole_plans += 1;
        self.screening = true;
        Err(Problem::ReplaysMissed {
            pass,
            ran: self.report.members.len(),
            needed: self.needed,
            members: self.ensemble.len(),
            first_miss: self.first_miss(replays.iter().map(Some), tol),
        })
    }

    fn report(&self) -> Option<RobustReport> {
        Some(self.report.clone())
    }

    /// The worlds no candidate served, and what to change.
    fn hint(&self) -> Option<RobustHint> {
        let r = &self.report;
        (r.rejected_by_rollouts + r.rejected_whole_plans > 0).then(|| RobustHint {
            // Missed, and never landed a rollout (a member the screen has not reached yet
            // is not named).
            never_landed: r
                .member_rollout_passes
                .iter()
                .zip(&self.misses)
                .filter(|((_, n), &missed)| *n == 0 && missed > 0)
                .map(|((p, _), _)| p.label())
                .collect(),
        })
    }
}

/// Member indices by misses so far, most first (ties by index).
pub fn likeliest_misses_first(misses: &[usize]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..misses.len()).collect();
    order.sort_by(|&a, &b| misses[b].cmp(&misses[a]).then(a.cmp(&b)));
    order
}

/// A member landed: settled within tolerance, in the funnel at arrival (NaN: unmeasured).
pub fn lands<const D: usize>(o: &Outcome<D>, tol: f64, arrival_tol: f64) -> bool {
    o.within(tol, tol) && (o.arrival_tip_error_m.is_nan() || o.arrival_tip_error_m <= arrival_tol)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn outcome(status: Status, tip_m: f64, arrival_m: f64) -> Outcome<2> {
        Outcome::measured(status, tip_m, 0.0, arrival_m, 0.0)
    }

    #[test]
    fn checks_run_the_members_that_missed_most_first() {
        assert_eq!(
            likeliest_misses_first(&[0, 3, 1, 3, 0]),
            vec![1, 3, 2, 0, 4]
        );
        assert_eq!(likeliest_misses_first(&[]), Vec::<usize>::new());
    }

    #[test]
    fn a_member_lands_settled_within_tolerance_and_in_the_funnel() {
        let (tol, arrival) = (0.03, 0.05);
        assert!(lands(&outcome(Status::Settled, 0.01, 0.04), tol, arrival));
        // Unmeasured arrival (a replay stopped before the motion ended) does not count.
        assert!(lands(
            &outcome(Status::Settled, 0.01, f64::NAN),
            tol,
            arrival
        ));
        assert!(!lands(&outcome(Status::Settled, 0.01, 0.06), tol, arrival));
        assert!(!lands(&outcome(Status::Settled, 0.04, 0.01), tol, arrival));
        assert!(!lands(
            &outcome(Status::StillMoving, 0.01, 0.01),
            tol,
            arrival
        ));
    }

    #[test]
    fn the_nominal_policy_admits_everything_and_ranks_by_tip_error() {
        let o = outcome(Status::Settled, 0.012, 9.0);
        assert!(Policy::<2>::admits(&Nominal, &o));
        assert!(!Policy::<2>::robust(&Nominal));
        assert!(Policy::<2>::report(&Nominal).is_none());
        assert_eq!(Policy::<2>::accept_plan(&mut Nominal, 0.03), Ok(()));
    }
}
