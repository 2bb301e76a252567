//! The search of RRT-underactuated (Algorithm 1 of the paper), as an object: draw a batch
//! of pseudo-goal candidates, roll them out, rank those that landed, try each (RRT to its
//! p, then the whole-plan simulation), grow the acceptance margin from what the tries
//! show, learn, and give up with the reason. What it accepts is its [`Policy`]'s.
use super::failure::{miss, Best, Failure, Problem};
use super::plan::{Plan, PlanConfig, PlanError};
use super::policy::Policy;
use super::rrt::{self, RrtPath};
use super::sampler::Sampler;
use super::streams::{stream, RRT_STREAM, SAMPLER_STREAM};
use super::verify::{self, Started};
use super::verify_robust;
use crate::mujoco;
use crate::sim::Deadline;
use crate::sim::{batch, Candidate, Outcome, Status};
use crate::world::geometry::{dist, Point};
use crate::world::region::Keepout;
use crate::world::scene::Scene;
use rand_chacha::ChaCha8Rng;
use std::time::Instant;

/// The search's state between batches.
pub struct Search<'s, 'c, const D: usize, P: Policy<D>> {
    scene: &'s Scene<D>,
    cfg: &'c PlanConfig,
    deadline: Deadline,
    sampler: Sampler<D>,
    sample_rng: ChaCha8Rng,
    rrt_rng: ChaCha8Rng,
    /// A rollout counts as landed within the tolerance less this, m (see
    /// [`PlanConfig::initial_margin_fraction`]).
    margin: f64,
    best: Best,
    /// The last thing that went wrong, for the failure message.
    problem: Problem,
    plan: Plan<D>,
    policy: P,
}

/// Candidate 0's RRT path and its whole-plan simulation (or the start of it), run beside
/// its rollout.
struct Ahead<'m, const D: usize> {
    path: Result<RrtPath<D>, rrt::RrtError<D>>,
    /// The RRT's random stream after it.
    rng: ChaCha8Rng,
    rrt_s: f64,
    /// Wall time of the whole-plan simulation (or its start) run beside, s.
    sim_s: f64,
    /// None: the RRT found no path.
    started: Option<mujoco::Result<Started<'m, D>>>,
}

/// The finished part of a batch: its candidates and their outcomes, in batch order.
struct Rolled<'m, const D: usize> {
    candidates: Vec<Candidate<D>>,
    outcomes: Vec<Outcome<D>>,
    ahead: Option<Ahead<'m, D>>,
}

/// How a batch ended.
enum BatchEnd<const D: usize> {
    /// A plan was found and accepted.
    Planned,
    /// The search cannot go on.
    Failed(Failure),
    /// Nothing accepted: learn from what was rolled out.
    Learn(Vec<Candidate<D>>, Vec<Outcome<D>>),
}

impl<'s, 'c, const D: usize, P: Policy<D>> Search<'s, 'c, D, P> {
    /// A search on `scene` with `cfg` until `deadline`, accepting by `policy`.
    pub fn new(scene: &'s Scene<D>, cfg: &'c PlanConfig, deadline: Deadline, policy: P) -> Self {
        // The contact phase obeys the scene's speed limit like every other motion.
        let mut sampler_params = cfg.sampler.clone();
        let v = scene.limits.max_speed_mps;
        sampler_params.speed_range_mps = sampler_params.speed_range_mps.map(|s| s.min(v));
        let mut sampler = Sampler::new(sampler_params, scene.goal_base).with_trail(scene.goal_tip);
        if !policy.approach().wait_at_p {
            // From the real state at p: fast crossings, the quickest motion first.
            let mut params = cfg.sampler.clone();
            params.speed_range_mps = cfg.real_state.speed_fraction.map(|f| f * v);
            sampler = Sampler::new(params, scene.goal_base)
                .with_trail(scene.goal_tip)
                .with_motion(scene.outside_c_start(), v);
        }
        Search {
            scene,
            cfg,
            deadline,
            sampler,
            sample_rng: stream(cfg.seed, SAMPLER_STREAM),
            rrt_rng: stream(cfg.seed, RRT_STREAM),
            margin: cfg.initial_margin_fraction * scene.tolerance_m,
            best: Best::default(),
            problem: Problem::None,
            plan: Plan::empty(cfg),
            policy,
        }
    }

