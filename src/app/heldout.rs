//! The `robustness` job: plan N seeds nominally and robustly (interleaved, in one run),
//! then replay every verified plan open loop on a held-out grid of perturbed models (one
//! parameter changed per cell, none of them drawn for planning), and count the (plan,
//! cell) pairs that still land within tolerance.
use crate::app::bench::{mean, num, quantile};
use crate::app::shard::ShardInfo;
use crate::closed::{execute_plan, ExecConfig, ExecError, RunError};
use crate::planner::{self, PlanConfig, PlanError};
use crate::robust::{perturbed_scene, replay_on, Member, Perturbation};
use crate::world::scene::Scene;
use serde::{Deserialize, Serialize};

/// One plan's record.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct PlanRecord {
    /// Seed.
    pub seed: u64,
    /// Verified (for the robust mode: on its ensemble too).
    pub success: bool,
    /// Planning wall-clock time, s.
    pub time_s: f64,
    /// Rollouts of candidates on the nominal model.
    pub rollouts: usize,
    /// Simulations on ensemble members (rollouts and whole-plan replays).
    pub member_sims: usize,
    /// The held-out cells it fails (labels), if verified.
    pub failed_cells: Vec<String>,
    /// With `--closed-loop`: the cells its closed-loop run fails.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub closed_failed_cells: Option<Vec<String>>,
    /// With `--closed-loop`: per cell, the closed loop's motion time over the open
    /// loop's in the same world.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub closed_motion_ratios: Vec<f64>,
    /// With `--closed-loop`: replans over all its cells.
    #[serde(default)]
    pub closed_replans: usize,
}

/// One held-out cell's tally.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CellRecord {
    /// What the cell changes.
    pub label: String,
    /// The cell's parameters.
    pub perturbation: Perturbation,
    /// Verified plans landing within tolerance in it.
    pub within: usize,
    /// With `--closed-loop`: verified plans whose closed-loop run lands in it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub closed_within: Option<usize>,
}

/// One scene and planning mode.
#[derive(Debug, Clone, Serialize)]
pub struct ModeReport {
    /// Scene file.
    pub scene: String,
    /// "nominal" or "robust K".
    pub mode: String,
    /// Ensemble size (0: nominal).
    pub members: usize,
    /// Seeds planned.
    pub seeds: usize,
    /// Verified plans.
    pub successes: usize,
    /// Median plan time, s.
    pub median_time_s: f64,
    /// 90th-percentile plan time, s.
    pub p90_time_s: f64,
    /// Mean nominal rollouts per plan.
    pub rollouts_per_plan: f64,
    /// Mean member simulations per plan.
    pub member_sims_per_plan: f64,
    /// (verified plan, cell) pairs within tolerance.
    pub pairs_within: usize,
    /// (verified plan, cell) pairs.
    pub pairs: usize,
    /// Verified plans that fail at least one cell.
    pub plans_failing_any: usize,
    /// With `--closed-loop`: (verified plan, cell) pairs landed in closed loop.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub closed_pairs_within: Option<usize>,
    /// With `--closed-loop`: the median, over pairs, of closed-loop motion time over
    /// open-loop motion time in the same world.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub closed_motion_ratio: Option<f64>,
    /// Per cell.
    pub cells: Vec<CellRecord>,
    /// Per plan.
    pub plans: Vec<PlanRecord>,
    /// With `--shard I/N`: which shard of which run (absent otherwise).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub shard: Option<ShardInfo>,
}

