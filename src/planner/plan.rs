//! A plan and what it depends on: the [`Method`], the [`PlanConfig`], the resulting
//! [`Plan`] with its [`Timings`], and the [`PlanError`] for input no plan can serve.
use super::failure::Failure;
use super::flown::Flown;
use super::rrt::{RrtParams, Tree};
use super::sampler::SamplerParams;
use super::stats::PlanStats;
use super::verify::Verified;
use crate::mujoco;
use crate::robust::{RobustConfig, RobustReport};
use crate::sim::{Candidate, Outcome, RolloutParams, Row};
use crate::world::geometry::{de, ser, Point};
use std::sync::atomic::AtomicBool;
use std::time::Instant;

/// Which planner.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize, clap::ValueEnum,
)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// Pseudo goal just outside C, judged by the whole-plan simulation from the real state
    /// at p (no wait for rest, the quickest crossing that lands), RRT to it.
    Underactuated,
    /// The paper's rule: rest at p, then the crossing validated from rest (the search of
    /// earlier versions, bit for bit).
    UnderactuatedRest,
    /// RRT over X_a alone straight to X_a(g), ignoring the part (the paper's baseline).
    Baseline,
    /// Receding-horizon predictive sampling over knots of the servo targets (MuJoCo MPC's).
    PredictiveSampling,
    /// Receding-horizon MPC by the cross-entropy method.
    Cem,
    /// Receding-horizon MPPI.
    Mppi,
    /// Offline CEM over the whole horizon, the last knot pinned at X_a(g).
    CemPinned,
    /// Control-space RRT over the full state (OMPL's control RRT).
    KinoRrt,
    /// Stable sparse RRT (OMPL's SST).
    Sst,
}

impl Method {
    /// Name as in the paper's Table I.
    pub fn label(self) -> &'static str {
        match self {
            Method::Underactuated => "RRT-underactuated",
            Method::UnderactuatedRest => "RRT-underactuated, rest at p (the paper's)",
            Method::Baseline => "RRT-baseline",
            Method::PredictiveSampling => "MPC predictive sampling",
            Method::Cem => "MPC CEM",
            Method::Mppi => "MPC MPPI",
            Method::CemPinned => "offline CEM, last knot at X_a(g)",
            Method::KinoRrt => "kinodynamic RRT",
            Method::Sst => "SST",
        }
    }

    /// The peers: the methods beside the paper's two.
    pub const PEERS: [Method; 6] = [
        Method::PredictiveSampling,
        Method::Cem,
        Method::Mppi,
        Method::CemPinned,
        Method::KinoRrt,
        Method::Sst,
    ];

    /// The methods a name stands for: a method's own (`underactuated`, `cem-pinned`, ...)
    /// or a group: `both` (the paper's two), `mpc` (the sampling MPCs and the offline
    /// CEM), `kinodynamic` (RRT and SST), `peers` (those six), `all`. A comma list joins
    /// them, each method once, in the order given.
    pub fn parse_list(s: &str) -> Result<Vec<Method>, String> {
        use clap::ValueEnum;
        let mut out: Vec<Method> = Vec::new();
        for name in s.split(',').map(str::trim) {
            let group: Vec<Method> = match name {
                "both" => vec![Method::Underactuated, Method::Baseline],
                "mpc" => Method::PEERS[..4].to_vec(),
                "kinodynamic" => Method::PEERS[4..].to_vec(),
                "peers" => Method::PEERS.to_vec(),
                "all" => Method::value_variants().to_vec(),
                "paper" => vec![Method::UnderactuatedRest, Method::Baseline],
                _ => vec![Method::from_str(name, true).map_err(|_| {
                    format!(
                        "unknown method {name:?}: expected one of underactuated, underactuated-rest, baseline, predictive-sampling, cem, mppi, cem-pinned, kino-rrt, sst, or a group: both, paper, mpc, kinodynamic, peers, all"
                    )
                })?],
            };
            for m in group {
                if !out.contains(&m) {
                    out.push(m);
                }
            }
        }
        Ok(out)
    }
}