    /// Searches batch by batch until a plan is accepted, the time limit, the rollout cap
    /// (`--max-rollouts`) or the whole-plan simulations allowed run out, or nothing can be
    /// drawn. From the real state at p, every `max_batches` batches without a plan the
    /// draw widens ([`Sampler::widen`]): the search uses the time it is given; the
    /// others give up after `max_batches`, as the paper's search.
    pub fn run(mut self) -> Result<Plan<D>, PlanError> {
        let every = self.cfg.sampler.max_batches.max(1);
        let anytime = !self.policy.approach().wait_at_p;
        let mut rounds = 0;
        loop {
            if let Some(cap) = self
                .cfg
                .max_rollouts
                .filter(|&c| self.plan.stats.rollouts >= c)
            {
                let failure = Failure::RolloutCap {
                    cap,
                    rollouts: self.plan.stats.rollouts,
                    batches: self.plan.stats.batches,
                    best: self.best.clone(),
                    problem: self.problem.clone(),
                };
                self.plan.accept_margin_m = self.margin;
                return Ok(self.end(Some(failure)));
            }
            if !anytime && rounds == self.cfg.sampler.max_batches {
                // The paper's search and the ensemble's give up after their batches.
                return Ok(self.give_up());
            }
            rounds += 1;
            let batches = self.plan.stats.batches;
            if anytime && batches > 0 && batches.is_multiple_of(every) {
                self.sampler.widen(self.scene.limits.max_speed_mps);
            }
            if self.deadline.passed() {
                self.plan.accept_margin_m = self.margin;
                let failure = Failure::TimeLimit {
                    limit_s: self.cfg.time_limit_s,
                    rollouts: self.plan.stats.rollouts,
                    batches: self.plan.stats.batches,
                    best: self.best.clone(),
                    problem: self.problem.clone(),
                };
                return Ok(self.end(Some(failure)));
            }
            let t = Instant::now();
            let _span = tracing::info_span!("batch", index = self.plan.stats.batches).entered();
            let Some(batch) = self
                .sampler
                .next_batch(&self.scene.region, &mut self.sample_rng)
            else {
                return Ok(self.end(Some(Failure::NoPseudoGoal)));
            };
            self.plan.stats.batches += 1;
            self.plan.timings.rollouts_s += t.elapsed().as_secs_f64();
            match self.run_batch(&batch)? {
                BatchEnd::Planned => return Ok(self.end(None)),
                BatchEnd::Failed(f) => return Ok(self.end(Some(f))),
                BatchEnd::Learn(seen, outcomes) => {
                    if self.out_of_verifications() {
                        return Ok(self.give_up());
                    }
                    let tol = self.scene.tolerance_m;
                    let funnel = self.policy.robust();
                    self.sampler.update(&seen, &outcomes, tol, funnel);
                }
            }
        }
    }

    /// Rolls a batch out and tries what landed. Without an ensemble a batch is rolled out
    /// once (stopping at its first accepted candidate); with one, a cut batch whose
    /// accepted candidate the ensemble rejects resumes after it.
    fn run_batch(&mut self, batch: &[Candidate<D>]) -> Result<BatchEnd<D>, PlanError> {
        let (mut seen, mut seen_outcomes) = (Vec::new(), Vec::new());
        let mut from = 0;
        while from < batch.len() {
            let t = Instant::now();
            let mut part = self.roll_out(&batch[from..])?;
            from += part.candidates.len().max(1);
            self.plan.stats.count_rollouts(&part.outcomes);
            self.plan.timings.rollouts_s += t.elapsed().as_secs_f64();
            for o in &part.outcomes {
                self.best.see(o, self.scene.tolerance_m);
            }
            if let Some(f) = all_failed(&part.outcomes) {
                return Ok(BatchEnd::Failed(f));
            }
            if let Some(p) = all_diverged(&part.outcomes) {
                self.problem = p;
            }
            if self.try_ranked(&mut part)? {
                return Ok(BatchEnd::Planned);
            }
            seen.extend(part.candidates);
            seen_outcomes.extend(part.outcomes);
            if !self.policy.robust() || self.out_of_verifications() {
                break;
            }
        }
        Ok(BatchEnd::Learn(seen, seen_outcomes))
    }

