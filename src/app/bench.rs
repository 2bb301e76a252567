//! The `bench` job: N seeded trials of each method on one scene, summarised as the paper's
//! Table I (plus median and p90 plan time, rollouts per plan and final tip error).
use crate::app::shard::{seed_range, ShardInfo};
use crate::app::words::count;
use crate::planner::{self, Method, PlanConfig, PlanError, Timings};
use crate::world::scene::Scene;
use serde::{Deserialize, Serialize};

/// One trial.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Trial {
    /// Planner.
    pub method: Method,
    /// Seed.
    pub seed: u64,
    /// Verified by the whole-plan simulation.
    pub success: bool,
    /// Planning wall-clock time, s.
    pub time_s: f64,
    /// Time per phase.
    pub timings: Timings,
    /// Rollouts simulated.
    pub rollouts: usize,
    /// MuJoCo steps over all rollouts.
    pub rollout_steps: usize,
    /// MuJoCo steps by phase: rollouts waiting at p, rollouts moving, rollouts settling,
    /// whole-plan simulations, ensemble members (rollouts and replays).
    pub phase_steps: [usize; 5],
    /// The whole-plan simulations' steps by phase: to the end of the path, wait at p,
    /// contact phase, settle.
    pub verify_phase_steps: [usize; 4],
    /// Final tip error of the verifying simulation, m (None if nothing was simulated).
    pub tip_error_m: Option<f64>,
    /// Largest robot-obstacle contact force of the verifying simulation, N.
    pub robot_contact_n: f64,
    /// Via points of the chosen contact phase.
    pub via_points: usize,
    /// Why it failed.
    pub failure: Option<String>,
    /// With `--robust K`: the fraction of ensemble members on which the final plan landed
    /// within tolerance.
    pub ensemble_within: Option<f64>,
    /// Every MuJoCo step the plan took: rollouts, whole-plan simulations, ensemble members.
    #[serde(default)]
    pub steps: usize,
    /// The verified motion's duration, s: the whole-plan simulation to the end of its
    /// contact phase, the settle left out (None without a verified plan).
    #[serde(default)]
    pub motion_s: Option<f64>,
    /// The verified plan's commanded path length, m (None without one).
    #[serde(default)]
    pub path_m: Option<f64>,
    /// How far X_a flew off the commanded path in the verifying simulation, m (`plan.json`'s
    /// `flown`; None without a verified plan).
    #[serde(default)]
    pub flown_off_path_m: Option<f64>,
    /// X_a's peak speed in the verifying simulation, m/s (None without a verified plan).
    #[serde(default)]
    pub flown_peak_speed_mps: Option<f64>,
    /// A verified plan whose X_a flew off the commanded path by more than the scene's
    /// tolerance (the summary's warning).
    #[serde(default)]
    pub flown_off_path: bool,
    /// The verifying simulation's largest part-obstacle normal contact force, N (`plan.json`'s
    /// `flown`; None if nothing was simulated).
    #[serde(default)]
    pub part_obstacle_peak_n: Option<f64>,
    /// The verified motion's phases, s: to p (the path, with the move out of C), the wait
    /// at p, the crossing of C (the contact phase), the settle at the goal (None without a
    /// verified plan; a peer's or the baseline's motion is all "to p").
    #[serde(default)]
    pub motion_phases_s: Option<[f64; 4]>,
}

