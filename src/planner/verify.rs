//! The whole-plan simulation that decides success (its robust form is
//! [`super::verify_robust`]): from the initial state, the path, the wait at p, the contact
//! phase, the settle. It can run in two parts ([`prefix`], [`complete`]) so that the first
//! runs beside the candidate's rollout.
use crate::mujoco::{self, Data, State};
use crate::sim::effort::Effort;
use crate::sim::Deadline;
use crate::sim::{Candidate, Outcome, Row, Sim, Status, Stop, Suspended};
use crate::world::damping::ActiveDamping;
use crate::world::geometry::Point;
use crate::world::rest::Rest;
use crate::world::scene::Scene;
use crate::world::shaping::Shaper;

/// A whole-plan simulation's MuJoCo steps by phase (a phase not reached counts 0).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct VerifyPhases {
    /// To the end of the path (with the move out of C).
    pub path: usize,
    /// The wait at p.
    pub dwell: usize,
    /// The contact phase.
    pub contact: usize,
    /// The settle at the goal.
    pub settle: usize,
}

impl VerifyPhases {
    /// In the order of `bench.json`'s `verify_phase_steps`.
    pub fn to_array(self) -> [usize; 4] {
        [self.path, self.dwell, self.contact, self.settle]
    }
}

impl std::ops::AddAssign for VerifyPhases {
    fn add_assign(&mut self, o: VerifyPhases) {
        self.path += o.path;
        self.dwell += o.dwell;
        self.contact += o.contact;
        self.settle += o.settle;
    }
}

/// How a whole-plan simulation reaches p and starts its contact phase.
#[derive(Debug, Clone, PartialEq)]
pub struct Approach {
    /// The legs to p (outside C) convolved with this shaper (the identity: unshaped).
    pub shaper: Shaper,
    /// Wait at p until the part is at rest (the paper's rule), or start the contact phase
    /// on arrival, from the state the simulation is in.
    pub wait_at_p: bool,
    /// Blend the corners of an unshaped path to p ([`Scene::blended_law`]) instead of
    /// stopping at each.
    pub blend: bool,
}

impl Approach {
    /// The paper's: unshaped legs, then rest at p.
    pub fn rest() -> Approach {
        Approach {
            shaper: Shaper::none(),
            wait_at_p: true,
            blend: false,
        }
    }
}

/// The state a whole-plan simulation reached at p, where its contact phase began: MuJoCo's
/// ([`Data::state`]) and the simulation's record so far, to go on from again (a contact
/// phase tried anew from the real state).
#[derive(Debug, Clone)]
pub struct AtP<const D: usize> {
    /// MuJoCo's state.
    pub state: State,
    /// The simulation so far.
    pub sim: Suspended<D>,
    /// Steps at the end of the path.
    pub path_end: usize,
    /// [`Verified::path_curve`].
    pub path_curve: Option<Vec<Point<D>>>,
}

/// A simulated plan.
#[derive(Debug, Clone)]
pub struct Verified<const D: usize = 2> {
    /// How it ended.
    pub outcome: Outcome<D>,
    /// Every step.
    pub rows: Vec<Row<D>>,
    /// The actuators' effort over it.
    pub effort: Effort,
    /// qpos before the first step.
    pub initial_qpos: Vec<f64>,
    /// The part's final pose as segments in X_a's coordinates.
    pub final_part: Vec<[Point<D>; 2]>,
    /// Steps by phase.
    pub phases: VerifyPhases,
    /// Its state at p, kept when it did not wait there ([`Approach::wait_at_p`]).
    pub at_p: Option<AtP<D>>,
    /// The candidate as flown, when it is not the one given (a contact phase refined from
    /// the state at p: another speed, a wait).
    pub refined: Option<Candidate<D>>,
    /// Contact phases tried again from the state at p before this one (each a simulation
    /// from p on), and their MuJoCo steps.
    pub retries: (usize, usize),
    /// For a plan whose end was moved to land the tip closer ([`super::real_state`]'s
    /// polish): the tip the unmoved plan reached, which the rollout predicted.
    pub unpolished_tip: Option<Point<D>>,
    /// The curve X_a was commanded along to p, where it is not the waypoints' polyline
    /// (corners blended, [`Approach::blend`]): what its flight there is measured against.
    pub path_curve: Option<Vec<Point<D>>>,
}

impl<const D: usize> Verified<D> {
    /// Splits the steps at the ends of the path, of the wait at p and of the contact phase
    /// (None: not reached).
    pub(super) fn split_at(&mut self, [path, dwell, contact]: [Option<usize>; 3]) {
        let total = self.rows.len();
        let end = |e: Option<usize>, last: usize| e.unwrap_or(total).clamp(last, total);
        let path_end = end(path, 0);
        let dwell_end = end(dwell, path_end);
        let contact_end = end(contact, dwell_end);
        self.phases = VerifyPhases {
            path: path_end,
            dwell: dwell_end - path_end,
            contact: contact_end - dwell_end,
            settle: total - contact_end,
        };
    }
}

