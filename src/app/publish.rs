//! Publishing the files of one run into an output directory as one set.
//!
//! `plan --out DIR` writes `plan.json`, `trajectory.csv` and `plan.svg`; `bench --out DIR`
//! writes `table.md`, `bench.json` and `plan_time*.svg`. Several runs may write into one
//! `DIR` at once and any of them may be killed at any point, so [`publish`] works in two
//! phases:
//!
//! 1. **Stage.** The files go into a fresh hidden directory `DIR/.contact-rrt-<run>.tmp`
//!    (`<run>` = pid, a counter and 64 random bits), each fsynced, together with the run's
//!    `manifest.json`: the run id and each file's name, length and FNV-1a 64 hash. The run
//!    holds an exclusive `flock` on its staging directory while it lives.
//! 2. **Publish**, under an exclusive `flock` on `DIR` itself (publishers take turns):
//!    remove `DIR/manifest.json`, rename each staged file over its final name, fsync `DIR`,
//!    rename the staged manifest to `DIR/manifest.json` (last), fsync `DIR`, remove the
//!    staging directory. Staging directories whose owner died (their lock is free) are
//!    removed at this point too.
//!
//! Every rename is atomic, so a final name always holds a whole file; and whenever no run
//! is publishing, `DIR/manifest.json`, if present, names exactly the files of one run, and
//! they match it. The reader's rule: **read `manifest.json` and then the files it names,
//! and trust them only if each file's length and hash match the manifest** (a mismatch
//! means a run is publishing right now; read again). A reader may instead hold a shared
//! `flock` on `DIR` while reading ([`read_set`] does both): then no run publishes
//! meanwhile. Without `manifest.json`, `DIR` holds no complete set (none yet, or a run was
//! killed while publishing; the next run publishes a whole one). Files of earlier runs that
//! the manifest does not name are left alone.
use serde::{Deserialize, Serialize};
use std::fs::{self, File};
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// The name of the manifest, written last.
pub const MANIFEST: &str = "manifest.json";

/// Prefix of every hidden temporary (staging directories, probes).
const PREFIX: &str = ".contact-rrt-";
/// Suffix of staging directories.
const SUFFIX: &str = ".tmp";

/// `manifest.json`: which files make up the set of one run.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Manifest {
    /// The run's id: pid, counter and random suffix.
    pub run: String,
    /// The files of the set, in the order they were given.
    pub files: Vec<FileEntry>,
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
/// directory is writable. One left by a run killed in between is removed by the next
/// publish into that directory.
pub fn probe_name() -> String {
    temp_name(PROBE_TAG)
}

const PROBE_TAG: &str = "probe";

/// fsyncs a directory, so that the renames and removals in it are durable.
pub fn sync_dir(dir: &Path) -> io::Result<()> {
    File::open(dir)?.sync_all()
}

