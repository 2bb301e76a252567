//! Publishing the files of one run into an output directory as one set.
//!
//! `plan --out DIR` writes `plan.json`, `trajectory.csv` and `plan.svg`; `bench --out DIR`
//! writes `table.md`, `bench.json` and `plan_time*.svg`. Several runs may write into one
//! `DIR` at once and any of them may be killed at any point, so [`publish`] works in two
//! phases:
//!
//! 1. **Stage.** The files go into a fresh hidden directory `DIR/.contact-rrt-<run>.tmp`
//!    (`<run>` = pid, a counter and 64 random bits) holding the marker file
//!    `.contact-rrt-stage`, each fsynced, together with the run's `manifest.json`: the
//!    command, the run id and each file's name, length and FNV-1a 64 hash. The run holds an
//!    exclusive `flock` on its staging directory while it lives.
//! 2. **Publish**, under an exclusive `flock` on `DIR` itself (publishers take turns, and
//!    wait at most a few seconds for it): check that the directory's set (if any) is this
//!    command's and that no file to be replaced is foreign (else refuse, unless forced),
//!    write the journal `DIR/.contact-rrt-publishing.json` (every name the old and the new
//!    set own), remove `DIR/manifest.json`, rename each staged file over its final name,
//!    remove the files of the previous set that this one does not write, fsync `DIR`,
//!    rename the staged manifest to `DIR/manifest.json` (last), remove the journal, fsync
//!    `DIR`, remove the staging directory. Staging directories whose owner died (their lock
//!    is free, and they hold the marker) are removed at this point too, file by file.
//!
//! Every rename is atomic, so a final name always holds a whole file; and whenever no run
//! is publishing, `DIR/manifest.json`, if present, names exactly the files of one run, and
//! they match it. The reader's rule: **read `manifest.json` and then the files it names,
//! and trust them only if each file's length and hash match the manifest** (a mismatch
//! means a run is publishing right now; read again). A reader may instead hold a shared
//! `flock` on `DIR` while reading ([`read_set`] does both): then no run publishes
//! meanwhile. Without `manifest.json`, `DIR` holds no complete set (none yet, or a run was
//! killed while publishing; the next run publishes a whole one).
//!
//! A file written beside a set by a later command (a video, `qpos.csv`; [`place`]) is
//! recorded in the set's manifest under `attached`: the set owns it, and the next set of
//! the directory removes it. Nothing else is ever replaced or removed without a
//! [`Claim`] with `force`.
use serde::{Deserialize, Serialize};
use std::fs::{self, File, TryLockError};
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

/// The name of the manifest, written last.
pub const MANIFEST: &str = "manifest.json";

/// Prefix of every hidden temporary (staging directories, probes).
const PREFIX: &str = ".contact-rrt-";
/// Suffix of staging directories.
const SUFFIX: &str = ".tmp";
/// The marker file every staging directory holds from its creation on: the cleanup
/// removes only directories that hold it.
const STAGE_MARKER: &str = ".contact-rrt-stage";
/// The journal of a publish in progress: what the old and the new set own.
const JOURNAL: &str = ".contact-rrt-publishing.json";
/// The longest wait for the lock on an output directory, unless
/// `CONTACT_RRT_LOCK_WAIT_S` says otherwise.
const LOCK_WAIT_S: f64 = 5.0;

/// Who writes: the command (`plan`, `bench`, `robustness`, `render`, `keyframes`),
/// whether it may replace what it did not write (`--force`), and the files it reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Claim<'a> {
    /// The command writing.
    pub command: &'a str,
    /// Replace another command's set, or files no set of the directory names.
    pub force: bool,
    /// The files the command reads (its scene and the files the scene names, a baseline,
    /// a plan set): never replaced or removed, whatever their names and `force`.
    pub inputs: &'a [PathBuf],
}