    fn out_of_verifications(&self) -> bool {
        self.plan.stats.verifications >= self.cfg.max_verifications
    }

    /// Rolls `candidates` out, stopping (with early exit) at the first accepted one (the
    /// same one at any thread count): what follows sees the finished prefix only.
    ///
    /// Candidate 0's RRT and whole-plan simulation (with an ensemble, the nominal part of
    /// the robust check up to p) run beside its rollout: they are of use if it is accepted
    /// (the verified candidate is then candidate 0), which on the pendulum is half the
    /// time. They start from a copy of the RRT's random stream, so the plan is the same as
    /// if they ran after.
    fn roll_out(&self, candidates: &[Candidate<D>]) -> Result<Rolled<'s, D>, PlanError> {
        let (scene, cfg, tol) = (self.scene, self.cfg, self.scene.tolerance_m);
        let accept_now = tol - self.margin;
        let policy = &self.policy;
        let accept =
            |o: &Outcome<D>| cfg.early_exit && o.within(accept_now, tol) && policy.admits(o);
        let first = &candidates[0];
        let ahead = |signals: &batch::Signals<'_>| -> Option<Ahead<'s, D>> {
            let cancelled = signals.cancelled;
            if cancelled() || self.out_of_verifications() {
                return None;
            }
            let t = Instant::now();
            let mut rng = self.rrt_rng.clone();
            let path = self.rrt_to(first.p, &mut rng);
            let rrt_s = t.elapsed().as_secs_f64();
            let t = Instant::now();
            if self.policy.robust() {
                // The robust check's nominal way to p and wait there; its members follow
                // in the check, once the candidate is accepted.
                let started = path.as_ref().ok().map(|p| {
                    verify_robust::nominal_to_p(
                        scene,
                        &p.waypoints,
                        first,
                        self.deadline,
                        Some(cancelled),
                    )
                    .map(Started::RobustToP)
                });
                return (!cancelled()).then_some(Ahead {
                    path,
                    rng,
                    rrt_s,
                    sim_s: t.elapsed().as_secs_f64(),
                    started,
                });
            }
            let approach = self.policy.approach();
            let prefix = match &path {
                Ok(p) => Some(verify::prefix_approach(
                    scene,
                    &p.waypoints,
                    Some(first),
                    self.deadline,
                    Some(cancelled),
                    &approach,
                )),
                Err(_) => None,
            };
            // Stopped part way: of no use.
            if cancelled() {
                return None;
            }
            // The rest of the simulation too, unless candidate 0 is rejected meanwhile:
            // on arms its rollout outlasts the way to p.
            let started = match prefix {
                Some(Ok(p)) => {
                    let whole = verify::complete_unless(
                        scene,
                        p,
                        Some(first),
                        self.deadline,
                        signals.rejected,
                    )?;
                    Some(Ok(Started::Whole(whole)))
                }
                other => other.map(|r| r.map(Started::Prefix)),
            };
            Some(Ahead {
                path,
                rng,
                rrt_s,
                sim_s: t.elapsed().as_secs_f64(),
                started,
            })
        };
        let ahead_job: Option<&batch::Beside<'_, Option<Ahead<'s, D>>>> =
            (cfg.early_exit && cfg.ahead).then_some(&ahead);
        let (outcomes, ahead) = batch::rollout_batch_beside(
            scene,
            candidates,
            &cfg.rollout,
            cfg.threads,
            self.deadline,
            &accept,
            ahead_job,
        )?;
        let finished = outcomes.iter().take_while(|o| o.is_some()).count();
        Ok(Rolled {
            candidates: candidates[..finished].to_vec(),
            outcomes: outcomes.into_iter().flatten().collect(),
            ahead: ahead.flatten(),
        })
    }

    /// The RRT from the start (or the point outside C it moves to) to a pseudo goal.
    fn rrt_to(&self, p: Point<D>, rng: &mut ChaCha8Rng) -> Result<RrtPath<D>, rrt::RrtError<D>> {
        let _span = tracing::info_span!("rrt").entered();
        let region = &self.scene.region;
        let free = |a, b| region.segment_free(a, b, Keepout::ContactRegion);
        let path = rrt::plan(
            self.scene.outside_c_start(),
            p,
            &region.bounds,
            &free,
            &self.cfg.rrt,
            rng,
            self.deadline,
        );
        if self.policy.approach().wait_at_p {
            return path;
        }
        // Short and of few legs: every corner costs a stop or a blend.
        path.map(|p| RrtPath {
            waypoints: rrt::simplify(p.waypoints, &free),
            ..p
        })
    }

    /// The candidates that landed, best first.
    fn rank(&mut self, outcomes: &[Outcome<D>]) -> Vec<usize> {
        let (policy, scene) = (&self.policy, self.scene);
        let (ok, turned_away) = rank(
            outcomes,
            scene.tolerance_m - self.margin,
            scene.tolerance_m,
            |o| policy.admits(o),
            |o| policy.rank_key(scene, o),
        );
        self.policy.note_turned_away(turned_away);
        ok
    }

    /// Tries the landed candidates best first; true once one is accepted.
    fn try_ranked(&mut self, part: &mut Rolled<'s, D>) -> Result<bool, PlanError> {
        let tol = self.scene.tolerance_m;
        for i in self.rank(&part.outcomes) {
            if self.out_of_verifications() {
                break;
            }
            // A candidate that now falls outside the grown margin waits for a better one.
            if !part.outcomes[i].within(tol - self.margin, tol) {
                continue;
            }
            // Candidate 0's RRT and the start of its simulation may have run already.
            let ready = if i == 0 { part.ahead.take() } else { None };
            if self.try_candidate(&part.candidates[i], &mut part.outcomes[i], ready)? {
                return Ok(true);
            }
        }
        Ok(false)
    }

    /// The RRT to `c`'s p (or the one that ran ahead), then the policy's whole-plan check;
    /// true if the plan is accepted.
    fn try_candidate(
        &mut self,
        c: &Candidate<D>,
        outcome: &mut Outcome<D>,
        ready: Option<Ahead<'s, D>>,
    ) -> Result<bool, PlanError> {
        let tol = self.scene.tolerance_m;
        let t = Instant::now();
        let (path, started) = match ready {
            Some(a) => {
                self.rrt_rng = a.rng;
                self.plan.timings.rrt_s += a.rrt_s;
                if a.started.is_some() {
                    self.plan.timings.verify_beside_s += a.sim_s;
                }
                (a.path, a.started)
            }
            None => {
                let mut rng = self.rrt_rng.clone();
                let path = self.rrt_to(c.p, &mut rng);
                self.rrt_rng = rng;
                self.plan.timings.rrt_s += t.elapsed().as_secs_f64();
                (path, None)
            }
        };
        let path = match path {
            Ok(p) => p,
            Err(e) => {
                self.problem = Problem::RrtFailed(e.to_string());
                // A p no path reaches is a miss to learn from, and its pocket is drawn no
                // more.
                if let rrt::RrtError::Exhausted { .. } = e {
                    outcome.tip_error_m = f64::INFINITY;
                    let from = self.scene.outside_c_start();
                    self.sampler.avoid_pockets(&self.scene.region, from, c.p);
                }
                return Ok(false);
            }
        };
        self.plan.stats.rrt_iterations += path.iterations;
        let t = Instant::now();
        let checked = self.policy.verify(
            self.scene,
            c,
            outcome,
            &path.waypoints,
            started,
            self.deadline,
        )?;
        // A candidate the ensemble's member rollouts rejected had no whole-plan verification.
        let spent = t.elapsed().as_secs_f64();
        match &checked {
            Ok(_) => self.plan.timings.verify_s += spent,
            Err(_) => self.plan.timings.members_s += spent,
        }
        let verified = match checked {
            Ok(v) => {
                self.plan.stats.retries += v.retries.0;
                self.plan.stats.retry_steps += v.retries.1;
                v
            }
            Err(problem) => {
                self.problem = problem;
                return Ok(false);
            }
        };
        let mut waypoints = Vec::new();
        if self.scene.escape.is_some() {
            waypoints.push(self.scene.start);
        }
        waypoints.extend_from_slice(&path.waypoints);
        // The candidate flown: a refinement's speed, a polished end.
        let flown = verified.refined.clone().unwrap_or_else(|| c.clone());
        waypoints.extend_from_slice(&flown.via);
        waypoints.push(flown.g);
        let predicted = verified.unpolished_tip.unwrap_or(verified.outcome.tip);
        self.grow_margin(dist(predicted, outcome.tip));
        self.plan.candidate = Some(flown);
        self.plan.accept_margin_m = self.margin;
        if self.plan.record(waypoints, path.tree, verified, tol) {
            match self.policy.accept_plan(tol) {
                Ok(()) => return Ok(true),
                Err(problem) => {
                    self.plan.success = false;
                    self.problem = problem;
                    return Ok(false);
                }
            }
        }
        self.problem = Problem::WholePlanMissed(miss(self.plan.recorded_outcome(), tol));
        Ok(false)
    }

    /// The margin is what rollout and whole-plan simulation were seen to drift apart by
    /// (`gap` between their final tips). A gap beyond the tolerance is not drift but a
    /// different outcome (a fragile candidate), which no margin fixes; the margin never
    /// exceeds half the tolerance.
    fn grow_margin(&mut self, gap: f64) {
        let tol = self.scene.tolerance_m;
        if gap < tol {
            self.margin = margin_after(self.margin, gap, tol);
        }
    }

    /// Batches or verifications ran out.
    fn give_up(mut self) -> Plan<D> {
        self.plan.accept_margin_m = self.margin;
        let s = &self.plan.stats;
        let failure = Failure::Exhausted {
            rollouts: s.rollouts,
            batches: s.batches,
            verifications: s.verifications,
            best: self.best.clone(),
            tolerance_m: self.scene.tolerance_m,
            problem: self.problem.clone(),
            hint: self.policy.hint(),
        };
        self.end(Some(failure))
    }

    /// The plan as the search leaves it, with the policy's report.
    fn end(mut self, failure: Option<Failure>) -> Plan<D> {
        self.plan.failure = failure;
        self.plan.robust = self.policy.report();
        self.plan
    }
}

