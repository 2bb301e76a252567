//! `contact-rrt robustness`: seeds planned nominally and robustly, every verified plan
//! replayed on a held-out grid of perturbed models; the table or JSON, and `--out`'s set.
use super::common::Common;
use super::output::{check_out, emit, progress_bar, publish_set};
use crate::app::heldout::{self, ModeReport};
use crate::app::shard::{check_seeds, RunInfo, Shard, ShardInfo};
use crate::planner::Method;
use crate::with_scene;
use std::path::PathBuf;
use std::process::ExitCode;

/// The files of `--out`'s set.
pub(super) const NAMES: [&str; 2] = ["table.md", "robustness.json"];

/// `contact-rrt robustness`.
#[derive(clap::Args)]
pub struct RobustnessArgs {
    /// MJCF scenes, or directories whose *.xml files are scenes.
    #[arg(required = true)]
    scenes: Vec<PathBuf>,
    #[command(flatten)]
    common: Common,
    /// Seeds per scene (each planned nominally and robustly; at most 100000).
    #[arg(long, value_parser = crate::app::args::runs, default_value = "20", allow_negative_numbers = true)]
    seeds: usize,
    /// Run only shard I of N (from 0) of the seeds: seed S+i if i mod N = I, for every
    /// scene and mode (a job array's task; `merge` joins the shards' --out).
    #[arg(long, value_name = "I/N", value_parser = Shard::parse, allow_hyphen_values = true)]
    shard: Option<Shard>,
    /// Also run every verified plan in closed loop in each held-out world (`execute`'s
    /// executor at 50 Hz): a closed-loop column beside the open loop's.
    #[arg(long)]
    closed_loop: bool,
    /// With --closed-loop: the latency charged per replan, s (default: measured).
    #[arg(long, value_name = "S", requires = "closed_loop", value_parser = crate::app::args::non_negative, allow_negative_numbers = true)]
    latency: Option<f64>,
}

/// Runs `robustness`.
pub fn run(a: RobustnessArgs) -> anyhow::Result<ExitCode> {
    check_seeds(a.common.seed, a.seeds, "--seed", "--seeds").map_err(anyhow::Error::msg)?;
    let given = super::common::scene_files(&a.scenes)?;
    if let Some(dir) = &a.common.out {
        check_out(dir, &a.common.claim("robustness", &given), &NAMES)?;
    }
    let scenes = a.common.load_scenes(&a.scenes)?;
    let inputs: Vec<PathBuf> = scenes
        .iter()
        .flat_map(|s| with_scene!(s, s => s.inputs()))
        .collect();
    let k = if a.common.robust == 0 {
        4
    } else {
        a.common.robust
    };
    let seeds = a
        .shard
        .unwrap_or(Shard::whole())
        .seeds(a.seeds, a.common.seed);
    let bar = progress_bar((seeds.len() * scenes.len()) as u64, "seeds");
    let mut reports = Vec::new();
    let mut paths = Vec::new();
    for scene in &scenes {
        paths.push(with_scene!(scene, s => s.path.display().to_string()));
        reports.extend(with_scene!(scene, scene => {
            let mut cfg = a.common.config(Method::Underactuated);
            cfg.robust = a.common.robust_config(scene, k);
            let closed = a.closed_loop.then(|| crate::closed::ExecConfig {
                latency_s: a.latency,
                ..crate::closed::ExecConfig::new(cfg.clone())
            });
            heldout::run(scene, &cfg, &seeds, k, closed.as_ref(), || bar.inc(1))
        })?);
    }
    bar.finish_and_clear();
    let threads = a.common.config(Method::Underactuated).threads;
    let footer = match a.shard {
        Some(shard) => {
            let run = RunInfo {
                command: "robustness".into(),
                scenes: paths,
                methods: vec![Method::Underactuated],
                runs: a.seeds,
                seed: a.common.seed,
                options: a.common.plan_options(),
            };
            let info = ShardInfo {
                shard,
                threads,
                run,
            };
            reports
                .iter_mut()
                .for_each(|r| r.shard = Some(info.clone()));
            shard.footer(
                a.seeds,
                "seed",
                "per scene and mode",
                a.common.seed,
                threads,
            )
        }
        None => footer(a.seeds, a.common.seed, threads),
    };
    let (table, json) = table_and_json(&reports, &footer);
    if let Some(dir) = &a.common.out {
        let files: [(&str, &[u8]); 2] = [(NAMES[0], table.as_bytes()), (NAMES[1], json.as_bytes())];
        publish_set(dir, &a.common.claim("robustness", &inputs), &files)?;
    }
    emit(&if a.common.json { json + "\n" } else { table })?;
    Ok(ExitCode::SUCCESS)
}

/// The footer line under the table of a whole run: its seeds and threads.
pub(super) fn footer(seeds: usize, seed: u64, threads: usize) -> String {
    use crate::app::{shard::seed_range, words::count};
    format!(
        "{} per scene and mode, {}, {}\n",
        count(seeds, "seed"),
        seed_range(seed, seeds),
        count(threads, "thread")
    )
}

/// The table (with `footer` and the grid's note) and the JSON of `reports`.
pub(super) fn table_and_json(reports: &[ModeReport], footer: &str) -> (String, String) {
    let table = format!(
        "{}\n{}; held-out grid: one parameter per cell, replayed open loop{}\n",
        heldout::markdown(reports),
        footer.trim_end(),
        if reports.iter().any(|r| r.closed_pairs_within.is_some()) {
            " and run in closed loop (the goal moved with the obstacles)"
        } else {
            ""
        },
    );
    let json = serde_json::to_string_pretty(&reports).expect("robustness reports serialize");
    (table, json)
}
