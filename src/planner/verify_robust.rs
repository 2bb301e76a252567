//! The robust whole-plan check: the whole-plan simulation beside the ensemble's rollouts of
//! the candidate (when the policy screens with them), with the wait at p timed for the
//! slowest-settling member, then the plan's controls replayed on every member. Its four
//! stages are the four functions below [`verify_robust`].
use super::verify::{into_verified, to_path_end, RobustToP, Verified};
use crate::mujoco::{self, Data};
use crate::robust::{Ensemble, Screen};
use crate::sim::Deadline;
use crate::sim::{pool, rollout, starvation, Candidate, Outcome, RolloutParams, Sim, Stop};
use crate::sim::{Suspended, Tape};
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
/// 1. the nominal simulation up to p (unless `started`: it ran beside the candidate's
///    rollout, [`nominal_to_p`]), beside the candidate's rollouts on the members of
///    `screen.order` (the likeliest to miss first, stopping at too many misses: then
///    `Rejected`; none when the order is empty);
/// 2. the nominal waits at p until at rest (at most `crrt_max_dwell`; a part still moving
///    then goes on from its state) and every member (replaying the nominal controls so far)
///    until calm ([`CALM_SPEED`]); the plan's wait is the longest of them,
///    so that a part settling slower than nominal does not start the contact phase
///    swinging;
/// 3. the nominal simulation waits that long and runs the contact phase and the settle;
/// 4. every member replays the plan's remaining controls and settles.
///
/// Stages 1 and 2 run as one batch, and so do 3 and 4 (members replay the nominal
/// controls from a [`Tape`] as they come, the way to p and then the contact phase): the
/// verdict is the stages' run one after the other, at any thread count.
///
/// Members' controls are the nominal simulation's, step for step: open loop.
pub fn verify_robust<const D: usize>(
    scene: &Scene<D>,
    ensemble: &Ensemble,
    path: &[Point<D>],
    job: MemberRollout<'_, D>,
    screen: Screen,
    started: Option<RobustToP<'_, D>>,
    deadline: Deadline,
) -> mujoco::Result<RobustVerdict<D>> {
    let check = Check {
        scene,
        ensemble,
        screen: &screen,
        deadline,
    };
    let (way_to_p, tape) = (Tape::default(), Tape::default());
    let mut datas: Vec<Data> = ensemble
        .members
        .iter()
        .map(|m| Data::new(&m.model))
        .collect::<mujoco::Result<_>>()?;
    let members = datas
        .iter_mut()
        .map(|d| Sim::start_replay(scene, d, deadline).map(Mutex::new))
        .collect::<mujoco::Result<Vec<_>>>()?;
    let (mut data, suspended, done) = nominal_start(scene, started)?;
    let nominal = match suspended {
        Some(s) => Sim::resume(scene, &mut data, s, deadline),
        None => Sim::start_recording(scene, &mut data, deadline)?,
    };
    let initial_qpos = done
        .as_ref()
        .map_or_else(|| nominal.data.qpos().to_vec(), |d| d.initial_qpos.clone());
    let at_p = check.to_p_and_wait(nominal, done, &way_to_p, path, job, &members)?;
    let misses = |o: &&Outcome<D>| !screen.lands(o);
    let missed = at_p.member_rollouts.iter().flatten().filter(misses).count();
    let AtP {
        nominal,
        to_p,
        member_rollouts,
        rows_to_p,
        waits,
    } = at_p;
    if missed > screen.allowed_misses {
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
    // Rest at p is the wait's goal, not a precondition: a nominal part still moving at
    // crrt_max_dwell goes on from its state as it is, and the settle decides.
    let nominal_dwell = match &waits[0] {
        Ok((_, n)) => *n,
        Err(stop) => {
            let mut verified = into_verified(scene, nominal, Err(stop.clone()), initial_qpos);
            verified.split_at([Some(rows_to_p), None, None]);
            return failed(verified, member_rollouts, 0.0, 0.0);
        }
    };
    let dwell = longest_wait(nominal_dwell, &waits[1..]);
    let dt = scene.model.timestep_s();
    let transfer_steps = (job.law.duration_s() / dt).ceil() as usize;
    let after_p = AfterP {
        extra_dwell: dwell - nominal_dwell,
        dwell,
        transfer_steps,
        law: job.law,
        tape: &tape,
    };
    let (settled, replays) =
        check.contact_phase_and_replays(&mut nominal, &members, &waits[1..], &after_p);
    let mut verified = into_verified(scene, nominal, settled, initial_qpos);
    let at_p = rows_to_p + dwell;
    verified.split_at([Some(rows_to_p), Some(at_p), Some(at_p + transfer_steps)]);
    let (nominal_dwell_s, dwell_s) = (nominal_dwell as f64 * dt, dwell as f64 * dt);
    let tol = screen.tolerance_m;
    if !verified.outcome.within(tol, tol) {
        return failed(verified, member_rollouts, nominal_dwell_s, dwell_s);
    }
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

/// The plan's wait at p, steps: the longest of the nominal's and the members' that got
/// there.
fn longest_wait(nominal: usize, members: &[Wait]) -> usize {
    members
        .iter()
        .filter_map(|w| w.as_ref().ok().map(|(_, n)| *n))
        .fold(nominal, usize::max)
}

/// Stage 1's nominal part, already simulated beside the candidate's rollout.
struct Done {
    initial_qpos: Vec<f64>,
    to_p: Result<(), Stop>,
    way: Vec<Vec<f64>>,
    hold: Option<Vec<f64>>,
    wait: Option<Wait>,
}

/// The nominal simulation's Data, and where it goes on from: the way to p and the wait
/// there that ran beside the candidate's rollout, or (None) a fresh start in stage 1.
fn nominal_start<'m, const D: usize>(
    scene: &'m Scene<D>,
    started: Option<RobustToP<'m, D>>,
) -> mujoco::Result<(Data<'m>, Option<Suspended<D>>, Option<Done>)> {
    Ok(match started {
        Some(s) => {
            let done = Done {
                initial_qpos: s.initial_qpos,
                to_p: s.to_p,
                way: s.way,
                hold: s.hold,
                wait: s.wait,
            };
            (s.data, Some(s.sim), Some(done))
        }
        None => (Data::new(&scene.model)?, None, None),
    })
}

/// The robust check's nominal simulation to p and its wait there on its own, beside the
/// candidate's rollout (`cancel` stops it: it is then of no use). [`verify_robust`] goes
/// on from it as if it had run in its first batch.
pub fn nominal_to_p<'m, const D: usize>(
    scene: &'m Scene<D>,
    path: &[Point<D>],
    c: &Candidate<D>,
    deadline: Deadline,
    cancel: Option<&(dyn Fn() -> bool + Sync)>,
) -> mujoco::Result<RobustToP<'m, D>> {
    let mut data = Data::new(&scene.model)?;
    let mut sim = Sim::start_recording(scene, &mut data, deadline)?;
    sim.cancel = cancel;
    let initial_qpos = sim.data.qpos().to_vec();
    let to_p = path_to_p(scene, &mut sim, path, c);
    let way = sim
        .rows()
        .map(|r| r.iter().map(|r| r.ctrl.clone()).collect())
        .unwrap_or_default();
    let hold = to_p.is_ok().then(|| sim.data.ctrl().to_vec());
    let wait = rest_at_p(scene, &mut sim, &to_p);
    let sim = sim.suspend();
    Ok(RobustToP {
        data,
        sim,
        initial_qpos,
        to_p,
        way,
        hold,
        wait,
    })
}