/// Simulates the whole plan from the initial state: the move out of C (if the start is in
/// it) and the wait for rest there, the RRT path, then (with a candidate) the wait at p
/// (see [`wait_at_p`]) and the contact phase, then the settle at the goal. Any
/// robot-obstacle contact fails it; a part still moving after the wait outside C fails it
/// too, while one still moving at p goes on to the contact phase.
pub fn verify<const D: usize>(
    scene: &Scene<D>,
    path: &[Point<D>],
    c: Option<&Candidate<D>>,
    deadline: Deadline,
) -> mujoco::Result<Verified<D>> {
    verify_approach(scene, path, c, deadline, &Approach::rest())
}

/// [`verify`], reaching p by `approach`.
pub fn verify_approach<const D: usize>(
    scene: &Scene<D>,
    path: &[Point<D>],
    c: Option<&Candidate<D>>,
    deadline: Deadline,
    approach: &Approach,
) -> mujoco::Result<Verified<D>> {
    Ok(complete(
        scene,
        prefix_approach(scene, path, c, deadline, None, approach)?,
        c,
        deadline,
    ))
}

/// The first part of [`verify`]'s simulation: up to the end of the path, and with a
/// candidate the wait at p. [`complete`] goes on from it, bit for bit as one [`verify`], so
/// that it can run beside the candidate's rollout, before the rollout is known to pass.
pub struct Prefix<'m, const D: usize> {
    data: Data<'m>,
    sim: Suspended<D>,
    initial_qpos: Vec<f64>,
    /// How the simulation so far went (a stop ends the plan's simulation there).
    so_far: Result<(), Stop>,
    /// Steps at the end of the path and of the wait at p, if reached.
    ends: [Option<usize>; 2],
    /// The state at p, if it did not wait there.
    at_p: Option<AtP<D>>,
    /// [`Verified::path_curve`].
    path_curve: Option<Vec<Point<D>>>,
}

/// Runs [`verify`]'s simulation up to the contact phase; `cancel`, polled as the
/// simulation goes, stops it early (the prefix is then of no use).
pub fn prefix<'m, const D: usize>(
    scene: &'m Scene<D>,
    path: &[Point<D>],
    c: Option<&Candidate<D>>,
    deadline: Deadline,
    cancel: Option<&(dyn Fn() -> bool + Sync)>,
) -> mujoco::Result<Prefix<'m, D>> {
    prefix_approach(scene, path, c, deadline, cancel, &Approach::rest())
}

/// [`prefix`], reaching p by `approach`: with no wait at p, the state there is kept.
pub fn prefix_approach<'m, const D: usize>(
    scene: &'m Scene<D>,
    path: &[Point<D>],
    c: Option<&Candidate<D>>,
    deadline: Deadline,
    cancel: Option<&(dyn Fn() -> bool + Sync)>,
    approach: &Approach,
) -> mujoco::Result<Prefix<'m, D>> {
    let _span = tracing::info_span!("verify: path and wait at p").entered();
    let mut data = Data::new(&scene.model)?;
    let mut sim = Sim::start_recording(scene, &mut data, deadline)?;
    sim.cancel = cancel;
    let initial_qpos = sim.data.qpos().to_vec();
    let mut ends = [None; 2];
    let mut at_p = None;
    let mut path_curve = None;
    let so_far = to_path_end_by(scene, &mut sim, path, approach).and_then(|curve| {
        path_curve = curve;
        ends[0] = Some(sim.steps);
        match c {
            Some(c) if approach.wait_at_p => {
                wait_at_p(scene, &mut sim, c.p)?;
            }
            Some(_) => {
                at_p = Some(AtP {
                    state: sim.data.state(),
                    sim: sim.snapshot(),
                    path_end: sim.steps,
                    path_curve: path_curve.clone(),
                })
            }
            None => {}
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
        at_p,
        path_curve,
    })
}

/// The rest of [`verify`]'s simulation after its [`prefix`]: the contact phase of `c` (if
/// any) and the settle at the goal.
pub fn complete<const D: usize>(
    scene: &Scene<D>,
    prefix: Prefix<'_, D>,
    c: Option<&Candidate<D>>,
    deadline: Deadline,
) -> Verified<D> {
    complete_polling(scene, prefix, c, deadline, None)
}

/// A whole-plan simulation as far as it ran beside the candidate's rollout.
pub enum Started<'m, const D: usize> {
    /// Up to the contact phase ([`complete`] goes on).
    Prefix(Prefix<'m, D>),
    /// Whole.
    Whole(Verified<D>),
    /// The robust check's nominal simulation to p and its wait there
    /// ([`super::verify_robust`] goes on).
    RobustToP(RobustToP<'m, D>),
}

/// The robust check's nominal simulation up to p and its wait at p, as far as it ran
/// beside the candidate's rollout: the robust check goes on from it bit for bit.
pub struct RobustToP<'m, const D: usize> {
    pub(super) data: Data<'m>,
    pub(super) sim: Suspended<D>,
    pub(super) initial_qpos: Vec<f64>,
    /// How the way to p went.
    pub(super) to_p: Result<(), Stop>,
    /// Every step's controls on the way to p, for the members to replay.
    pub(super) way: Vec<Vec<f64>>,
    /// The control held at p (None: not reached).
    pub(super) hold: Option<Vec<f64>>,
    /// The wait at p: at rest in time, and its steps (None: not reached).
    pub(super) wait: Option<Result<(bool, usize), Stop>>,
}