/// Table I row for one method.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    /// Planner.
    pub method: Method,
    /// Trials run.
    pub total: usize,
    /// Verified successes.
    pub successes: usize,
    /// Mean plan time, s.
    pub mean_time_s: f64,
    /// Median plan time, s.
    pub median_time_s: f64,
    /// 90th-percentile plan time, s.
    pub p90_time_s: f64,
    /// Mean rollouts per plan.
    pub rollouts_per_plan: f64,
    /// Mean final tip error over trials that simulated a plan, m.
    pub mean_tip_error_m: f64,
    /// Median time per phase, s: rollouts, RRT, whole-plan simulation (wherever it ran:
    /// `verify_s + verify_beside_s`, so the phases overlap where it ran beside the
    /// rollouts).
    pub median_phase_s: [f64; 3],
    /// Rollout throughput over all trials: MuJoCo steps per second of rollout phase.
    pub rollout_steps_per_s: f64,
    /// Largest robot-obstacle contact force of any verified plan, N (0 by design).
    pub max_contact_verified_n: f64,
    /// Largest robot-obstacle contact force of any whole-plan simulation, verified or not, N.
    pub max_contact_any_n: f64,
    /// With `--robust K`: the mean fraction of ensemble members within tolerance over the
    /// trials whose plan reached the ensemble (NaN: none did, or no ensemble).
    pub ensemble_within: f64,
    /// Mean MuJoCo steps per plan by phase (see [`Trial::phase_steps`]).
    pub mean_phase_steps: [f64; 5],
    /// Mean whole-plan simulation steps per plan by phase (see
    /// [`Trial::verify_phase_steps`]).
    pub mean_verify_phase_steps: [f64; 4],
    /// Median MuJoCo steps per plan, everything counted ([`Trial::steps`]).
    pub median_steps: f64,
    /// Median verified motion duration, s, over the successes.
    pub median_motion_s: f64,
    /// Median verified path length, m, over the successes.
    pub median_path_m: f64,
    /// Successes whose X_a flew off the commanded path by more than the tolerance (the
    /// summary's warning; the carrier knocked off its path, by an impact say).
    pub flown_off_path: usize,
    /// Median of X_a's peak speed over the successes, m/s.
    pub median_flown_peak_speed_mps: f64,
    /// Median over the successes of the verifying simulation's largest part-obstacle
    /// normal contact force, N: how hard the method lays the part on the obstacle.
    pub median_part_obstacle_peak_n: f64,
    /// The largest of those forces, N.
    pub max_part_obstacle_peak_n: f64,
    /// Medians over the successes of the motion's phases, s: to p, the wait at p, the
    /// crossing, the settle (see [`Trial::motion_phases_s`]).
    pub median_motion_phases_s: [f64; 4],
}

/// Everything a bench measured.
#[derive(Debug, Clone, Serialize)]
pub struct BenchReport {
    /// Scene file.
    pub scene: String,
    /// Rollout threads.
    pub threads: usize,
    /// One row per method.
    pub summary: Vec<Summary>,
    /// One record per trial.
    pub trials: Vec<Trial>,
    /// With `--shard I/N`: which shard of which run (absent otherwise).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub shard: Option<ShardInfo>,
}

/// Runs the trials of `seeds` (seed, seed+1, ... for a whole run) of each method;
/// `progress` is called after each trial. Once `base.cancel` is set no further trial
/// starts: the report then holds the trials finished before it (the caller, which set
/// the flag, discards it).
pub fn run<const D: usize>(
    scene: &Scene<D>,
    methods: &[Method],
    seeds: &[u64],
    base: &PlanConfig,
    mut progress: impl FnMut(),
) -> Result<BenchReport, PlanError> {
    let mut all = Vec::new();
    'methods: for &method in methods {
        for &seed in seeds {
            if base.cancelled() {
                break 'methods;
            }
            let t = trial(scene, method, seed, base)?;
            if base.cancelled() {
                // Cut short by the flag: not a trial of the method.
                break 'methods;
            }
            all.push(t);
            progress();
        }
    }
    Ok(report(
        scene.path.display().to_string(),
        base.threads,
        methods,
        all,
    ))
}

/// The report of `trials` (method by method in the order of `methods`, each by seed):
/// the summaries recomputed from the trials alone, as `merge` does for shards.
pub fn report(
    scene: String,
    threads: usize,
    methods: &[Method],
    trials: Vec<Trial>,
) -> BenchReport {
    let summary = methods.iter().map(|&m| summarise(m, &trials)).collect();
    BenchReport {
        scene,
        threads,
        summary,
        trials,
        shard: None,
    }
}

/// The footer line under a bench's table: the trials, seeds and threads of the run.
pub fn footer(trials: usize, seed: u64, threads: usize) -> String {
    format!(
        "{} per method and scene, {}, {}\n",
        count(trials, "trial"),
        seed_range(seed, trials),
        count(threads, "thread")
    )
}

