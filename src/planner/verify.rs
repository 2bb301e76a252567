//! The whole-plan simulation that decides success, and its robust form: the same
//! simulation beside the ensemble's rollouts of the candidate, with the wait at p timed for
//! the slowest-settling member, then the plan's controls replayed on every member.
use crate::mujoco::{self, Data};
use crate::robust::{Ensemble, Screen};
use crate::sim::{rollout, Candidate, Outcome, RolloutParams, Row, Sim, Stop, Suspended};
use crate::world::geometry::Point;
use crate::world::rest::Rest;
use crate::world::scene::Scene;
use crate::world::schedule::Schedule;
use std::sync::{Mutex, MutexGuard};
use std::time::Instant;

/// A simulated plan.
#[derive(Debug, Clone)]
pub struct Verified<const D: usize = 2> {
    /// How it ended.
    pub outcome: Outcome<D>,
    /// Every step.
    pub rows: Vec<Row<D>>,
    /// qpos before the first step.
    pub initial_qpos: Vec<f64>,
    /// The part's final pose as segments in X_a's coordinates.
    pub final_part: Vec<[Point<D>; 2]>,
    /// Steps by phase: to the end of the path (with the move out of C), the wait at p,
    /// the contact phase, the settle at the goal (a phase not reached counts 0).
    pub phase_steps: [usize; 4],
}

impl<const D: usize> Verified<D> {
    /// Splits the steps at the ends of the path, of the wait at p and of the contact phase
    /// (None: not reached).
    fn split_at(&mut self, ends: [Option<usize>; 3]) {
        let total = self.rows.len();
        let mut last = 0;
        for (k, end) in ends.iter().enumerate() {
            let e = end.unwrap_or(total).clamp(last, total);
            self.phase_steps[k] = e - last;
            last = e;
        }
        self.phase_steps[3] = total - last;
    }
}

/// Simulates the whole plan from the initial state: the move out of C (if the start is in
/// it) and the wait for rest there, the RRT path, then (with a candidate) the wait at p
/// until at rest and the contact phase, then the settle at the goal. Any robot-obstacle
/// contact fails it; a part still moving where the plan waits for rest fails it too.
pub fn verify<const D: usize>(
    scene: &Scene<D>,
    path: &[Point<D>],
    c: Option<&Candidate<D>>,
    deadline: Instant,
) -> mujoco::Result<Verified<D>> {
    Ok(finish(
        scene,
        prefix(scene, path, c, deadline, None)?,
        c,
        deadline,
    ))
}

/// The first part of [`verify`]'s simulation: up to the end of the path, and with a
/// candidate the wait at p. [`finish`] goes on from it, bit for bit as one [`verify`], so
/// that it can run beside the candidate's rollout, before the rollout is known to pass.
pub struct Prefix<'m, const D: usize> {
    data: Data<'m>,
    sim: Suspended<D>,
    initial_qpos: Vec<f64>,
    /// How the simulation so far went (a stop ends the plan's simulation there).
    so_far: Result<(), Stop>,
    /// Steps at the end of the path and of the wait at p, if reached.
    ends: [Option<usize>; 2],
}

/// Runs [`verify`]'s simulation up to the contact phase; `cancel`, polled as the
/// simulation goes, stops it early (the prefix is then of no use).
pub fn prefix<'m, const D: usize>(
    scene: &'m Scene<D>,
    path: &[Point<D>],
    c: Option<&Candidate<D>>,
    deadline: Instant,
    cancel: Option<&(dyn Fn() -> bool + Sync)>,
) -> mujoco::Result<Prefix<'m, D>> {
    let mut data = Data::new(&scene.model)?;
    let mut sim = Sim::start_recording(scene, &mut data, Some(deadline))?;
    sim.cancel = cancel;
    let initial_qpos = sim.data.qpos().to_vec();
    let mut ends = [None; 2];
    let so_far = to_path_end(scene, &mut sim, path).and_then(|_| {
        ends[0] = Some(sim.steps);
        if let Some(c) = c {
            sim.wait_for_rest(c.p, scene.limits.max_dwell_s, &Rest::default(), PSEUDO_GOAL)?;
        }
        ends[1] = Some(sim.steps);
        Ok(())
    });
    let sim = sim.suspend();
    Ok(Prefix {
        data,
        sim,
        initial_qpos,
        so_far,
        ends,
    })
}

