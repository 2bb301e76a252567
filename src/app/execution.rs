//! What `execute` writes: `execution.json` (the closed loop's result in the world, every
//! replan, and the open-loop plan's result in the same world), the summary, and the run as
//! a plan set in the world's terms, so that `render WORLD.xml DIR` draws what happened and
//! its rows replay on the world.
use crate::closed::{Execution, Replan, WorldResult};
use crate::planner::flown::Flown;
use crate::planner::Plan;
use crate::robust::Perturbation;
use crate::sim::{Outcome, RolloutPhases, Status};
use crate::world::scene::Scene;
use serde::Serialize;

/// The settings of a run, as `execution.json` records them.
#[derive(Debug, Clone, Serialize)]
pub struct Settings {
    /// The model's scene file.
    pub scene: String,
    /// The world's file, or the model's for a drawn world.
    pub world: String,
    /// A world drawn from the uncertainty spec: its parameters.
    pub world_perturbation: Option<Perturbation>,
    /// Seed of the plans (and of the observation noise).
    pub seed: u64,
    /// Observations per second.
    pub rate_hz: f64,
    /// The latency charged per replan, s (null: measured).
    pub latency_s: Option<f64>,
    /// Observation noise (sigma on every qpos and qvel).
    pub noise_sigma: f64,
    /// The deviation that sets off a replan, m.
    pub deviation_m: f64,
}

/// `execution.json`.
#[derive(Debug, Serialize)]
pub struct ExecutionJson<'a, const D: usize> {
    /// The settings.
    #[serde(flatten)]
    pub settings: &'a Settings,
    /// Whether the model's first plan was found (nothing ran without it).
    pub planned: bool,
    /// The closed loop in the world.
    pub closed_loop: Option<&'a WorldResult<D>>,
    /// Every replan.
    pub replans: &'a [Replan],
    /// Every model correction that kept the plan (continued from the observed state on
    /// the corrected model, it still landed).
    pub kept: &'a [Replan],
    /// The model correction at the end.
    pub estimate: Perturbation,
    /// The same, in words.
    pub estimate_label: String,
    /// Replans' wall-clock time: median and 95th percentile, s (null without replans).
    pub replan_wall_median_s: Option<f64>,
    /// 95th percentile.
    pub replan_wall_p95_s: Option<f64>,
    /// The first plan played open loop in the same world.
    pub open_loop: Option<&'a WorldResult<D>>,
    /// The first plan's own planning time, s.
    pub first_plan_s: f64,
}

impl<'a, const D: usize> ExecutionJson<'a, D> {
    /// The JSON view of `run`.
    pub fn new(settings: &'a Settings, run: &'a Execution<D>) -> Self {
        let walls: Vec<f64> = run.replans.iter().map(|r| r.wall_s).collect();
        let q = |f: f64| (!walls.is_empty()).then(|| crate::app::bench::quantile(&walls, f));
        ExecutionJson {
            settings,
            planned: run.first.success,
            closed_loop: run.closed.as_ref(),
            replans: &run.replans,
            kept: &run.kept,
            estimate: run.estimate,
            estimate_label: run.estimate.label(),
            replan_wall_median_s: q(0.5),
            replan_wall_p95_s: q(0.95),
            open_loop: run.open.as_ref(),
            first_plan_s: run.first.timings.total_s,
        }
    }
}

/// The run as a plan on `world`: its every step's ctrl, from the world's start.
pub fn world_plan<const D: usize>(world: &Scene<D>, run: &Execution<D>) -> Option<Plan<D>> {
    let c = run.closed.as_ref()?;
    let status = match (&c.robot_touch, c.at_rest) {
        (Some(t), _) => Status::RobotContact(t.clone()),
        (None, true) => Status::Settled,
        (None, false) => Status::StillMoving,
    };
    let last = c.rows.last()?;
    Some(Plan {
        success: c.success,
        failure: None,
        candidate: None,
        final_part: Vec::new(),
        tree: Default::default(),
        outcome: Some(Outcome {
            tip: c.final_tip,
            base: last.base,
            tip_error_m: c.tip_error_m,
            base_error_m: c.base_error_m,
            status,
            steps: c.rows.len(),
            robot_contact_n: c.robot_contact_n,
            arrival_tip_error_m: f64::NAN,
            settle_s: f64::NAN,
            dwell_steps: 0,
            phases: RolloutPhases::default(),
            off_path_m: 0.0,
        }),
        trajectory: c.rows.clone(),
        flown: Flown::default(),
        initial_qpos: c.initial_qpos.clone(),
        initial_qvel: vec![0.0; world.model.nv()],
        measured_start: false,
        ..run.first.clone()
    })
}

/// The human summary.
pub fn summary<const D: usize>(s: &Settings, run: &Execution<D>) -> String {
    use crate::app::words::count;
    let mut t = format!(
        "executed {} on {} in closed loop: {} Hz, latency {}, noise {}\n",
        s.scene,
        s.world,
        s.rate_hz,
        s.latency_s
            .map_or("as measured".into(), |l| format!("{:.0} ms", l * 1e3)),
        s.noise_sigma
    );
    let Some(c) = &run.closed else {
        return t + "  no plan on the model: nothing ran\n";
    };
    t += &format!("  closed loop: {}\n", verdict(c));
    t += &format!(
        "  {} and {} kept (deviation over {:.1} mm); model correction at the end: {}\n",
        count(run.replans.len(), "replan"),
        count(run.kept.len(), "plan"),
        s.deviation_m * 1e3,
        run.estimate.label()
    );
    for r in &run.replans {
        t += &format!(
            "    at {:.2} s: {}; correction {}; latency {:.0} ms{}{}\n",
            r.t_s,
            r.reason,
            r.correction_label,
            r.latency_s * 1e3,
            if r.hanging_end {
                "; to the hanging end (none at the goal base)"
            } else {
                ""
            },
            match &r.failure {
                None => String::new(),
                Some(f) => format!("; kept the old plan ({f})"),
            }
        );
    }
    if let Some(o) = &run.open {
        t += &format!("  open loop in the same world: {}\n", verdict(o));
    }
    t
}

/// One line of a world result.
fn verdict<const D: usize>(r: &WorldResult<D>) -> String {
    format!(
        "{}: tip {:.1} mm from the world's goal, {}, {}; {:.2} s",
        if r.success { "landed" } else { "missed" },
        r.tip_error_m * 1e3,
        if r.at_rest { "at rest" } else { "still moving" },
        r.robot_touch
            .as_ref()
            .map_or("no robot contact".into(), |t| format!("robot contact: {t}")),
        r.duration_s
    )
}