/// One trial: `method` planned with `seed`.
fn trial<const D: usize>(
    scene: &Scene<D>,
    method: Method,
    seed: u64,
    base: &PlanConfig,
) -> Result<Trial, PlanError> {
    let cfg = PlanConfig {
        method,
        seed,
        ..base.clone()
    };
    let p = planner::plan(scene, &cfg)?;
    let member_steps = p.robust.as_ref().map_or(0, |r| r.member_steps);
    let v = p.stats.last_verify_phases;
    let motion_end = v.path + v.dwell + v.contact;
    let motion_s = (p.success && motion_end > 0)
        .then(|| p.trajectory.get(motion_end - 1).map(|r| r.t))
        .flatten();
    let path_m = p.success.then(|| {
        p.waypoints
            .windows(2)
            .map(|w| crate::world::geometry::dist(w[0], w[1]))
            .sum()
    });
    Ok(Trial {
        method,
        seed: cfg.seed,
        success: p.success,
        time_s: p.timings.total_s,
        timings: p.timings.clone(),
        rollouts: p.stats.rollouts,
        rollout_steps: p.stats.rollout_steps,
        phase_steps: [
            p.stats.rollout_phases.dwell,
            p.stats.rollout_phases.contact,
            p.stats.rollout_phases.settle,
            p.stats.verify_steps,
            p.robust.as_ref().map_or(0, |r| r.member_steps),
        ],
        verify_phase_steps: p.stats.verify_phases.to_array(),
        tip_error_m: p
            .outcome
            .as_ref()
            .map(|o| o.tip_error_m)
            .filter(|e| e.is_finite()),
        robot_contact_n: p.max_robot_contact_n(),
        via_points: p.candidate.as_ref().map_or(0, |c| c.via.len()),
        failure: p.failure.as_ref().map(ToString::to_string),
        ensemble_within: p
            .robust
            .as_ref()
            .filter(|r| !r.members.is_empty())
            .map(|r| r.fraction_within),
        steps: p.stats.rollout_steps + p.stats.verify_steps + member_steps,
        motion_s,
        path_m,
        flown_off_path_m: p.success.then_some(p.flown.max_deviation_m),
        flown_peak_speed_mps: p.success.then_some(p.flown.peak_speed_mps),
        flown_off_path: p.success && p.flown.max_deviation_m > scene.tolerance_m,
        part_obstacle_peak_n: (!p.trajectory.is_empty()).then_some(p.flown.part_obstacle_peak_n),
        motion_phases_s: p.success.then(|| {
            let dt = scene.model.timestep_s();
            v.to_array().map(|n| n as f64 * dt)
        }),
    })
}

/// The mean of a sample; NaN (`null` in JSON, "-" in the tables) for none, as
/// [`quantile`].
pub fn mean(v: impl Iterator<Item = f64>) -> f64 {
    let (sum, n) = v.fold((0.0, 0usize), |(s, n), x| (s + x, n + 1));
    if n == 0 {
        f64::NAN
    } else {
        sum / n as f64
    }
}

/// The part-obstacle peak forces of the verified trials, N.
fn verified_forces(t: &[&Trial]) -> Vec<f64> {
    t.iter()
        .filter(|t| t.success)
        .filter_map(|t| t.part_obstacle_peak_n)
        .collect()
}

/// The q-quantile (0..1) of a sample, by linear interpolation.
pub fn quantile(values: &[f64], q: f64) -> f64 {
    if values.is_empty() {
        return f64::NAN;
    }
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let pos = q * (v.len() - 1) as f64;
    let (lo, hi) = (pos.floor() as usize, pos.ceil() as usize);
    v[lo] + (pos - lo as f64) * (v[hi] - v[lo])
}

fn summarise(method: Method, all: &[Trial]) -> Summary {
    let t: Vec<&Trial> = all.iter().filter(|t| t.method == method).collect();
    let times: Vec<f64> = t.iter().map(|t| t.time_s).collect();
    let errs: Vec<f64> = t.iter().filter_map(|t| t.tip_error_m).collect();
    let phase = |f: fn(&Timings) -> f64| {
        quantile(&t.iter().map(|t| f(&t.timings)).collect::<Vec<_>>(), 0.5)
    };
    Summary {
        method,
        total: t.len(),
        successes: t.iter().filter(|t| t.success).count(),
        mean_time_s: mean(times.iter().copied()),
        median_time_s: quantile(&times, 0.5),
        p90_time_s: quantile(&times, 0.9),
        rollouts_per_plan: mean(t.iter().map(|t| t.rollouts as f64)),
        mean_tip_error_m: mean(errs.iter().copied()),
        median_phase_s: [
            phase(|p| p.rollouts_s),
            phase(|p| p.rrt_s),
            phase(|p| p.verify_s + p.verify_beside_s),
        ],
        max_contact_verified_n: t
            .iter()
            .filter(|t| t.success)
            .map(|t| t.robot_contact_n)
            .fold(0.0, f64::max),
        max_contact_any_n: t.iter().map(|t| t.robot_contact_n).fold(0.0, f64::max),
        mean_phase_steps: std::array::from_fn(|k| mean(t.iter().map(|t| t.phase_steps[k] as f64))),
        mean_verify_phase_steps: std::array::from_fn(|k| {
            mean(t.iter().map(|t| t.verify_phase_steps[k] as f64))
        }),
        median_steps: quantile(&t.iter().map(|t| t.steps as f64).collect::<Vec<_>>(), 0.5),
        median_motion_s: quantile(
            &t.iter().filter_map(|t| t.motion_s).collect::<Vec<_>>(),
            0.5,
        ),
        median_path_m: quantile(&t.iter().filter_map(|t| t.path_m).collect::<Vec<_>>(), 0.5),
        flown_off_path: t.iter().filter(|t| t.flown_off_path).count(),
        median_flown_peak_speed_mps: quantile(
            &t.iter()
                .filter_map(|t| t.flown_peak_speed_mps)
                .collect::<Vec<_>>(),
            0.5,
        ),
        median_part_obstacle_peak_n: quantile(&verified_forces(&t), 0.5),
        max_part_obstacle_peak_n: verified_forces(&t).into_iter().fold(f64::NAN, f64::max),
        median_motion_phases_s: std::array::from_fn(|k| {
            let v: Vec<f64> = t
                .iter()
                .filter_map(|t| t.motion_phases_s)
                .map(|p| p[k])
                .collect();
            quantile(&v, 0.5)
        }),
        ensemble_within: mean(t.iter().filter_map(|t| t.ensemble_within)),
        rollout_steps_per_s: {
            let secs: f64 = t.iter().map(|t| t.timings.rollouts_s).sum();
            let steps: usize = t.iter().map(|t| t.rollout_steps).sum();
            if secs > 0.0 {
                steps as f64 / secs
            } else {
                f64::NAN
            }
        },
    }
}

