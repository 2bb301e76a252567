//! The robust whole-plan check: the whole-plan simulation beside the ensemble's rollouts of
//! the candidate, with the wait at p timed for the slowest-settling member, then the plan's
//! controls replayed on every member. Its four stages are the four functions below
//! [`verify_robust`].
use super::verify::{into_verified, to_path_end, Verified};
use crate::mujoco::{self, Data};
use crate::robust::{Ensemble, Screen};
use crate::sim::Deadline;
use crate::sim::{pool, rollout, Candidate, Outcome, RolloutParams, Row, Sim, Stop};
use crate::world::geometry::Point;
use crate::world::rest::Rest;
use crate::world::scene::Scene;
use crate::world::schedule::Schedule;
use std::sync::{Mutex, MutexGuard};

/// A candidate's rollout as the ensemble members replay it.
#[derive(Debug, Clone, Copy)]
pub struct MemberRollout<'a, const D: usize> {
    /// The candidate.
    pub candidate: &'a Candidate<D>,
    /// Its contact-phase law (the nominal simulation follows it too).
    pub law: &'a Schedule<D>,
    /// The nominal rollout's wait at p, steps.
    pub dwell_steps: usize,
    /// Rollout parameters.
    pub params: &'a RolloutParams,
}

/// What [`verify_robust`] found.
#[derive(Debug)]
pub enum RobustVerdict<const D: usize> {
    /// Too many members missed the candidate's rollout; the whole-plan simulation was cut
    /// short and is not reported.
    Rejected {
        /// Member rollouts by member index (`None`: not simulated).
        member_rollouts: Vec<Option<Outcome<D>>>,
    },
    /// The plan was simulated whole.
    Simulated {
        /// The nominal whole-plan simulation.
        verified: Box<Verified<D>>,
        /// Member rollouts by member index (`None`: not simulated).
        member_rollouts: Vec<Option<Outcome<D>>>,
        /// The plan replayed on every member (None: the nominal simulation failed).
        replays: Option<Vec<Outcome<D>>>,
        /// How long the nominal part took to come to rest at p, s.
        nominal_dwell_s: f64,
        /// How long the plan waits at p: the longest any member (or the nominal) needed
        /// to come to rest there, at most `crrt_max_dwell`, s.
        dwell_s: f64,
    },
}

/// Members need only be calm at p, every |qvel| below this (rad/s or m/s) for the rest
/// hold time, before the plan goes on: for the pendulum that is a swing under 3 degrees.
/// Waiting for full rest (0.01) in the slowest member measured 1.5x the robust plan time
/// for the same held-out robustness (100 pendulum seeds, all cells within tolerance).
pub const CALM_SPEED: f64 = 0.2;

fn lock<'g, T>(m: &'g Mutex<T>) -> MutexGuard<'g, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

/// What the checks share: the scene, the ensemble, the screen and the deadline.
struct Check<'a, const D: usize> {
    scene: &'a Scene<D>,
    ensemble: &'a Ensemble,
    screen: &'a Screen<'a>,
    deadline: Deadline,
}