impl Claim<'_> {
    /// The input that `path` is, if any.
    fn input_at(&self, path: &Path) -> Option<&Path> {
        if path.symlink_metadata().is_err() {
            return None;
        }
        self.inputs
            .iter()
            .map(PathBuf::as_path)
            .find(|i| same_file(path, i))
    }

    /// Refuses to replace or remove `path` if it is one of the inputs.
    fn refuse_input(&self, path: &Path) -> io::Result<()> {
        match self.input_at(path) {
            None => Ok(()),
            Some(input) => {
                let alias = if input == path {
                    String::new()
                } else {
                    format!(" (it is {})", input.display())
                };
                Err(refused(format!(
                    "{}{alias} is an input of `{}`, which never replaces its inputs, even with --force; give another --out, or move the input elsewhere",
                    path.display(),
                    self.command
                )))
            }
        }
    }
}

/// True when `a` and `b` name the same file or directory: the same canonical path (of
/// the parent, for a path that does not exist yet), or the same device and inode (hard
/// links).
pub fn same_file(a: &Path, b: &Path) -> bool {
    let canon = |p: &Path| {
        std::fs::canonicalize(p).ok().or_else(|| {
            let parent = p.parent().filter(|d| !d.as_os_str().is_empty());
            Some(
                std::fs::canonicalize(parent.unwrap_or(Path::new(".")))
                    .ok()?
                    .join(p.file_name()?),
            )
        })
    };
    if let (Some(x), Some(y)) = (canon(a), canon(b)) {
        if x == y {
            return true;
        }
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        if let (Ok(x), Ok(y)) = (std::fs::metadata(a), std::fs::metadata(b)) {
            return x.dev() == y.dev() && x.ino() == y.ino();
        }
    }
    false
}

/// `manifest.json`: which files make up the set of one run.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Manifest {
    /// The command that wrote the set; empty in sets of older versions (see [`Manifest::owner`]).
    #[serde(default)]
    pub command: String,
    /// The run's id: pid, counter and random suffix.
    pub run: String,
    /// The files of the set, in the order they were given.
    pub files: Vec<FileEntry>,
    /// Files written beside the set later ([`place`]): owned by the set, not part of its
    /// contents.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub attached: Vec<FileEntry>,
}

impl Manifest {
    /// The command that wrote the set; for a manifest without `command` (older versions),
    /// the command whose file it names: `plan` (plan.json), `bench` (bench.json),
    /// `robustness` (robustness.json) or `render` (frame_*.png).
    pub fn owner(&self) -> &str {
        if !self.command.is_empty() {
            return &self.command;
        }
        let has = |n: &str| self.files.iter().any(|f| f.name == n);
        if has("plan.json") {
            "plan"
        } else if has("bench.json") {
            "bench"
        } else if has("robustness.json") {
            "robustness"
        } else if self.files.iter().any(|f| f.name.starts_with("frame_")) {
            "render"
        } else {
            "an unknown command"
        }
    }

    /// Every file the set owns: its own and the attached ones.
    fn owned(&self) -> impl Iterator<Item = &FileEntry> {
        self.files.iter().chain(&self.attached)
    }
}

/// One file of a set.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct FileEntry {
    /// File name inside the output directory.
    pub name: String,
    /// Length in bytes.
    pub bytes: u64,
    /// FNV-1a 64 hash of the contents, 16 hex digits.
    pub fnv1a64: String,
}

impl FileEntry {
    fn of(name: &str, bytes: &[u8]) -> FileEntry {
        FileEntry {
            name: name.to_string(),
            bytes: bytes.len() as u64,
            fnv1a64: format!("{:016x}", fnv1a64(bytes)),
        }
    }

    /// Whether `path` (a regular file, not a link) holds exactly this entry's contents.
    fn matches(&self, path: &Path) -> bool {
        let regular = path
            .symlink_metadata()
            .is_ok_and(|m| m.is_file() && m.len() == self.bytes);
        regular && fs::read(path).is_ok_and(|b| FileEntry::of(&self.name, &b) == *self)
    }
}

/// FNV-1a, 64 bits.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// An id unique among runs and calls: `<pid>-<counter>-<16 random hex digits>`.
pub fn unique_id() -> String {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    format!(
        "{}-{}-{:016x}",
        std::process::id(),
        COUNTER.fetch_add(1, Ordering::Relaxed),
        rand::random::<u64>()
    )
}

/// A hidden temporary name, unique among runs and calls: `.contact-rrt-<tag>-<id>.tmp`.
pub fn temp_name(tag: &str) -> String {
    format!("{PREFIX}{tag}-{}{SUFFIX}", unique_id())
}