/// The nominal simulation's way to p: the path, then p commanded.
fn path_to_p<const D: usize>(
    scene: &Scene<D>,
    sim: &mut Sim<'_, '_, D>,
    path: &[Point<D>],
    c: &Candidate<D>,
) -> Result<(), Stop> {
    let _span = tracing::info_span!("verify: path").entered();
    to_path_end(scene, sim, path).and_then(|_| sim.command(c.p).map_err(Stop::from))
}

/// The nominal simulation's wait at p until at rest, if it got there.
fn rest_at_p<const D: usize>(
    scene: &Scene<D>,
    sim: &mut Sim<'_, '_, D>,
    to_p: &Result<(), Stop>,
) -> Option<Wait> {
    to_p.is_ok().then(|| {
        let _span = tracing::info_span!("verify: wait at p").entered();
        wait(scene, sim, &Rest::default())
    })
}

/// Waits at p until `rest` holds (at most `crrt_max_dwell`).
fn wait<const D: usize>(scene: &Scene<D>, sim: &mut Sim<'_, '_, D>, rest: &Rest) -> Wait {
    let before = sim.steps;
    let at_rest = sim.settle(scene.limits.max_dwell_s, rest)?;
    Ok((at_rest, sim.steps - before))
}

/// A job of stages 1 and 2: the nominal to p (how it went, its steps, its wait at p if it
/// got there), a member's rollout, or a member's wait at p.
enum ToP<const D: usize> {
    Nominal(Result<(), Stop>, usize, Option<Wait>),
    Member(mujoco::Result<Outcome<D>>),
    Wait(Wait),
}