/// Everything a plan depends on besides the scene.
#[derive(Debug, Clone)]
pub struct PlanConfig {
    /// Planner.
    pub method: Method,
    /// Seed of every random choice.
    pub seed: u64,
    /// Rollout worker threads (results do not depend on it).
    pub threads: usize,
    /// Wall-clock limit for the whole plan, s, counted from the start of [`plan`].
    pub time_limit_s: f64,
    /// An absolute deadline instead (the CLI counts from the process start).
    pub deadline: Option<Instant>,
    /// Stops the plan once set (the Python package's Ctrl-C): the plan then ends with
    /// [`Failure::Cancelled`](crate::planner::Failure::Cancelled). Clear it before reuse.
    pub cancel: Option<&'static AtomicBool>,
    /// RRT parameters.
    pub rrt: RrtParams,
    /// Pseudo-goal sampler parameters.
    pub sampler: SamplerParams,
    /// Rollout parameters.
    pub rollout: RolloutParams,
    /// A rollout counts as a success when its tip error is within the tolerance less a
    /// margin for the drift between rollout and whole-plan simulation. The margin starts
    /// at this fraction of the tolerance and grows with the drift measured on this plan's
    /// verifications (1.25 times the largest gap under the tolerance, at most half the
    /// tolerance). Default 0.1.
    pub initial_margin_fraction: f64,
    /// Verified attempts (RRT + whole-plan simulation) before giving up. Default 8.
    pub max_verifications: usize,
    /// Rollouts before giving up (None, the default: none, the search goes on, its draw
    /// widening, until the time limit).
    pub max_rollouts: Option<usize>,
    /// Stop each batch at its first accepted candidate instead of rolling it out whole.
    /// Default true.
    pub early_exit: bool,
    /// Run the first candidate's RRT and whole-plan simulation up to its contact phase
    /// beside its rollout (plans are the same either way). Default true.
    pub ahead: bool,
    /// Robust planning over an ensemble of perturbed models (members 0: off).
    pub robust: RobustConfig,
    /// The peers' parameters (the methods beside the paper's two).
    pub peers: super::peers::params::PeerParams,
    /// The real-state search's parameters (the default method).
    pub real_state: super::real_state_params::RealStateParams,
}

impl Default for PlanConfig {
    fn default() -> Self {
        PlanConfig {
            method: Method::Underactuated,
            seed: 0,
            threads: crate::sim::pool::cores(),
            time_limit_s: 60.0,
            deadline: None,
            cancel: None,
            rrt: RrtParams::default(),
            sampler: SamplerParams::default(),
            rollout: RolloutParams::default(),
            initial_margin_fraction: 0.1,
            max_verifications: 8,
            max_rollouts: None,
            early_exit: true,
            ahead: true,
            robust: RobustConfig::default(),
            peers: super::peers::params::PeerParams::default(),
            real_state: super::real_state_params::RealStateParams::default(),
        }
    }
}

/// Wall-clock time per phase, s.
#[derive(Debug, Clone, Default, serde::Serialize, serde::Deserialize)]
pub struct Timings {
    /// Pseudo-goal sampling and batched rollouts, with the work beside them (candidate 0's
    /// RRT and whole-plan simulation).
    pub rollouts_s: f64,
    /// RRT and shortcutting.
    pub rrt_s: f64,
    /// Simulating the whole plan after the batch (what did not run beside the rollout).
    pub verify_s: f64,
    /// Of `rollouts_s`, the whole-plan simulation of the verified candidate run beside its
    /// rollout (on another core, or after it at 1 thread), s: the verification's time is
    /// `verify_s + verify_beside_s`.
    #[serde(default)]
    pub verify_beside_s: f64,
    /// Robust plans: rolling candidates out on the ensemble's members (the nominal
    /// simulation to p beside them) when the members rejected the candidate before any
    /// whole-plan simulation ended (0 for nominal plans).
    pub members_s: f64,
    /// Everything, scene loading excluded.
    pub total_s: f64,
}