/// The name of a write probe: an empty file created and removed at once to test that a
/// directory is writable. One left by a run killed in between (still empty) is removed by
/// the next publish into that directory.
pub fn probe_name() -> String {
    temp_name(PROBE_TAG)
}

const PROBE_TAG: &str = "probe";

/// fsyncs a directory, so that the renames and removals in it are durable.
pub fn sync_dir(dir: &Path) -> io::Result<()> {
    File::open(dir)?.sync_all()
}

/// How long a lock on an output directory is waited for.
fn lock_wait() -> Duration {
    let s = std::env::var("CONTACT_RRT_LOCK_WAIT_S")
        .ok()
        .and_then(|v| v.parse::<f64>().ok())
        .filter(|v| v.is_finite() && *v >= 0.0)
        .unwrap_or(LOCK_WAIT_S);
    Duration::from_secs_f64(s.min(3600.0))
}

/// `flock` (shared or exclusive) on `f`, the handle of `dir`, waiting at most
/// [`lock_wait`]; then a `TimedOut` error naming the holder. A platform without `flock`
/// publishes unlocked.
fn lock(f: &File, exclusive: bool, dir: &Path) -> io::Result<()> {
    let wait = lock_wait();
    let deadline = Instant::now() + wait;
    loop {
        let r = if exclusive {
            f.try_lock()
        } else {
            f.try_lock_shared()
        };
        match r {
            Ok(()) => return Ok(()),
            Err(TryLockError::Error(e)) if e.kind() == io::ErrorKind::Unsupported => return Ok(()),
            Err(TryLockError::Error(e)) => return Err(e),
            Err(TryLockError::WouldBlock) if Instant::now() >= deadline => {
                return Err(io::Error::new(
                    io::ErrorKind::TimedOut,
                    format!(
                        "{} is locked by {} (a flock on the directory, held for more than {:.1} s); let it finish or end it, or give another --out",
                        dir.display(),
                        lock_holder(dir),
                        wait.as_secs_f64()
                    ),
                ))
            }
            Err(TryLockError::WouldBlock) => std::thread::sleep(Duration::from_millis(10)),
        }
    }
}

/// Who holds a `flock` on `dir`, from `/proc/locks` (Linux): `pid N (name)`.
fn lock_holder(dir: &Path) -> String {
    use std::os::unix::fs::MetadataExt;
    let (Ok(meta), Ok(locks)) = (fs::metadata(dir), fs::read_to_string("/proc/locks")) else {
        return "another process".into();
    };
    let inode = format!(":{}", meta.ino());
    let holder = locks.lines().find_map(|l| {
        let f: Vec<&str> = l.split_whitespace().collect();
        (f.get(1) == Some(&"FLOCK") && f.get(5).is_some_and(|d| d.ends_with(&inode)))
            .then(|| f.get(4).map(|p| p.to_string()))
            .flatten()
    });
    match holder {
        Some(pid) => match fs::read_to_string(format!("/proc/{pid}/comm")) {
            Ok(name) => format!("pid {pid} ({})", name.trim()),
            Err(_) => format!("pid {pid}"),
        },
        None => "another process".into(),
    }
}

/// Creates `path` (which must not exist), writes `bytes` and fsyncs it.
fn write_synced(path: &Path, bytes: &[u8]) -> io::Result<()> {
    let mut f = File::options().write(true).create_new(true).open(path)?;
    f.write_all(bytes)?;
    f.sync_all()
}

fn check_name(name: &str) -> io::Result<()> {
    let plain = !name.is_empty()
        && !name.starts_with('.')
        && !name.contains(['/', '\\'])
        && name != MANIFEST;
    if plain {
        Ok(())
    } else {
        Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("`{name}` is not a plain output file name"),
        ))
    }
}

fn refused(msg: String) -> io::Error {
    io::Error::new(io::ErrorKind::AlreadyExists, msg)
}

/// A dangling symlink at `path`, as an error naming it and its target.
pub fn dangling(path: &Path) -> Option<io::Error> {
    let link = path.symlink_metadata().ok()?.file_type().is_symlink() && !path.exists();
    link.then(|| {
        let target = fs::read_link(path).unwrap_or_default();
        io::Error::new(
            io::ErrorKind::NotFound,
            format!(
                "{} is a dangling symlink (to {}, which does not exist); remove it, or point it at a directory",
                path.display(),
                target.display()
            ),
        )
    })
}

