//! `bench --compare BASELINE.json`: a regression gate for continuous integration. The run's
//! rows (scene label, method) are matched with the baseline's (a `bench.json` written by an
//! earlier `bench --out`); per matched row the median plan time ratio, the success rate
//! drop and the median tip error rise are held against thresholds. A regression exits
//! [`REGRESSION_EXIT`] (3); the table of deltas is printed and, with `--out`, written as
//! `gate.md` and `gate.json` beside the bench set (attached to it).
use crate::app::bench::{self, BenchReport};
use crate::app::cli::output::emit;
use crate::app::publish;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// The exit code of a regression against the baseline.
pub const REGRESSION_EXIT: u8 = 3;
/// The first line of `gate.md`, and `gate.json`'s `written_by`: how the gate recognises its
/// own files in `--out`.
const MARK: &str = "written by contact-rrt bench --compare";
/// The help heading of the gate's flags.
const GATE: &str = "Regression gate (CI)";
/// Slack on the comparisons, so that a run compared with itself never fails on rounding.
const EPS: f64 = 1e-12;

/// The gate's flags (flattened into `bench`'s).
#[derive(clap::Args, Clone)]
pub struct GateArgs {
    /// Compare this run with BASELINE.json (a bench.json of an earlier `bench --out`) and
    /// exit 3 on a regression (an input: --out never replaces it).
    #[arg(long, value_name = "BASELINE.json", value_parser = baseline, help_heading = GATE)]
    pub compare: Option<Baseline>,
    /// Largest allowed ratio of median plan times, new / baseline (1.5: up to 50% slower).
    #[arg(long, value_name = "RATIO", default_value = "1.5", value_parser = non_negative, allow_negative_numbers = true, requires = "compare", help_heading = GATE)]
    pub max_slowdown: f64,
    /// Largest allowed drop of the success rate, as a fraction (0.1: 10 percentage points).
    #[arg(long, value_name = "FRACTION", default_value = "0.1", value_parser = non_negative, allow_negative_numbers = true, requires = "compare", help_heading = GATE)]
    pub max_success_drop: f64,
    /// Largest allowed rise of the median final tip error, m (new - baseline).
    #[arg(long, value_name = "M", default_value = "0.005", value_parser = non_negative, allow_negative_numbers = true, requires = "compare", help_heading = GATE)]
    pub max_tip_error_rise: f64,
    /// Count a (scene, method) row found in only one of the run and the baseline as a
    /// regression (by default such rows are listed and pass).
    #[arg(long, requires = "compare", help_heading = GATE)]
    pub fail_unmatched: bool,
}

/// A finite number >= 0.
pub fn non_negative(s: &str) -> Result<f64, String> {
    let v = crate::app::args::finite(s)?;
    if v >= 0.0 {
        Ok(v)
    } else {
        Err(format!("`{s}` must be at least 0"))
    }
}

/// The medians the gate compares, of one (scene, method) row.
#[derive(Debug, Clone, Serialize)]
pub struct Row {
    /// The scene's label (its file name, or the tail of its path that tells it apart).
    pub scene: String,
    /// The method's bench.json name (`underactuated`, `baseline`, `cem-pinned`, ...).
    pub method: String,
    /// Trials.
    pub total: usize,
    /// Verified successes.
    pub successes: usize,
    /// Median plan time, s.
    pub median_time_s: f64,
    /// Median final tip error over the trials that simulated a plan, m.
    pub median_tip_error_m: Option<f64>,
}

impl Row {
    fn success_rate(&self) -> f64 {
        self.successes as f64 / self.total.max(1) as f64
    }

    fn key(&self) -> (&str, &str) {
        (&self.scene, &self.method)
    }

    /// `scene method-label`, naming the row in messages.
    fn name(&self) -> String {
        let label = method_label(&self.method).unwrap_or(&self.method);
        format!("{} {label}", self.scene)
    }
}

/// A baseline: the rows of a bench.json.
#[derive(Debug, Clone)]
pub struct Baseline {
    /// The file read.
    pub path: PathBuf,
    /// One row per scene and method.
    pub rows: Vec<Row>,
}

