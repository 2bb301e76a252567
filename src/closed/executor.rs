//! The executor: observations in, commands out. It plays its plan; when an observation
//! leaves the plan's prediction by more than the deviation threshold, it fits a corrected
//! model to what it observed, predicts where the world will be once the replan is ready
//! (the latency: the old commands play on meanwhile), plans from there on the corrected
//! model, and switches to the new plan at that time. It never sees the world itself.
//!
//! The world's success is the tip's alone. Where no plan on the corrected model ends with
//! X_a at the scene's goal base, the replans end with X_a above the goal tip by the part's
//! hanging offset instead (the part hung straight onto the goal): a strip on a shelf it
//! sticks to (or, with MuJoCo's pyramidal cones at friction x10, sinks into) cannot be
//! laid bent at the goal base, and can be lowered onto the goal.
use super::estimate::{self, FitParams, Seen};
use super::plant::{data_at, Observation};
use super::settings::{ExecConfig, ExecError, Replan};
use super::timeline::{leg_at, Leg};
use crate::mujoco::{self, Data};
use crate::planner::{self, Plan, PlanConfig, PlanError};
use crate::robust::{perturbed_scene, Perturbation};
use crate::sim::Row;
use crate::world::geometry::{dist, Point};
use crate::world::scene::{Scene, StartState};
use std::time::Instant;

/// A plan is kept when its forecast on the corrected model puts the tip within this
/// fraction of the tolerance: close enough to land, with a margin for the forecast's own
/// error (at half the tolerance, shelves 1 cm off were replanned for nothing, and those
/// replans cost 1.5-3x the motion).
const KEEP_WITHIN: f64 = 0.8;

/// The rollouts a replan to the goal base may take before the hanging end is tried: the
/// replans that find one take 1-3 on the moved shelves, and the world plays on under the
/// old commands while the replan runs (a cap of rollouts, unlike one of time, is the same
/// on any machine).
const BASE_END_ROLLOUTS: usize = 24;

/// The closed loop's controller.
pub struct Executor<const D: usize> {
    /// The model as loaded (the corrections are made from it); a copy of the caller's,
    /// so that the executor outlives it (a Python object holds one).
    nominal: Scene<D>,
    cfg: ExecConfig,
    dt: f64,
    /// The corrected model, and the correction.
    model: Scene<D>,
    estimate: Perturbation,
    /// The plans, in the order they take over.
    legs: Vec<Leg<D>>,
    seen: Vec<Seen<D>>,
    /// Corrections that kept the plan.
    kept: Vec<Replan>,
    /// Where the correction's evidence starts: a window before the first deviation.
    evidence_from: Option<f64>,
    replans: Vec<Replan>,
    quiet_until: f64,
    calm_since: Option<f64>,
    latency_guess_s: f64,
    done: bool,
    first: Plan<D>,
    /// X_a less the tip with the part hanging at rest: above the (corrected) goal tip by
    /// this is the replans' end once none ends at the goal base.
    hang_offset: Point<D>,
    /// A replan found no plan ending at the goal base on the corrected model.
    base_end_failed: bool,
}

impl<const D: usize> Executor<D> {
    /// Plans on `nominal` from its start; the loop starts at time 0 from there.
    pub fn new(nominal: &Scene<D>, cfg: ExecConfig) -> Result<Self, PlanError> {
        let first = planner::plan(nominal, &cfg.plan)?;
        Ok(Executor::with_plan(nominal, cfg, first)?)
    }

    /// Runs `first`, a plan made on `nominal` from its start, instead of planning it.
    pub fn with_plan(nominal: &Scene<D>, cfg: ExecConfig, first: Plan<D>) -> mujoco::Result<Self> {
        let mut kin = Data::new(&nominal.model)?;
        nominal.start_initial(&mut kin)?;
        let (tip0, base0) = (nominal.tip(&kin), nominal.actuation.measure(&kin));
        drop(kin);
        let legs = if first.success {
            vec![Leg {
                rows: first.trajectory.clone(),
                t0: 0.0,
                from: 0.0,
                tip0,
                base0,
            }]
        } else {
            Vec::new()
        };
        Ok(Executor {
            model: nominal.try_clone()?,
            dt: nominal.model.timestep_s(),
            nominal: nominal.try_clone()?,
            estimate: Perturbation::default(),
            legs,
            seen: Vec::new(),
            kept: Vec::new(),
            evidence_from: None,
            replans: Vec::new(),
            quiet_until: 0.0,
            calm_since: None,
            latency_guess_s: cfg.latency_s.unwrap_or(0.0),
            done: false,
            first,
            hang_offset: std::array::from_fn(|k| base0[k] - tip0[k]),
            base_end_failed: false,
            cfg,
        })
    }

