//! `contact-rrt bench`: seeded trials of each method on each scene, Table I (or a suite's
//! table) and JSON, and `--out`'s set with the plan-time plots.
use super::common::Common;
use super::output::{check_out, emit, progress_bar, publish_set};
use crate::app::bench::{self, BenchReport};
use crate::app::plot;
use crate::app::shard::{check_seeds, RunInfo, Shard, ShardInfo};
use crate::planner::{Method, PlanConfig};
use crate::with_scene;
use std::path::PathBuf;
use std::process::ExitCode;

/// The methods a bench runs: `--method`'s value (see [`Method::parse_list`]).
#[derive(Debug, Clone)]
pub struct Methods(pub Vec<Method>);

/// Parses `--method` (a method, a group or a comma list; see [`Method::parse_list`]).
pub fn methods(s: &str) -> Result<Methods, String> {
    Method::parse_list(s).map(Methods)
}

/// `contact-rrt bench`.
#[derive(clap::Args)]
pub struct BenchArgs {
    /// MJCF scenes, or directories whose *.xml files are scenes (a suite): one row each.
    #[arg(required = true)]
    scenes: Vec<PathBuf>,
    #[command(flatten)]
    common: Common,
    /// Trials per method (at most 100000).
    #[arg(long, value_parser = crate::app::args::runs, default_value = "20", allow_negative_numbers = true)]
    trials: usize,
    /// Which planners: a method (underactuated, baseline, predictive-sampling, cem, mppi,
    /// cem-pinned, kino-rrt, sst), a group (both: the paper's two; mpc; kinodynamic; peers;
    /// all), or a comma list of them.
    #[arg(long, value_parser = methods, default_value = "both")]
    method: Methods,
    /// Run only shard I of N (from 0) of the trials: trial i (seed S+i) if i mod N = I,
    /// for every scene and method (a job array's task; `merge` joins the shards' --out).
    #[arg(long, value_name = "I/N", value_parser = Shard::parse, allow_hyphen_values = true)]
    shard: Option<Shard>,
    #[command(flatten)]
    gate: crate::app::gate::GateArgs,
}

/// Runs `bench`.
pub fn run(a: BenchArgs) -> anyhow::Result<ExitCode> {
    let methods: &[Method] = &a.method.0;
    check_seeds(a.common.seed, a.trials, "--seed", "--trials").map_err(anyhow::Error::msg)?;
    // The scenes and the --compare baseline are inputs: never written over.
    let mut inputs = super::common::scene_files(&a.scenes)?;
    inputs.extend(a.gate.compare.as_ref().map(|b| b.path.clone()));
    if let Some(dir) = &a.common.out {
        let claim = a.common.claim("bench", &inputs);
        check_out(dir, &claim, &["table.md", "bench.json"])?;
    }
    let cfg = a.common.config(methods[0]);
    crate::sim::pool::prepare(cfg.threads);
    let scenes = a.common.load_scenes(&a.scenes)?;
    let paths: Vec<String> = scenes
        .iter()
        .map(|s| with_scene!(s, s => s.path.display().to_string()))
        .collect();
    inputs.extend(scenes.iter().flat_map(|s| with_scene!(s, s => s.inputs())));
    let names = out_names(&paths);
    if let Some(dir) = &a.common.out {
        let names: Vec<&str> = names.iter().map(String::as_str).collect();
        check_out(dir, &a.common.claim("bench", &inputs), &names)?;
    }
    let seeds = a
        .shard
        .unwrap_or(Shard::whole())
        .seeds(a.trials, a.common.seed);
    let bar = progress_bar(
        (seeds.len() * methods.len() * scenes.len()) as u64,
        "trials",
    );
    let mut reports = Vec::new();
    for scene in &scenes {
        reports.push(with_scene!(scene, scene => {
            let cfg = PlanConfig {
                robust: a.common.robust_config(scene, a.common.robust),
                ..cfg.clone()
            };
            bench::run(scene, methods, &seeds, &cfg, || bar.inc(1))
        })?);
    }
    bar.finish_and_clear();
    let footer = match a.shard {
        Some(shard) => {
            let run = RunInfo {
                command: "bench".into(),
                scenes: paths.clone(),
                methods: methods.to_vec(),
                runs: a.trials,
                seed: a.common.seed,
                options: a.common.plan_options(),
            };
            let (threads, info) = (
                cfg.threads,
                ShardInfo {
                    shard,
                    threads: cfg.threads,
                    run,
                },
            );
            reports
                .iter_mut()
                .for_each(|r| r.shard = Some(info.clone()));
            shard.footer(
                a.trials,
                "trial",
                "per method and scene",
                a.common.seed,
                threads,
            )
        }
        None => bench::footer(a.trials, a.common.seed, cfg.threads),
    };
    let (table, json) = table_and_json(&reports, &footer);
    if let Some(dir) = &a.common.out {
        let files = out_files(&reports, &names, &table, &json)?;
        let files: Vec<(&str, &[u8])> = files.iter().map(|(n, b)| (n.as_str(), &b[..])).collect();
        publish_set(dir, &a.common.claim("bench", &inputs), &files)?;
    }
    emit(&if a.common.json { json + "\n" } else { table })?;
    let out = a.common.out.as_deref();
    let claim = a.common.claim("bench", &inputs);
    crate::app::gate::finish(&a.gate, &reports, out, &claim, a.common.json)
}