/// What a directory holds of earlier publishes: its manifest and the journal of a publish
/// that was killed.
#[derive(Debug, Default)]
struct Previous {
    manifest: Option<Manifest>,
    journal: Option<Manifest>,
    /// `manifest.json` exists but is not a manifest.
    unreadable: bool,
}

impl Previous {
    fn read(dir: &Path) -> Previous {
        let parse = |name: &str| -> Result<Option<Manifest>, ()> {
            match fs::read(dir.join(name)) {
                Err(e) if e.kind() == io::ErrorKind::NotFound => Ok(None),
                Err(_) => Err(()),
                Ok(t) => serde_json::from_slice(&t).map(Some).map_err(|_| ()),
            }
        };
        let manifest = parse(MANIFEST);
        Previous {
            unreadable: manifest.is_err(),
            manifest: manifest.unwrap_or(None),
            journal: parse(JOURNAL).unwrap_or(None),
        }
    }

    /// The command whose set the directory holds.
    fn owner(&self) -> Option<&str> {
        self.manifest
            .as_ref()
            .or(self.journal.as_ref())
            .map(Manifest::owner)
    }

    /// Every entry the directory's sets own (a name may come twice).
    fn entries(&self) -> impl Iterator<Item = &FileEntry> {
        let m = self.manifest.iter().flat_map(Manifest::owned);
        m.chain(self.journal.iter().flat_map(|j| &j.files))
    }

    fn owns(&self, name: &str) -> bool {
        self.entries().any(|e| e.name == name)
    }

    /// Refuses, unless forced, a directory holding another command's set (or an
    /// unreadable manifest).
    fn refuse_other_set(&self, dir: &Path, claim: &Claim) -> io::Result<()> {
        if claim.force {
            return Ok(());
        }
        let d = dir.display();
        if self.unreadable {
            return Err(refused(format!(
                "{d}/{MANIFEST} is not a contact-rrt manifest; give another --out, or --force to replace it"
            )));
        }
        match self.owner() {
            Some(owner) if owner != claim.command => Err(refused(format!(
                "{d} holds the output set of `{owner}` (see its {MANIFEST}), which `{}` does not replace; give another --out, or --force to replace that set",
                claim.command
            ))),
            _ => Ok(()),
        }
    }

    /// Refuses, unless forced, to replace `dir/name` when no set of the directory owns it
    /// and `ours` does not recognise it.
    fn refuse_foreign(
        &self,
        dir: &Path,
        name: &str,
        claim: &Claim,
        ours: &dyn Fn(&Path) -> bool,
    ) -> io::Result<()> {
        let path = dir.join(name);
        claim.refuse_input(&path)?;
        if claim.force || path.symlink_metadata().is_err() || self.owns(name) || ours(&path) {
            return Ok(());
        }
        if let Some(e) = dangling(&path) {
            return Err(refused(format!("{e}, or --force to replace it")));
        }
        Err(refused(format!(
            "{} exists and was not written by `{}` here (no {MANIFEST} of {} names it); move it away, give another --out, or --force to replace it",
            path.display(),
            claim.command,
            dir.display()
        )))
    }
}

/// Checks, before any work, that `claim` may publish `names` into `dir` (holding a shared
/// lock on it meanwhile); creates nothing. A missing `dir` passes.
pub fn check(dir: &Path, claim: &Claim, names: &[&str]) -> io::Result<()> {
    if let Some(e) = dangling(dir) {
        return Err(e);
    }
    if !dir.is_dir() {
        return Ok(());
    }
    let handle = File::open(dir)?;
    lock(&handle, false, dir)?;
    let prev = Previous::read(dir);
    let result = prev.refuse_other_set(dir, claim).and_then(|_| {
        names
            .iter()
            .try_for_each(|n| prev.refuse_foreign(dir, n, claim, &|_| false))
    });
    handle.unlock()?;
    result
}