/// The rest of [`verify`]'s simulation after its [`prefix`]: the contact phase of `c` (if
/// any) and the settle at the goal.
pub fn finish<const D: usize>(
    scene: &Scene<D>,
    prefix: Prefix<'_, D>,
    c: Option<&Candidate<D>>,
    deadline: Instant,
) -> Verified<D> {
    let Prefix {
        mut data,
        sim,
        initial_qpos,
        so_far,
        ends,
    } = prefix;
    let mut sim = Sim::resume(scene, &mut data, sim, Some(deadline));
    let mut contact_end = None;
    let settled = so_far.and_then(|_| {
        if let Some(c) = c {
            sim.follow(&c.contact_phase_law(scene)?)?;
        }
        contact_end = Some(sim.steps);
        sim.hold_until_rest(scene.goal_base, scene.limits.max_settle_s, &Rest::default())
    });
    let mut v = into_verified(scene, sim, settled, initial_qpos);
    v.split_at([ends[0], ends[1], contact_end]);
    v
}

/// Where the plan waits before the contact phase, in messages.
const PSEUDO_GOAL: &str = "the pseudo goal";

/// A finished whole-plan simulation: its outcome, rows and the part's final pose.
fn into_verified<const D: usize>(
    scene: &Scene<D>,
    mut sim: Sim<'_, '_, D>,
    settled: Result<bool, Stop>,
    initial_qpos: Vec<f64>,
) -> Verified<D> {
    let outcome = sim.finish(settled);
    let final_part = scene.part_segments(sim.data);
    // finish() completed the last row: no poses are left to compute, so nothing can fail.
    let rows = sim.into_rows().unwrap_or_default();
    let phase_steps = [0, 0, 0, rows.len()];
    Verified {
        outcome,
        rows,
        initial_qpos,
        final_part,
        phase_steps,
    }
}

/// The move out of C (and the wait there) if the start is in C, then the path.
fn to_path_end<const D: usize>(
    scene: &Scene<D>,
    sim: &mut Sim<'_, '_, D>,
    path: &[Point<D>],
) -> Result<(), Stop> {
    let law = |points: Vec<Point<D>>| {
        scene.law(
            points,
            scene.limits.max_speed_mps,
            scene.limits.max_accel_mps2,
        )
    };
    if let Some(e) = scene.escape {
        sim.follow(&law(vec![scene.start, e])?)?;
        sim.wait_for_rest(
            e,
            scene.limits.max_dwell_s,
            &Rest::default(),
            "the point outside C the start moves to",
        )?;
    }
    sim.follow(&law(path.to_vec())?)
}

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