/// Plans the seeds of `seeds` with `base` nominally and with an ensemble of `k`
/// members, and replays each verified plan on the held-out grid; `progress` is called
/// after each seed. Once `base.cancel` is set no further plan or replay starts, and the
/// seed it cut short is left out (the caller, which set the flag, discards the report).
pub fn run<const D: usize>(
    scene: &Scene<D>,
    base: &PlanConfig,
    seeds: &[u64],
    k: usize,
    closed: Option<&ExecConfig>,
    mut progress: impl FnMut(),
) -> Result<Vec<ModeReport>, PlanError> {
    let grid: Vec<Member> = Perturbation::held_out_grid(D)
        .into_iter()
        .map(|p| Member::new(scene, p))
        .collect::<Result<_, crate::mujoco::Error>>()?;
    let tol = scene.tolerance_m;
    let mut modes: Vec<(usize, Vec<PlanRecord>)> = vec![(0, Vec::new()), (k, Vec::new())];
    let cancel = crate::sim::Deadline::NONE.cancelled_by(base.cancel);
    'seeds: for &seed in seeds {
        let mut seed_records = Vec::with_capacity(modes.len());
        for (members, _) in &modes {
            let mut cfg = PlanConfig {
                seed,
                ..base.clone()
            };
            cfg.robust.members = *members;
            let p = planner::plan(scene, &cfg)?;
            if base.cancelled() {
                break 'seeds;
            }
            let mut failed_cells = Vec::new();
            let mut closed_run = closed.map(|_| ClosedTally::default());
            if p.success {
                let out = replay_on(scene, &grid, &p.trajectory, cfg.threads, cancel)?;
                if base.cancelled() {
                    break 'seeds;
                }
                for (cell, o) in grid.iter().zip(&out) {
                    if !o.within(tol, tol) {
                        failed_cells.push(cell.perturbation.label());
                    }
                }
                if let (Some(ec), Some(tally)) = (closed, closed_run.as_mut()) {
                    tally.run(scene, &grid, ec, &cfg, &p)?;
                    if base.cancelled() {
                        break 'seeds;
                    }
                }
            }
            seed_records.push(PlanRecord {
                seed: cfg.seed,
                success: p.success,
                time_s: p.timings.total_s,
                rollouts: p.stats.rollouts,
                member_sims: p
                    .robust
                    .as_ref()
                    .map_or(0, |r| r.member_rollouts + r.member_replays),
                failed_cells,
                closed_failed_cells: closed_run.as_ref().map(|c| c.failed.clone()),
                closed_motion_ratios: closed_run
                    .as_ref()
                    .map_or_else(Vec::new, |c| c.ratios.clone()),
                closed_replans: closed_run.as_ref().map_or(0, |c| c.replans),
            });
        }
        for ((_, records), r) in modes.iter_mut().zip(seed_records) {
            records.push(r);
        }
        progress();
    }
    let cells: Vec<Perturbation> = grid.iter().map(|m| m.perturbation).collect();
    let path = scene.path.display().to_string();
    Ok(modes
        .into_iter()
        .map(|(members, plans)| report(path.clone(), &cells, members, plans))
        .collect())
}

/// One verified plan's closed-loop runs over the held-out grid.
#[derive(Debug, Default)]
struct ClosedTally {
    failed: Vec<String>,
    ratios: Vec<f64>,
    replans: usize,
}

impl ClosedTally {
    /// Runs `plan` in closed loop in each cell's world (the goal moved with the obstacles).
    fn run<const D: usize>(
        &mut self,
        scene: &Scene<D>,
        grid: &[Member],
        ec: &ExecConfig,
        cfg: &PlanConfig,
        plan: &planner::Plan<D>,
    ) -> Result<(), PlanError> {
        for cell in grid {
            if cfg.cancelled() {
                return Ok(());
            }
            let world = perturbed_scene(scene, &cell.perturbation)?;
            let ec = ExecConfig {
                plan: cfg.clone(),
                ..ec.clone()
            };
            let run =
                execute_plan(scene, &world, ec, plan.clone(), cfg.seed).map_err(|e| match e {
                    RunError::Plan(p) => p,
                    RunError::World(m) | RunError::Exec(ExecError::Mujoco(m)) => {
                        PlanError::Mujoco(m)
                    }
                    RunError::Exec(e) => PlanError::BadGoal(e.to_string()),
                })?;
            self.replans += run.replans.len();
            match (&run.closed, &run.open) {
                (Some(c), Some(o)) => {
                    if !c.success {
                        self.failed.push(cell.perturbation.label());
                    }
                    self.ratios.push(c.duration_s / o.duration_s.max(1e-9));
                }
                _ => self.failed.push(cell.perturbation.label()),
            }
        }
        Ok(())
    }
}

