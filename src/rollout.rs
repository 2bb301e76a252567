//! Simulating actuated motions in MuJoCo: one rollout of a pseudo-goal candidate, batches of
//! them in parallel (one `Data` per worker over the shared `Model`), and the recorder the
//! verifying simulation writes `trajectory.csv` from.
//!
//! Results never depend on the thread count: each candidate is simulated from scratch by a
//! deterministic MuJoCo, and results are stored by candidate index.
use crate::decisive::Decisive;
use crate::geometry::{dist, ser, Point};
use crate::mujoco::{self, Data};
use crate::rest::{Rest, RestWatch};
use crate::scene::{Scene, Touch};
use crate::schedule::Schedule;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;
use std::time::Instant;

/// Why a simulation stopped before its end.
#[derive(Debug, Clone)]
pub enum Stop {
    /// MuJoCo failed or the state diverged.
    Mujoco(mujoco::Error),
    /// The wall-clock deadline passed.
    TimeLimit,
    /// A robot geom touched an obstacle (rollouts stop at once).
    Touch(Touch),
    /// The part did not come to rest where it had to; why.
    NotAtRest(String),
}

impl From<mujoco::Error> for Stop {
    fn from(e: mujoco::Error) -> Stop {
        Stop::Mujoco(e)
    }
}

/// Steps between two looks at the clock.
const CLOCK_EVERY: usize = 32;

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
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Candidate<const D: usize = 2> {
    /// X_a(p).
    #[serde(serialize_with = "ser::point")]
    pub p: Point<D>,
    /// Via points of the contact phase, in order (at most two).
    #[serde(serialize_with = "ser::points")]
    pub via: Vec<Point<D>>,
    /// X_a(g) commanded at the end.
    #[serde(serialize_with = "ser::point")]
    pub g: Point<D>,
    /// Cruise speed of the p -> g motion, m/s.
    pub speed_mps: f64,
}

/// How a simulation ended.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// Came to rest at the end.
    Settled,
    /// Still moving when the settle time ran out (or with too little of it left to come to
    /// rest).
    StillMoving,
    /// The settle stopped early: the tip had come to a stop far from the goal (see
    /// [`crate::decisive`]); where.
    StoppedAway(String),
    /// Diverged (NaN or MuJoCo's bad-qacc warnings); the reason.
    Unstable(String),
    /// MuJoCo raised an error; its message.
    Failed(String),
    /// Cut short by the time limit.
    TimeLimit,
    /// A robot geom touched an obstacle; which, how hard, when.
    RobotContact(String),
    /// The part did not come to rest where the plan waits for it; why.
    NotAtRest(String),
}

/// The result of one rollout.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Outcome<const D: usize = 2> {
    /// Final tip.
    #[serde(serialize_with = "ser::point")]
    pub tip: Point<D>,
    /// Final X_a.
    #[serde(serialize_with = "ser::point")]
    pub base: Point<D>,
    /// Distance of the tip from the goal tip, m.
    pub tip_error_m: f64,
    /// Distance of X_a from X_a(g), m.
    pub base_error_m: f64,
    /// How it ended.
    pub status: Status,
    /// MuJoCo steps taken.
    pub steps: usize,
    /// The largest normal force between a robot geom and an obstacle, N (0: none touched).
    pub robot_contact_n: f64,
    /// Tip error when the commanded motion ended, m: the top of the funnel (NaN where
    /// there is no such moment, infinite if the run stopped before it).
    pub arrival_tip_error_m: f64,
    /// Time from the end of the commanded motion until at rest, s (NaN: not measured).
    pub settle_s: f64,
    /// Steps of the wait for rest at p before the motion (0 if none).
    pub dwell_steps: usize,
    /// Steps spent waiting at p, moving, and settling (a run stopped early counts its
    /// steps in the phase it stopped in; whole-plan runs count everything as settle).
    pub phase_steps: [usize; 3],
}

impl<const D: usize> Outcome<D> {
    /// A run that stopped early: no final state to measure.
    pub fn stopped(stop: Stop, steps: usize) -> Outcome<D> {
        Outcome {
            tip: [f64::NAN; D],
            base: [f64::NAN; D],
            tip_error_m: f64::INFINITY,
            base_error_m: f64::INFINITY,
            robot_contact_n: match &stop {
                Stop::Touch(t) => t.force_n,
                _ => 0.0,
            },
            status: failed_status(stop),
            steps,
            arrival_tip_error_m: f64::INFINITY,
            settle_s: f64::NAN,
            dwell_steps: 0,
            phase_steps: [0, 0, steps],
        }
    }

