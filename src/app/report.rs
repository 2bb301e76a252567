//! Plan -> `plan.json`, `trajectory.csv` (formats in docs/outputs.md), and
//! the writers of `--out` files.
use crate::app::words::count;
use crate::planner::flown::Flown;
use crate::planner::{Method, Plan, Timings};
use crate::sim::effort::ActuatorEffort;
use crate::sim::Status;
use crate::world::geometry::{axis_name, fmt_point, Point};
use crate::world::scene::Scene;
use serde::Serialize;
use std::io::{self, Write};
use std::path::Path;

/// The contents of `plan.json`.
#[derive(Debug, Serialize)]
pub struct PlanJson<'a> {
    /// Scene file.
    pub scene: String,
    /// Planner.
    pub method: Method,
    /// Seed.
    pub seed: u64,
    /// True only if the whole-plan simulation met the tolerance.
    pub success: bool,
    /// Why there is no plan.
    pub failure: Option<String>,
    /// Goal tip ((x, z), or (x, y, z) in a 3-D scene).
    pub goal_tip: Vec<f64>,
    /// X_a(g).
    pub actuated_goal: Vec<f64>,
    /// Tolerance on tip and base, m.
    pub tolerance_m: f64,
    /// Tip at the end of the verifying simulation.
    pub final_tip: Option<Vec<f64>>,
    /// Its distance from the goal tip, m.
    pub tip_error_m: Option<f64>,
    /// X_a at the end of the verifying simulation.
    pub final_base: Option<Vec<f64>>,
    /// Its distance from X_a(g), m.
    pub base_error_m: Option<f64>,
    /// How the verifying simulation ended.
    pub final_status: Option<&'a Status>,
    /// X_a(p).
    pub pseudo_goal: Option<Vec<f64>>,
    /// Via points of the contact phase p -> ... -> g (empty: straight).
    pub via_points: Vec<Vec<f64>>,
    /// Speed of the contact phase, m/s.
    pub transfer_speed_mps: Option<f64>,
    /// For a start inside C: the point outside C the plan first moves to.
    pub escape_point: Option<Vec<f64>>,
    /// The largest normal force between a robot geom and an obstacle in the verifying
    /// simulation, N (0 for a verified plan).
    pub max_robot_contact_force_n: f64,
    /// Longest wait for rest at a pseudo goal (or the escape point), s.
    pub max_dwell_s: f64,
    /// The actuated path.
    pub waypoints: Vec<Vec<f64>>,
    /// Rollouts simulated.
    pub rollouts: usize,
    /// Rollouts discarded because a robot geom touched an obstacle.
    pub rollouts_robot_contact: usize,
    /// Acceptance margin in force at the end (rollout tip error <= tolerance - margin), m.
    pub accept_margin_m: f64,
    /// MuJoCo steps over all rollouts.
    pub rollout_steps: usize,
    /// Rollout batches.
    pub batches: usize,
    /// Whole-plan simulations.
    pub verifications: usize,
    /// RRT iterations.
    pub rrt_iterations: usize,
    /// Contact phases tried again from the state a whole-plan simulation reached at p.
    pub retries: usize,
    /// Whether the real-state search ran out of whole-plan simulations and the paper's
    /// search (rest at p) made the plan.
    pub rest_fallback: bool,
    /// Nodes of the final RRT tree.
    pub rrt_nodes: usize,
    /// Steps of the verifying simulation (rows of trajectory.csv).
    pub sim_steps: usize,
    /// How the verifying simulation flew the commanded motion: each actuator's effort
    /// against its force limit, the largest distance of X_a off the commanded path, the
    /// peak speed of X_a.
    pub flown: FlownJson<'a>,
    /// Wall-clock time per phase.
    pub timings: &'a Timings,
    /// MuJoCo library version.
    pub mujoco_version: String,
    /// Simulation timestep, s.
    pub timestep_s: f64,
    /// qpos to set after mj_resetData before replaying trajectory.csv.
    pub initial_qpos: &'a [f64],
    /// qvel of the initial state (zeros but for a plan from a measured state).
    pub initial_qvel: &'a [f64],
    /// Whether the plan starts from a measured state (`plan --start`, `--start-key`,
    /// `--from`) rather than X_a at crrt_start with the part at rest.
    pub measured_start: bool,
    /// Actuator names: the ctrl columns of trajectory.csv.
    pub actuator_names: Vec<String>,
    /// Tip site name (a site tip only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tip_site: Option<&'a str>,
    /// A body or geom tip: its kind, name, offset or end and point in its frame.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tip_frame: Option<crate::world::tip::TipJson>,
    /// Reach of the underactuated part (C: every X_a within it of an obstacle), m.
    pub reach_m: f64,
    /// Obstacle geoms: name and MuJoCo shape.
    pub obstacles: Vec<ObstacleJson>,
    /// Robust planning (`--robust K`): the ensemble settings, each member's parameters and
    /// final tip error on the plan, the fraction within tolerance, the worst error. Absent
    /// without an ensemble.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub robust: Option<&'a crate::robust::RobustReport>,
}