/// Stages 1 and 2 done: the nominal simulation at p, how its way there went, the member
/// rollouts by member index, the steps to p, and the waits at p (nominal, then members by
/// index; empty if the rollouts rejected the candidate or the way to p failed).
struct AtP<'a, 'm, const D: usize> {
    nominal: Sim<'a, 'm, D>,
    to_p: Result<(), Stop>,
    member_rollouts: Vec<Option<Outcome<D>>>,
    rows_to_p: usize,
    waits: Vec<Wait>,
}

/// What stages 3 and 4 go by.
struct AfterP<'t, const D: usize> {
    /// Steps the nominal waits at p beyond its own rest.
    extra_dwell: usize,
    /// The plan's wait at p, steps.
    dwell: usize,
    /// The contact phase's steps.
    transfer_steps: usize,
    law: &'t Schedule<D>,
    /// The nominal controls after the wait at p, as they come.
    tape: &'t Tape,
}

/// The nominal simulation's way to p, for the members to replay behind it: every step's
/// controls on the tape as they come, then (once known) the control held at p (None: it
/// did not get there).
struct Way<'t> {
    tape: &'t Tape,
    hold: Mutex<Option<Option<Vec<f64>>>>,
    known: std::sync::Condvar,
}

impl Way<'_> {
    /// The control held at p, once the nominal simulation has got there or stopped.
    fn hold(&self) -> Option<Vec<f64>> {
        let mut got = lock(&self.hold);
        while got.is_none() {
            got = starvation::waiting(|| self.known.wait(got)).unwrap_or_else(|e| e.into_inner());
        }
        got.clone().flatten()
    }
}

/// Publishes the control held at p when set, or (dropped unset) that there is none, and
/// closes the tape: a member never waits for a nominal simulation that stopped (a panic
/// too).
struct Published<'w, 't>(&'w Way<'t>);

impl Published<'_, '_> {
    fn set(self, hold: Option<Vec<f64>>) {
        *lock(&self.0.hold) = Some(hold);
    }
}

impl Drop for Published<'_, '_> {
    fn drop(&mut self) {
        let mut w = lock(&self.0.hold);
        if w.is_none() {
            *w = Some(None);
        }
        self.0.known.notify_all();
        drop(w);
        self.0.tape.close();
    }
}