    /// A rollout's risk in [0, 2]: how close to the tolerance its tip was at arrival or at
    /// the end, plus how much of the longest settle it needed to come to rest. Lower is
    /// more robust: the part is already in the funnel when the motion ends.
    pub fn risk(&self, tolerance_m: f64, max_settle_s: f64) -> f64 {
        let worst = self.arrival_tip_error_m.max(self.tip_error_m);
        (worst / tolerance_m).min(1.0) + (self.settle_s / max_settle_s).clamp(0.0, 1.0)
    }

    /// Tip and base both within `tolerance_m`, at rest, and stable.
    pub fn within(&self, tip_tolerance_m: f64, base_tolerance_m: f64) -> bool {
        self.status == Status::Settled
            && self.tip_error_m <= tip_tolerance_m
            && self.base_error_m <= base_tolerance_m
    }
}

/// One row of the verifying simulation: the controls applied before a step, and the
/// state after it.
#[derive(Debug, Clone, PartialEq)]
pub struct Row<const D: usize = 2> {
    /// Simulated time after the step, s.
    pub t: f64,
    /// ctrl applied for this step (one value per actuator).
    pub ctrl: Vec<f64>,
    /// Tip of the state after the step (poses recomputed by mj_kinematics).
    pub tip: Point<D>,
    /// X_a of the state after the step.
    pub base: Point<D>,
}

/// Steps a Data through motion phases, optionally recording every step.
pub struct Sim<'a, 'm, const D: usize> {
    scene: &'a Scene<D>,
    /// The simulated state.
    pub data: &'a mut Data<'m>,
    record: Option<Vec<Row<D>>>,
    deadline: Option<Instant>,
    /// True once this run's result would be dropped (a candidate past its batch's cut, a
    /// speculative run no longer needed): the run then stops.
    pub cancel: Option<&'a (dyn Fn() -> bool + Sync)>,
    /// Steps taken.
    pub steps: usize,
    /// Stop at the first robot-obstacle contact (rollouts) or keep going and report the
    /// strongest (the whole-plan simulation).
    stop_on_touch: bool,
    /// The strongest robot-obstacle contact so far.
    pub worst_touch: Option<Touch>,
    /// Why the settle stopped before rest, if the decisive rule stopped it.
    decided: Option<String>,
    /// The last recorded row still needs its state's poses (see [`Sim::step`]).
    pending: bool,
}

impl<'a, 'm, const D: usize> Sim<'a, 'm, D> {
    /// Places the scene at rest with X_a at `at` (the part in its rest posture) and starts
    /// simulating it, stopping at the first robot-obstacle contact.
    pub fn start(
        scene: &'a Scene<D>,
        data: &'a mut Data<'m>,
        at: Point<D>,
        deadline: Option<Instant>,
    ) -> mujoco::Result<Self> {
        scene.actuation.place(data, at)?;
        Ok(Sim::new(scene, data, deadline, None, true))
    }

    fn new(
        scene: &'a Scene<D>,
        data: &'a mut Data<'m>,
        deadline: Option<Instant>,
        record: Option<Vec<Row<D>>>,
        stop_on_touch: bool,
    ) -> Self {
        Sim {
            scene,
            data,
            record,
            deadline,
            cancel: None,
            steps: 0,
            stop_on_touch,
            worst_touch: None,
            decided: None,
            pending: false,
        }
    }

    /// Records every step from now on (as the whole-plan simulation does).
    pub fn recorded(mut self) -> Self {
        self.record = Some(Vec::new());
        self
    }

    /// Starts from the scene's initial state, recording every step and running through
    /// robot-obstacle contacts (to report the strongest): the whole-plan simulation.
    pub fn start_recording(
        scene: &'a Scene<D>,
        data: &'a mut Data<'m>,
        deadline: Option<Instant>,
    ) -> mujoco::Result<Self> {
        scene.start_initial(data)?;
        Ok(Sim::new(scene, data, deadline, Some(Vec::new()), false))
    }

