//! Simulating actuated motions in MuJoCo: one rollout of a pseudo-goal candidate, batches of
//! them in parallel (one `Data` per worker over the shared `Model`), and the recorder the
//! verifying simulation writes `trajectory.csv` from.
//!
//! Results never depend on the thread count: each candidate is simulated from scratch by a
//! deterministic MuJoCo, and results are stored by candidate index.
use crate::geometry::{dist, Point};
use crate::mujoco::{self, Data};
use crate::scene::Scene;
use crate::schedule::Schedule;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

/// Why a simulation stopped before its end.
#[derive(Debug, Clone)]
pub enum Stop {
    /// MuJoCo failed or the state diverged.
    Mujoco(mujoco::Error),
    /// The wall-clock deadline passed.
    TimeLimit,
}

impl From<mujoco::Error> for Stop {
    fn from(e: mujoco::Error) -> Stop {
        Stop::Mujoco(e)
    }
}

/// Steps between two looks at the clock.
const CLOCK_EVERY: usize = 32;

/// Rollout parameters (seconds, metres).
#[derive(Debug, Clone, serde::Serialize)]
pub struct RolloutParams {
    /// "At rest": every |qvel| below this (m/s or rad/s). Default 0.01.
    pub rest_speed: f64,
    /// How long the state must stay at rest to count as settled, s. Default 0.1.
    pub rest_hold_s: f64,
    /// Longest dwell at the pseudo goal waiting for rest, s. Default 4.
    pub max_dwell_s: f64,
    /// Longest settle at the goal after the motion, s. Default 4.
    pub max_settle_s: f64,
}

impl Default for RolloutParams {
    fn default() -> Self {
        RolloutParams {
            rest_speed: 0.01,
            rest_hold_s: 0.1,
            max_dwell_s: 4.0,
            max_settle_s: 4.0,
        }
    }
}

/// A pseudo-goal candidate: rest at `p`, then move straight to `g` at `speed_mps`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Candidate {
    /// X_a(p).
    pub p: Point,
    /// X_a(g) commanded at the end.
    pub g: Point,
    /// Cruise speed of the p -> g motion, m/s.
    pub speed_mps: f64,
}

/// How a simulation ended.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// Came to rest at the end.
    Settled,
    /// Still moving when the settle time ran out.
    StillMoving,
    /// Diverged (NaN or MuJoCo's bad-qacc warnings); the reason.
    Unstable(String),
    /// MuJoCo raised an error; its message.
    Failed(String),
    /// Cut short by the time limit.
    TimeLimit,
}

/// The result of one rollout.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Outcome {
    /// Final tip (x, z).
    pub tip: Point,
    /// Final X_a.
    pub base: Point,
    /// Distance of the tip from the goal tip, m.
    pub tip_error_m: f64,
    /// Distance of X_a from X_a(g), m.
    pub base_error_m: f64,
    /// How it ended.
    pub status: Status,
    /// MuJoCo steps taken.
    pub steps: usize,
}