impl BenchReport {
    /// The Markdown table: Table I's columns, then the extra measurements.
    pub fn markdown(&self) -> String {
        let mut s = String::from(
            "| method | total tests | success | avg time (s) | median (ms) | p90 (ms) | rollouts/plan | mean tip error (m) | median rollouts / rrt / verify (ms) | rollout steps/s | ensemble within | median steps/plan | median motion (s, m) | flown off path / peak speed (m/s) | part-obstacle force, median / max (N) |\n\
             |---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
        );
        for r in &self.summary {
            s += &format!(
                "| {} | {} | {} | {} | {} | {} | {} | {} | {} / {} / {} | {} | {} | {} | {} / {} | {} / {} | {} / {} |\n",
                r.method.label(),
                r.total,
                r.successes,
                num(r.mean_time_s, 4),
                num(1e3 * r.median_time_s, 2),
                num(1e3 * r.p90_time_s, 2),
                num(r.rollouts_per_plan, 1),
                num(r.mean_tip_error_m, 4),
                num(1e3 * r.median_phase_s[0], 2),
                num(1e3 * r.median_phase_s[1], 2),
                num(1e3 * r.median_phase_s[2], 2),
                num(r.rollout_steps_per_s, 0),
                percent(r.ensemble_within),
                steps(r.median_steps),
                num(r.median_motion_s, 1),
                num(r.median_path_m, 2),
                r.flown_off_path,
                num(r.median_flown_peak_speed_mps, 2),
                num(r.median_part_obstacle_peak_n, 1),
                num(r.max_part_obstacle_peak_n, 1),
            );
        }
        s += &self.phases_table();
        s += &self.steps_table(
            "MuJoCo steps per plan (mean), where the time goes",
            &[
                "rollouts: wait at p",
                "rollouts: contact phase",
                "rollouts: settle",
                "whole-plan simulations",
                "ensemble members",
            ],
            |r| r.mean_phase_steps.to_vec(),
        );
        s += &self.steps_table(
            "Whole-plan simulation steps per plan (mean), by phase",
            &[
                "to the end of the path",
                "wait at p",
                "contact phase",
                "settle at the goal",
            ],
            |r| r.mean_verify_phase_steps.to_vec(),
        );
        s
    }

    /// The verified motions' phases per method (medians, s).
    fn phases_table(&self) -> String {
        let mut s = String::from(
            "\nVerified motion by phase (median s): to p, wait at p, crossing, settle:\n\n| method | to p | wait | crossing | settle | motion |\n|---|---|---|---|---|---|\n",
        );
        for r in &self.summary {
            let [to_p, wait, cross, settle] = r.median_motion_phases_s;
            s += &format!(
                "| {} | {} | {} | {} | {} | {} |\n",
                r.method.label(),
                num(to_p, 2),
                num(wait, 2),
                num(cross, 2),
                num(settle, 2),
                num(r.median_motion_s, 2)
            );
        }
        s
    }