    fn step(&mut self) -> Result<(), Stop> {
        if self.steps.is_multiple_of(CLOCK_EVERY) {
            if self.deadline.is_some_and(|d| Instant::now() >= d) {
                return Err(Stop::TimeLimit);
            }
            // Never reported: a cancelled candidate's result is dropped with the cut.
            if self.cancel.is_some_and(|cancelled| cancelled()) {
                return Err(Stop::TimeLimit);
            }
        }
        if let Err(e) = self.data.step() {
            // A step that ran but warned (Degraded) left the pending row's poses; after a
            // trapped error or an instability MuJoCo reset the state, and the row gets the
            // reset state's (the run has failed either way).
            self.complete_row();
            return Err(e.into());
        }
        self.steps += 1;
        if let Some(t) = self.scene.contacts.touch(self.data) {
            if self.worst_touch.is_none_or(|w| t.force_n > w.force_n) {
                self.worst_touch = Some(t);
            }
            if self.stop_on_touch {
                return Err(Stop::Touch(t));
            }
        }
        if self.record.is_some() {
            // After mj_step the poses belong to the state before this step's integration:
            // the state the previous row ended in. They complete that row, so recording
            // costs no kinematics pass of its own.
            self.complete_row();
            let row = Row {
                t: self.data.time_s(),
                ctrl: self.data.ctrl().to_vec(),
                tip: [f64::NAN; D],
                // Direct actuation measures from qpos, already this state's; an arm's site
                // is filled in with the tip.
                base: self.scene.actuation.measure(self.data),
            };
            if let Some(rows) = &mut self.record {
                rows.push(row);
            }
            self.pending = true;
        }
        Ok(())
    }

    /// Fills the pending row from the poses in `data`, which must be its state's: the tip,
    /// an arm's X_a, and robot geoms MuJoCo does not collide, checked against the solids.
    fn complete_row(&mut self) {
        let Some(row) = self.record.as_mut().and_then(|r| r.last_mut()) else {
            return;
        };
        if !std::mem::take(&mut self.pending) {
            return;
        }
        row.tip = self.scene.tip(self.data);
        if self.scene.actuation.is_arm() {
            row.base = self.scene.actuation.measure(self.data);
        }
        if let Some(mut t) = self.scene.contacts.unseen_touch(self.data) {
            t.t = row.t;
            if self.worst_touch.is_none() {
                self.worst_touch = Some(t);
            }
        }
    }

    /// Computes the current state's own poses and completes the last row with them.
    fn pose_now(&mut self) -> mujoco::Result<()> {
        self.data.poses()?;
        self.complete_row();
        Ok(())
    }

    /// Commands the schedule's target at every step until it ends.
    pub fn follow(&mut self, schedule: &Schedule<D>) -> Result<(), Stop> {
        let dt = self.scene.model.timestep_s();
        let n = (schedule.duration_s() / dt).ceil() as usize;
        for k in 0..n {
            let target = schedule.at(k as f64 * dt);
            self.scene.actuation.command(self.data, target)?;
            self.step()?;
        }
        Ok(())
    }

    /// Holds `target` until everything is at rest (see [`Rest`]), at most `max_s`.
    /// Returns true if it came to rest.
    pub fn hold_until_rest(
        &mut self,
        target: Point<D>,
        max_s: f64,
        rest: &Rest,
    ) -> Result<bool, Stop> {
        self.scene.actuation.command(self.data, target)?;
        self.settle(max_s, rest)
    }

    /// Steps with the controls as they are until at rest, at most `max_s`; true if it
    /// came to rest.
    pub fn settle(&mut self, max_s: f64, rest: &Rest) -> Result<bool, Stop> {
        self.settle_unless_decided(max_s, rest, None)
    }

    /// Like [`Sim::hold_until_rest`], but stops as soon as the candidate can no longer pass
    /// (see [`crate::decisive`]); the outcome then says why.
    pub fn hold_until_decided(
        &mut self,
        target: Point<D>,
        max_s: f64,
        rest: &Rest,
        rule: &Decisive,
    ) -> Result<bool, Stop> {
        self.scene.actuation.command(self.data, target)?;
        self.settle_unless_decided(max_s, rest, Some(rule))
    }