/// The table to print (one scene's Table I, or a suite's) with `footer`, and the JSON.
pub(super) fn table_and_json(reports: &[BenchReport], footer: &str) -> (String, String) {
    if reports.len() == 1 {
        let r = &reports[0];
        (
            format!("{}\n{} on {}\n", r.markdown(), footer.trim_end(), r.scene),
            serde_json::to_string_pretty(r).expect("bench report serializes"),
        )
    } else {
        (
            format!("{}\n{footer}", bench::suite_markdown(reports)),
            serde_json::to_string_pretty(&reports).expect("bench reports serialize"),
        )
    }
}

/// The names of `--out`'s set for the scenes at `paths`: table.md, bench.json, then
/// plan_time.svg for one scene, else plan_time_<label>.svg each (the label of
/// [`bench::labels`] without `.xml`, `/` as `_`; distinct, a `-2`.. added if need be).
pub(super) fn out_names(paths: &[String]) -> Vec<String> {
    let mut names = vec!["table.md".to_string(), "bench.json".to_string()];
    if paths.len() == 1 {
        names.push("plan_time.svg".into());
        return names;
    }
    for label in bench::labels(paths) {
        let stem = label
            .trim_end_matches(".xml")
            .replace(['/', '\\', ' ', '#'], "_");
        let stem: String = stem.chars().filter(|c| !c.is_control()).collect();
        let stem = stem.trim_start_matches('.');
        let mut name = format!("plan_time_{stem}.svg");
        let mut k = 2;
        while names.contains(&name) {
            name = format!("plan_time_{stem}-{k}.svg");
            k += 1;
        }
        names.push(name);
    }
    names
}

/// `--out`'s set: table.md, bench.json and the plots (named by [`out_names`]), published
/// together.
pub(super) fn out_files(
    reports: &[BenchReport],
    names: &[String],
    table: &str,
    json: &str,
) -> anyhow::Result<Vec<(String, Vec<u8>)>> {
    let mut files = vec![
        (names[0].clone(), table.as_bytes().to_vec()),
        (names[1].clone(), json.as_bytes().to_vec()),
    ];
    for (r, name) in reports.iter().zip(&names[2..]) {
        let svg = plot::bench_svg(r).map_err(|e| anyhow::anyhow!("drawing plan_time.svg: {e}"))?;
        files.push((name.clone(), svg.into_bytes()));
    }
    Ok(files)
}