/// The robust whole-plan check of `c` reached along `path`:
/// 1. the nominal simulation up to p, beside the candidate's member rollouts (the likeliest
///    to miss first, stopping at too many misses: then `Rejected`);
/// 2. the nominal waits at p until at rest (at most `crrt_max_dwell`; a part still moving
///    then goes on from its state) and every member (replaying the nominal controls so far)
///    until calm ([`CALM_SPEED`]); the plan's wait is the longest of them,
///    so that a part settling slower than nominal does not start the contact phase
///    swinging;
/// 3. the nominal simulation waits that long and runs the contact phase and the settle;
/// 4. every member replays the plan's remaining controls and settles.
///
/// Members' controls are the nominal simulation's, step for step: open loop.
pub fn verify_robust<const D: usize>(
    scene: &Scene<D>,
    ensemble: &Ensemble,
    path: &[Point<D>],
    job: MemberRollout<'_, D>,
    screen: Screen,
    needed: usize,
    deadline: Deadline,
) -> mujoco::Result<RobustVerdict<D>> {
    let check = Check {
        scene,
        ensemble,
        screen: &screen,
        deadline,
    };
    let mut data = Data::new(&scene.model)?;
    let nominal = Sim::start_recording(scene, &mut data, deadline)?;
    let initial_qpos = nominal.data.qpos().to_vec();
    let (nominal, to_p, member_rollouts) = check.to_p_beside_members(nominal, path, job)?;
    let pass = member_rollouts
        .iter()
        .flatten()
        .filter(|o| screen.lands(o))
        .count();
    if pass < needed {
        return Ok(RobustVerdict::Rejected { member_rollouts });
    }
    // The nominal simulation failed: nothing to replay on the members.
    let failed = |verified: Verified<D>, member_rollouts, nominal_dwell_s, dwell_s| {
        Ok(RobustVerdict::Simulated {
            verified: Box::new(verified),
            member_rollouts,
            replays: None,
            nominal_dwell_s,
            dwell_s,
        })
    };
    if let Err(stop) = to_p {
        let mut verified = into_verified(scene, nominal, Err(stop), initial_qpos);
        verified.split_at([None; 3]);
        return failed(verified, member_rollouts, 0.0, 0.0);
    }
    let mut nominal = nominal;
    let rows_to_p = nominal.rows()?.to_vec();
    let mut datas: Vec<Data> = ensemble
        .members
        .iter()
        .map(|m| Data::new(&m.model))
        .collect::<mujoco::Result<_>>()?;
    let mut members: Vec<Mutex<Sim<'_, '_, D>>> = Vec::with_capacity(datas.len());
    for d in datas.iter_mut() {
        members.push(Mutex::new(Sim::start_replay(scene, d, deadline)?));
    }
    let (mut nominal, waits) = check.wait_at_p(nominal, &members, &rows_to_p);
    // Rest at p is the wait's goal, not a precondition: a nominal part still moving at
    // crrt_max_dwell goes on from its state as it is, and the settle decides.
    let nominal_dwell = match &waits[0] {
        Ok((_, n)) => *n,
        Err(stop) => {
            let mut verified = into_verified(scene, nominal, Err(stop.clone()), initial_qpos);
            verified.split_at([Some(rows_to_p.len()), None, None]);
            return failed(verified, member_rollouts, 0.0, 0.0);
        }
    };
    let dwell = waits[1..]
        .iter()
        .filter_map(|w| w.as_ref().ok().map(|(_, n)| *n))
        .fold(nominal_dwell, usize::max);
    let settled = check.contact_phase(&mut nominal, dwell - nominal_dwell, job.law);
    let mut verified = into_verified(scene, nominal, settled, initial_qpos);
    let dt = scene.model.timestep_s();
    let transfer_steps = (job.law.duration_s() / dt).ceil() as usize;
    let at_p = rows_to_p.len() + dwell;
    verified.split_at([
        Some(rows_to_p.len()),
        Some(at_p),
        Some(at_p + transfer_steps),
    ]);
    let (nominal_dwell_s, dwell_s) = (nominal_dwell as f64 * dt, dwell as f64 * dt);
    let tol = screen.tolerance_m;
    if !verified.outcome.within(tol, tol) {
        return failed(verified, member_rollouts, nominal_dwell_s, dwell_s);
    }
    let motion_end = (at_p + transfer_steps).min(verified.rows.len());
    let contact_phase = &verified.rows[at_p..motion_end];
    let settle = &verified.rows[motion_end..];
    let replays = check.replay_on_members(&members, &waits[1..], dwell, contact_phase, settle);
    Ok(RobustVerdict::Simulated {
        verified: Box::new(verified),
        member_rollouts,
        replays: Some(replays),
        nominal_dwell_s,
        dwell_s,
    })
}

/// A wait at p: at rest (or calm) in time, and the steps it took.
type Wait = Result<(bool, usize), Stop>;