/// The indices of the outcomes that landed (settled, tip within `tip_within_m`, base within
/// `tolerance_m`) and that `admits` accepts, by `key` (ties broken by index: the order does
/// not depend on the thread count), and how many landed but were not admitted.
pub fn rank<const D: usize>(
    outcomes: &[Outcome<D>],
    tip_within_m: f64,
    tolerance_m: f64,
    admits: impl Fn(&Outcome<D>) -> bool,
    key: impl Fn(&Outcome<D>) -> f64,
) -> (Vec<usize>, usize) {
    let mut ok: Vec<usize> = (0..outcomes.len())
        .filter(|&i| outcomes[i].within(tip_within_m, tolerance_m))
        .collect();
    let before = ok.len();
    ok.retain(|&i| admits(&outcomes[i]));
    let turned_away = before - ok.len();
    ok.sort_by(|&a, &b| {
        key(&outcomes[a])
            .total_cmp(&key(&outcomes[b]))
            .then(a.cmp(&b))
    });
    (ok, turned_away)
}

/// The margin after a verification whose final tip was `gap` from its rollout's (within
/// the tolerance): 1.25 times the largest such gap, at least the margin so far, at most
/// half the tolerance.
pub fn margin_after(margin: f64, gap: f64, tolerance_m: f64) -> f64 {
    margin.max(1.25 * gap).min(0.5 * tolerance_m)
}

