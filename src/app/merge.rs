//! `merge`: the `--out` sets of the shards of one `bench --shard I/N` or `robustness
//! --shard I/N` run, checked to belong together (one run, each shard once) and merged into
//! the reports of the whole run, their summaries recomputed by the code `bench` and
//! `robustness` use.
use crate::app::bench::{self, BenchReport, Trial};
use crate::app::heldout::{self, CellRecord, ModeReport, PlanRecord};
use crate::app::publish;
use crate::app::shard::{self, RunInfo, ShardInfo};
use crate::robust::Perturbation;
use anyhow::{bail, Context};
use serde::de::DeserializeOwned;
use serde::Deserialize;
use std::path::Path;

/// One shard's set as read: its directory (for messages), the command that wrote it
/// (`bench` or `robustness`) and its JSON (`bench.json` or `robustness.json`).
pub struct Input {
    /// The directory, as given.
    pub dir: String,
    /// The set's command.
    pub command: String,
    /// The JSON file's contents.
    pub json: Vec<u8>,
}

/// A bench shard's report of one scene, as read back (the summaries are recomputed).
#[derive(Deserialize)]
struct BenchPart {
    scene: String,
    trials: Vec<Trial>,
    shard: Option<ShardInfo>,
}

/// A robustness shard's report of one scene and mode, as read back.
#[derive(Deserialize)]
struct ModePart {
    scene: String,
    members: usize,
    cells: Vec<CellRecord>,
    plans: Vec<PlanRecord>,
    shard: Option<ShardInfo>,
}

/// `bench.json`: one report, or a suite's list.
#[derive(Deserialize)]
#[serde(untagged)]
enum OneOrMany<T> {
    One(T),
    Many(Vec<T>),
}

/// A shard's parts (one per scene, or per scene and mode) and its record.
struct Set<T> {
    dir: String,
    info: ShardInfo,
    parts: Vec<T>,
}

/// Reads the complete set in `dir` by the reader's rule: a `bench` or `robustness` set.
pub fn read(dir: &Path) -> anyhow::Result<Input> {
    let shown = dir.display().to_string();
    if !dir.is_dir() {
        bail!("{shown} is not a directory (a shard's --out)");
    }
    let (manifest, contents) = publish::read_set(dir)
        .with_context(|| format!("cannot read the output set in {shown}"))?
        .ok_or_else(|| {
            anyhow::anyhow!("{shown} holds no complete output set (no manifest.json)")
        })?;
    let command = manifest.owner().to_string();
    let name = match command.as_str() {
        "bench" => "bench.json",
        "robustness" => "robustness.json",
        other => bail!("{shown} holds the set of {other}, not of bench or robustness"),
    };
    let json = manifest
        .files
        .iter()
        .zip(contents)
        .find(|(f, _)| f.name == name)
        .map(|(_, c)| c)
        .ok_or_else(|| anyhow::anyhow!("{shown}'s set has no {name}"))?;
    Ok(Input {
        dir: shown,
        command,
        json,
    })
}

/// Parses each input's JSON and orders the shards 0..N, checking they are of one run,
/// each present once; returns the run and the sets in shard order.
fn sets<T: DeserializeOwned>(
    inputs: &[Input],
    info_of: fn(&T) -> Option<&ShardInfo>,
) -> anyhow::Result<(RunInfo, Vec<Set<T>>)> {
    let mut sets = Vec::new();
    for input in inputs {
        let parts = match serde_json::from_slice(&input.json)
            .with_context(|| format!("{}: its {} JSON cannot be read", input.dir, input.command))?
        {
            OneOrMany::One(p) => vec![p],
            OneOrMany::Many(v) => v,
        };
        let info = parts.first().and_then(info_of).cloned().ok_or_else(|| {
            anyhow::anyhow!(
                "{} is not a shard's set (its {} ran without --shard I/N)",
                input.dir,
                input.command
            )
        })?;
        if parts.iter().any(|p| info_of(p) != Some(&info)) {
            bail!("{}: its reports are of different shards", input.dir);
        }
        sets.push(Set {
            dir: input.dir.clone(),
            info,
            parts,
        });
    }
    let run = order(&mut sets)?;
    Ok((run, sets))
}

