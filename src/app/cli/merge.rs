//! `contact-rrt merge`: the `--out` sets of the shards of one `bench --shard I/N` or
//! `robustness --shard I/N` run, merged into the report, tables and figures of the whole
//! run, and published as the set that command would have written (its manifest's command
//! is `bench` or `robustness`: the set is that command's).
use super::output::{check_out, emit, publish_set};
use super::{bench, robustness};
use crate::app::publish::Claim;
use crate::app::{bench as bench_report, merge, shard::RunInfo};
use anyhow::bail;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// `contact-rrt merge`.
#[derive(clap::Args)]
pub struct MergeArgs {
    /// The shards' --out directories (bench or robustness sets written with --shard I/N),
    /// every shard 0..N of one run exactly once, in any order.
    #[arg(required = true)]
    dirs: Vec<PathBuf>,
    /// Output directory (created if needed) for the whole run's set; not one of DIRS.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Replace, in --out, another command's output set or files no set there names.
    #[arg(long)]
    force: bool,
    /// Print the JSON instead of the table.
    #[arg(long)]
    json: bool,
}

/// Runs `merge`.
pub fn run(a: MergeArgs) -> anyhow::Result<ExitCode> {
    if let Some(out) = &a.out {
        if let Some(d) = a.dirs.iter().find(|d| same_dir(d, out)) {
            bail!(
                "--out {} is one of the shards being merged ({}): give another directory",
                out.display(),
                d.display()
            );
        }
    }
    let inputs: Vec<merge::Input> = a
        .dirs
        .iter()
        .map(|d| merge::read(d))
        .collect::<anyhow::Result<_>>()?;
    let command = inputs[0].command.clone();
    if let Some(other) = inputs.iter().find(|i| i.command != command) {
        bail!(
            "{} holds a {} set but {} a {command} set: shards of one run are of one command",
            other.dir,
            other.command,
            inputs[0].dir
        );
    }
    let (table, json, files) = if command == "bench" {
        merge_bench(&a, &inputs)?
    } else {
        merge_robustness(&a, &inputs)?
    };
    if let Some(dir) = &a.out {
        let files: Vec<(&str, &[u8])> = files.iter().map(|(n, b)| (n.as_str(), &b[..])).collect();
        publish_set(dir, &claim(&command, a.force, &shard_files(&a)), &files)?;
    }
    emit(&if a.json { json + "\n" } else { table })?;
    Ok(ExitCode::SUCCESS)
}

/// The table, the JSON and the files of `--out`'s set.
type Outputs = (String, String, Vec<(String, Vec<u8>)>);

/// The merged bench: the table, the JSON and the files `bench --out` writes.
fn merge_bench(a: &MergeArgs, inputs: &[merge::Input]) -> anyhow::Result<Outputs> {
    let (run, threads, reports) = merge::bench(inputs)?;
    let names = bench::out_names(&run.scenes);
    check(a, "bench", &names)?;
    let footer = bench_report::footer(run.runs, run.seed, threads);
    let (table, json) = bench::table_and_json(&reports, &footer);
    let files = bench::out_files(&reports, &names, &table, &json)?;
    Ok((table, json, files))
}

/// The merged robustness run: the table, the JSON and the files `robustness --out` writes.
fn merge_robustness(a: &MergeArgs, inputs: &[merge::Input]) -> anyhow::Result<Outputs> {
    let (run, threads, reports): (RunInfo, usize, _) = merge::robustness(inputs)?;
    let names: Vec<String> = robustness::NAMES.iter().map(|n| n.to_string()).collect();
    check(a, "robustness", &names)?;
    let footer = robustness::footer(run.runs, run.seed, threads);
    let (table, json) = robustness::table_and_json(&reports, &footer);
    let files = vec![
        (names[0].clone(), table.clone().into_bytes()),
        (names[1].clone(), json.clone().into_bytes()),
    ];
    Ok((table, json, files))
}

/// Fails if `--out` may not take the set of `command` named `names`.
fn check(a: &MergeArgs, command: &str, names: &[String]) -> anyhow::Result<()> {
    let Some(dir) = &a.out else {
        return Ok(());
    };
    let names: Vec<&str> = names.iter().map(String::as_str).collect();
    check_out(dir, &claim(command, a.force, &shard_files(a)), &names)
}

/// The files of the shards' sets: the merge's inputs, never written over.
fn shard_files(a: &MergeArgs) -> Vec<PathBuf> {
    let names = ["bench.json", "robustness.json", "table.md", "manifest.json"];
    a.dirs
        .iter()
        .flat_map(|d| names.iter().map(move |n| d.join(n)))
        .collect()
}

/// The claim of a merge of `command`'s shards on `--out`.
fn claim<'a>(command: &'a str, force: bool, inputs: &'a [PathBuf]) -> Claim<'a> {
    Claim {
        command,
        force,
        inputs,
    }
}

/// Whether `a` and `b` name one directory (both exist and canonicalize alike, or are
/// the same path).
fn same_dir(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(x), Ok(y)) => x == y,
        _ => a == b,
    }
}