    /// Replans stop once `cancel` is set (a Python caller's Ctrl-C); `None` clears it.
    pub fn set_cancel(&mut self, cancel: Option<&'static std::sync::atomic::AtomicBool>) {
        self.cfg.plan.cancel = cancel;
    }

    /// The first plan, made open loop from the start.
    pub fn first_plan(&self) -> &Plan<D> {
        &self.first
    }

    /// The replans so far.
    pub fn replans(&self) -> &[Replan] {
        &self.replans
    }

    /// The corrections that kept the plan (its forecast on the corrected model lands).
    pub fn kept(&self) -> &[Replan] {
        &self.kept
    }

    /// True once the current plan has ended and the world rests where it predicts.
    pub fn done(&self) -> bool {
        self.done
    }

    /// The correction in force.
    pub fn estimate(&self) -> &Perturbation {
        &self.estimate
    }

    /// When the newest plan's rows end, s of world time.
    pub fn end_s(&self) -> f64 {
        self.legs.last().map_or(0.0, |l| l.end_s(self.dt))
    }

    /// The plan in force at t.
    fn leg_at(&self, t: f64) -> &Leg<D> {
        leg_at(&self.legs, t, self.dt)
    }

    /// The ctrl to apply for the step that starts at t (the plan's own resolution).
    pub fn command(&self, t: f64) -> Vec<f64> {
        self.leg_at(t).row(t, self.dt).ctrl.clone()
    }

    /// Takes an observation; returns the ctrl to apply now.
    pub fn step(&mut self, obs: &Observation) -> Result<Vec<f64>, ExecError> {
        if self.legs.is_empty() {
            return Ok(vec![0.0; self.nominal.model.nu()]);
        }
        let seen = self.see(obs)?;
        let (tip, base) = self.leg_at(obs.t).predict(obs.t, self.dt);
        let deviation = dist(seen.tip, tip).max(dist(seen.base, base));
        let stray = crate::world::geometry::lift(
            std::array::from_fn::<f64, D, _>(|i| seen.tip[i] - tip[i]),
            0.0,
        );
        self.seen.push(seen);
        let still = (3.0 * self.cfg.noise_sigma).max(crate::world::rest::Rest::default().speed);
        if obs.qvel.iter().all(|v| v.abs() <= still) {
            self.calm_since.get_or_insert(obs.t);
        } else {
            self.calm_since = None;
        }
        let threshold = self
            .cfg
            .deviation_m
            .unwrap_or(0.5 * self.nominal.tolerance_m);
        let pending = self.legs.last().is_some_and(|l| l.from > obs.t);
        if deviation > threshold
            && !pending
            && obs.t >= self.quiet_until
            && self.replans.len() < self.cfg.max_replans
            && self.kept.len() < 4 * self.cfg.max_replans
        {
            self.react(obs, deviation, stray)?;
        }
        let ended = obs.t >= self.end_s() && !self.legs.last().is_some_and(|l| l.from > obs.t);
        let rested = self
            .calm_since
            .is_some_and(|t0| obs.t - t0 >= crate::world::rest::Rest::default().hold_s);
        self.done = ended
            && rested
            && (deviation <= threshold || self.replans.len() >= self.cfg.max_replans);
        Ok(self.command(obs.t))
    }

    /// The observation with the tip and X_a the model puts it at.
    fn see(&self, obs: &Observation) -> Result<Seen<D>, ExecError> {
        let (nq, nv) = (self.nominal.model.nq(), self.nominal.model.nv());
        if obs.qpos.len() != nq || obs.qvel.len() != nv {
            return Err(ExecError::BadObservation(format!(
                "an observation has {} qpos and {} qvel; the model's nq is {nq} and nv {nv}",
                obs.qpos.len(),
                obs.qvel.len()
            )));
        }
        if let Some(x) = obs.qpos.iter().chain(&obs.qvel).find(|x| !x.is_finite()) {
            return Err(ExecError::BadObservation(format!(
                "an observation holds {x}: qpos and qvel must be finite"
            )));
        }
        let mut kin = Data::new(&self.nominal.model)?;
        kin.qpos_mut().copy_from_slice(&obs.qpos);
        kin.poses()?;
        Ok(Seen {
            t: obs.t,
            qpos: obs.qpos.clone(),
            qvel: obs.qvel.clone(),
            tip: self.nominal.tip(&kin),
            base: self.nominal.actuation.measure(&kin),
        })
    }