    /// [`Sim::settle`]; with a rule, it also stops (false) once rest is out of reach before
    /// `max_s` or the rule finds the tip stopped far from the goal.
    fn settle_unless_decided(
        &mut self,
        max_s: f64,
        rest: &Rest,
        rule: Option<&Decisive>,
    ) -> Result<bool, Stop> {
        let dt = self.scene.model.timestep_s();
        let max = (max_s / dt).ceil() as usize;
        let mut watch = rest.watch(dt);
        let tol = self.scene.tolerance_m;
        let mut away = rule.map(|r| (r, r.watch(dt, tol)));
        for k in 1..=max {
            self.step()?;
            if watch.update(self.data.qvel()) {
                return Ok(true);
            }
            let Some((rule, away)) = &mut away else {
                continue;
            };
            if watch.steps_to_rest() > max - k {
                return Ok(false);
            }
            if away.due(k) {
                self.data.poses()?;
                let tip = self.scene.tip(self.data);
                let error = dist(tip, self.scene.goal_tip);
                if away.update(&tip, error) {
                    self.decided = Some(format!(
                        "the tip came to a stop {error:.3} m from the goal tip, more than {} x the tolerance of {tol} m",
                        rule.far_tolerances
                    ));
                    return Ok(false);
                }
            }
        }
        Ok(false)
    }

    /// Holds `target` for exactly `steps` steps.
    pub fn hold_for(&mut self, target: Point<D>, steps: usize) -> Result<(), Stop> {
        self.scene.actuation.command(self.data, target)?;
        self.hold_steps(steps)
    }

    /// Like [`Sim::hold_until_rest`], but not coming to rest is a stop: the plan cannot go
    /// on from a state its rollout never saw. `place` names the point for the message.
    pub fn wait_for_rest(
        &mut self,
        target: Point<D>,
        max_s: f64,
        rest: &Rest,
        place: &str,
    ) -> Result<(), Stop> {
        if self.hold_until_rest(target, max_s, rest)? {
            Ok(())
        } else {
            Err(self.not_at_rest(max_s, place))
        }
    }

    /// The stop of a part still moving after the longest wait, `max_s`, at `place`.
    pub fn not_at_rest(&self, max_s: f64, place: &str) -> Stop {
        Stop::NotAtRest(format!(
            "the part was still moving ({:.3} rad/s or m/s) after waiting the longest dwell of {max_s} s at {place}; raise crrt_max_dwell or --max-dwell",
            RestWatch::fastest(self.data.qvel())
        ))
    }

    /// Starts from the scene's initial state to replay a plan's controls open loop,
    /// stopping at the first robot-obstacle contact (see [`replay`]).
    pub fn start_replay(
        scene: &'a Scene<D>,
        data: &'a mut Data<'m>,
        deadline: Option<Instant>,
    ) -> mujoco::Result<Self> {
        scene.start_initial(data)?;
        Ok(Sim::new(scene, data, deadline, None, true))
    }

    /// Sets the controls that drive X_a towards `target` (they stay until changed).
    pub fn command(&mut self, target: Point<D>) -> mujoco::Result<()> {
        self.scene.actuation.command(self.data, target)
    }

    /// One step per row with that row's controls.
    pub fn replay_rows(&mut self, rows: &[Row<D>]) -> Result<(), Stop> {
        for r in rows {
            self.data.ctrl_mut().copy_from_slice(&r.ctrl);
            self.step()?;
        }
        Ok(())
    }

    /// `steps` steps with the controls as they are.
    pub fn hold_steps(&mut self, steps: usize) -> Result<(), Stop> {
        for _ in 0..steps {
            self.step()?;
        }
        Ok(())
    }

    /// Stops simulating, keeping what [`Sim::resume`] needs to go on exactly where this
    /// left off (the state itself stays in the `Data`).
    pub fn suspend(self) -> Suspended<D> {
        Suspended {
            pending: self.pending,
            record: self.record,
            steps: self.steps,
            stop_on_touch: self.stop_on_touch,
            worst_touch: self.worst_touch,
        }
    }

    /// Goes on with a suspended simulation on its `Data`, bit for bit as if it had never
    /// stopped.
    pub fn resume(
        scene: &'a Scene<D>,
        data: &'a mut Data<'m>,
        s: Suspended<D>,
        deadline: Option<Instant>,
    ) -> Self {
        let mut sim = Sim::new(scene, data, deadline, s.record, s.stop_on_touch);
        // The next step's poses complete the last row, as if the run had never stopped.
        sim.pending = s.pending;
        sim.steps = s.steps;
        sim.worst_touch = s.worst_touch;
        sim
    }