/// The report of one scene and mode from its plans (by seed) and the held-out grid's
/// `cells`: every tally recomputed from the plans alone, as `merge` does for shards.
pub fn report(
    scene: String,
    grid: &[Perturbation],
    members: usize,
    plans: Vec<PlanRecord>,
) -> ModeReport {
    let times: Vec<f64> = plans.iter().map(|p| p.time_s).collect();
    let verified: Vec<&PlanRecord> = plans.iter().filter(|p| p.success).collect();
    let closed = verified.iter().any(|p| p.closed_failed_cells.is_some());
    let ratios: Vec<f64> = verified
        .iter()
        .flat_map(|p| p.closed_motion_ratios.iter().copied())
        .collect();
    let cells: Vec<CellRecord> = grid
        .iter()
        .map(|c| {
            let label = c.label();
            CellRecord {
                within: verified
                    .iter()
                    .filter(|p| !p.failed_cells.contains(&label))
                    .count(),
                closed_within: closed.then(|| {
                    verified
                        .iter()
                        .filter(|p| {
                            p.closed_failed_cells
                                .as_ref()
                                .is_some_and(|f| !f.contains(&label))
                        })
                        .count()
                }),
                label,
                perturbation: *c,
            }
        })
        .collect();
    ModeReport {
        scene,
        mode: if members == 0 {
            "nominal".into()
        } else {
            format!("robust {members}")
        },
        members,
        seeds: plans.len(),
        successes: verified.len(),
        median_time_s: quantile(&times, 0.5),
        p90_time_s: quantile(&times, 0.9),
        rollouts_per_plan: mean(plans.iter().map(|p| p.rollouts as f64)),
        member_sims_per_plan: mean(plans.iter().map(|p| p.member_sims as f64)),
        pairs_within: cells.iter().map(|c| c.within).sum(),
        closed_pairs_within: closed.then(|| cells.iter().filter_map(|c| c.closed_within).sum()),
        closed_motion_ratio: (!ratios.is_empty()).then(|| quantile(&ratios, 0.5)),
        pairs: verified.len() * grid.len(),
        plans_failing_any: verified
            .iter()
            .filter(|p| !p.failed_cells.is_empty())
            .count(),
        cells,
        plans,
        shard: None,
    }
}

/// The summary table (one row per scene and mode), then the cells per mode.
pub fn markdown(reports: &[ModeReport]) -> String {
    let name = |s: &str| {
        std::path::Path::new(s)
            .file_name()
            .map_or(s.to_string(), |f| f.to_string_lossy().into_owned())
    };
    let mut s = String::from(
        "| scene | mode | verified | (plan, cell) within | plans failing any cell | median (ms) | p90 (ms) | rollouts/plan | member sims/plan |",
    );
    let closed = reports.iter().any(|r| r.closed_pairs_within.is_some());
    if closed {
        s += " closed loop within | closed/open motion |";
    }
    s += "\n|---|---|---|---|---|---|---|---|---|";
    if closed {
        s += "---|---|";
    }
    s += "\n";
    for r in reports {
        s += &format!(
            "| {} | {} | {}/{} | {}/{} ({}) | {}/{} | {} | {} | {} | {} |",
            name(&r.scene),
            r.mode,
            r.successes,
            r.seeds,
            r.pairs_within,
            r.pairs,
            match r.pairs {
                0 => "-".to_string(),
                n => format!("{:.1}%", 100.0 * r.pairs_within as f64 / n as f64),
            },
            r.plans_failing_any,
            r.successes,
            num(1e3 * r.median_time_s, 1),
            num(1e3 * r.p90_time_s, 1),
            num(r.rollouts_per_plan, 1),
            num(r.member_sims_per_plan, 1),
        );
        if closed {
            s += &format!(
                " {} | {} |",
                r.closed_pairs_within
                    .map_or("-".into(), |c| format!("{c}/{}", r.pairs)),
                r.closed_motion_ratio
                    .map_or("-".into(), |m| format!("{m:.2}x")),
            );
        }
        s += "\n";
    }
    s += "\nVerified plans within tolerance per held-out cell:\n\n| scene | mode |";
    let Some(first) = reports.first() else {
        return s;
    };
    for c in &first.cells {
        s += &format!(" {} |", c.label);
    }
    s += "\n|---|---|";
    s += &"---|".repeat(first.cells.len());
    s += "\n";
    for r in reports {
        s += &format!("| {} | {} |", name(&r.scene), r.mode);
        for c in &r.cells {
            s += &format!(" {}/{} |", c.within, r.successes);
        }
        s += "\n";
        if r.closed_pairs_within.is_some() {
            s += &format!("| {} | {}, closed loop |", name(&r.scene), r.mode);
            for c in &r.cells {
                s += &format!(" {}/{} |", c.closed_within.unwrap_or(0), r.successes);
            }
            s += "\n";
        }
    }
    s
}