    /// Corrects the model from the window; keeps the plan if, continued from `obs` on the
    /// corrected model, it still lands; otherwise replans.
    fn react(&mut self, obs: &Observation, deviation: f64, stray: [f64; 3]) -> mujoco::Result<()> {
        let wall = Instant::now();
        // From a second before the first deviation, at most the window's length back.
        let first = *self.evidence_from.get_or_insert(obs.t - 1.0);
        let from = first.max(obs.t - self.cfg.window_s);
        let start = self.seen.iter().position(|s| s.t >= from).unwrap_or(0);
        let (legs, dt) = (&self.legs, self.dt);
        let ctrl_at = move |t: f64| leg_at(legs, t, dt).row(t, dt).ctrl.clone();
        let fit = estimate::fit(
            &self.nominal,
            &self.estimate,
            &self.seen[start..],
            &ctrl_at,
            &FitParams {
                good_m: self.cfg.fit.good_m.max(3.0 * self.cfg.noise_sigma),
                ..self.cfg.fit
            },
            stray,
            self.cfg.plan.threads,
        )?;
        let fit_s = wall.elapsed().as_secs_f64();
        if fit.best != self.estimate {
            self.model = perturbed_scene(&self.nominal, &fit.best)?;
            self.estimate = fit.best;
        }
        let mut event = Replan {
            t_s: obs.t,
            reason: format!(
                "observed tip or X_a {:.1} mm from the plan's prediction",
                deviation * 1e3
            ),
            deviation_m: deviation,
            latency_s: 0.0,
            wall_s: 0.0,
            correction: self.estimate,
            correction_label: self.estimate.label(),
            fit_rms_m: fit.rms_m,
            previous_rms_m: fit.current_rms_m,
            fit_sims: fit.sims,
            fit_s,
            kept: false,
            planned: false,
            failure: None,
            steps: 0,
            hanging_end: false,
        };
        if let Some(leg) = self.forecast(obs)? {
            self.legs.push(leg);
            self.quiet_until = obs.t + 2.0 / self.cfg.rate_hz;
            event.kept = true;
            event.wall_s = wall.elapsed().as_secs_f64();
            self.kept.push(event);
            return Ok(());
        }
        self.replan(obs, event, wall)
    }

    /// The current plan's remaining commands from `obs` on the corrected model, then held
    /// until rest: a leg predicting that, if it lands within [`KEEP_WITHIN`] of the tolerance.
    fn forecast(&self, obs: &Observation) -> mujoco::Result<Option<Leg<D>>> {
        let m = &self.model;
        let leg = self.leg_at(obs.t);
        let k = ((obs.t - leg.t0) / self.dt).round().max(0.0) as usize;
        let rest_of: Vec<Vec<f64>> = leg.rows[k.min(leg.rows.len())..]
            .iter()
            .map(|r| r.ctrl.clone())
            .collect();
        let Some(last) = leg.rows.last().map(|r| r.ctrl.clone()) else {
            return Ok(None);
        };
        let mut data = data_at(&m.model, &obs.qpos, &obs.qvel)?;
        let (tip0, base0) = (m.tip(&data), m.actuation.measure(&data));
        let mut rows = Vec::with_capacity(rest_of.len());
        let mut watch = crate::world::rest::Rest::default().watch(self.dt);
        // Once the commands are done, the tip come to a stop away from the goal decides it.
        let mut stopped = crate::sim::decisive::Decisive {
            far_tolerances: KEEP_WITHIN,
            ..Default::default()
        }
        .watch(self.dt, m.tolerance_m);
        let settle = (2.0 * m.limits.max_settle_s / self.dt).ceil() as usize;
        let mut rested = false;
        for (i, u) in rest_of
            .iter()
            .chain(std::iter::repeat_n(&last, settle))
            .enumerate()
        {
            data.ctrl_mut().copy_from_slice(u);
            if data.step().is_err() || data.warnings().unstable() {
                return Ok(None);
            }
            rested = watch.update(data.qvel());
            data.poses()?;
            rows.push(Row {
                t: obs.t + (i + 1) as f64 * self.dt,
                ctrl: u.clone(),
                tip: m.tip(&data),
                base: m.actuation.measure(&data),
            });
            let after = (i + 1).saturating_sub(rest_of.len());
            if after > 0 && rested {
                break;
            }
            let tip = rows.last().map_or(tip0, |r| r.tip);
            if after > 0 && stopped.due(after) && stopped.update(&tip, dist(tip, m.goal_tip)) {
                return Ok(None);
            }
            if m.contacts.touch(&data).is_some() {
                return Ok(None);
            }
        }
        let end = rows.last().map_or(tip0, |r| r.tip);
        let lands = rested && dist(end, m.goal_tip) <= KEEP_WITHIN * m.tolerance_m;
        Ok(lands.then_some(Leg {
            rows,
            t0: obs.t,
            from: obs.t,
            tip0,
            base0,
        }))
    }