/// What the gate reads of a bench.json (serde ignores the rest).
#[derive(Deserialize)]
struct ReportIn {
    scene: String,
    summary: Vec<SummaryIn>,
    trials: Vec<TrialIn>,
}

#[derive(Deserialize)]
struct SummaryIn {
    method: String,
    total: usize,
    successes: usize,
    /// `null` in a summary of no trials (an empty shard's: the median of nothing).
    median_time_s: Option<f64>,
}

#[derive(Deserialize)]
struct TrialIn {
    method: String,
    success: bool,
    time_s: f64,
    tip_error_m: Option<f64>,
}

/// Parses `--compare`: a bench.json (one scene's report or a suite's list of them) of this
/// version's format; anything else is refused with one line.
pub fn baseline(s: &str) -> Result<Baseline, String> {
    let path = PathBuf::from(s);
    let text = std::fs::read_to_string(&path).map_err(|e| format!("cannot read {s}: {e}"))?;
    let value: serde_json::Value = serde_json::from_str(&text)
        .map_err(|e| format!("{s} is not a bench.json (not JSON: {e})"))?;
    let list = match value {
        serde_json::Value::Array(v) => v,
        v => vec![v],
    };
    let looks_like_bench = |v: &serde_json::Value| {
        v.get("scene").is_some() && v.get("summary").is_some_and(|s| s.is_array())
    };
    if list.is_empty() || !list.iter().all(looks_like_bench) {
        return Err(format!(
            "{s} is not a bench.json (no `scene` and `summary`; give the bench.json of a `bench --out` directory)"
        ));
    }
    let reports: Vec<ReportIn> = list
        .into_iter()
        .map(serde_json::from_value)
        .collect::<Result<_, _>>()
        .map_err(|e| {
            format!("{s} is a bench.json of an incompatible version ({e}); write a new baseline with this version's `bench --out`")
        })?;
    let rows = rows_in(&reports).map_err(|e| {
        format!("{s} is not a baseline to compare with: {e}; write a new one with this version's `bench --out`")
    })?;
    if rows.is_empty() {
        return Err(format!(
            "{s} holds no trials (the bench.json of an empty shard, say): there is nothing to compare with; give the bench.json of a run that planned"
        ));
    }
    Ok(Baseline { path, rows })
}

/// The rows of a parsed bench.json, each summary checked against its trials (a baseline
/// that contradicts itself is refused); summaries of no trials (an empty shard's) give
/// no row.
fn rows_in(reports: &[ReportIn]) -> Result<Vec<Row>, String> {
    let scenes: Vec<String> = reports.iter().map(|r| r.scene.clone()).collect();
    let mut rows = Vec::new();
    for (r, label) in reports.iter().zip(bench::labels(&scenes)) {
        for s in &r.summary {
            if method_label(&s.method).is_none() {
                return Err(format!(
                    "its summary of {label} names an unknown method `{}`",
                    s.method
                ));
            }
            let trials: Vec<&TrialIn> = r.trials.iter().filter(|t| t.method == s.method).collect();
            check_summary(s, &trials).map_err(|e| {
                format!(
                    "its summary of {label} {} contradicts its trials ({e})",
                    s.method
                )
            })?;
            let Some(median_time_s) = s.median_time_s.filter(|_| s.total > 0) else {
                continue;
            };
            let errs: Vec<f64> = trials.iter().filter_map(|t| t.tip_error_m).collect();
            rows.push(Row {
                scene: label.clone(),
                method: s.method.clone(),
                total: s.total,
                successes: s.successes,
                median_time_s,
                median_tip_error_m: median(&errs),
            });
        }
    }
    Ok(rows)
}

