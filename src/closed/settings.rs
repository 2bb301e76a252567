//! What the executor is told (its configuration), what it reports (each reaction to a
//! deviation) and what stops it.
use super::estimate::FitParams;
use crate::mujoco;
use crate::planner::PlanConfig;
use crate::robust::Perturbation;

/// How the executor runs.
#[derive(Debug, Clone)]
pub struct ExecConfig {
    /// Every plan's configuration (replans get seeds of their own from its seed).
    pub plan: PlanConfig,
    /// Observations per second the loop gives (for the rest rule and the cooldown).
    pub rate_hz: f64,
    /// The latency charged per replan, s; `None`: its measured wall-clock time.
    pub latency_s: Option<f64>,
    /// Replan when the observed tip or X_a strays from the prediction by more than this,
    /// m; `None`: half the scene's tolerance.
    pub deviation_m: Option<f64>,
    /// The observation noise the loop expects (sigma), for the rest rule.
    pub noise_sigma: f64,
    /// The model correction.
    pub fit: FitParams,
    /// Observations, at most this far back, the correction fits, s.
    pub window_s: f64,
    /// Replans at most.
    pub max_replans: usize,
    /// Wall-clock limit of one replan, s (the first plan has the plan's own).
    pub replan_limit_s: f64,
}

impl ExecConfig {
    /// The defaults around `plan`.
    pub fn new(plan: PlanConfig) -> ExecConfig {
        ExecConfig {
            plan,
            rate_hz: 50.0,
            latency_s: None,
            deviation_m: None,
            noise_sigma: 0.0,
            fit: FitParams::default(),
            window_s: 3.0,
            max_replans: 8,
            replan_limit_s: 5.0,
        }
    }
}

/// One replan, for `execution.json` and Python's `ex.replans`.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Replan {
    /// The observation that set it off, s of world time.
    pub t_s: f64,
    /// Why.
    pub reason: String,
    /// How far the observation was from the prediction, m.
    pub deviation_m: f64,
    /// The latency charged, s: the new plan takes over at `t_s` plus this.
    pub latency_s: f64,
    /// Its measured wall-clock time, s.
    pub wall_s: f64,
    /// The model correction in force from it on.
    pub correction: Perturbation,
    /// The same, in words.
    pub correction_label: String,
    /// The correction's RMS distance from the observations, m, and the previous
    /// estimate's.
    pub fit_rms_m: f64,
    /// The previous estimate's RMS distance, m.
    pub previous_rms_m: f64,
    /// Candidate worlds the correction simulated.
    pub fit_sims: usize,
    /// Wall-clock time of the correction, s (the rest of `wall_s` is the plan's).
    pub fit_s: f64,
    /// The plan was kept, not replaced: continued from the observed state on the corrected
    /// model, it still lands (its forecast is the new prediction).
    pub kept: bool,
    /// Whether a plan was found (if not, the old one plays on).
    pub planned: bool,
    /// Why not, if not.
    pub failure: Option<String>,
    /// The new plan's steps.
    pub steps: usize,
    /// The replan ended with X_a above the goal tip, the part hanging onto it, since no
    /// plan on the corrected model ended at the goal base.
    #[serde(default)]
    pub hanging_end: bool,
}

/// What stops a step of the executor.
#[derive(Debug, thiserror::Error)]
pub enum ExecError {
    /// The observation does not fit the model.
    #[error("{0}")]
    BadObservation(String),
    /// MuJoCo failed.
    #[error(transparent)]
    Mujoco(#[from] mujoco::Error),
}