/// Publishes `files` (name, contents) into `dir` (created if needed) as one set of
/// `claim`'s command, with its `manifest.json` last (see the module documentation);
/// returns the manifest. Refuses (`AlreadyExists`), unless forced, a directory holding
/// another command's set or a file to replace that no set of the directory owns.
///
/// On an error, no final name holds a partial file and `manifest.json` names no file of
/// this run; the staging directory is removed.
pub fn publish(dir: &Path, claim: &Claim, files: &[(&str, &[u8])]) -> io::Result<Manifest> {
    for (i, (name, _)) in files.iter().enumerate() {
        check_name(name)?;
        if files[..i].iter().any(|(n, _)| n == name) {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                format!("`{name}` is given twice"),
            ));
        }
    }
    if let Some(e) = dangling(dir) {
        return Err(e);
    }
    if !dir.is_dir() {
        fs::create_dir_all(dir)?;
        if let Some(parent) = dir.parent().filter(|p| !p.as_os_str().is_empty()) {
            sync_dir(parent)?;
        }
    }
    let handle = File::open(dir)?;
    let run = unique_id();
    let stage = dir.join(format!("{PREFIX}{run}{SUFFIX}"));
    // Create, mark and lock the staging directory under a shared lock, so that a
    // publisher (exclusive) never sees it unlocked and takes it for a dead run's.
    lock(&handle, false, dir)?;
    let staged = fs::create_dir(&stage).and_then(|_| {
        let s = File::open(&stage)?;
        lock(&s, true, &stage)?;
        write_synced(&stage.join(STAGE_MARKER), run.as_bytes())?;
        Ok(s)
    });
    handle.unlock()?;
    let stage_lock = match staged {
        Ok(s) => s,
        Err(e) => {
            let _ = fs::remove_dir_all(&stage);
            return Err(e);
        }
    };
    let manifest = Manifest {
        command: claim.command.to_string(),
        run,
        files: files.iter().map(|(n, b)| FileEntry::of(n, b)).collect(),
        attached: Vec::new(),
    };
    let result = stage_and_publish(dir, &handle, &stage, claim, &manifest, files);
    if result.is_err() {
        let _ = fs::remove_dir_all(&stage);
    }
    drop(stage_lock);
    result.map(|_| manifest)
}

fn stage_and_publish(
    dir: &Path,
    handle: &File,
    stage: &Path,
    claim: &Claim,
    manifest: &Manifest,
    files: &[(&str, &[u8])],
) -> io::Result<()> {
    for (name, bytes) in files {
        write_synced(&stage.join(name), bytes)?;
    }
    write_synced(&stage.join(MANIFEST), &to_json(manifest))?;
    sync_dir(stage)?;

    lock(handle, true, dir)?;
    let result = (|| {
        collect_dead_stages(dir, stage);
        let prev = Previous::read(dir);
        prev.refuse_other_set(dir, claim)?;
        for (name, _) in files {
            prev.refuse_foreign(dir, name, claim, &|_| false)?;
        }
        swap_in(dir, stage, &prev, claim, manifest)
    })();
    handle.unlock()?;
    result
}

fn to_json(m: &Manifest) -> Vec<u8> {
    (serde_json::to_string_pretty(m).expect("the manifest serializes") + "\n").into_bytes()
}

/// The publish proper (under the exclusive lock): journal, old manifest out, files in,
/// the previous set's other files out, manifest in, journal out.
fn swap_in(
    dir: &Path,
    stage: &Path,
    prev: &Previous,
    claim: &Claim,
    manifest: &Manifest,
) -> io::Result<()> {
    let journal = Manifest {
        files: prev.entries().chain(&manifest.files).cloned().collect(),
        attached: Vec::new(),
        ..manifest.clone()
    };
    write_synced(&stage.join("journal.json"), &to_json(&journal))?;
    fs::rename(stage.join("journal.json"), dir.join(JOURNAL))?;
    match fs::remove_file(dir.join(MANIFEST)) {
        Err(e) if e.kind() != io::ErrorKind::NotFound => return Err(e),
        _ => {}
    }
    sync_dir(dir)?;
    for f in &manifest.files {
        fs::rename(stage.join(&f.name), dir.join(&f.name))?;
    }
    // The previous set's files that this one does not write, if they are still as the
    // previous set left them.
    for e in prev.entries() {
        let path = dir.join(&e.name);
        if check_name(&e.name).is_ok()
            && !manifest.files.iter().any(|f| f.name == e.name)
            && e.matches(&path)
            && claim.input_at(&path).is_none()
        {
            let _ = fs::remove_file(&path);
        }
    }
    sync_dir(dir)?;
    fs::rename(stage.join(MANIFEST), dir.join(MANIFEST))?;
    fs::remove_file(dir.join(JOURNAL))?;
    sync_dir(dir)?;
    fs::remove_file(stage.join(STAGE_MARKER))?;
    fs::remove_dir(stage)?;
    sync_dir(dir)
}