/// Whether a summary says what its method's trials say: their number, their successes,
/// and the median of their plan times.
fn check_summary(s: &SummaryIn, trials: &[&TrialIn]) -> Result<(), String> {
    let successes = trials.iter().filter(|t| t.success).count();
    if s.total != trials.len() || s.successes != successes {
        return Err(format!(
            "{} of {} successes, but the trials hold {successes} of {}",
            s.successes,
            s.total,
            trials.len()
        ));
    }
    let times: Vec<f64> = trials.iter().map(|t| t.time_s).collect();
    let bad_time = |t: &f64| !t.is_finite() || *t < 0.0;
    if times.iter().any(bad_time) {
        return Err("a trial's plan time is not a finite number >= 0".into());
    }
    match (s.median_time_s, median(&times)) {
        (None, None) => Ok(()),
        (Some(m), Some(want)) if (m - want).abs() <= 1e-9 * want.abs().max(1.0) => Ok(()),
        (m, want) => Err(format!(
            "a median plan time of {}, but the trials' is {}",
            m.map_or("none".into(), |v| format!("{v} s")),
            want.map_or("none".into(), |v| format!("{v} s"))
        )),
    }
}

/// The Table I label of a method's bench.json name, or None for a name no method has.
fn method_label(name: &str) -> Option<&'static str> {
    serde_json::from_value::<crate::planner::Method>(serde_json::Value::String(name.into()))
        .ok()
        .map(crate::planner::Method::label)
}

fn median(v: &[f64]) -> Option<f64> {
    (!v.is_empty()).then(|| bench::quantile(v, 0.5))
}

/// The rows of this run's reports.
pub fn rows_of(reports: &[BenchReport]) -> Vec<Row> {
    let scenes: Vec<String> = reports.iter().map(|r| r.scene.clone()).collect();
    let mut rows = Vec::new();
    for (r, label) in reports.iter().zip(bench::labels(&scenes)) {
        // A method with no trial here (an empty shard's) has nothing to compare.
        for s in r.summary.iter().filter(|s| s.total > 0) {
            let errs: Vec<f64> = r
                .trials
                .iter()
                .filter(|t| t.method == s.method)
                .filter_map(|t| t.tip_error_m)
                .collect();
            rows.push(Row {
                scene: label.clone(),
                method: serde_json::to_value(s.method)
                    .ok()
                    .and_then(|v| v.as_str().map(String::from))
                    .unwrap_or_default(),
                total: s.total,
                successes: s.successes,
                median_time_s: s.median_time_s,
                median_tip_error_m: median(&errs),
            });
        }
    }
    rows
}

/// The thresholds, as `gate.json` records them.
#[derive(Debug, Clone, Serialize)]
pub struct Thresholds {
    /// Largest median plan time ratio.
    pub max_slowdown: f64,
    /// Largest success rate drop (fraction).
    pub max_success_drop: f64,
    /// Largest median tip error rise, m.
    pub max_tip_error_rise_m: f64,
    /// Unmatched rows fail.
    pub fail_unmatched: bool,
}

/// One matched row's deltas.
#[derive(Debug, Clone, Serialize)]
pub struct Delta {
    /// The baseline's row.
    pub baseline: Row,
    /// This run's row.
    pub new: Row,
    /// Median plan time, new / baseline.
    pub time_ratio: f64,
    /// Success rate, baseline - new (fraction).
    pub success_drop: f64,
    /// Median tip error, new - baseline, m (None unless both simulated a plan).
    pub tip_error_rise_m: Option<f64>,
    /// Which thresholds it exceeds: `slowdown`, `success_drop`, `tip_error_rise`.
    pub regressions: Vec<&'static str>,
}

/// The comparison: `gate.json`.
#[derive(Debug, Clone, Serialize)]
pub struct Comparison {
    /// [`MARK`].
    pub written_by: &'static str,
    /// The baseline file.
    pub baseline: String,
    /// The thresholds applied.
    pub thresholds: Thresholds,
    /// One per matched (scene, method).
    pub rows: Vec<Delta>,
    /// Rows of the baseline this run does not have.
    pub baseline_only: Vec<Row>,
    /// Rows of this run the baseline does not have.
    pub run_only: Vec<Row>,
    /// Whether the gate fails (exit 3).
    pub regression: bool,
}