    /// The rows recorded so far (empty if not recording); computes the current state's
    /// poses to complete the last one.
    pub fn rows(&mut self) -> mujoco::Result<&[Row<D>]> {
        if self.pending {
            self.pose_now()?;
        }
        Ok(self.record.as_deref().unwrap_or_default())
    }

    /// The recorded rows (empty if not recording); see [`Sim::rows`].
    pub fn into_rows(mut self) -> mujoco::Result<Vec<Row<D>>> {
        self.rows()?;
        Ok(self.record.unwrap_or_default())
    }

    /// The outcome of a run that ended with `settled` (came to rest or not) or stopped.
    pub fn finish(&mut self, settled: Result<bool, Stop>) -> Outcome<D> {
        // The final state's own poses (after mj_step they lag one step), which also complete
        // the last row, whether the run settled or stopped.
        let posed = self.pose_now();
        let settled = settled.and_then(|s| posed.map(|_| s).map_err(Stop::from));
        let mut o = match settled {
            Ok(true) => self.outcome(Status::Settled),
            Ok(false) => match self.decided.take() {
                Some(why) => self.outcome(Status::StoppedAway(why)),
                None => self.outcome(Status::StillMoving),
            },
            Err(stop) => Outcome::stopped(stop, self.steps),
        };
        if let Some(t) = self.worst_touch {
            o.robot_contact_n = o.robot_contact_n.max(t.force_n);
            if !matches!(o.status, Status::RobotContact(_)) {
                o.status = Status::RobotContact(self.scene.describe_touch(&t));
            }
        }
        o
    }

    /// The outcome of the state now against the scene's goal.
    fn outcome(&self, status: Status) -> Outcome<D> {
        let tip = self.scene.tip(self.data);
        let base = self.scene.actuation.measure(self.data);
        Outcome {
            tip,
            base,
            tip_error_m: dist(tip, self.scene.goal_tip),
            base_error_m: dist(base, self.scene.goal_base),
            status,
            steps: self.steps,
            robot_contact_n: 0.0,
            arrival_tip_error_m: f64::NAN,
            settle_s: f64::NAN,
            dwell_steps: 0,
            phase_steps: [0, 0, self.steps],
        }
    }

    /// The tip's distance from the goal tip now (poses recomputed first).
    pub fn tip_error_now(&mut self) -> Result<f64, Stop> {
        self.data.poses()?;
        Ok(dist(self.scene.tip(self.data), self.scene.goal_tip))
    }
}

/// A [`Sim`] between [`Sim::suspend`] and [`Sim::resume`].
#[derive(Debug)]
pub struct Suspended<const D: usize> {
    record: Option<Vec<Row<D>>>,
    pending: bool,
    steps: usize,
    stop_on_touch: bool,
    worst_touch: Option<Touch>,
}

/// Maps a simulation error to a final status.
pub fn failed_status(e: Stop) -> Status {
    match e {
        Stop::Mujoco(e @ mujoco::Error::Unstable { .. }) => Status::Unstable(e.to_string()),
        Stop::Mujoco(other) => Status::Failed(other.to_string()),
        Stop::TimeLimit => Status::TimeLimit,
        // Rollouts only say that a robot geom touched; the whole-plan simulation names it.
        Stop::Touch(t) => Status::RobotContact(format!(
            "a robot geom touched an obstacle with {:.1} N",
            t.force_n
        )),
        Stop::NotAtRest(why) => Status::NotAtRest(why),
    }
}

/// The contact phase of a candidate: p, its via points, g.
pub fn transfer<const D: usize>(scene: &Scene<D>, c: &Candidate<D>) -> mujoco::Result<Schedule<D>> {
    scene.law(c.polyline(), c.speed_mps, scene.max_accel_mps2)
}

impl<const D: usize> Candidate<D> {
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
    deadline: Option<Instant>,
) -> Outcome<D> {
    rollout_cancellable(scene, data, c, params, deadline, Hooks::default())
}

/// What a rollout in a batch reports to the batch as it runs, and asks it.
#[derive(Clone, Copy, Default)]
struct Hooks<'a> {
    /// True once the result would be dropped (past the batch's cut): the run then stops.
    cancel: Option<&'a (dyn Fn() -> bool + Sync)>,
    /// Told the tip error when the contact phase's motion ends.
    on_arrival: Option<&'a (dyn Fn(f64) + Sync)>,
}