/// Writes the lone file `dir/name` (a video, `qpos.csv`) by `write` (which must write it
/// whole, e.g. through a temporary and a rename), under the exclusive lock of `dir`. It
/// replaces an existing file only if a set of `dir` owns it, `ours` recognises it, or
/// `claim` is forced; and if `dir` holds a set, the file is recorded in its manifest
/// (`attached`), so that the directory's next set removes it.
pub fn place(
    dir: &Path,
    name: &str,
    claim: &Claim,
    ours: &dyn Fn(&Path) -> bool,
    write: &mut dyn FnMut(&Path) -> io::Result<()>,
) -> io::Result<()> {
    check_name(name)?;
    let handle = File::open(dir)?;
    lock(&handle, true, dir)?;
    let result = (|| {
        let prev = Previous::read(dir);
        refuse_place(dir, name, claim, ours, &prev)?;
        let path = dir.join(name);
        write(&path)?;
        if let Some(mut m) = prev.manifest {
            m.attached.retain(|e| e.name != name);
            m.attached.push(FileEntry::of(name, &fs::read(&path)?));
            write_atomic(dir, MANIFEST, &to_json(&m))?;
        }
        Ok(())
    })();
    handle.unlock()?;
    result
}

fn refuse_place(
    dir: &Path,
    name: &str,
    claim: &Claim,
    ours: &dyn Fn(&Path) -> bool,
    prev: &Previous,
) -> io::Result<()> {
    if let Some(m) = prev
        .manifest
        .as_ref()
        .filter(|m| m.files.iter().any(|f| f.name == name))
    {
        return Err(refused(format!(
            "{} is a file of the `{}` set in {}; give another name",
            dir.join(name).display(),
            m.owner(),
            dir.display()
        )));
    }
    prev.refuse_foreign(dir, name, claim, ours)
}

/// Checks, before any work, that [`place`] may write `dir/name` (under a shared lock);
/// creates nothing. A missing `dir` passes.
pub fn check_place(
    dir: &Path,
    name: &str,
    claim: &Claim,
    ours: &dyn Fn(&Path) -> bool,
) -> io::Result<()> {
    check_name(name)?;
    if !dir.is_dir() {
        return Ok(());
    }
    let handle = File::open(dir)?;
    lock(&handle, false, dir)?;
    let result = refuse_place(dir, name, claim, ours, &Previous::read(dir));
    handle.unlock()?;
    result
}

/// Writes `bytes` to `dir/name` alone: through a uniquely named temporary in `dir`
/// (fsynced), a rename, and an fsync of `dir`, so a failure or a crash leaves no partial
/// file under `name`.
pub fn write_atomic(dir: &Path, name: &str, bytes: &[u8]) -> io::Result<()> {
    let tmp = dir.join(temp_name(name));
    let result = write_synced(&tmp, bytes)
        .and_then(|_| fs::rename(&tmp, dir.join(name)))
        .and_then(|_| sync_dir(dir));
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}