/// Compares `new` with the baseline's rows under `t`.
pub fn compare(base: &Baseline, new: &[Row], t: Thresholds) -> Comparison {
    let find = |rows: &[Row], r: &Row| rows.iter().find(|x| x.key() == r.key()).cloned();
    let mut deltas = Vec::new();
    for n in new {
        if let Some(b) = find(&base.rows, n) {
            deltas.push(delta(b, n.clone(), &t));
        }
    }
    let baseline_only: Vec<Row> = base
        .rows
        .iter()
        .filter(|b| find(new, b).is_none())
        .cloned()
        .collect();
    let run_only: Vec<Row> = new
        .iter()
        .filter(|n| find(&base.rows, n).is_none())
        .cloned()
        .collect();
    let regression = deltas.iter().any(|d| !d.regressions.is_empty())
        || (t.fail_unmatched && !(baseline_only.is_empty() && run_only.is_empty()));
    Comparison {
        written_by: MARK,
        baseline: base.path.display().to_string(),
        thresholds: t,
        rows: deltas,
        baseline_only,
        run_only,
        regression,
    }
}

fn delta(baseline: Row, new: Row, t: &Thresholds) -> Delta {
    let time_ratio = if baseline.median_time_s > 0.0 {
        new.median_time_s / baseline.median_time_s
    } else if new.median_time_s > 0.0 {
        f64::INFINITY
    } else {
        1.0
    };
    let success_drop = baseline.success_rate() - new.success_rate();
    let tip_error_rise_m = baseline
        .median_tip_error_m
        .zip(new.median_tip_error_m)
        .map(|(b, n)| n - b);
    let mut regressions = Vec::new();
    if time_ratio > t.max_slowdown * (1.0 + EPS) {
        regressions.push("slowdown");
    }
    if success_drop > t.max_success_drop + EPS {
        regressions.push("success_drop");
    }
    if tip_error_rise_m.is_some_and(|r| r > t.max_tip_error_rise_m + EPS) {
        regressions.push("tip_error_rise");
    }
    Delta {
        baseline,
        new,
        time_ratio,
        success_drop,
        tip_error_rise_m,
        regressions,
    }
}

impl Comparison {
    /// The Markdown table of deltas, then the unmatched rows and the verdict.
    pub fn markdown(&self) -> String {
        let t = &self.thresholds;
        let mut s = format!(
            "Compared with {} (limits: time x{}, success -{:.1} points, tip error +{} m):\n\n\
             | scene | method | median time (ms), baseline -> new | ratio | success, baseline -> new | drop (points) | median tip error (m), baseline -> new | rise (m) | verdict |\n\
             |---|---|---|---|---|---|---|---|---|\n",
            self.baseline,
            t.max_slowdown,
            100.0 * t.max_success_drop,
            t.max_tip_error_rise_m
        );
        for d in &self.rows {
            s += &row_markdown(d);
        }
        s += &unmatched_markdown("in the baseline only", &self.baseline_only);
        s += &unmatched_markdown("in this run only", &self.run_only);
        if !(self.baseline_only.is_empty() && self.run_only.is_empty()) {
            s += if t.fail_unmatched {
                "\nUnmatched rows fail the gate (--fail-unmatched).\n"
            } else {
                "\nUnmatched rows are not compared and do not fail the gate (--fail-unmatched makes them).\n"
            };
        }
        s += &format!("\n{}\n", self.verdict());
        s
    }

    /// One line: the verdict, naming the rows that regressed.
    pub fn verdict(&self) -> String {
        let failed: Vec<String> = self
            .rows
            .iter()
            .filter(|d| !d.regressions.is_empty())
            .map(|d| format!("{} ({})", d.new.name(), d.regressions.join(", ")))
            .collect();
        let unmatched = self.baseline_only.len() + self.run_only.len();
        if !failed.is_empty() {
            format!("regression against the baseline: {}", failed.join("; "))
        } else if self.regression {
            format!(
                "regression against the baseline: {} (--fail-unmatched)",
                rows(unmatched, "unmatched row")
            )
        } else {
            format!(
                "no regression: {} within the limits",
                rows(self.rows.len(), "row")
            )
        }
    }
}

/// `n what`, plural if need be.
fn rows(n: usize, what: &str) -> String {
    format!("{n} {what}{}", if n == 1 { "" } else { "s" })
}

