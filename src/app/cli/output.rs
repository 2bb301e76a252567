//! What the commands share around their work: printing, progress bars, and the early
//! check of `--out`.
use crate::app::publish;
use anyhow::Context;
use std::io::{IsTerminal, Write};
use std::path::Path;
use std::process::ExitCode;

/// Prints a command's result line; exit code 0.
pub fn done(line: &str) -> anyhow::Result<ExitCode> {
    emit(&format!("{line}\n"))?;
    Ok(ExitCode::SUCCESS)
}

/// Prints to stdout; a closed pipe (`| head`) is not an error.
pub fn emit(text: &str) -> anyhow::Result<()> {
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|_| out.flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(e.into()),
        _ => Ok(()),
    }
}

/// A progress bar on stderr, drawn only on a terminal.
pub fn progress_bar(len: u64, what: &str) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(len);
    if std::io::stderr().is_terminal() {
        bar.set_style(
            indicatif::ProgressStyle::with_template(&format!(
                "{{bar:40}} {{pos}}/{{len}} {what}, {{elapsed}} elapsed, eta {{eta}}"
            ))
            .expect("the template is valid"),
        );
    } else {
        bar.set_draw_target(indicatif::ProgressDrawTarget::hidden());
    }
    bar
}

/// Fails before any planning if `dir` cannot be created or written; creates nothing.
pub fn check_writable(dir: &Path) -> anyhow::Result<()> {
    // The nearest existing ancestor must be a writable directory; a dangling symlink on
    // the way is named.
    let mut existing = dir;
    while !existing.exists() {
        if let Some(e) = publish::dangling(existing) {
            anyhow::bail!("--out {}: {e}", dir.display());
        }
        existing = match existing.parent() {
            Some(p) if !p.as_os_str().is_empty() => p,
            _ => Path::new("."),
        };
    }
    if !existing.is_dir() {
        anyhow::bail!(
            "--out {}: {} is not a directory",
            dir.display(),
            existing.display()
        );
    }
    let probe = existing.join(publish::probe_name());
    std::fs::File::create_new(&probe).with_context(|| {
        format!(
            "--out {}: {} is not writable",
            dir.display(),
            existing.display()
        )
    })?;
    let _ = std::fs::remove_file(probe);
    Ok(())
}

/// Fails before any work if `claim` may not publish `names` into `dir`: not writable,
/// another command's set there, a file to replace that no set of `dir` names (unless
/// forced), or one of the command's inputs (never); creates nothing.
pub fn check_out(dir: &Path, claim: &publish::Claim, names: &[&str]) -> anyhow::Result<()> {
    check_writable(dir)?;
    publish::check(dir, claim, names)
        .with_context(|| format!("cannot write into {}", dir.display()))
}

/// Publishes `files` into `dir` as one set of `claim`'s command.
pub fn publish_set(
    dir: &Path,
    claim: &publish::Claim,
    files: &[(&str, &[u8])],
) -> anyhow::Result<()> {
    publish::publish(dir, claim, files)
        .map(drop)
        .with_context(|| format!("cannot write into {}", dir.display()))
}