/// `flock` (shared or exclusive), blocking; a platform without it publishes unlocked.
fn lock(f: &File, exclusive: bool) -> io::Result<()> {
    match if exclusive { f.lock() } else { f.lock_shared() } {
        Err(e) if e.kind() == io::ErrorKind::Unsupported => Ok(()),
        r => r,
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

/// Publishes `files` (name, contents) into `dir` (created if needed) as one set, with its
/// `manifest.json` last (see the module documentation); returns the manifest.
///
/// On an error, no final name holds a partial file and `manifest.json` names no file of
/// this run; the staging directory is removed.
pub fn publish(dir: &Path, files: &[(&str, &[u8])]) -> io::Result<Manifest> {
    for (i, (name, _)) in files.iter().enumerate() {
        check_name(name)?;
        if files[..i].iter().any(|(n, _)| n == name) {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                format!("`{name}` is given twice"),
            ));
        }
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
    // Create and lock the staging directory under a shared lock, so that a publisher
    // (exclusive) never sees it unlocked and takes it for a dead run's.
    lock(&handle, false)?;
    let staged = fs::create_dir(&stage).and_then(|_| {
        let s = File::open(&stage)?;
        lock(&s, true)?;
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
    let result = stage_and_publish(dir, &handle, &stage, &run, files);
    if result.is_err() {
        let _ = fs::remove_dir_all(&stage);
    }
    drop(stage_lock);
    result
}

fn stage_and_publish(
    dir: &Path,
    handle: &File,
    stage: &Path,
    run: &str,
    files: &[(&str, &[u8])],
) -> io::Result<Manifest> {
    let manifest = Manifest {
        run: run.to_string(),
        files: files.iter().map(|(n, b)| FileEntry::of(n, b)).collect(),
    };
    for (name, bytes) in files {
        write_synced(&stage.join(name), bytes)?;
    }
    let text = serde_json::to_string_pretty(&manifest).expect("the manifest serializes") + "\n";
    write_synced(&stage.join(MANIFEST), text.as_bytes())?;
    sync_dir(stage)?;

    lock(handle, true)?;
    let result = (|| {
        collect_dead_stages(dir, stage);
        match fs::remove_file(dir.join(MANIFEST)) {
            Err(e) if e.kind() != io::ErrorKind::NotFound => return Err(e),
            _ => {}
        }
        sync_dir(dir)?;
        for (name, _) in files {
            fs::rename(stage.join(name), dir.join(name))?;
        }
        sync_dir(dir)?;
        fs::rename(stage.join(MANIFEST), dir.join(MANIFEST))?;
        sync_dir(dir)?;
        fs::remove_dir(stage)?;
        sync_dir(dir)
    })();
    handle.unlock()?;
    result.map(|_| manifest)
}

/// Removes the staging directories in `dir` (other than `own`) whose run died (nobody
/// holds their lock), and write probes left behind. Called under the exclusive lock of
/// `dir`; best effort.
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
        if name.starts_with(&format!("{PREFIX}{PROBE_TAG}-"))
            && e.file_type().is_ok_and(|t| t.is_file())
        {
            // A probe lives for microseconds; removing a live one only makes its own
            // (ignored) removal fail.
            let _ = fs::remove_file(&path);
            continue;
        }
        if !e.file_type().is_ok_and(|t| t.is_dir()) {
            continue;
        }
        let free = File::open(&path).is_ok_and(|f| f.try_lock().is_ok());
        if free {
            let _ = fs::remove_dir_all(&path);
        }
    }
}

/// Reads the set in `dir` by the reader's rule, holding a shared lock on `dir`: the
/// manifest and the contents of each file it names (in its order). `Ok(None)`: no
/// `manifest.json`. An `InvalidData` error: a file does not match the manifest (written by
/// something that does not take the lock).
pub fn read_set(dir: &Path) -> io::Result<Option<(Manifest, Vec<Vec<u8>>)>> {
    let handle = File::open(dir)?;
    lock(&handle, false)?;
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
        publish(dir, &v).unwrap()
    }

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
        fs::write(dead.join("a.json"), "partial").unwrap();
        // And a run killed between creating and removing its write probe.
        let probe = dir.join(probe_name());
        fs::write(&probe, "").unwrap();
        publish_set(dir, &set("live"));
        assert!(!dead.exists());
        assert!(!probe.exists());
        assert!(temporaries(dir).unwrap().is_empty());
        for bad in [MANIFEST, ".hidden", "x/y", ""] {
            let e = publish(dir, &[(bad, b"x")]).unwrap_err();
            assert_eq!(e.kind(), io::ErrorKind::InvalidInput, "{bad}");
        }
        assert!(publish(dir, &[("a", b"x"), ("a", b"y")]).is_err());
        check_one_of(dir, &[set("live")]);
        // A file changed behind the publisher's back is refused.
        fs::write(dir.join("b.csv"), "tampered").unwrap();
        assert_eq!(
            read_set(dir).unwrap_err().kind(),
            io::ErrorKind::InvalidData
        );
    }
}