fn row_markdown(d: &Delta) -> String {
    let ms = |v: f64| format!("{:.2}", 1e3 * v);
    let tip = |v: Option<f64>| v.map_or("-".into(), |e| format!("{e:.4}"));
    let mark = |bad: &str| {
        if d.regressions.contains(&bad) {
            " **!**"
        } else {
            ""
        }
    };
    format!(
        "| {} | {} | {} -> {} | {:.2}{} | {}/{} -> {}/{} | {:.1}{} | {} -> {} | {}{} | {} |\n",
        d.new.scene,
        method_label(&d.new.method).unwrap_or(&d.new.method),
        ms(d.baseline.median_time_s),
        ms(d.new.median_time_s),
        d.time_ratio,
        mark("slowdown"),
        d.baseline.successes,
        d.baseline.total,
        d.new.successes,
        d.new.total,
        100.0 * d.success_drop,
        mark("success_drop"),
        tip(d.baseline.median_tip_error_m),
        tip(d.new.median_tip_error_m),
        d.tip_error_rise_m
            .map_or("-".into(), |r| format!("{r:+.4}")),
        mark("tip_error_rise"),
        if d.regressions.is_empty() {
            "ok".to_string()
        } else {
            format!("REGRESSION ({})", d.regressions.join(", "))
        },
    )
}

fn unmatched_markdown(what: &str, rows: &[Row]) -> String {
    if rows.is_empty() {
        return String::new();
    }
    let names: Vec<String> = rows.iter().map(Row::name).collect();
    format!("\nUnmatched, {what}: {}\n", names.join(", "))
}

/// After `bench` has run (and published its set into `out`): compares its reports with
/// `--compare`'s baseline, if given, prints the table (on stderr with `--json`, whose
/// stdout is the bench report), writes `gate.md` and `gate.json` into `out` (attached to
/// the bench set there), and gives the exit code: 0, or 3 on a regression. No matched row
/// at all is bad input (the baseline is of other scenes or methods).
pub fn finish(
    a: &GateArgs,
    reports: &[BenchReport],
    out: Option<&Path>,
    claim: &publish::Claim,
    json: bool,
) -> anyhow::Result<ExitCode> {
    let Some(base) = &a.compare else {
        return Ok(ExitCode::SUCCESS);
    };
    let thresholds = Thresholds {
        max_slowdown: a.max_slowdown,
        max_success_drop: a.max_success_drop,
        max_tip_error_rise_m: a.max_tip_error_rise,
        fail_unmatched: a.fail_unmatched,
    };
    let new = rows_of(reports);
    if new.is_empty() {
        anyhow::bail!(
            "--compare {}: this run planned no trial (an empty shard), so there is nothing to compare",
            base.path.display()
        );
    }
    let c = compare(base, &new, thresholds);
    if c.rows.is_empty() {
        let names = |rows: &[Row]| rows.iter().map(Row::name).collect::<Vec<_>>().join(", ");
        anyhow::bail!(
            "--compare {}: no scene and method of this run is in the baseline (baseline: {}; this run: {})",
            base.path.display(),
            names(&base.rows),
            names(&c.run_only)
        );
    }
    let md = c.markdown();
    if let Some(dir) = out {
        write_files(dir, claim, &md, &c)?;
    }
    if json {
        eprint!("\n{md}");
    } else {
        emit(&format!("\n{md}"))?;
    }
    if c.regression {
        eprintln!("{}", c.verdict());
        return Ok(ExitCode::from(REGRESSION_EXIT));
    }
    Ok(ExitCode::SUCCESS)
}

/// Writes `gate.md` and `gate.json` into `dir`, each attached to the bench set there.
fn write_files(dir: &Path, claim: &publish::Claim, md: &str, c: &Comparison) -> anyhow::Result<()> {
    let json = serde_json::to_string_pretty(c).expect("the comparison serializes") + "\n";
    let md = format!("<!-- {MARK} -->\n{md}");
    let ours = |p: &Path| {
        std::fs::read_to_string(p).is_ok_and(|t| t.contains(MARK) && t.len() < 10_000_000)
    };
    for (name, bytes) in [("gate.md", md.as_bytes()), ("gate.json", json.as_bytes())] {
        publish::place(dir, name, claim, &ours, &mut |_| {
            publish::write_atomic(dir, name, bytes)
        })
        .map_err(|e| anyhow::anyhow!("cannot write {}: {e}", dir.join(name).display()))?;
    }
    Ok(())
}