/// What a planner did and how it ended. It serializes whole (the Python package pickles
/// it), floats bit for bit in a binary format; `plan.json` is [`crate::app::report`]'s.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct Plan<const D: usize = 2> {
    /// Planner used.
    pub method: Method,
    /// Seed used.
    pub seed: u64,
    /// True only if the whole-plan simulation put tip and base within tolerance.
    pub success: bool,
    /// Why there is no plan (None on success).
    pub failure: Option<Failure>,
    /// The chosen pseudo goal, via points and contact-phase speed (RRT-underactuated).
    pub candidate: Option<Candidate<D>>,
    /// The actuated path: the start, the escape point out of C (if the start is in C),
    /// the RRT waypoints, then (RRT-underactuated) the via points and g.
    #[serde(serialize_with = "ser::points", deserialize_with = "de::points")]
    pub waypoints: Vec<Point<D>>,
    /// The part's final pose in the verifying simulation, as segments in X_a's coordinates.
    #[serde(serialize_with = "ser::segments", deserialize_with = "de::segments")]
    pub final_part: Vec<[Point<D>; 2]>,
    /// The RRT tree that found the path.
    pub tree: Tree<D>,
    /// The verifying simulation's result.
    pub outcome: Option<Outcome<D>>,
    /// Every step of the verifying simulation.
    pub trajectory: Vec<Row<D>>,
    /// How that simulation flew the commanded motion: actuator effort, distance off the
    /// commanded path, speed.
    pub flown: Flown<D>,
    /// qpos before the first step of the verifying simulation.
    pub initial_qpos: Vec<f64>,
    /// qvel then: zeros but for a plan from a measured state.
    #[serde(default)]
    pub initial_qvel: Vec<f64>,
    /// Whether the plan starts from a measured state ([`Scene::set_start_state`]).
    ///
    /// [`Scene::set_start_state`]: crate::world::scene::Scene::set_start_state
    #[serde(default)]
    pub measured_start: bool,
    /// What the search did: rollouts, batches, simulations, steps.
    pub stats: PlanStats,
    /// The acceptance margin in force at the end, m (see `initial_margin_fraction`).
    pub accept_margin_m: f64,
    /// Wall-clock time per phase.
    pub timings: Timings,
    /// What the robust planner did (None without an ensemble).
    pub robust: Option<RobustReport>,
}

/// The input made planning impossible before it started.
#[derive(Debug, thiserror::Error)]
pub enum PlanError {
    /// The start is not usable.
    #[error("the start X_a = {0} is {1}; move it (crrt_start) out of there")]
    BadStart(String, &'static str),
    /// The goal is impossible as given.
    #[error("{0}")]
    BadGoal(String),
    /// MuJoCo failed outside any rollout (allocating the data).
    #[error(transparent)]
    Mujoco(#[from] mujoco::Error),
}

impl PlanConfig {
    /// Whether the caller's cancel flag is set: a loop over plans (trials, seeds, cells,
    /// methods) stops before its next item.
    pub fn cancelled(&self) -> bool {
        self.cancel
            .is_some_and(|c| c.load(std::sync::atomic::Ordering::Relaxed))
    }
}

impl<const D: usize> Plan<D> {
    /// No plan yet: nothing simulated.
    pub(super) fn empty(cfg: &PlanConfig) -> Plan<D> {
        Plan {
            method: cfg.method,
            seed: cfg.seed,
            success: false,
            failure: None,
            candidate: None,
            waypoints: Vec::new(),
            final_part: Vec::new(),
            tree: Tree::default(),
            outcome: None,
            trajectory: Vec::new(),
            flown: Flown::default(),
            initial_qpos: Vec::new(),
            initial_qvel: Vec::new(),
            measured_start: false,
            stats: PlanStats::default(),
            accept_margin_m: 0.0,
            timings: Timings::default(),
            robust: None,
        }
    }

    /// Keeps one simulated attempt (its path, tree and verifying simulation) as the plan's
    /// latest; returns whether that simulation met the tolerance.
    pub(super) fn record(
        &mut self,
        waypoints: Vec<Point<D>>,
        tree: Tree<D>,
        v: Verified<D>,
        tolerance_m: f64,
    ) -> bool {
        self.stats.verifications += 1;
        self.stats.verify_steps += v.rows.len();
        self.stats.verify_phases += v.phases;
        self.stats.last_verify_phases = v.phases;
        self.success = v.outcome.within(tolerance_m, tolerance_m);
        self.waypoints = waypoints;
        self.tree = tree;
        self.initial_qpos = v.initial_qpos;
        self.flown = Flown::measure(
            &self.waypoints,
            v.path_curve.as_deref(),
            &v.rows,
            v.phases,
            v.effort,
        );
        self.trajectory = v.rows;
        self.final_part = v.final_part;
        self.outcome = Some(v.outcome);
        self.success
    }

    /// The outcome [`Plan::record`] just stored.
    pub(super) fn recorded_outcome(&self) -> &Outcome<D> {
        self.outcome.as_ref().expect("set by Plan::record")
    }

    /// The largest robot-obstacle contact force of the verifying simulation, N (0 for a
    /// good plan: any contact fails it).
    pub fn max_robot_contact_n(&self) -> f64 {
        self.outcome.as_ref().map_or(0.0, |o| o.robot_contact_n)
    }
}
