//! The simulator driver: [`Sim`] steps one `Data` through the phases of a motion (follow
//! a time law, hold until at rest, settle), optionally recording every step as a [`Row`]
//! (the verifying simulation writes `trajectory.csv` from them), and can be suspended and
//! resumed across threads ([`Suspended`]).
use super::deadline::Deadline;
use super::decisive::Decisive;
use super::effort::Effort;
use super::outcome::{Outcome, RolloutPhases, Status, Stop};
use super::tape::Tape;
use crate::mujoco::{self, Data};
use crate::world::damping::{ActiveDamping, SwingDamper};
use crate::world::geometry::{de, dist, dist_point_polyline, ser, Point};
use crate::world::rest::{Rest, RestWatch};
use crate::world::scene::{Scene, Touch};
use crate::world::schedule::Schedule;

/// Steps between two looks at the clock.
const CLOCK_EVERY: usize = 32;
/// One row of the verifying simulation: the controls applied before a step, and the
/// state after it.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Row<const D: usize = 2> {
    /// Simulated time after the step, s.
    pub t: f64,
    /// ctrl applied for this step (one value per actuator).
    pub ctrl: Vec<f64>,
    /// Tip of the state after the step (poses recomputed by mj_kinematics).
    #[serde(serialize_with = "ser::point", deserialize_with = "de::point")]
    pub tip: Point<D>,
    /// X_a of the state after the step.
    #[serde(serialize_with = "ser::point", deserialize_with = "de::point")]
    pub base: Point<D>,
}

/// Steps a Data through motion phases, optionally recording every step.
pub struct Sim<'a, 'm, const D: usize> {
    scene: &'a Scene<D>,
    /// The simulated state.
    pub data: &'a mut Data<'m>,
    record: Option<Vec<Row<D>>>,
    /// The actuators' effort, measured while recording.
    effort: Option<Effort>,
    deadline: Deadline,
    /// True once this run's result would be dropped (a candidate past its batch's cut, a
    /// speculative run no longer needed): the run then stops.
    pub cancel: Option<&'a (dyn Fn() -> bool + Sync)>,
    /// Where every step's controls go as it is taken, for a replay running behind.
    pub tape: Option<&'a Tape>,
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
    /// The commanded polyline X_a is watched against ([`Sim::watch_path`]).
    path: Option<Vec<Point<D>>>,
    /// The farthest X_a has been from `path`, m.
    off_path_m: f64,
}

impl<'a, 'm, const D: usize> Sim<'a, 'm, D> {
    /// Places the scene at rest with X_a at `at` (the part in its rest posture) and starts
    /// simulating it, stopping at the first robot-obstacle contact.
    pub fn start(
        scene: &'a Scene<D>,
        data: &'a mut Data<'m>,
        at: Point<D>,
        deadline: Deadline,
    ) -> mujoco::Result<Self> {
        scene.actuation.place(data, at)?;
        Ok(Sim::new(scene, data, deadline, None, true))
    }

    /// Goes on simulating `data` from the state it holds (restored with
    /// [`Data::set_state`], say), stopping at the first robot-obstacle contact: the knot
    /// planners' rollouts from a state they reached.
    pub fn go_on(scene: &'a Scene<D>, data: &'a mut Data<'m>, deadline: Deadline) -> Self {
        Sim::new(scene, data, deadline, None, true)
    }

    fn new(
        scene: &'a Scene<D>,
        data: &'a mut Data<'m>,
        deadline: Deadline,
        record: Option<Vec<Row<D>>>,
        stop_on_touch: bool,
    ) -> Self {
        Sim {
            scene,
            data,
            effort: record.as_ref().map(|_| Effort::new(&scene.model)),
            record,
            deadline,
            cancel: None,
            tape: None,
            steps: 0,
            stop_on_touch,
            worst_touch: None,
            decided: None,
            pending: false,
            path: None,
            off_path_m: 0.0,
        }
    }