/// `plan.json`'s `flown`.
#[derive(Debug, Serialize)]
pub struct FlownJson<'a> {
    /// Per actuator, in the order of `actuator_names`.
    pub actuators: Vec<ActuatorJson<'a>>,
    /// The largest distance from the simulated X_a to the commanded polyline
    /// (`waypoints`), m.
    pub max_path_deviation_m: f64,
    /// Simulated time of that largest distance, s.
    pub max_path_deviation_at_s: f64,
    /// The simulated X_a there.
    pub max_path_deviation_x_a: Vec<f64>,
    /// The largest speed of the simulated X_a over one step, m/s.
    pub peak_speed_mps: f64,
    /// The same in the contact phase (p to g), m/s.
    pub contact_peak_speed_mps: f64,
    /// The largest normal contact force between the part and a listed obstacle, N (a part
    /// struck into the obstacle shows here).
    pub part_obstacle_peak_force_n: f64,
    /// Simulated time of it, s.
    pub part_obstacle_peak_force_at_s: f64,
}

/// One actuator in `flown`: its name, then its [`ActuatorEffort`] (`force_limits`: its
/// forcerange, or a motor's ctrlrange times its gain, null if unlimited; `peak_force`, the
/// largest |actuator_force|; `peak_force_ratio`; `steps_at_limit`, within 0.1%;
/// `first_at_limit_s`).
#[derive(Debug, Serialize)]
pub struct ActuatorJson<'a> {
    /// Actuator name.
    pub name: String,
    /// What it gave.
    #[serde(flatten)]
    pub effort: &'a ActuatorEffort,
}