impl<const D: usize> Check<'_, D> {
    /// Stage 1: the nominal simulation to p (the path, then p commanded) beside the
    /// candidate's member rollouts, likeliest misses first, stopping once too many missed.
    /// Returns the nominal simulation, how its way to p went, and the member rollouts by
    /// member index.
    #[allow(clippy::type_complexity)]
    fn to_p_beside_members<'a, 'm>(
        &self,
        nominal: Sim<'a, 'm, D>,
        path: &[Point<D>],
        job: MemberRollout<'_, D>,
    ) -> mujoco::Result<(Sim<'a, 'm, D>, Result<(), Stop>, Vec<Option<Outcome<D>>>)> {
        enum Job<const D: usize> {
            Nominal(Result<(), Stop>),
            Member(mujoco::Result<Outcome<D>>),
        }
        let (scene, screen, c) = (self.scene, self.screen, job.candidate);
        let nominal = Mutex::new(nominal);
        let misses = |j: &Job<D>| match j {
            Job::Member(Ok(o)) => !screen.lands(o),
            Job::Member(Err(_)) => true,
            Job::Nominal(_) => false,
        };
        let ran = pool::map_until(
            1 + screen.order.len(),
            screen.threads,
            |k| {
                if k == 0 {
                    let _span = tracing::info_span!("verify: path").entered();
                    let mut sim = lock(&nominal);
                    let r = to_path_end(scene, &mut sim, path)
                        .and_then(|_| sim.command(c.p).map_err(Stop::from));
                    return Job::Nominal(r);
                }
                let m = &self.ensemble.members[screen.order[k - 1]];
                let _span =
                    tracing::info_span!("member rollout", member = screen.order[k - 1]).entered();
                Job::Member(Data::new(&m.model).map(|mut d| {
                    rollout::rollout_member(
                        scene,
                        &mut d,
                        c,
                        job.law,
                        job.dwell_steps,
                        job.params,
                        self.deadline,
                    )
                }))
            },
            |prefix: &[Job<D>]| prefix.iter().filter(|j| misses(j)).count() > screen.allowed_misses,
        );
        let mut member_rollouts: Vec<Option<Outcome<D>>> = vec![None; self.ensemble.len()];
        let mut to_p = Ok(());
        for (k, j) in ran.into_iter().enumerate() {
            match j {
                Some(Job::Nominal(r)) => to_p = r,
                Some(Job::Member(o)) => member_rollouts[screen.order[k - 1]] = Some(o?),
                None => {}
            }
        }
        let nominal = nominal.into_inner().unwrap_or_else(|e| e.into_inner());
        Ok((nominal, to_p, member_rollouts))
    }

    /// Stage 2: the nominal waits at p until at rest, every member (replaying the nominal
    /// controls to p, then holding them) until calm. Waits in order nominal, members.
    fn wait_at_p<'a, 'm>(
        &self,
        nominal: Sim<'a, 'm, D>,
        members: &[Mutex<Sim<'_, '_, D>>],
        rows_to_p: &[Row<D>],
    ) -> (Sim<'a, 'm, D>, Vec<Wait>) {
        let scene = self.scene;
        let hold_ctrl = nominal.data.ctrl().to_vec();
        let nominal = Mutex::new(nominal);
        let rest = Rest::default();
        let calm = Rest {
            speed: CALM_SPEED,
            ..rest
        };
        let wait = |sim: &mut Sim<'_, '_, D>, rest: &Rest| -> Wait {
            let before = sim.steps;
            let at_rest = sim.settle(scene.limits.max_dwell_s, rest)?;
            Ok((at_rest, sim.steps - before))
        };
        let waits = pool::map(1 + members.len(), self.screen.threads, |k| {
            if k == 0 {
                let _span = tracing::info_span!("verify: wait at p").entered();
                return wait(&mut lock(&nominal), &rest);
            }
            let _span = tracing::info_span!("member: path and wait at p", member = k - 1).entered();
            let mut sim = lock(&members[k - 1]);
            sim.replay_rows(rows_to_p)?;
            sim.data.ctrl_mut().copy_from_slice(&hold_ctrl);
            wait(&mut sim, &calm)
        });
        (
            nominal.into_inner().unwrap_or_else(|e| e.into_inner()),
            waits,
        )
    }

    /// Stage 3: the nominal simulation waits `extra_dwell` more steps at p, then runs the
    /// contact phase and the settle at the goal.
    fn contact_phase(
        &self,
        nominal: &mut Sim<'_, '_, D>,
        extra_dwell: usize,
        law: &Schedule<D>,
    ) -> Result<bool, Stop> {
        let _span = tracing::info_span!("verify: contact phase and settle").entered();
        nominal.hold_steps(extra_dwell)?;
        nominal.follow(law)?;
        nominal.hold_until_rest(
            self.scene.goal_base,
            self.scene.limits.max_settle_s,
            &Rest::default(),
        )
    }

    /// Stage 4: every member replays the rest of the plan: the wait at p up to `dwell`,
    /// the contact phase (where its tip is when that ends is its arrival), then the settle.
    fn replay_on_members(
        &self,
        members: &[Mutex<Sim<'_, '_, D>>],
        waits: &[Wait],
        dwell: usize,
        contact_phase: &[Row<D>],
        settle: &[Row<D>],
    ) -> Vec<Outcome<D>> {
        let max_settle = rollout::MEMBER_SETTLE_FACTOR * self.scene.limits.max_settle_s;
        pool::map(members.len(), self.screen.threads, |k| {
            let _span = tracing::info_span!("member: replay", member = k).entered();
            let mut sim = lock(&members[k]);
            let mut arrival = f64::NAN;
            let settled = match &waits[k] {
                Err(stop) => Err(stop.clone()),
                Ok((_, waited)) => (|| {
                    sim.hold_steps(dwell - waited)?;
                    sim.replay_rows(contact_phase)?;
                    arrival = sim.tip_error_now()?;
                    sim.replay_rows(settle)?;
                    sim.settle(max_settle, &Rest::default())
                })(),
            };
            let mut o = sim.conclude(settled);
            o.arrival_tip_error_m = arrival;
            o
        })
    }
}