/// [`rollout`], as a candidate of a batch, with its [`Hooks`].
fn rollout_cancellable<const D: usize>(
    scene: &Scene<D>,
    data: &mut Data,
    c: &Candidate<D>,
    params: &RolloutParams,
    deadline: Option<Instant>,
    hooks: Hooks<'_>,
) -> Outcome<D> {
    // The contact phase's law first, in this worker's own Data (an arm samples its joint
    // path there; Sim::start resets it): no allocation per rollout.
    let law = match scene.law_in(
        Some(&mut *data),
        c.polyline(),
        c.speed_mps,
        scene.max_accel_mps2,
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
    deadline: Option<Instant>,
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
    deadline: Option<Instant>,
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
                sim.hold_until_rest(c.p, scene.max_dwell_s, &params.rest)?;
            }
        }
        dwell = sim.steps;
        dwell_end = Some(sim.steps);
        sim.follow(law)?;
        motion_end = Some(sim.steps);
        arrival = sim.tip_error_now()?;
        if let Some(f) = hooks.on_arrival {
            f(arrival);
        }
        let before = sim.steps;
        // A perturbed world may settle slower than the nominal one; it gets twice as long.
        let max_settle = match dwell_steps {
            Some(_) => MEMBER_SETTLE_FACTOR * scene.max_settle_s,
            None => scene.max_settle_s,
        };
        let r = match (dwell_steps, &params.decisive) {
            (None, Some(rule)) => sim.hold_until_decided(c.g, max_settle, &params.rest, rule),
            _ => sim.hold_until_rest(c.g, max_settle, &params.rest),
        };
        settle_steps = Some(sim.steps - before);
        r
    })();
    let mut o = sim.finish(settled);
    let total = o.steps;
    let (d, m) = (dwell_end.unwrap_or(total), motion_end.unwrap_or(total));
    o.phase_steps = [d, m - d, total - m];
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
    deadline: Option<Instant>,
) -> Outcome<D> {
    let mut sim = match Sim::start_replay(scene, data, deadline) {
        Ok(sim) => sim,
        Err(e) => return Outcome::stopped(e.into(), 0),
    };
    let settled = sim
        .replay_rows(rows)
        .and_then(|_| sim.settle(MEMBER_SETTLE_FACTOR * scene.max_settle_s, &Rest::default()));
    sim.finish(settled)
}

/// How much longer than `crrt_max_settle` a perturbed model may take to come to rest:
/// the robot holds X_a(g) as long as it takes; what counts is where the part stops.
pub const MEMBER_SETTLE_FACTOR: f64 = 2.0;

/// A candidate whose tip arrives more than this many tolerances from the goal is unlikely to
/// pass, so work beside it that is of use only if it passes stops. It decides nothing:
/// the candidate's outcome is still its whole rollout's. Over the first batches of 20
/// seeds, 9 of 78 accepted pendulum rollouts and 2 of 31 UR5 ones arrived farther than
/// this; 82 of 82 and 126 of 129 rejected ones did.
pub const HOPELESS_ARRIVAL: f64 = 2.0;

/// Rolls out every candidate over `threads` workers, each with its own `Data` (stopping
/// each at `deadline`, if given). The result has one outcome per candidate, in candidate
/// order.
pub fn rollout_batch<const D: usize>(
    scene: &Scene<D>,
    candidates: &[Candidate<D>],
    params: &RolloutParams,
    threads: usize,
    deadline: Option<Instant>,
) -> mujoco::Result<Vec<Outcome<D>>> {
    let out = rollout_batch_until(scene, candidates, params, threads, deadline, &|_| false)?;
    Ok(out
        .into_iter()
        .map(|o| o.expect("nothing is accepted, so nothing is cut"))
        .collect())
}

/// Like [`rollout_batch`], but stops the batch at its first accepted candidate: once
/// candidate i is accepted and every lower index has finished, higher indices are not
/// started, and any that ran are dropped. The result is `Some` for exactly the indices up
/// to that first accepted one (all of them if none is accepted), whatever the thread count:
/// workers take candidates in index order and the cut is decided on the finished prefix.
pub fn rollout_batch_until<const D: usize>(
    scene: &Scene<D>,
    candidates: &[Candidate<D>],
    params: &RolloutParams,
    threads: usize,
    deadline: Option<Instant>,
    accept: &(dyn Fn(&Outcome<D>) -> bool + Sync),
) -> mujoco::Result<Vec<Option<Outcome<D>>>> {
    let none: Option<&Beside<'_, ()>> = None;
    let (out, _) =
        rollout_batch_beside(scene, candidates, params, threads, deadline, accept, none)?;
    Ok(out)
}