    /// From now on, measures how far X_a strays from the polyline `path` (reported in
    /// the outcome's `off_path_m`): a rollout's screen for a part struck into place.
    pub fn watch_path(&mut self, path: Vec<Point<D>>) {
        self.path = Some(path);
    }

    /// Records every step from now on (as the whole-plan simulation does).
    pub fn recorded(mut self) -> Self {
        self.record = Some(Vec::new());
        self.effort = Some(Effort::new(&self.scene.model));
        self
    }

    /// Starts from the scene's initial state, recording every step and running through
    /// robot-obstacle contacts (to report the strongest): the whole-plan simulation.
    pub fn start_recording(
        scene: &'a Scene<D>,
        data: &'a mut Data<'m>,
        deadline: Deadline,
    ) -> mujoco::Result<Self> {
        scene.start_initial(data)?;
        Ok(Sim::new(scene, data, deadline, Some(Vec::new()), false))
    }

    fn step(&mut self) -> Result<(), Stop> {
        if self.steps.is_multiple_of(CLOCK_EVERY) {
            if self.deadline.passed() {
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
        if let Some(path) = &self.path {
            let x: Point<D> = self.scene.actuation.measure(self.data);
            self.off_path_m = self.off_path_m.max(dist_point_polyline(x, path));
        }
        if let Some(t) = self.tape {
            t.push(self.data.ctrl());
        }
        if let Some(e) = &mut self.effort {
            e.update(self.data);
            e.update_part_force(
                self.scene.contacts.part_force_n(self.data),
                self.data.time_s(),
            );
        }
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

    /// Commands `leg.at(j·dt − t0)` at each step j of `steps`: one leg of a longer path
    /// whose [`Sim::follow`] started at step 0 and reached this leg at time `t0`, sampled
    /// exactly as that follow samples it, so a path simulated leg by leg (from saved
    /// states) steps as the whole path does.
    pub fn follow_leg(
        &mut self,
        leg: &Schedule<D>,
        t0: f64,
        steps: std::ops::Range<usize>,
    ) -> Result<(), Stop> {
        let dt = self.scene.model.timestep_s();
        for j in steps {
            let target = leg.at(j as f64 * dt - t0);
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
    /// (see [`crate::sim::decisive`]); the outcome then says why.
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

    /// The wait at a pseudo goal before the contact phase: holds `target` until at rest, at
    /// most `max_s`. With `damping`, a part still moving after its `after_s` is damped
    /// actively for the rest of the wait ([`Sim::damp_until_rest`]). Not coming to rest is
    /// no stop: rest at p is the wait's goal, not the plan's precondition, and the
    /// simulation that follows decides. Returns whether it came to rest.
    pub fn wait_at_pseudo_goal(
        &mut self,
        target: Point<D>,
        max_s: f64,
        rest: &Rest,
        damping: Option<&ActiveDamping>,
    ) -> Result<bool, Stop> {
        let Some(rule) = damping.filter(|r| r.after_s < max_s) else {
            return self.hold_until_rest(target, max_s, rest);
        };
        if self.hold_until_rest(target, rule.after_s, rest)? {
            return Ok(true);
        }
        self.damp_until_rest(target, max_s - rule.after_s, rest, rule)
    }

    /// Moves X_a about `target` against the part's swing ([`SwingDamper`], the tip's
    /// velocity relative to X_a, within the scene's speed and acceleration limits, never
    /// into C) until at rest, at most `max_s`, then brings X_a back to `target` and still
    /// (the contact phase starts there). True if it came to rest.
    pub fn damp_until_rest(
        &mut self,
        target: Point<D>,
        max_s: f64,
        rest: &Rest,
        rule: &ActiveDamping,
    ) -> Result<bool, Stop> {
        let scene = self.scene;
        let dt = scene.model.timestep_s();
        let limits = &scene.limits;
        let region = &scene.region;
        let b = &region.bounds;
        let to_bounds = (0..D)
            .map(|i| (target[i] - b.min[i]).min(b.max[i] - target[i]))
            .fold(f64::INFINITY, f64::min);
        // Never into C (the part could touch an obstacle there) nor out of the bounds.
        let room = (region.obstacle_distance(target) - region.reach_m).min(to_bounds);
        let mut damper =
            SwingDamper::<D>::new(*rule, dt, limits.max_speed_mps, limits.max_accel_mps2)
                .with_room(0.5 * room);
        let mut watch = rest.watch(dt);
        let mut at_rest = false;
        for _ in 0..(max_s / dt).ceil() as usize {
            self.pose_now()?;
            let (tip, base): (Point<D>, Point<D>) =
                (scene.tip(self.data), scene.actuation.measure(self.data));
            let offset = damper.update(std::array::from_fn(|i| tip[i] - base[i]));
            self.command(std::array::from_fn(|i| target[i] + offset[i]))?;
            self.step()?;
            if watch.update(self.data.qvel()) {
                at_rest = true;
                break;
            }
        }
        while !damper.released() {
            let offset = damper.release();
            self.command(std::array::from_fn(|i| target[i] + offset[i]))?;
            self.step()?;
        }
        Ok(at_rest)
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
        deadline: Deadline,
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
        self.replay_controls(rows.iter().map(|r| &r.ctrl[..]))
    }

    /// One step per entry with those controls (one value per actuator).
    pub fn replay_controls<'c>(
        &mut self,
        ctrl: impl IntoIterator<Item = &'c [f64]>,
    ) -> Result<(), Stop> {
        for u in ctrl {
            self.data.ctrl_mut().copy_from_slice(u);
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
            effort: self.effort,
            steps: self.steps,
            stop_on_touch: self.stop_on_touch,
            worst_touch: self.worst_touch,
        }
    }

    /// What [`Sim::suspend`] would keep, without stopping: with the `Data`'s state
    /// ([`Data::state`]), a point to go on from several times.
    pub fn snapshot(&self) -> Suspended<D> {
        Suspended {
            pending: self.pending,
            record: self.record.clone(),
            effort: self.effort.clone(),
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
        deadline: Deadline,
    ) -> Self {
        let mut sim = Sim::new(scene, data, deadline, s.record, s.stop_on_touch);
        // The next step's poses complete the last row, as if the run had never stopped.
        sim.pending = s.pending;
        sim.effort = s.effort;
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

    /// The actuators' effort so far (empty if not recording).
    pub fn take_effort(&mut self) -> Effort {
        self.effort.take().unwrap_or_default()
    }

    /// The recorded rows (empty if not recording); see [`Sim::rows`].
    pub fn into_rows(mut self) -> mujoco::Result<Vec<Row<D>>> {
        self.rows()?;
        Ok(self.record.unwrap_or_default())
    }

    /// The outcome of a run that ended with `settled` (came to rest or not) or stopped.
    pub fn conclude(&mut self, settled: Result<bool, Stop>) -> Outcome<D> {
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
            phases: RolloutPhases::settle_only(self.steps),
            off_path_m: self.off_path_m,
        }
    }

    /// The tip's distance from the goal tip now (poses recomputed first).
    pub fn tip_error_now(&mut self) -> Result<f64, Stop> {
        self.data.poses()?;
        Ok(dist(self.scene.tip(self.data), self.scene.goal_tip))
    }
}

/// A [`Sim`] between [`Sim::suspend`] and [`Sim::resume`] (cloned, it resumes several
/// times from one state, each on a `Data` set to that state).
#[derive(Debug, Clone)]
pub struct Suspended<const D: usize> {
    record: Option<Vec<Row<D>>>,
    effort: Option<Effort>,
    pending: bool,
    steps: usize,
    stop_on_touch: bool,
    worst_touch: Option<Touch>,
}