/// Removes the staging directories in `dir` (other than `own`) whose run died (nobody
/// holds their lock, and they hold the marker; an unmarked one only if empty), and empty
/// write probes left behind.
/// Called under the exclusive lock of `dir`; best effort.
fn collect_dead_stages(dir: &Path, own: &Path) {
    let Ok(entries) = fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let name = e.file_name();
        let name = name.to_string_lossy();
        let path = e.path();
        if !name.starts_with(PREFIX) || !name.ends_with(SUFFIX) || path == own {
            continue;
        }
        let Ok(meta) = path.symlink_metadata() else {
            continue;
        };
        if name.starts_with(&format!("{PREFIX}{PROBE_TAG}-")) && meta.is_file() && meta.len() == 0 {
            // A probe lives for microseconds; removing a live one only makes its own
            // (ignored) removal fail.
            let _ = fs::remove_file(&path);
            continue;
        }
        let marked = path
            .join(STAGE_MARKER)
            .symlink_metadata()
            .is_ok_and(|m| m.is_file());
        if meta.is_dir() && File::open(&path).is_ok_and(|f| f.try_lock().is_ok()) {
            if marked {
                remove_stage(&path);
            } else {
                // Killed between creating and marking it: empty (else this fails).
                let _ = fs::remove_dir(&path);
            }
        }
    }
}

/// Removes a dead run's staging directory: only the files a staging directory holds
/// (plain output names, the manifest, the journal, the marker; no links, no
/// subdirectories), then the directory if that emptied it.
fn remove_stage(stage: &Path) {
    let Ok(entries) = fs::read_dir(stage) else {
        return;
    };
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        let expected = name == MANIFEST || check_name(&name).is_ok();
        if expected && e.file_type().is_ok_and(|t| t.is_file()) {
            let _ = fs::remove_file(e.path());
        }
    }
    // The marker last, so that a cleanup killed halfway leaves a marked directory.
    let _ = fs::remove_file(stage.join(STAGE_MARKER));
    let _ = fs::remove_dir(stage);
}

/// Reads the set in `dir` by the reader's rule, holding a shared lock on `dir`: the
/// manifest and the contents of each file it names (in its order). `Ok(None)`: no
/// `manifest.json`. An `InvalidData` error: a file does not match the manifest (written by
/// something that does not take the lock).
pub fn read_set(dir: &Path) -> io::Result<Option<(Manifest, Vec<Vec<u8>>)>> {
    let handle = File::open(dir)?;
    lock(&handle, false, dir)?;
    let result = read_unlocked(dir);
    handle.unlock()?;
    result
}

/// [`read_set`] without the lock: a mismatch (`InvalidData`) can then also mean that a
/// run is publishing; read again.
pub fn read_unlocked(dir: &Path) -> io::Result<Option<(Manifest, Vec<Vec<u8>>)>> {
    let text = match fs::read(dir.join(MANIFEST)) {
        Ok(t) => t,
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(e),
    };
    let manifest: Manifest =
        serde_json::from_slice(&text).map_err(|e| io::Error::new(io::ErrorKind::InvalidData, e))?;
    let mut contents = Vec::new();
    for f in &manifest.files {
        check_name(&f.name)?;
        let bytes = fs::read(dir.join(&f.name))?;
        if FileEntry::of(&f.name, &bytes) != *f {
            return Err(io::Error::new(
                io::ErrorKind::InvalidData,
                format!(
                    "{} does not match {MANIFEST} (run {})",
                    f.name, manifest.run
                ),
            ));
        }
        contents.push(bytes);
    }
    Ok(Some((manifest, contents)))
}

