//! What MuJoCo will open, checked before it opens anything: the scene file and every file
//! it names (`<include file>`, and the `file*` attributes of `<mesh>`, `<hfield>`,
//! `<texture>`, `<skin>`), recursively through includes. Each that exists must be a regular
//! file: `open()` on a FIFO blocks until a writer comes, forever, and a device may never
//! end; MuJoCo's loader cannot be interrupted. A missing file, or text that is not XML, is
//! left to MuJoCo, whose message says so as before.
use std::collections::HashSet;
use std::path::{Path, PathBuf};

/// Most documents (the scene and its includes) the scan reads; MuJoCo itself refuses an
/// include cycle, the scan only must not follow one forever.
const MAX_DOCUMENTS: usize = 1000;

/// Checks `scene` and the files it names; the error names the file and what it is.
/// Returns the files that MuJoCo may read: the scene, its includes, and every existing
/// file an asset attribute can name (the inputs a command must never write over).
pub fn check(scene: &Path) -> Result<Vec<PathBuf>, String> {
    if let Some(kind) = irregular(scene) {
        return Err(format!(
            "it is {kind}, not a regular file; only regular files are read (opening it would block); give the scene's .xml file"
        ));
    }
    if !scene.is_file() {
        return Ok(Vec::new()); // missing or a directory: MuJoCo's message, as before
    }
    let main_dir = scene.parent().unwrap_or(Path::new(".")).to_path_buf();
    let mut scan = Scan {
        main_dir,
        asset_dirs: vec![PathBuf::new()],
        seen: HashSet::new(),
        pending: vec![scene.to_path_buf()],
        named: Vec::new(),
        read: Vec::new(),
    };
    scan.read_all()?;
    let mut files: Vec<PathBuf> = std::mem::take(&mut scan.read);
    for (tag, attr, value, dir) in std::mem::take(&mut scan.named) {
        files.extend(scan.check_named(&tag, &attr, &value, &dir)?);
    }
    files.dedup();
    Ok(files)
}

/// The state of a scan: directories files may be relative to, documents read and to read,
/// and the asset files named so far (element, attribute, value, directory of the naming
/// document).
struct Scan {
    main_dir: PathBuf,
    asset_dirs: Vec<PathBuf>,
    seen: HashSet<PathBuf>,
    pending: Vec<PathBuf>,
    named: Vec<(String, String, String, PathBuf)>,
    /// The documents read, in order.
    read: Vec<PathBuf>,
}

impl Scan {
    /// Reads every document reachable through includes, collecting `<compiler>`
    /// directories and the asset files named.
    fn read_all(&mut self) -> Result<(), String> {
        while let Some(doc) = self.pending.pop() {
            let key = doc.canonicalize().unwrap_or_else(|_| doc.clone());
            if !self.seen.insert(key) || self.seen.len() > MAX_DOCUMENTS {
                continue;
            }
            let Ok(text) = std::fs::read_to_string(&doc) else {
                continue; // unreadable: MuJoCo reports it
            };
            self.read.push(doc.clone());
            let Ok(xml) = roxmltree::Document::parse(&text) else {
                continue; // not XML: MuJoCo reports it, with the line
            };
            let dir = doc.parent().unwrap_or(Path::new(".")).to_path_buf();
            for node in xml.descendants().filter(|n| n.is_element()) {
                self.read_element(node, &dir)?;
            }
        }
        Ok(())
    }

    /// One element: a `<compiler>`'s directories, an include to read, asset files to check.
    fn read_element(&mut self, node: roxmltree::Node, dir: &Path) -> Result<(), String> {
        let tag = node.tag_name().name();
        if tag == "compiler" {
            for a in ["meshdir", "texturedir", "assetdir"] {
                if let Some(d) = node.attribute(a) {
                    self.asset_dirs.push(PathBuf::from(d));
                }
            }
        }
        for attr in node.attributes().filter(|a| a.name().starts_with("file")) {
            if tag == "include" {
                for c in candidates(&[PathBuf::new()], &self.main_dir, dir, attr.value()) {
                    refuse_irregular(&c, tag, attr.name(), attr.value())?;
                    if c.is_file() {
                        self.pending.push(c);
                    }
                }
            } else {
                let (a, v) = (attr.name().to_string(), attr.value().to_string());
                self.named.push((tag.to_string(), a, v, dir.into()));
            }
        }
        Ok(())
    }

    /// An asset file named by `<tag attr="value">` in a document in `dir`; returns the
    /// candidates that exist.
    fn check_named(
        &self,
        tag: &str,
        attr: &str,
        value: &str,
        dir: &Path,
    ) -> Result<Vec<PathBuf>, String> {
        let mut found = Vec::new();
        for c in candidates(&self.asset_dirs, &self.main_dir, dir, value) {
            refuse_irregular(&c, tag, attr, value)?;
            if c.is_file() {
                found.push(c);
            }
        }
        Ok(found)
    }
}

/// Where MuJoCo may look for `value`: itself if absolute, else under each of `subdirs`
/// (the compiler's directories, themselves absolute or relative) of the main file's
/// directory and of the naming document's.
fn candidates(subdirs: &[PathBuf], main_dir: &Path, dir: &Path, value: &str) -> Vec<PathBuf> {
    let file = Path::new(value);
    if file.is_absolute() {
        return vec![file.to_path_buf()];
    }
    let mut v = Vec::new();
    for base in [main_dir, dir] {
        for sub in subdirs {
            let p = base.join(sub).join(file);
            if !v.contains(&p) {
                v.push(p);
            }
        }
    }
    v
}

/// An error if `path` exists and is neither a regular file nor a directory.
fn refuse_irregular(path: &Path, tag: &str, attr: &str, value: &str) -> Result<(), String> {
    match irregular(path) {
        None => Ok(()),
        Some(kind) => Err(format!(
            "{tag} {attr}=\"{value}\" is {} and it is {kind}, not a regular file; only regular files are read (opening it would block)",
            path.display()
        )),
    }
}

/// What `path` is if it exists but is neither a regular file nor a directory.
fn irregular(path: &Path) -> Option<&'static str> {
    let meta = std::fs::metadata(path).ok()?;
    let t = meta.file_type();
    if t.is_file() || t.is_dir() {
        return None;
    }
    Some(kind_of(&t))
}

/// A name for a file type that is not a regular file or a directory.
#[cfg(unix)]
fn kind_of(t: &std::fs::FileType) -> &'static str {
    use std::os::unix::fs::FileTypeExt;
    if t.is_fifo() {
        "a FIFO (named pipe)"
    } else if t.is_socket() {
        "a socket"
    } else if t.is_char_device() {
        "a character device"
    } else if t.is_block_device() {
        "a block device"
    } else {
        "a special file"
    }
}

/// A name for a file type that is not a regular file or a directory.
#[cfg(not(unix))]
fn kind_of(_: &std::fs::FileType) -> &'static str {
    "a special file"
}