/// [`complete`], stopped if `cancel` turns true on the way (None: the rest of the
/// simulation is then lost): run beside the rollout before it is known to pass.
pub fn complete_unless<const D: usize>(
    scene: &Scene<D>,
    prefix: Prefix<'_, D>,
    c: Option<&Candidate<D>>,
    deadline: Deadline,
    cancel: &(dyn Fn() -> bool + Sync),
) -> Option<Verified<D>> {
    let v = complete_polling(scene, prefix, c, deadline, Some(cancel));
    // A simulation that ended before the flag turned is whole all the same.
    (!(cancel() && matches!(v.outcome.status, Status::TimeLimit))).then_some(v)
}

fn complete_polling<const D: usize>(
    scene: &Scene<D>,
    prefix: Prefix<'_, D>,
    c: Option<&Candidate<D>>,
    deadline: Deadline,
    cancel: Option<&(dyn Fn() -> bool + Sync)>,
) -> Verified<D> {
    let Prefix {
        mut data,
        sim,
        initial_qpos,
        so_far,
        ends,
        at_p,
        path_curve,
    } = prefix;
    let _span = tracing::info_span!("verify: contact phase and settle").entered();
    let mut sim = Sim::resume(scene, &mut data, sim, deadline);
    sim.cancel = cancel;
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
    v.at_p = at_p;
    v.path_curve = path_curve;
    v
}

/// The wait at p: until at rest, and with direct actuation a part still swinging after
/// [`ActiveDamping::after_s`] damped by the carrier (an arm's joint limits are not the
/// damper's to keep); at `crrt_max_dwell` the plan goes on from the part's state as it is,
/// and the settle decides.
fn wait_at_p<const D: usize>(
    scene: &Scene<D>,
    sim: &mut Sim<'_, '_, D>,
    p: Point<D>,
) -> Result<(), Stop> {
    let damping = ActiveDamping::default();
    let damping = (!scene.actuation.is_arm()).then_some(&damping);
    sim.wait_at_pseudo_goal(p, scene.limits.max_dwell_s, &Rest::default(), damping)?;
    Ok(())
}

/// A finished whole-plan simulation: its outcome, rows and the part's final pose.
pub(super) fn into_verified<const D: usize>(
    scene: &Scene<D>,
    mut sim: Sim<'_, '_, D>,
    settled: Result<bool, Stop>,
    initial_qpos: Vec<f64>,
) -> Verified<D> {
    let outcome = sim.conclude(settled);
    let final_part = scene.part_segments(sim.data);
    let effort = sim.take_effort();
    // conclude() completed the last row: no poses are left to compute, so nothing can fail.
    let rows = sim.into_rows().unwrap_or_default();
    let phases = VerifyPhases {
        settle: rows.len(),
        ..VerifyPhases::default()
    };
    Verified {
        outcome,
        effort,
        rows,
        initial_qpos,
        final_part,
        phases,
        at_p: None,
        refined: None,
        retries: (0, 0),
        unpolished_tip: None,
        path_curve: None,
    }
}

/// The move out of C (and the wait there) if the start is in C, then the path.
pub(super) fn to_path_end<const D: usize>(
    scene: &Scene<D>,
    sim: &mut Sim<'_, '_, D>,
    path: &[Point<D>],
) -> Result<(), Stop> {
    to_path_end_by(scene, sim, path, &Approach::rest()).map(|_| ())
}

/// [`to_path_end`] as `approach` flies the path: each leg convolved with its shaper on
/// its own (so the command stays on the path; the move out of C is not shaped), or,
/// unshaped, its corners blended if it says so. Where it cut a corner, the curve
/// commanded (the move out of C first): [`Verified::path_curve`].
pub(super) fn to_path_end_by<const D: usize>(
    scene: &Scene<D>,
    sim: &mut Sim<'_, '_, D>,
    path: &[Point<D>],
    approach: &Approach,
) -> Result<Option<Vec<Point<D>>>, Stop> {
    let shaper = &approach.shaper;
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
    if shaper.is_none() && approach.blend {
        let law = scene.blended_law(path.to_vec())?;
        sim.follow(&law)?;
        if !law.cuts_corners() {
            return Ok(None);
        }
        let mut curve: Vec<Point<D>> = scene.escape.map(|_| scene.start).into_iter().collect();
        curve.extend(law.curve(crate::world::scene::blend::CHORDS));
        return Ok(Some(curve));
    }
    let law = law(path.to_vec())?;
    if shaper.is_none() {
        sim.follow(&law)?;
    } else {
        sim.follow(&law.shaped_per_leg(shaper.clone()))?;
    }
    Ok(None)
}