/// Sorts `sets` by shard index; each of 0..N exactly once, all of the first's run.
fn order<T>(sets: &mut [Set<T>]) -> anyhow::Result<RunInfo> {
    let first = &sets[0];
    let (run, count) = (first.info.run.clone(), first.info.shard.count);
    if run.runs == 0 || shard::last_seed(run.seed, run.runs).is_none() {
        bail!(
            "{}: its run's {} seeds from {} do not fit below 2^64 (a {}.json was changed)",
            first.dir,
            run.runs,
            run.seed,
            run.command
        );
    }
    for s in sets.iter() {
        if let Some(d) = shard::difference(&run, &s.info.run) {
            bail!(
                "{} is a shard of another run than {}: {d}",
                s.dir,
                first.dir
            );
        }
        if s.info.shard.count != count {
            bail!(
                "{} is shard {} but {} is of {count} shards",
                s.dir,
                s.info.shard,
                first.dir
            );
        }
    }
    sets.sort_by_key(|s| s.info.shard.index);
    for w in sets.windows(2) {
        if w[0].info.shard.index == w[1].info.shard.index {
            bail!(
                "shard {} is given twice: {} and {}",
                w[0].info.shard,
                w[0].dir,
                w[1].dir
            );
        }
    }
    let missing: Vec<String> = (0..count)
        .filter(|i| !sets.iter().any(|s| s.info.shard.index == *i))
        .map(|i| format!("{i}/{count}"))
        .collect();
    if !missing.is_empty() {
        bail!(
            "{} of {count} shards given: missing shard {}",
            sets.len(),
            missing.join(", ")
        );
    }
    Ok(run)
}

/// The parts at `k` of every set, checked to be of `scene`.
fn column<'a, T>(
    sets: &'a [Set<T>],
    k: usize,
    scene: &str,
    scene_of: fn(&T) -> &str,
) -> anyhow::Result<Vec<&'a T>> {
    sets.iter()
        .map(|s| match s.parts.get(k) {
            Some(p) if scene_of(p) == scene => Ok(p),
            _ => bail!("{}: its reports do not follow its run's scenes", s.dir),
        })
        .collect()
}

/// The merged bench: the run, the threads of shard 0, and one report per scene, its
/// trials in the order the unsharded run has them.
pub fn bench(inputs: &[Input]) -> anyhow::Result<(RunInfo, usize, Vec<BenchReport>)> {
    let (run, sets) = sets::<BenchPart>(inputs, |p| p.shard.as_ref())?;
    let mut reports = Vec::new();
    for (j, scene) in run.scenes.iter().enumerate() {
        let mut trials: Vec<Trial> = column(&sets, j, scene, |p| &p.scene)?
            .into_iter()
            .flat_map(|p| p.trials.iter().cloned())
            .collect();
        let rank = |t: &Trial| run.methods.iter().position(|m| *m == t.method);
        trials.sort_by_key(|t| (rank(t), t.seed));
        let got: Vec<_> = trials.iter().map(|t| (rank(t), t.seed)).collect();
        let want: Vec<_> = (0..run.methods.len())
            .flat_map(|m| (0..run.runs as u64).map(move |i| (Some(m), run.seed + i)))
            .collect();
        if got != want {
            bail!("the shards' trials of {scene} are not those of their run (a bench.json was changed)");
        }
        reports.push(bench::report(
            scene.clone(),
            sets[0].info.threads,
            &run.methods,
            trials,
        ));
    }
    Ok((run, sets[0].info.threads, reports))
}

/// The merged robustness run: the run, the threads of shard 0, and the reports per scene
/// and mode, each with its plans in seed order.
pub fn robustness(inputs: &[Input]) -> anyhow::Result<(RunInfo, usize, Vec<ModeReport>)> {
    let (run, sets) = sets::<ModePart>(inputs, |p| p.shard.as_ref())?;
    let modes = sets[0].parts.len();
    if modes != 2 * run.scenes.len() || sets.iter().any(|s| s.parts.len() != modes) {
        bail!("the shards' reports are not two modes per scene of their run");
    }
    let mut reports = Vec::new();
    for k in 0..modes {
        let scene = &run.scenes[k / 2];
        let col = column(&sets, k, scene, |p| &p.scene)?;
        let first = col[0];
        if col.iter().any(|p| p.members != first.members) {
            bail!("the shards' modes of {scene} differ");
        }
        let mut plans: Vec<PlanRecord> = col.iter().flat_map(|p| p.plans.iter().cloned()).collect();
        plans.sort_by_key(|p| p.seed);
        let want: Vec<u64> = (0..run.runs as u64).map(|i| run.seed + i).collect();
        if plans.iter().map(|p| p.seed).ne(want) {
            bail!("the shards' plans of {scene} are not those of their run (a robustness.json was changed)");
        }
        let grid: Vec<Perturbation> = first.cells.iter().map(|c| c.perturbation).collect();
        reports.push(heldout::report(scene.clone(), &grid, first.members, plans));
    }
    Ok((run, sets[0].info.threads, reports))
}