    /// Predicts the state at the end of the latency and plans from it.
    fn replan(
        &mut self,
        obs: &Observation,
        mut event: Replan,
        wall: Instant,
    ) -> mujoco::Result<()> {
        let n = self.replans.len() as u64;
        let latency = self.cfg.latency_s.unwrap_or(self.latency_guess_s);
        let lag = (latency / self.dt).ceil() as usize;
        let start = self.predict_state(obs, lag)?;
        let at = obs.t + lag as f64 * self.dt;
        let (plan, failure) = self.plan_ends(&start, n + 1, &mut event);
        let wall_s = wall.elapsed().as_secs_f64();
        let charged = self.cfg.latency_s.unwrap_or(wall_s);
        self.latency_guess_s = self.latency_guess_s.max(wall_s);
        let takes_over = obs.t + (charged / self.dt).ceil().max(lag as f64) * self.dt;
        event.steps = plan.as_ref().map_or(0, |p| p.trajectory.len());
        if let Some(p) = plan {
            let (tip0, base0) = self.leg_at(at).predict(at, self.dt);
            self.legs.push(Leg {
                rows: p.trajectory,
                t0: at,
                from: takes_over,
                tip0,
                base0,
            });
        }
        self.quiet_until = takes_over + 2.0 / self.cfg.rate_hz;
        event.latency_s = charged;
        event.wall_s = wall_s;
        event.planned = failure.is_none();
        event.failure = failure;
        self.replans.push(event);
        Ok(())
    }

    /// The corrected model's state `lag` steps after `obs`, under the commands in force.
    fn predict_state(&self, obs: &Observation, lag: usize) -> mujoco::Result<StartState> {
        let mut data = data_at(&self.model.model, &obs.qpos, &obs.qvel)?;
        for k in 0..lag {
            let ctrl = self.command(obs.t + k as f64 * self.dt);
            data.ctrl_mut().copy_from_slice(&ctrl);
            data.step()?;
        }
        Ok(StartState {
            qpos: data.qpos().to_vec(),
            qvel: data.qvel().to_vec(),
        })
    }

    /// A plan on the corrected model from `start` ending at the goal base, or once none
    /// does, at the hanging end (said in `event`); or why not.
    fn plan_ends(
        &mut self,
        start: &StartState,
        n: u64,
        event: &mut Replan,
    ) -> (Option<Plan<D>>, Option<String>) {
        if !self.base_end_failed {
            match self.plan_from(start, n, None, Some(BASE_END_ROLLOUTS)) {
                Ok(p) => return (Some(p), None),
                Err(Unplanned::Error(e)) => return (None, Some(e)),
                Err(Unplanned::NoPlan(_)) => self.base_end_failed = true,
            }
        }
        let end: Point<D> = std::array::from_fn(|k| self.model.goal_tip[k] + self.hang_offset[k]);
        if !self.model.region.in_bounds(end) || self.model.region.in_obstacle(end) {
            return (None, Some("no plan ends at the goal base, and the hanging end is out of bounds or in an obstacle".into()));
        }
        event.hanging_end = true;
        match self.plan_from(start, n, Some(end), None) {
            Ok(p) => (Some(p), None),
            Err(Unplanned::NoPlan(e) | Unplanned::Error(e)) => (None, Some(e)),
        }
    }

    /// A plan on the corrected model from `start` (ending at `end`, if given, instead of
    /// the goal base), with at most `max_rollouts` if given, and the `n`th replan's seed;
    /// or why not.
    fn plan_from(
        &self,
        start: &StartState,
        n: u64,
        end: Option<Point<D>>,
        max_rollouts: Option<usize>,
    ) -> Result<Plan<D>, Unplanned> {
        let mut scene = self
            .model
            .try_clone()
            .map_err(|e| Unplanned::Error(e.to_string()))?;
        if let Some(end) = end {
            scene.goal_base = end;
        }
        scene
            .set_start_state(start)
            .map_err(|e| Unplanned::Error(format!("the predicted state: {e}")))?;
        let mut cfg = PlanConfig {
            seed: self.cfg.plan.seed.wrapping_add(n.wrapping_mul(0x9e37_79b9)),
            deadline: None,
            time_limit_s: self.cfg.plan.time_limit_s.min(self.cfg.replan_limit_s),
            max_rollouts: max_rollouts.or(self.cfg.plan.max_rollouts),
            ..self.cfg.plan.clone()
        };
        // The latency is charged: a replan does not polish its landing (up to two more
        // whole-plan simulations: the UR5's replans took twice as long with it).
        cfg.real_state.polish = false;
        match planner::plan(&scene, &cfg) {
            Ok(p) if p.success => Ok(p),
            Ok(p) => Err(Unplanned::NoPlan(
                p.failure
                    .map_or_else(|| "no plan".into(), |f| format!("no plan: {f}")),
            )),
            Err(e) => Err(Unplanned::Error(e.to_string())),
        }
    }
}

/// Why a replan has no plan, in words.
enum Unplanned {
    /// The planner searched and found none.
    NoPlan(String),
    /// It could not search (the model, the predicted state).
    Error(String),
}
