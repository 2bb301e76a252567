//! The `robustness` job: plan N seeds nominally and robustly (interleaved, in one run),
//! then replay every verified plan open loop on a held-out grid of perturbed models (one
//! parameter changed per cell, none of them drawn for planning), and count the (plan,
//! cell) pairs that still land within tolerance.
use crate::app::bench::{mean, num, quantile};
use crate::app::shard::ShardInfo;
use crate::planner::{self, PlanConfig, PlanError};
use crate::robust::{replay_on, Member, Perturbation};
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
    let cells: Vec<CellRecord> = grid
        .iter()
        .map(|c| {
            let label = c.label();
            CellRecord {
                within: verified
                    .iter()
                    .filter(|p| !p.failed_cells.contains(&label))
                    .count(),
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
        "| scene | mode | verified | (plan, cell) within | plans failing any cell | median (ms) | p90 (ms) | rollouts/plan | member sims/plan |\n\
         |---|---|---|---|---|---|---|---|---|\n",
    );
    for r in reports {
        s += &format!(
            "| {} | {} | {}/{} | {}/{} ({}) | {}/{} | {} | {} | {} | {} |\n",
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
    }
    s
}