impl<'a> FlownJson<'a> {
    fn new<const D: usize>(scene: &Scene<D>, f: &'a Flown<D>) -> FlownJson<'a> {
        FlownJson {
            actuators: scene
                .actuator_names()
                .into_iter()
                .zip(&f.actuators)
                .map(|(name, effort)| ActuatorJson { name, effort })
                .collect(),
            max_path_deviation_m: f.max_deviation_m,
            max_path_deviation_at_s: f.max_deviation_at_s,
            max_path_deviation_x_a: f.max_deviation_x_a.to_vec(),
            peak_speed_mps: f.peak_speed_mps,
            contact_peak_speed_mps: f.contact_peak_speed_mps,
            part_obstacle_peak_force_n: f.part_obstacle_peak_n,
            part_obstacle_peak_force_at_s: f.part_obstacle_peak_at_s,
        }
    }
}

/// One obstacle in `plan.json`.
#[derive(Debug, Serialize)]
pub struct ObstacleJson {
    /// Geom name.
    pub name: String,
    /// MuJoCo shape (box, sphere, capsule, cylinder, ellipsoid, mesh, plane).
    pub shape: &'static str,
}

impl<'a> PlanJson<'a> {
    /// The JSON view of a plan.
    pub fn new<const D: usize>(scene: &'a Scene<D>, plan: &'a Plan<D>) -> PlanJson<'a> {
        let v = |p: &Point<D>| p.to_vec();
        let o = plan.outcome.as_ref();
        PlanJson {
            scene: scene.path.display().to_string(),
            method: plan.method,
            seed: plan.seed,
            success: plan.success,
            failure: plan.failure.as_ref().map(ToString::to_string),
            goal_tip: v(&scene.goal_tip),
            actuated_goal: v(&scene.goal_base),
            tolerance_m: scene.tolerance_m,
            final_tip: o.map(|o| v(&o.tip)),
            tip_error_m: o.map(|o| o.tip_error_m),
            final_base: o.map(|o| v(&o.base)),
            base_error_m: o.map(|o| o.base_error_m),
            final_status: o.map(|o| &o.status),
            pseudo_goal: plan.candidate.as_ref().map(|c| v(&c.p)),
            via_points: plan
                .candidate
                .as_ref()
                .map(|c| c.via.iter().map(v).collect())
                .unwrap_or_default(),
            transfer_speed_mps: plan.candidate.as_ref().map(|c| c.speed_mps),
            escape_point: scene.escape.as_ref().map(v),
            max_robot_contact_force_n: plan.max_robot_contact_n(),
            max_dwell_s: scene.limits.max_dwell_s,
            waypoints: plan.waypoints.iter().map(v).collect(),
            rollouts: plan.stats.rollouts,
            rollouts_robot_contact: plan.stats.rollouts_robot_contact,
            accept_margin_m: plan.accept_margin_m,
            rollout_steps: plan.stats.rollout_steps,
            batches: plan.stats.batches,
            verifications: plan.stats.verifications,
            rrt_iterations: plan.stats.rrt_iterations,
            retries: plan.stats.retries,
            rest_fallback: plan.stats.rest_fallback,
            rrt_nodes: plan.tree.nodes.len(),
            sim_steps: plan.trajectory.len(),
            flown: FlownJson::new(scene, &plan.flown),
            timings: &plan.timings,
            mujoco_version: crate::mujoco::version_string(),
            timestep_s: scene.model.timestep_s(),
            initial_qpos: &plan.initial_qpos,
            initial_qvel: &plan.initial_qvel,
            measured_start: plan.measured_start,
            actuator_names: scene.actuator_names(),
            tip_site: scene.tip.site_name(),
            tip_frame: scene.tip.json(),
            reach_m: scene.reach_m(),
            obstacles: scene
                .obstacles
                .iter()
                .map(|o| ObstacleJson {
                    name: o.name.clone(),
                    shape: o.solid.kind,
                })
                .collect(),
            robust: plan.robust.as_ref(),
        }
    }

    /// Pretty JSON text.
    pub fn to_string_pretty(&self) -> String {
        serde_json::to_string_pretty(self).expect("plan JSON has only serializable fields")
    }
}

/// Writes trajectory.csv: `step,t,<one column per actuator>,tip_x,tip_z` (`tip_x,tip_y,
/// tip_z` in a 3-D scene), one row per step of the verifying simulation (t after the step,
/// ctrl applied before it, tip after it).
pub fn write_trajectory_csv<const D: usize>(
    w: &mut impl Write,
    scene: &Scene<D>,
    plan: &Plan<D>,
) -> io::Result<()> {
    let names = scene.actuator_names();
    let tips: Vec<String> = (0..D)
        .map(|i| format!("tip_{}", axis_name::<D>(i)))
        .collect();
    writeln!(w, "step,t,{},{}", names.join(","), tips.join(","))?;
    for (i, r) in plan.trajectory.iter().enumerate() {
        write!(w, "{i},{:?}", r.t)?;
        for c in &r.ctrl {
            // {:?} prints the shortest text that parses back to the same f64: replay is exact.
            write!(w, ",{c:?}")?;
        }
        for c in &r.tip {
            write!(w, ",{c:?}")?;
        }
        writeln!(w)?;
    }
    Ok(())
}

/// Writes `bytes` to `dir/name` alone: through a uniquely named temporary in `dir`
/// (fsynced), a rename, and an fsync of `dir`, so a failure or a crash leaves no partial
/// file under `name`. A set of files that belong together goes through
/// [`crate::app::publish::publish`] instead.
pub fn write_atomic(dir: &Path, name: &str, bytes: &[u8]) -> io::Result<()> {
    crate::app::publish::write_atomic(dir, name, bytes)
}

/// The files of a plan's set, in the manifest's order.
pub const PLAN_FILES: [&str; 3] = ["plan.json", "trajectory.csv", "plan.svg"];

/// The trace `plan --trace` adds to the plan's set ([`crate::app::trace`]).
pub const TRACE_FILE: &str = "trace.json";