impl<const D: usize> Check<'_, D> {
    /// Stages 1 and 2 as one batch: the nominal simulation to p (the path, then p
    /// commanded) and its wait at p, then the candidate's rollouts on the screen's members
    /// (likeliest misses first), then each member's replay of the way to p and its wait
    /// there. It stops once too many member rollouts missed, so the members' waits run
    /// only for a candidate the rollouts keep; they replay the nominal's way to p behind
    /// it, from the tape.
    fn to_p_and_wait<'a, 'm>(
        &self,
        nominal: Sim<'a, 'm, D>,
        done: Option<Done>,
        way_to_p: &'a Tape,
        path: &[Point<D>],
        job: MemberRollout<'_, D>,
        members: &[Mutex<Sim<'_, '_, D>>],
    ) -> mujoco::Result<AtP<'a, 'm, D>> {
        let screen = self.screen;
        let k = screen.order.len();
        let nominal = Mutex::new(nominal);
        let way = Way {
            tape: way_to_p,
            hold: Mutex::new(None),
            known: std::sync::Condvar::new(),
        };
        // Already at p: its way is all on the tape before the members start.
        let done = done.map(|d| {
            let steps = d.way.len();
            way.tape.append(d.way);
            Published(&way).set(d.hold);
            ToP::Nominal(d.to_p, steps, d.wait)
        });
        let done = Mutex::new(done);
        let misses = |j: &ToP<D>| match j {
            ToP::Member(Ok(o)) => !screen.lands(o),
            ToP::Member(Err(_)) => true,
            ToP::Nominal(..) | ToP::Wait(_) => false,
        };
        let ran = pool::map_until(
            1 + k + members.len(),
            screen.threads,
            |j| match j {
                0 => match lock(&done).take() {
                    Some(at_p) => at_p,
                    None => self.nominal_to_p(&mut lock(&nominal), path, job.candidate, &way),
                },
                j if j <= k => ToP::Member(self.member_rollout(screen.order[j - 1], &job)),
                j => ToP::Wait(self.member_to_p(&mut lock(&members[j - k - 1]), &way)),
            },
            |prefix: &[ToP<D>]| prefix.iter().filter(|j| misses(j)).count() > screen.allowed_misses,
        );
        let mut member_rollouts: Vec<Option<Outcome<D>>> = vec![None; self.ensemble.len()];
        let (mut to_p, mut rows_to_p, mut nominal_wait) = (Ok(()), 0, None);
        let mut member_waits = Vec::new();
        for (j, r) in ran.into_iter().enumerate() {
            match r {
                Some(ToP::Nominal(r, n, w)) => (to_p, rows_to_p, nominal_wait) = (r, n, w),
                Some(ToP::Member(o)) => member_rollouts[screen.order[j - 1]] = Some(o?),
                Some(ToP::Wait(w)) => member_waits.push(w),
                None => {}
            }
        }
        let nominal = nominal.into_inner().unwrap_or_else(|e| e.into_inner());
        let waits = match nominal_wait {
            Some(w) if member_waits.len() == members.len() => {
                std::iter::once(w).chain(member_waits).collect()
            }
            _ => Vec::new(),
        };
        Ok(AtP {
            nominal,
            to_p,
            member_rollouts,
            rows_to_p,
            waits,
        })
    }

    /// Stage 1's nominal simulation to p, whose way there it writes to the tape for the
    /// members to replay behind it, then the control it holds at p (the members block
    /// until both are known: they are on every path out, a panic too), then its wait at p
    /// until at rest.
    fn nominal_to_p<'a>(
        &self,
        sim: &mut Sim<'a, '_, D>,
        path: &[Point<D>],
        c: &Candidate<D>,
        way: &Way<'a>,
    ) -> ToP<D> {
        let publish = Published(way);
        sim.tape = Some(way.tape);
        let to_p = path_to_p(self.scene, sim, path, c);
        sim.tape = None;
        let steps = sim.rows().map_or(0, <[_]>::len);
        publish.set(to_p.is_ok().then(|| sim.data.ctrl().to_vec()));
        let waited = rest_at_p(self.scene, sim, &to_p);
        ToP::Nominal(to_p, steps, waited)
    }

    /// Member `m`'s rollout of the candidate.
    fn member_rollout(&self, m: usize, job: &MemberRollout<'_, D>) -> mujoco::Result<Outcome<D>> {
        let _span = tracing::info_span!("member rollout", member = m).entered();
        let mut d = Data::new(&self.ensemble.members[m].model)?;
        Ok(rollout::rollout_member(
            self.scene,
            &mut d,
            job.candidate,
            job.law,
            job.dwell_steps,
            job.params,
            self.deadline,
        ))
    }

    /// Stage 2 for a member: the nominal way to p replayed behind it, then the control
    /// held at p until calm ([`CALM_SPEED`]).
    fn member_to_p(&self, sim: &mut Sim<'_, '_, D>, way: &Way<'_>) -> Wait {
        let _span = tracing::info_span!("member: path and wait at p").entered();
        for steps in way.tape.chunks() {
            sim.replay_controls(steps.iter().map(Vec::as_slice))?;
        }
        let Some(hold) = way.hold() else {
            // The nominal did not get to p: this wait is not used.
            return Err(Stop::TimeLimit);
        };
        sim.data.ctrl_mut().copy_from_slice(&hold);
        let calm = Rest {
            speed: CALM_SPEED,
            ..Rest::default()
        };
        wait(self.scene, sim, &calm)
    }

    /// Stages 3 and 4 as one batch: the nominal simulation waits `extra_dwell` more steps
    /// at p, then runs the contact phase and the settle at the goal, writing its controls
    /// to the tape; every member, behind it, waits at p up to `dwell`, replays them (where
    /// its tip is after the contact phase is its arrival), then settles. The members'
    /// replays are of use only if the nominal lands.
    fn contact_phase_and_replays<'s>(
        &self,
        nominal: &mut Sim<'s, '_, D>,
        members: &[Mutex<Sim<'_, '_, D>>],
        waits: &[Wait],
        after: &AfterP<'s, D>,
    ) -> (Result<bool, Stop>, Vec<Outcome<D>>) {
        enum Job<const D: usize> {
            Nominal(Result<bool, Stop>),
            Member(Outcome<D>),
        }
        let nominal = Mutex::new(nominal);
        let max_settle = rollout::MEMBER_SETTLE_FACTOR * self.scene.limits.max_settle_s;
        let ran = pool::map(1 + members.len(), self.screen.threads, |j| {
            if j == 0 {
                let _span = tracing::info_span!("verify: contact phase and settle").entered();
                let _writing = after.tape.writing();
                let mut guard = lock(&nominal);
                let sim = &mut **guard;
                return Job::Nominal((|| {
                    sim.hold_steps(after.extra_dwell)?;
                    sim.tape = Some(after.tape);
                    sim.follow(after.law)?;
                    sim.hold_until_rest(
                        self.scene.goal_base,
                        self.scene.limits.max_settle_s,
                        &Rest::default(),
                    )
                })());
            }
            let k = j - 1;
            let _span = tracing::info_span!("member: replay", member = k).entered();
            let mut sim = lock(&members[k]);
            let mut arrival = f64::NAN;
            let settled = match &waits[k] {
                Err(stop) => Err(stop.clone()),
                Ok((_, waited)) => (|| {
                    sim.hold_steps(after.dwell - waited)?;
                    let mut done = 0;
                    for steps in after.tape.chunks() {
                        // The contact phase's part of these, then its end (the arrival).
                        let contact = after.transfer_steps.saturating_sub(done).min(steps.len());
                        sim.replay_controls(steps[..contact].iter().map(Vec::as_slice))?;
                        if contact < steps.len() && done + contact == after.transfer_steps {
                            arrival = sim.tip_error_now()?;
                        }
                        sim.replay_controls(steps[contact..].iter().map(Vec::as_slice))?;
                        done += steps.len();
                    }
                    if done <= after.transfer_steps {
                        arrival = sim.tip_error_now()?;
                    }
                    sim.settle(max_settle, &Rest::default())
                })(),
            };
            let mut o = sim.conclude(settled);
            o.arrival_tip_error_m = arrival;
            Job::Member(o)
        });
        let mut settled = Ok(false);
        let mut replays = Vec::with_capacity(members.len());
        for r in ran {
            match r {
                Job::Nominal(s) => settled = s,
                Job::Member(o) => replays.push(o),
            }
        }
        (settled, replays)
    }
}