/// The hidden temporaries (staging directories, probes) in `dir`.
pub fn temporaries(dir: &Path) -> io::Result<Vec<PathBuf>> {
    let mut v = Vec::new();
    for e in fs::read_dir(dir)? {
        let e = e?;
        if e.file_name().to_string_lossy().starts_with(PREFIX) {
            v.push(e.path());
        }
    }
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn set(tag: &str) -> Vec<(String, Vec<u8>)> {
        vec![
            (
                "a.json".into(),
                format!("{{\"run\": \"{tag}\"}}").into_bytes(),
            ),
            ("b.csv".into(), format!("{tag}\n").repeat(1000).into_bytes()),
            ("c.svg".into(), format!("<svg>{tag}</svg>").into_bytes()),
        ]
    }

    fn publish_set(dir: &Path, s: &[(String, Vec<u8>)]) -> Manifest {
        let v: Vec<(&str, &[u8])> = s.iter().map(|(n, b)| (n.as_str(), &b[..])).collect();
        publish(dir, &TEST, &v).unwrap()
    }

    const TEST: Claim = Claim {
        command: "test",
        force: false,
        inputs: &[],
    };

    /// The set found must be exactly one of the given sets.
    fn check_one_of(dir: &Path, sets: &[Vec<(String, Vec<u8>)>]) -> Manifest {
        let (m, contents) = read_set(dir).unwrap().expect("a manifest");
        let names: Vec<&str> = m.files.iter().map(|f| f.name.as_str()).collect();
        assert_eq!(names, ["a.json", "b.csv", "c.svg"]);
        assert!(
            sets.iter()
                .any(|s| s.iter().map(|(_, b)| b).eq(contents.iter())),
            "a mixed set"
        );
        m
    }

    #[test]
    fn fnv1a64_known_values() {
        assert_eq!(fnv1a64(b""), 0xcbf29ce484222325);
        assert_eq!(fnv1a64(b"a"), 0xaf63dc4c8601ec8c);
        assert_eq!(fnv1a64(b"foobar"), 0x85944171f73967e8);
    }

    #[test]
    fn a_set_written_twice_leaves_the_second_whole() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().join("out");
        let (s1, s2) = (set("one"), set("two"));
        let m1 = publish_set(&dir, &s1);
        assert_eq!(check_one_of(&dir, std::slice::from_ref(&s1)), m1);
        let m2 = publish_set(&dir, &s2);
        assert_ne!(m1.run, m2.run);
        assert_eq!(check_one_of(&dir, std::slice::from_ref(&s2)), m2);
        let mut names: Vec<String> = fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        assert_eq!(names, ["a.json", "b.csv", "c.svg", MANIFEST]);
    }

    #[test]
    fn concurrent_publishers_and_readers_never_see_a_mixed_set() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().to_path_buf();
        let sets: Vec<_> = (0..4).map(|i| set(&format!("run{i}"))).collect();
        publish_set(&dir, &sets[0]);
        std::thread::scope(|sc| {
            for s in &sets {
                let dir = &dir;
                sc.spawn(move || {
                    for _ in 0..25 {
                        publish_set(dir, s);
                    }
                });
            }
            sc.spawn(|| {
                for _ in 0..500 {
                    check_one_of(&dir, &sets);
                    // Without the lock: a mismatch is detected, never passed on.
                    if let Ok(Some((_, c))) = read_unlocked(&dir) {
                        assert!(sets.iter().any(|s| s.iter().map(|(_, b)| b).eq(c.iter())));
                    }
                }
            });
        });
        check_one_of(&dir, &sets);
        assert!(temporaries(&dir).unwrap().is_empty());
    }

    #[test]
    fn a_dead_runs_staging_directory_is_collected_and_names_are_checked() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path();
        // What a run killed while staging leaves: an unlocked staging directory.
        let dead = dir.join(temp_name("dead"));
        fs::create_dir(&dead).unwrap();
        fs::write(dead.join(STAGE_MARKER), "run").unwrap();
        fs::write(dead.join("a.json"), "partial").unwrap();
        // A directory of the user's that only looks like one: no marker, kept.
        let mine = dir.join(".contact-rrt-mine.tmp");
        fs::create_dir_all(mine.join("sub")).unwrap();
        fs::write(mine.join("sub/data"), "precious").unwrap();
        // And a run killed between creating and removing its write probe.
        let probe = dir.join(probe_name());
        fs::write(&probe, "").unwrap();
        publish_set(dir, &set("live"));
        assert!(!dead.exists());
        assert!(!probe.exists());
        assert_eq!(temporaries(dir).unwrap(), std::slice::from_ref(&mine));
        fs::remove_dir_all(&mine).unwrap();
        for bad in [MANIFEST, ".hidden", "x/y", ""] {
            let e = publish(dir, &TEST, &[(bad, b"x")]).unwrap_err();
            assert_eq!(e.kind(), io::ErrorKind::InvalidInput, "{bad}");
        }
        assert!(publish(dir, &TEST, &[("a", b"x"), ("a", b"y")]).is_err());
        check_one_of(dir, &[set("live")]);
        // A file changed behind the publisher's back is refused.
        fs::write(dir.join("b.csv"), "tampered").unwrap();
        assert_eq!(
            read_set(dir).unwrap_err().kind(),
            io::ErrorKind::InvalidData
        );
    }
}