/// MuJoCo itself failed on every candidate of the batch: more batches cannot help.
fn all_failed<const D: usize>(outcomes: &[Outcome<D>]) -> Option<Failure> {
    let Some(Status::Failed(first)) = outcomes.first().map(|o| &o.status) else {
        return None;
    };
    outcomes
        .iter()
        .all(|o| matches!(o.status, Status::Failed(_)))
        .then(|| Failure::MujocoFailed {
            batch: outcomes.len(),
            message: first.clone(),
        })
}

/// Every rollout of the batch diverged (or failed, with at least one divergence).
fn all_diverged<const D: usize>(outcomes: &[Outcome<D>]) -> Option<Problem> {
    let r = outcomes.iter().find_map(|o| match &o.status {
        Status::Unstable(r) => Some(r),
        _ => None,
    })?;
    outcomes
        .iter()
        .all(|o| matches!(o.status, Status::Unstable(_) | Status::Failed(_)))
        .then(|| Problem::Diverged(r.clone()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn outcome(status: Status, tip_m: f64, base_m: f64) -> Outcome<2> {
        Outcome {
            steps: 10,
            ..Outcome::measured(status, tip_m, base_m, tip_m, 0.1)
        }
    }

    #[test]
    fn ranking_keeps_the_landed_ones_by_key_and_breaks_ties_by_index() {
        let tol = 0.03;
        let o = [
            outcome(Status::Settled, 0.020, 0.0),
            outcome(Status::StillMoving, 0.001, 0.0),
            outcome(Status::Settled, 0.010, 0.0),
            outcome(Status::Settled, 0.028, 0.0), // beyond tolerance less margin
            outcome(Status::Settled, 0.010, 0.0),
            outcome(Status::Settled, 0.005, 0.05), // base off
        ];
        let (ok, away) = rank(&o, tol - 0.003, tol, |_| true, |o| o.tip_error_m);
        assert_eq!(ok, vec![2, 4, 0]);
        assert_eq!(away, 0);
    }

    #[test]
    fn ranking_counts_the_landed_candidates_the_policy_turns_away() {
        let tol = 0.03;
        let mut o: Vec<Outcome<2>> = (0..5)
            .map(|i| outcome(Status::Settled, 0.002 * i as f64, 0.0))
            .collect();
        o[1].arrival_tip_error_m = 0.5;
        o[3].arrival_tip_error_m = 0.5;
        let funnel = |o: &Outcome<2>| o.arrival_tip_error_m <= tol;
        // A key that reverses the order: the key decides, not the tip error.
        let (ok, away) = rank(&o, tol, tol, funnel, |o| -o.tip_error_m);
        assert_eq!(ok, vec![4, 2, 0]);
        assert_eq!(away, 2);
    }

    #[test]
    fn the_margin_grows_to_125_percent_of_the_drift_and_stops_at_half_the_tolerance() {
        let tol = 0.03;
        assert!((margin_after(0.003, 0.004, tol) - 0.005).abs() < 1e-12);
        // Never shrinks.
        assert_eq!(margin_after(0.006, 0.001, tol), 0.006);
        // Capped at half the tolerance.
        assert_eq!(margin_after(0.003, 0.029, tol), 0.015);
    }

    #[test]
    fn a_batch_fails_for_mujoco_only_when_every_rollout_failed_in_it() {
        let failed = |m: &str| outcome(Status::Failed(m.into()), f64::INFINITY, f64::INFINITY);
        let all = [failed("Stack overflow"), failed("other")];
        assert_eq!(
            all_failed(&all).map(|f| f.to_string()).as_deref(),
            Some("every rollout of a batch of 2 failed inside MuJoCo: Stack overflow")
        );
        let mixed = [failed("Stack overflow"), outcome(Status::Settled, 0.0, 0.0)];
        assert!(all_failed(&mixed).is_none());
        let first_ok = [outcome(Status::Settled, 0.0, 0.0), failed("x")];
        assert!(all_failed(&first_ok).is_none());
        assert!(all_failed::<2>(&[]).is_none());
    }

    #[test]
    fn a_batch_counts_as_diverged_when_every_rollout_diverged_or_failed() {
        let unstable = outcome(Status::Unstable("NaN in qacc".into()), 1.0, 1.0);
        let failed = outcome(Status::Failed("e".into()), 1.0, 1.0);
        let p = all_diverged(&[failed.clone(), unstable.clone()]).unwrap();
        assert_eq!(
            p.to_string(),
            "; every rollout of the last batch diverged: NaN in qacc"
        );
        assert!(all_diverged(&[failed.clone(), failed]).is_none());
        assert!(all_diverged(&[unstable, outcome(Status::Settled, 0.0, 0.0)]).is_none());
    }
}