/// Publishes plan.json, trajectory.csv and plan.svg (and `extra` files, such as
/// [`TRACE_FILE`]) into `dir` (created if needed) as one set of the `plan` command with its
/// `manifest.json` ([`crate::app::publish`]); `svg` is [`crate::app::plot::plan_svg`]'s.
/// `force`: replace another command's set or files no set of `dir` names. The scene's
/// files ([`Scene::inputs`]) are never replaced.
pub fn write_plan_set<const D: usize>(
    dir: &Path,
    scene: &Scene<D>,
    plan: &Plan<D>,
    svg: &str,
    extra: &[(&str, &[u8])],
    force: bool,
) -> io::Result<crate::app::publish::Manifest> {
    write_set_of("plan", dir, scene, plan, svg, extra, &scene.inputs(), force)
}

/// [`write_plan_set`] as `command`'s set, which reads `inputs`.
#[allow(clippy::too_many_arguments)]
pub fn write_set_of<const D: usize>(
    command: &str,
    dir: &Path,
    scene: &Scene<D>,
    plan: &Plan<D>,
    svg: &str,
    extra: &[(&str, &[u8])],
    inputs: &[std::path::PathBuf],
    force: bool,
) -> io::Result<crate::app::publish::Manifest> {
    let json = PlanJson::new(scene, plan).to_string_pretty();
    let mut csv = Vec::new();
    write_trajectory_csv(&mut csv, scene, plan)?;
    let claim = crate::app::publish::Claim {
        command,
        force,
        inputs,
    };
    let mut files: Vec<(&str, &[u8])> = vec![
        ("plan.json", json.as_bytes()),
        ("trajectory.csv", &csv),
        ("plan.svg", svg.as_bytes()),
    ];
    files.extend_from_slice(extra);
    crate::app::publish::publish(dir, &claim, &files)
}

/// Draws plan.svg and publishes it with plan.json and trajectory.csv ([`write_plan_set`]).
pub fn write_plan_files<const D: usize>(
    dir: &Path,
    scene: &Scene<D>,
    plan: &Plan<D>,
) -> io::Result<crate::app::publish::Manifest> {
    let svg = crate::app::plot::plan_svg(scene, plan)
        .map_err(|e| io::Error::other(format!("drawing plan.svg: {e}")))?;
    write_plan_set(dir, scene, plan, &svg, &[], false)
}

/// The summary's line of times, ms: every phase with what ran in it, the whole-plan
/// simulation counted whole even where it ran beside the rollouts (the phases then
/// overlap: their sum exceeds the total).
fn timing_line(t: &crate::planner::Timings, members: &str) -> String {
    let sim = t.verify_s + t.verify_beside_s;
    let beside = if t.verify_beside_s > 0.0 {
        format!(
            " ({:.1} of it beside the rollouts, on another core: the phases overlap)",
            1e3 * t.verify_beside_s
        )
    } else {
        String::new()
    };
    format!(
        "  time {:.1} ms: rollouts {:.1}, RRT {:.1}, whole-plan simulation {:.1}{beside}{members}\n",
        1e3 * t.total_s,
        1e3 * t.rollouts_s,
        1e3 * t.rrt_s,
        1e3 * sim
    )
}

/// The summary's lines on how the verifying simulation flew the plan: the speed and the
/// path flown, and a warning for each actuator that reached its force limit and for a
/// path left by more than the tolerance.
fn flown_lines<const D: usize>(scene: &Scene<D>, plan: &Plan<D>) -> String {
    let f = &plan.flown;
    if plan.trajectory.is_empty() {
        return String::new();
    }
    let mut s = format!(
        "  flown: X_a at up to {:.2} m/s ({:.2} m/s from p to g), at most {:.4} m off the commanded path; the part met the obstacles with at most {:.1} N\n",
        f.peak_speed_mps, f.contact_peak_speed_mps, f.max_deviation_m, f.part_obstacle_peak_n
    );
    for (name, a) in scene.actuator_names().iter().zip(&f.actuators) {
        if let (Some(t), Some(r)) = (a.first_at_limit_s, a.peak_ratio) {
            s += &format!(
                "  warning: actuator `{name}` was at its force limit for {} steps from t = {t:.2} s (peak |force| {:.1}, {:.0}% of the limit): the motion asks more than it can give\n",
                a.steps_at_limit,
                a.peak_force,
                100.0 * r
            );
        }
    }
    if f.max_deviation_m > scene.tolerance_m {
        s += &format!(
            "  warning: X_a left the commanded path by {:.3} m at t = {:.2} s (at {}), more than the tolerance of {} m\n",
            f.max_deviation_m,
            f.max_deviation_at_s,
            fmt_point(f.max_deviation_x_a),
            scene.tolerance_m
        );
    }
    s
}

