//! `contact-rrt robustness`: seeds planned nominally and robustly, every verified plan
//! replayed on a held-out grid of perturbed models; the table or JSON, and `--out`'s set.
use super::common::Common;
use super::output::{check_out, emit, progress_bar, publish_set};
use crate::app::heldout;
use crate::planner::Method;
use crate::with_scene;
use std::path::PathBuf;
use std::process::ExitCode;

/// The files of `--out`'s set.
const NAMES: [&str; 2] = ["table.md", "robustness.json"];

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
}

/// Runs `robustness`.
pub fn run(a: RobustnessArgs) -> anyhow::Result<ExitCode> {
    if let Some(dir) = &a.common.out {
        check_out(dir, "robustness", a.common.force, &NAMES)?;
    }
    let scenes = a.common.load_scenes(&a.scenes)?;
    let k = if a.common.robust == 0 {
        4
    } else {
        a.common.robust
    };
    let bar = progress_bar((a.seeds * scenes.len()) as u64, "seeds");
    let mut reports = Vec::new();
    for scene in &scenes {
        reports.extend(with_scene!(scene, scene => {
            let mut cfg = a.common.config(Method::Underactuated);
            cfg.robust = a.common.robust_config(scene, k);
            heldout::run(scene, &cfg, a.seeds, a.common.seed, k, || bar.inc(1))
        })?);
    }
    bar.finish_and_clear();
    let threads = a.common.config(Method::Underactuated).threads;
    let table = format!(
        "{}\n{} seeds per scene and mode, seeds {}..{}, {} threads; held-out grid: one parameter per cell, replayed open loop\n",
        heldout::markdown(&reports),
        a.seeds,
        a.common.seed,
        a.common.seed + a.seeds as u64 - 1,
        threads
    );
    let json = serde_json::to_string_pretty(&reports).expect("robustness reports serialize");
    if let Some(dir) = &a.common.out {
        let files: [(&str, &[u8]); 2] = [(NAMES[0], table.as_bytes()), (NAMES[1], json.as_bytes())];
        publish_set(dir, "robustness", a.common.force, &files)?;
    }
    emit(&if a.common.json { json + "\n" } else { table })?;
    Ok(ExitCode::SUCCESS)
}