    /// A Markdown table of step counts per method, each with its share of the row.
    fn steps_table(
        &self,
        title: &str,
        columns: &[&str],
        steps: impl Fn(&Summary) -> Vec<f64>,
    ) -> String {
        let mut s = format!("\n{title}:\n\n| method | {} |\n|---|", columns.join(" | "));
        s += &"---|".repeat(columns.len());
        s += "\n";
        for r in &self.summary {
            let p = steps(r);
            let total: f64 = p.iter().sum();
            let cells: Vec<String> = p
                .iter()
                .map(|v| match v.is_finite() {
                    true => format!("{v:.0} ({:.0}%)", 100.0 * v / total.max(1.0)),
                    false => "-".into(),
                })
                .collect();
            s += &format!("| {} | {} |\n", r.method.label(), cells.join(" | "));
        }
        s
    }
}

/// A number with `digits` decimals, or "-" where there is none (nothing was measured).
pub(crate) fn num(v: f64, digits: usize) -> String {
    if v.is_finite() {
        format!("{v:.digits$}")
    } else {
        "-".into()
    }
}

/// A step count in three significant figures (2.65e3), or "-".
fn steps(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.2e}")
    } else {
        "-".into()
    }
}

/// A fraction as a percentage, or "-".
fn percent(v: f64) -> String {
    if v.is_finite() {
        format!("{:.1}%", 100.0 * v)
    } else {
        "-".into()
    }
}

/// Each scene's label in a suite: the shortest tail of its path (the file name, else
/// with as many folders as it takes) that no other scene's path ends with; a scene given
/// twice gets ` #2`, ` #3`, ... after its path.
pub fn labels(scenes: &[String]) -> Vec<String> {
    let parts: Vec<Vec<String>> = scenes
        .iter()
        .map(|s| {
            let p = std::path::Path::new(s);
            let v: Vec<String> = p.iter().map(|c| c.to_string_lossy().into_owned()).collect();
            v.into_iter().rev().collect()
        })
        .collect();
    let tail = |i: usize, k: usize| -> String {
        let v: Vec<&str> = parts[i].iter().take(k).rev().map(String::as_str).collect();
        v.join("/")
    };
    let mut out: Vec<String> = Vec::new();
    for (i, p) in parts.iter().enumerate() {
        let n = p.len().max(1);
        let unique = |k: usize| (0..scenes.len()).all(|j| j == i || tail(j, k) != tail(i, k));
        let label = (1..=n)
            .find(|&k| unique(k))
            .map_or_else(|| tail(i, n), |k| tail(i, k));
        let copies = out
            .iter()
            .filter(|l| l.split(" #").next() == Some(&label))
            .count();
        out.push(if copies == 0 {
            label
        } else {
            format!("{label} #{}", copies + 1)
        });
    }
    out
}

/// One row per scene and method: the suite table.
pub fn suite_markdown(reports: &[BenchReport]) -> String {
    let mut s = String::from(
        "| scene | method | success | median (ms) | p90 (ms) | rollouts/plan | mean tip error (m) | max robot contact, verified / any (N) | ensemble within | median steps/plan | median motion (s, m) | flown off path | part-obstacle force, median (N) |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    let scenes: Vec<String> = reports.iter().map(|r| r.scene.clone()).collect();
    for (rep, name) in reports.iter().zip(labels(&scenes)) {
        for r in &rep.summary {
            s += &format!(
                "| {name} | {} | {}/{} | {} | {} | {} | {} | {:.1} / {:.1} | {} | {} | {} / {} | {} | {} |\n",
                r.method.label(),
                r.successes,
                r.total,
                num(1e3 * r.median_time_s, 1),
                num(1e3 * r.p90_time_s, 1),
                num(r.rollouts_per_plan, 1),
                num(r.mean_tip_error_m, 4),
                r.max_contact_verified_n,
                r.max_contact_any_n,
                percent(r.ensemble_within),
                steps(r.median_steps),
                num(r.median_motion_s, 1),
                num(r.median_path_m, 2),
                r.flown_off_path,
                num(r.median_part_obstacle_peak_n, 1),
            );
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::labels;

    #[test]
    fn labels_tell_scenes_of_one_name_apart() {
        let s = |v: &[&str]| v.iter().map(|x| x.to_string()).collect::<Vec<_>>();
        assert_eq!(
            labels(&s(&["m/a/p.xml", "m/b/p.xml", "m/q.xml"])),
            ["a/p.xml", "b/p.xml", "q.xml"]
        );
        assert_eq!(
            labels(&s(&["x/p.xml", "x/p.xml"])),
            ["x/p.xml", "x/p.xml #2"]
        );
    }

    #[test]
    fn quantiles_interpolate() {
        let v = [4.0, 1.0, 3.0, 2.0];
        assert_eq!(super::quantile(&v, 0.5), 2.5);
        assert_eq!(super::quantile(&v, 0.0), 1.0);
        assert_eq!(super::quantile(&v, 1.0), 4.0);
    }
}