/// The summary's line on a measured start (none for the scene's start at rest).
fn start_line<const D: usize>(scene: &Scene<D>, plan: &Plan<D>) -> String {
    if !plan.measured_start {
        return String::new();
    }
    let speed = plan.initial_qvel.iter().map(|v| v * v).sum::<f64>().sqrt();
    let escape = scene.escape.map_or(String::new(), |e| {
        format!(" (inside C: first out to {})", fmt_point(e))
    });
    format!(
        "  from a measured state: X_a {}{escape}, |qvel| {speed:.3}\n",
        fmt_point(scene.start)
    )
}

/// The summary's lines on the real-state search's retries and fallback.
fn search_lines<const D: usize>(plan: &Plan<D>) -> String {
    let mut s = String::new();
    if plan.stats.retries > 0 {
        s += &format!(
            "  {} tried again from the state reached at p before the one flown\n",
            count(plan.stats.retries, "contact phase")
        );
    }
    if plan.stats.rest_fallback {
        s += "  no contact phase from the real state at p laid the part in place: planned by the paper's rule (rest at p)\n";
    }
    s
}

/// The human summary printed by `plan`.
pub fn summary<const D: usize>(scene: &Scene<D>, plan: &Plan<D>) -> String {
    let mut s = format!(
        "{} on {} (seed {}): {}\n",
        plan.method.label(),
        scene.path.display(),
        plan.seed,
        if plan.success {
            "verified plan"
        } else {
            "no plan"
        }
    );
    if let Some(o) = &plan.outcome {
        if o.tip_error_m.is_finite() {
            s += &format!(
                "  simulated tip {}, error {:.4} m; base error {:.4} m; tolerance {} m\n",
                fmt_point(o.tip),
                o.tip_error_m,
                o.base_error_m,
                scene.tolerance_m
            );
        } else {
            s += "  the whole-plan simulation stopped before the end (see the reason)\n";
        }
        if o.robot_contact_n > 0.0 {
            s += &format!(
                "  largest robot-obstacle contact force {:.1} N\n",
                o.robot_contact_n
            );
        }
    }
    if let Some(e) = scene.escape {
        s += &format!("  start inside C: first moves out to {}\n", fmt_point(e));
    }
    if let Some(c) = &plan.candidate {
        let via: String = c
            .via
            .iter()
            .map(|&w| format!(" -> {}", fmt_point(w)))
            .collect();
        s += &format!(
            "  pseudo goal {}{via} -> g, speed cap {:.2} m/s\n",
            fmt_point(c.p),
            c.speed_mps
        );
    }
    s += &start_line(scene, plan);
    s += &flown_lines(scene, plan);
    s += &format!(
        "  {}; {} in {}; {}; the plan is {}\n",
        count(plan.waypoints.len(), "waypoint"),
        count(plan.stats.rollouts, "rollout"),
        count(plan.stats.batches, "batch"),
        count(plan.stats.verifications, "whole-plan simulation"),
        count(plan.trajectory.len(), "step"),
    );
    s += &search_lines(plan);
    if let Some(r) = &plan.robust {
        let k = r.config.as_ref().map_or(0, |c| c.members);
        if r.members.is_empty() {
            s += &format!("  robust over {k} perturbed models: no plan reached the ensemble\n");
        } else {
            s += &format!(
                "  robust over {k} perturbed models: {:.0}% within tolerance, worst tip error {:.4} m; rejected {} by rollouts, {} whole, {} by arrival\n",
                100.0 * r.fraction_within,
                r.worst_tip_error_m,
                count(r.rejected_by_rollouts, "candidate"),
                count(r.rejected_whole_plans, "plan"),
                r.rejected_by_arrival
            );
        }
    }
    let t = &plan.timings;
    let members = if plan.robust.is_some() {
        format!(
            "; member rollouts of rejected candidates {:.1}",
            1e3 * t.members_s
        )
    } else {
        String::new()
    };
    s += &timing_line(t, &members);
    if let Some(f) = &plan.failure {
        s += &format!("  reason: {f}\n");
    }
    s
}
