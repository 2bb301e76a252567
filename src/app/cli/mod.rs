//! The command line's subcommands: each module holds a command's flags and what it runs,
//! so that `main.rs` only parses and dispatches (`render` and `keyframes` live in
//! [`crate::app::render::cli`]).
//!
//! Exit codes: 0 a verified plan (or a finished bench), 1 no plan within the limits,
//! 2 bad input (a `plan --video` that fails after the plan is written is a warning),
//! 3 a regression against `bench --compare`'s baseline ([`crate::app::gate`]).
pub mod bench;
pub mod common;
pub mod execute;
pub mod merge;
pub mod output;
pub mod plan;
pub mod robustness;

use crate::app::render::cli::{run_keyframes, run_render, KeyframesArgs, RenderArgs};
use std::process::ExitCode;

/// Runs `render`: prints one line about the video written.
pub fn render(a: &RenderArgs) -> anyhow::Result<ExitCode> {
    run_render(a).and_then(|l| output::done(&l))
}

/// Runs `keyframes`: prints what it wrote.
pub fn keyframes(a: &KeyframesArgs) -> anyhow::Result<ExitCode> {
    run_keyframes(a).and_then(|l| output::done(&l))
}

/// What a parse error prints and exits with: `--help` and `--version` as clap prints
/// them (0), anything else as clap's first line (2).
pub fn parse_failed(e: &clap::Error) -> ExitCode {
    if !e.use_stderr() {
        let _ = e.print();
        return ExitCode::SUCCESS;
    }
    eprintln!("{} (see --help)", parse_error_line(e));
    ExitCode::from(2)
}

/// A parse error in one line: clap's first, without the usage block that follows it
/// (`error: ...`; the Python package raises it too).
pub fn parse_error_line(e: &clap::Error) -> String {
    let text = e.render().to_string();
    let mut lines = text.lines().map(str::trim).filter(|l| !l.is_empty());
    let mut line = lines.next().unwrap_or("error: bad arguments").to_string();
    if line.ends_with(':') {
        line = format!("{line} {}", lines.next().unwrap_or(""));
    }
    line
}

/// A command's error: bad input, exit code 2.
pub fn failed(e: anyhow::Error) -> ExitCode {
    eprintln!("error: {e:#}");
    ExitCode::from(2)
}