/// The robust whole-plan check of `c` reached along `path`:
/// 1. the nominal simulation up to p, beside the candidate's member rollouts (the likeliest
///    to miss first, stopping at too many misses: then `Rejected`);
/// 2. the nominal waits at p until at rest and every member (replaying the nominal
///    controls so far) until calm ([`CALM_SPEED`]); the plan's wait is the longest of them,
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
    deadline: Instant,
) -> mujoco::Result<RobustVerdict<D>> {
    let c = job.candidate;
    let tol = screen.tolerance_m;
    let rest = Rest::default();
    let dt = scene.model.timestep_s();
    let mut data = Data::new(&scene.model)?;
    let nominal = Mutex::new(Sim::start_recording(scene, &mut data, Some(deadline))?);
    let initial_qpos = lock(&nominal).data.qpos().to_vec();

    // 1. The nominal simulation to p beside the member rollouts.
    enum Job<const D: usize> {
        Nominal(Result<(), Stop>),
        Member(mujoco::Result<Outcome<D>>),
    }
    let misses = |j: &Job<D>| match j {
        Job::Member(Ok(o)) => !screen.lands(o),
        Job::Member(Err(_)) => true,
        Job::Nominal(_) => false,
    };
    let ran = crate::sim::pool::map_until(
        1 + screen.order.len(),
        screen.threads,
        |k| {
            if k == 0 {
                let mut sim = lock(&nominal);
                let r = to_path_end(scene, &mut sim, path)
                    .and_then(|_| sim.command(c.p).map_err(Stop::from));
                return Job::Nominal(r);
            }
            let m = &ensemble.members[screen.order[k - 1]];
            Job::Member(Data::new(&m.model).map(|mut d| {
                rollout::rollout_member(
                    scene,
                    &mut d,
                    c,
                    job.law,
                    job.dwell_steps,
                    job.params,
                    Some(deadline),
                )
            }))
        },
        |prefix: &[Job<D>]| prefix.iter().filter(|j| misses(j)).count() > screen.allowed_misses,
    );
    let mut member_rollouts: Vec<Option<Outcome<D>>> = vec![None; ensemble.len()];
    let mut to_p = Ok(());
    for (k, j) in ran.into_iter().enumerate() {
        match j {
            Some(Job::Nominal(r)) => to_p = r,
            Some(Job::Member(o)) => member_rollouts[screen.order[k - 1]] = Some(o?),
            None => {}
        }
    }
    let pass = member_rollouts
        .iter()
        .flatten()
        .filter(|o| screen.lands(o))
        .count();
    if pass < needed {
        return Ok(RobustVerdict::Rejected { member_rollouts });
    }
    let mut nominal = nominal.into_inner().unwrap_or_else(|e| e.into_inner());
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

    // 2. Everyone waits at p until at rest.
    let rows_to_p = nominal.rows()?.to_vec();
    let hold_ctrl = nominal.data.ctrl().to_vec();
    let mut datas: Vec<Data> = ensemble
        .members
        .iter()
        .map(|m| Data::new(&m.model))
        .collect::<mujoco::Result<_>>()?;
    let mut members: Vec<Mutex<Sim<'_, '_, D>>> = Vec::with_capacity(datas.len());
    for d in datas.iter_mut() {
        members.push(Mutex::new(Sim::start_replay(scene, d, Some(deadline))?));
    }
    let nominal = Mutex::new(nominal);
    let calm = Rest {
        speed: CALM_SPEED,
        ..rest
    };
    let wait = |sim: &mut Sim<'_, '_, D>, rest: &Rest| -> Result<(bool, usize), Stop> {
        let before = sim.steps;
        let at_rest = sim.settle(scene.limits.max_dwell_s, rest)?;
        Ok((at_rest, sim.steps - before))
    };
    let waits: Vec<Result<(bool, usize), Stop>> =
        crate::sim::pool::map(1 + members.len(), screen.threads, |k| {
            if k == 0 {
                return wait(&mut lock(&nominal), &rest);
            }
            let mut sim = lock(&members[k - 1]);
            sim.replay_rows(&rows_to_p)?;
            sim.data.ctrl_mut().copy_from_slice(&hold_ctrl);
            wait(&mut sim, &calm)
        });
    let mut nominal = nominal.into_inner().unwrap_or_else(|e| e.into_inner());
    let nominal_dwell = match &waits[0] {
        Ok((true, n)) => *n,
        not_at_rest => {
            let stop = match not_at_rest {
                Err(stop) => stop.clone(),
                Ok(_) => nominal.not_at_rest(scene.limits.max_dwell_s, PSEUDO_GOAL),
            };
            let mut verified = into_verified(scene, nominal, Err(stop), initial_qpos);
            verified.split_at([Some(rows_to_p.len()), None, None]);
            return failed(verified, member_rollouts, 0.0, 0.0);
        }
    };
    let dwell = waits[1..]
        .iter()
        .filter_map(|w| w.as_ref().ok().map(|(_, n)| *n))
        .fold(nominal_dwell, usize::max);

    // 3. The nominal simulation waits that long, then the contact phase and the settle.
    let settled = (|| -> Result<bool, Stop> {
        nominal.hold_steps(dwell - nominal_dwell)?;
        nominal.follow(job.law)?;
        nominal.hold_until_rest(scene.goal_base, scene.limits.max_settle_s, &rest)
    })();
    let mut verified = into_verified(scene, nominal, settled, initial_qpos);
    let transfer_steps = (job.law.duration_s() / dt).ceil() as usize;
    let at_p = rows_to_p.len() + dwell;
    verified.split_at([
        Some(rows_to_p.len()),
        Some(at_p),
        Some(at_p + transfer_steps),
    ]);
    let (nominal_dwell_s, dwell_s) = (nominal_dwell as f64 * dt, dwell as f64 * dt);
    if !verified.outcome.within(tol, tol) {
        return failed(verified, member_rollouts, nominal_dwell_s, dwell_s);
    }

    // 4. Every member replays the rest of the plan: the contact phase (where its tip is
    // when that ends is its arrival), then the settle.
    let motion_end = (rows_to_p.len() + dwell + transfer_steps).min(verified.rows.len());
    let contact_phase = &verified.rows[rows_to_p.len() + dwell..motion_end];
    let settle = &verified.rows[motion_end..];
    let replays: Vec<Outcome<D>> = crate::sim::pool::map(members.len(), screen.threads, |k| {
        let mut sim = lock(&members[k]);
        let mut arrival = f64::NAN;
        let settled = match &waits[k + 1] {
            Err(stop) => Err(stop.clone()),
            Ok((_, waited)) => (|| {
                sim.hold_steps(dwell - waited)?;
                sim.replay_rows(contact_phase)?;
                arrival = sim.tip_error_now()?;
                sim.replay_rows(settle)?;
                sim.settle(
                    rollout::MEMBER_SETTLE_FACTOR * scene.limits.max_settle_s,
                    &rest,
                )
            })(),
        };
        let mut o = sim.finish(settled);
        o.arrival_tip_error_m = arrival;
        o
    });
    Ok(RobustVerdict::Simulated {
        verified: Box::new(verified),
        member_rollouts,
        replays: Some(replays),
        nominal_dwell_s,
        dwell_s,
    })
}
