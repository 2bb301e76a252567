//! One rollout of a pseudo-goal candidate: rest at p, the contact phase's motion through
//! the via points to g, the settle; the same run on a perturbed model (an ensemble
//! member), and the open-loop replay of a whole plan.
//!
//! Results never depend on the thread count: each candidate is simulated from scratch by a
//! deterministic MuJoCo.
use super::deadline::Deadline;
use super::decisive::Decisive;
use super::driver::{Row, Sim};
use super::outcome::{Outcome, RolloutPhases, Stop};
use crate::mujoco::{self, Data};
use crate::world::geometry::{de, ser, Point};
use crate::world::rest::Rest;
use crate::world::scene::Scene;
use crate::world::schedule::Schedule;

/// Rollout parameters.
#[derive(Debug, Clone, serde::Serialize)]
pub struct RolloutParams {
    /// When a state counts as at rest. The dwell and settle caps are the scene's
    /// (`crrt_max_dwell`, `crrt_max_settle`).
    pub rest: Rest,
    /// When a rollout's settle stops early, rejected (None: every settle runs until rest
    /// or the cap).
    pub decisive: Option<Decisive>,
}

impl Default for RolloutParams {
    fn default() -> Self {
        RolloutParams {
            rest: Rest::default(),
            decisive: Some(Decisive::default()),
        }
    }
}

/// A pseudo-goal candidate: rest at `p`, then move to `g` through the via points (none: a
/// straight line) at `speed_mps`.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Candidate<const D: usize = 2> {
    /// X_a(p).
    #[serde(serialize_with = "ser::point", deserialize_with = "de::point")]
    pub p: Point<D>,
    /// Via points of the contact phase, in order (at most two).
    #[serde(serialize_with = "ser::points", deserialize_with = "de::points")]
    pub via: Vec<Point<D>>,
    /// X_a(g) commanded at the end.
    #[serde(serialize_with = "ser::point", deserialize_with = "de::point")]
    pub g: Point<D>,
    /// Cruise speed of the p -> g motion, m/s.
    pub speed_mps: f64,
}
impl<const D: usize> Candidate<D> {
    /// The contact phase's time law: p, the via points, g, at the candidate's speed.
    pub fn contact_phase_law(&self, scene: &Scene<D>) -> mujoco::Result<Schedule<D>> {
        scene.law(self.polyline(), self.speed_mps, scene.limits.max_accel_mps2)
    }

    /// p, the via points, g.
    pub fn polyline(&self) -> Vec<Point<D>> {
        let mut v = vec![self.p];
        v.extend_from_slice(&self.via);
        v.push(self.g);
        v
    }
}

/// Rolls one candidate out: rest at p, move p -> g, settle, measure the tip; stops at
/// `deadline` if one is given.
pub fn rollout<const D: usize>(
    scene: &Scene<D>,
    data: &mut Data,
    c: &Candidate<D>,
    params: &RolloutParams,
    deadline: Deadline,
) -> Outcome<D> {
    rollout_cancellable(scene, data, c, params, deadline, Hooks::default())
}

/// What a rollout in a batch reports to the batch as it runs, and asks it.
#[derive(Clone, Copy, Default)]
pub(super) struct Hooks<'a> {
    /// True once the result would be dropped (past the batch's cut): the run then stops.
    pub(super) cancel: Option<&'a (dyn Fn() -> bool + Sync)>,
    /// Told the tip error when the contact phase's motion ends.
    pub(super) on_arrival: Option<&'a (dyn Fn(f64) + Sync)>,
}
/// [`rollout`], as a candidate of a batch, with its [`Hooks`].
pub(super) fn rollout_cancellable<const D: usize>(
    scene: &Scene<D>,
    data: &mut Data,
    c: &Candidate<D>,
    params: &RolloutParams,
    deadline: Deadline,
    hooks: Hooks<'_>,
) -> Outcome<D> {
    // The contact phase's law first, in this worker's own Data (an arm samples its joint
    // path there; Sim::start resets it): no allocation per rollout.
    let law = match scene.law_in(
        Some(&mut *data),
        c.polyline(),
        c.speed_mps,
        scene.limits.max_accel_mps2,
    ) {
        Ok(law) => law,
        Err(e) => return Outcome::stopped(e.into(), 0),
    };
    run_candidate(scene, data, c, &law, None, params, deadline, hooks)
}