/// Work run beside a batch's first rollout, given the flag that says it is no longer of use.
pub type Beside<'a, B> = dyn Fn(&(dyn Fn() -> bool + Sync)) -> B + Sync + 'a;

/// [`rollout_batch_until`], with `beside` run next to candidate 0's rollout (on another
/// worker, if there is one): work that is of use only if candidate 0 is accepted, such as
/// the start of its whole-plan simulation. `beside` gets a flag to poll, which turns true
/// once candidate 0 is rejected or looks hopeless (see [`HOPELESS_ARRIVAL`]); its result is
/// returned if it ran. The outcomes are the same as [`rollout_batch_until`]'s at any
/// thread count.
pub fn rollout_batch_beside<const D: usize, B: Send>(
    scene: &Scene<D>,
    candidates: &[Candidate<D>],
    params: &RolloutParams,
    threads: usize,
    deadline: Option<Instant>,
    accept: &(dyn Fn(&Outcome<D>) -> bool + Sync),
    beside: Option<&Beside<'_, B>>,
) -> mujoco::Result<(Vec<Option<Outcome<D>>>, Option<B>)> {
    enum Job<const D: usize, B> {
        Rollout(Option<Outcome<D>>),
        Beside(B),
    }
    let n = candidates.len();
    // Jobs: candidate 0, then `beside` (if any), then candidates 1.. .
    let extra = usize::from(beside.is_some() && n > 0);
    let candidate = |job: usize| if job == 0 { 0 } else { job - extra };
    let give_up_beside = AtomicBool::new(false);
    let made = Mutex::new(None);
    let out = crate::pool::map_until_with(
        n + extra,
        threads,
        // Each worker makes its Data on its first rollout and reuses it.
        || None,
        |data: &mut Option<Data>, job, cut| {
            if job == 1 && extra == 1 {
                let beside = beside.expect("a job for it");
                let cancelled = || give_up_beside.load(Ordering::SeqCst) || cut.passed();
                return Job::Beside(beside(&cancelled));
            }
            if data.is_none() {
                match Data::new(&scene.model) {
                    Ok(d) => *data = Some(d),
                    Err(e) => {
                        *made.lock().unwrap_or_else(|e| e.into_inner()) = Some(e);
                        return Job::Rollout(None);
                    }
                }
            }
            let data = data.as_mut().expect("made above");
            let passed = || cut.passed();
            let give_up = |arrival: f64| {
                if arrival > HOPELESS_ARRIVAL * scene.tolerance_m {
                    give_up_beside.store(true, Ordering::SeqCst);
                }
            };
            let hooks = Hooks {
                cancel: Some(&passed),
                on_arrival: (job == 0 && extra == 1).then_some(&give_up),
            };
            let c = &candidates[candidate(job)];
            let o = rollout_cancellable(scene, data, c, params, deadline, hooks);
            if job == 0 && !accept(&o) {
                give_up_beside.store(true, Ordering::SeqCst);
            }
            Job::Rollout(Some(o))
        },
        |prefix: &[Job<D, B>]| match prefix.last() {
            // Candidate 0 accepted stops the batch once `beside` is done too.
            Some(Job::Rollout(Some(o))) => accept(o) && (prefix.len() > 1 || extra == 0),
            Some(Job::Beside(_)) => matches!(&prefix[0], Job::Rollout(Some(o)) if accept(o)),
            // A worker without a Data stops the batch; the error is returned below.
            Some(Job::Rollout(None)) | None => true,
        },
    );
    if let Some(e) = made.into_inner().unwrap_or_else(|e| e.into_inner()) {
        return Err(e);
    }
    let (mut outcomes, mut side) = (Vec::with_capacity(n), None);
    for job in out {
        match job {
            Some(Job::Rollout(o)) => outcomes.push(o),
            Some(Job::Beside(b)) => side = Some(b),
            None => outcomes.push(None),
        }
    }
    // A cut beside job leaves one slot too many.
    outcomes.truncate(n);
    Ok((outcomes, side))
}