impl Outcome {
    /// A run that stopped early: no final state to measure.
    pub fn stopped(stop: Stop, steps: usize) -> Outcome {
        Outcome {
            tip: [f64::NAN; 2],
            base: [f64::NAN; 2],
            tip_error_m: f64::INFINITY,
            base_error_m: f64::INFINITY,
            status: failed_status(stop),
            steps,
        }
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
pub struct Row {
    /// Simulated time after the step, s.
    pub t: f64,
    /// ctrl applied for this step (one value per actuator).
    pub ctrl: Vec<f64>,
    /// Tip (x, z) after the step.
    pub tip: Point,
    /// X_a after the step.
    pub base: Point,
}

/// Steps a Data through motion phases, optionally recording every step.
pub struct Sim<'a, 'm> {
    scene: &'a Scene,
    /// The simulated state.
    pub data: &'a mut Data<'m>,
    record: Option<Vec<Row>>,
    deadline: Option<Instant>,
    /// Steps taken.
    pub steps: usize,
}

impl<'a, 'm> Sim<'a, 'm> {
    /// Places the scene at rest with X_a at `at` and starts simulating it.
    pub fn start(
        scene: &'a Scene,
        data: &'a mut Data<'m>,
        at: Point,
        record: bool,
        deadline: Option<Instant>,
    ) -> mujoco::Result<Self> {
        scene.actuation.place(data, at)?;
        Ok(Sim {
            scene,
            data,
            record: record.then(Vec::new),
            deadline,
            steps: 0,
        })
    }

    fn step(&mut self) -> Result<(), Stop> {
        if self.steps.is_multiple_of(CLOCK_EVERY)
            && self.deadline.is_some_and(|d| Instant::now() >= d)
        {
            return Err(Stop::TimeLimit);
        }
        self.data.step()?;
        self.steps += 1;
        if let Some(rows) = &mut self.record {
            rows.push(Row {
                t: self.data.time_s(),
                ctrl: self.data.ctrl().to_vec(),
                tip: self.scene.tip(self.data),
                base: self.scene.actuation.measure(self.data),
            });
        }
        Ok(())
    }

    /// Commands the schedule's target at every step until it ends.
    pub fn follow(&mut self, schedule: &Schedule) -> Result<(), Stop> {
        let dt = self.scene.model.timestep_s();
        let n = (schedule.duration_s() / dt).ceil() as usize;
        for k in 0..n {
            let target = schedule.at(k as f64 * dt);
            self.scene.actuation.command(self.data, target)?;
            self.step()?;
        }
        Ok(())
    }

    /// Holds `target` until everything is at rest for `rest_hold_s`, at most `max_s`.
    /// Returns true if it came to rest.
    pub fn hold_until_rest(
        &mut self,
        target: Point,
        max_s: f64,
        p: &RolloutParams,
    ) -> Result<bool, Stop> {
        let dt = self.scene.model.timestep_s();
        let need = (p.rest_hold_s / dt).ceil() as usize;
        let max = (max_s / dt).ceil() as usize;
        self.scene.actuation.command(self.data, target)?;
        let mut calm = 0;
        for _ in 0..max {
            self.step()?;
            let moving = self.data.qvel().iter().any(|v| v.abs() > p.rest_speed);
            calm = if moving { 0 } else { calm + 1 };
            if calm >= need {
                return Ok(true);
            }
        }
        Ok(false)
    }

    /// The recorded rows (empty if not recording).
    pub fn into_rows(self) -> Vec<Row> {
        self.record.unwrap_or_default()
    }

    /// The outcome of a run that ended with `settled` (came to rest or not) or stopped.
    pub fn finish(&self, settled: Result<bool, Stop>) -> Outcome {
        match settled {
            Ok(true) => self.outcome(Status::Settled),
            Ok(false) => self.outcome(Status::StillMoving),
            Err(stop) => Outcome::stopped(stop, self.steps),
        }
    }

    /// The outcome of the state now against the scene's goal.
    fn outcome(&self, status: Status) -> Outcome {
        let tip = self.scene.tip(self.data);
        let base = self.scene.actuation.measure(self.data);
        Outcome {
            tip,
            base,
            tip_error_m: dist(tip, self.scene.goal_tip),
            base_error_m: dist(base, self.scene.goal_base),
            status,
            steps: self.steps,
        }
    }
}

/// Maps a simulation error to a final status.
pub fn failed_status(e: Stop) -> Status {
    match e {
        Stop::Mujoco(e @ mujoco::Error::Unstable { .. }) => Status::Unstable(e.to_string()),
        Stop::Mujoco(other) => Status::Failed(other.to_string()),
        Stop::TimeLimit => Status::TimeLimit,
    }
}

/// The p -> g motion of a candidate.
pub fn transfer(scene: &Scene, c: &Candidate) -> Schedule {
    Schedule::new(vec![c.p, c.g], c.speed_mps, scene.max_accel_mps2)
}

/// Rolls one candidate out: rest at p, move p -> g, settle, measure the tip; stops at
/// `deadline` if one is given.
pub fn rollout(
    scene: &Scene,
    data: &mut Data,
    c: &Candidate,
    params: &RolloutParams,
    deadline: Option<Instant>,
) -> Outcome {
    let mut sim = match Sim::start(scene, data, c.p, false, deadline) {
        Ok(sim) => sim,
        Err(e) => return Outcome::stopped(e.into(), 0),
    };
    let settled = sim
        .hold_until_rest(c.p, params.max_dwell_s, params)
        .and_then(|_| sim.follow(&transfer(scene, c)))
        .and_then(|_| sim.hold_until_rest(c.g, params.max_settle_s, params));
    sim.finish(settled)
}

/// Rolls out every candidate over `threads` workers, each with its own `Data` (stopping
/// each at `deadline`, if given). The result
/// has one outcome per candidate, in candidate order.
pub fn rollout_batch(
    scene: &Scene,
    candidates: &[Candidate],
    params: &RolloutParams,
    threads: usize,
    deadline: Option<Instant>,
) -> mujoco::Result<Vec<Outcome>> {
    let threads = threads.clamp(1, candidates.len().max(1));
    if threads == 1 {
        let mut data = Data::new(&scene.model)?;
        return Ok(candidates
            .iter()
            .map(|c| rollout(scene, &mut data, c, params, deadline))
            .collect());
    }
    let next = AtomicUsize::new(0);
    let parts: Vec<mujoco::Result<Vec<(usize, Outcome)>>> = std::thread::scope(|s| {
        let workers: Vec<_> = (0..threads)
            .map(|_| {
                s.spawn(|| {
                    let mut data = Data::new(&scene.model)?;
                    let mut done = Vec::new();
                    loop {
                        let i = next.fetch_add(1, Ordering::Relaxed);
                        let Some(c) = candidates.get(i) else { break };
                        done.push((i, rollout(scene, &mut data, c, params, deadline)));
                    }
                    Ok(done)
                })
            })
            .collect();
        workers
            .into_iter()
            .map(|w| w.join().unwrap_or_else(|p| std::panic::resume_unwind(p)))
            .collect()
    });
    let mut out: Vec<Option<Outcome>> = vec![None; candidates.len()];
    for part in parts {
        for (i, o) in part? {
            out[i] = Some(o);
        }
    }
    Ok(out
        .into_iter()
        .map(|o| o.expect("every candidate was taken by a worker"))
        .collect())
}