/// Replays a candidate's rollout on another model (an ensemble member): the same wait at
/// p, `dwell_steps` long as the nominal rollout's was, so that a part settling slower than
/// nominal starts the motion still moving; then the same contact-phase law `law` and the
/// settle. The controls equal the nominal rollout's step for step: the servos' commands
/// (and an arm's IK, which runs on the commanded joint values) do not depend on the
/// part's physics.
pub fn rollout_member<const D: usize>(
    scene: &Scene<D>,
    data: &mut Data,
    c: &Candidate<D>,
    law: &Schedule<D>,
    dwell_steps: usize,
    params: &RolloutParams,
    deadline: Deadline,
) -> Outcome<D> {
    run_candidate(
        scene,
        data,
        c,
        law,
        Some(dwell_steps),
        params,
        deadline,
        Hooks::default(),
    )
}

#[allow(clippy::too_many_arguments)]
fn run_candidate<'a, const D: usize>(
    scene: &'a Scene<D>,
    data: &'a mut Data,
    c: &Candidate<D>,
    law: &Schedule<D>,
    dwell_steps: Option<usize>,
    params: &RolloutParams,
    deadline: Deadline,
    hooks: Hooks<'a>,
) -> Outcome<D> {
    let mut sim = match Sim::start(scene, data, c.p, deadline) {
        Ok(sim) => sim,
        Err(e) => return Outcome::stopped(e.into(), 0),
    };
    sim.cancel = hooks.cancel;
    let (mut dwell, mut arrival, mut settle_steps) = (0, f64::INFINITY, None);
    let (mut dwell_end, mut motion_end) = (None, None);
    let settled = (|| -> Result<bool, Stop> {
        match dwell_steps {
            Some(n) => sim.hold_for(c.p, n)?,
            None => {
                sim.hold_until_rest(c.p, scene.limits.max_dwell_s, &params.rest)?;
            }
        }
        dwell = sim.steps;
        dwell_end = Some(sim.steps);
        sim.watch_path(c.polyline());
        sim.follow(law)?;
        motion_end = Some(sim.steps);
        arrival = sim.tip_error_now()?;
        if let Some(f) = hooks.on_arrival {
            f(arrival);
        }
        let before = sim.steps;
        // A perturbed world may settle slower than the nominal one; it gets twice as long.
        let max_settle = match dwell_steps {
            Some(_) => MEMBER_SETTLE_FACTOR * scene.limits.max_settle_s,
            None => scene.limits.max_settle_s,
        };
        let r = match (dwell_steps, &params.decisive) {
            (None, Some(rule)) => sim.hold_until_decided(c.g, max_settle, &params.rest, rule),
            _ => sim.hold_until_rest(c.g, max_settle, &params.rest),
        };
        settle_steps = Some(sim.steps - before);
        r
    })();
    let mut o = sim.conclude(settled);
    let total = o.steps;
    let (d, m) = (dwell_end.unwrap_or(total), motion_end.unwrap_or(total));
    o.phases = RolloutPhases {
        dwell: d,
        contact: m - d,
        settle: total - m,
    };
    o.dwell_steps = dwell;
    o.arrival_tip_error_m = arrival;
    o.settle_s = settle_steps.map_or(f64::NAN, |n| n as f64 * scene.model.timestep_s());
    o
}

/// Replays a whole plan open loop on `data`'s model (a perturbed copy, say): from the
/// scene's initial state, each row's controls for one step, then the last controls held
/// until at rest (at most the scene's settle time). The first robot-obstacle contact
/// stops it.
pub fn replay<const D: usize>(
    scene: &Scene<D>,
    data: &mut Data,
    rows: &[Row<D>],
    deadline: Deadline,
) -> Outcome<D> {
    let mut sim = match Sim::start_replay(scene, data, deadline) {
        Ok(sim) => sim,
        Err(e) => return Outcome::stopped(e.into(), 0),
    };
    let settled = sim.replay_rows(rows).and_then(|_| {
        sim.settle(
            MEMBER_SETTLE_FACTOR * scene.limits.max_settle_s,
            &Rest::default(),
        )
    });
    sim.conclude(settled)
}

/// How much longer than `crrt_max_settle` a perturbed model may take to come to rest:
/// the robot holds X_a(g) as long as it takes; what counts is where the part stops.
pub const MEMBER_SETTLE_FACTOR: f64 = 2.0;
