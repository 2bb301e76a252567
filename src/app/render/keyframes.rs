//! A replayed plan exported for other tools: `qpos.csv` (the state after each step) and a
//! copy of the scene with `<keyframe>` entries (qpos, qvel, ctrl) every S seconds, so that
//! the stock `simulate` viewer steps through the plan with its key slider.
use super::replay::{PlanFiles, Replay};
use crate::mujoco::{self, JointType, Model, ObjType};
use quick_xml::events::{BytesEnd, BytesStart, BytesText, Event};
use quick_xml::{Reader, Writer, XmlVersion};
use std::path::{Path, PathBuf};

/// The state after one step of a replayed plan.
#[derive(Debug, Clone, PartialEq)]
pub struct State {
    /// Rows of trajectory.csv replayed (0: the initial state).
    pub steps: usize,
    /// Simulated time, s.
    pub t: f64,
    /// Generalized positions (nq).
    pub qpos: Vec<f64>,
    /// Generalized velocities (nv).
    pub qvel: Vec<f64>,
    /// The ctrl of the last step (of the first row for the initial state).
    pub ctrl: Vec<f64>,
}

/// Replays the whole plan: the initial state, then the state after every row. A replay
/// that stops early (a MuJoCo warning the verifying simulation also met) ends there; the
/// reason is returned with the states.
pub fn replay_states(
    model: &Model,
    plan: &PlanFiles,
) -> mujoco::Result<(Vec<State>, Option<String>)> {
    let mut r = Replay::new(model, plan)?;
    let first = plan
        .ctrl
        .first()
        .cloned()
        .unwrap_or_else(|| vec![0.0; model.nu()]);
    let snap = |r: &Replay, ctrl: Vec<f64>| State {
        steps: r.steps(),
        t: r.data.time_s(),
        qpos: r.data.qpos().to_vec(),
        qvel: r.data.qvel().to_vec(),
        ctrl,
    };
    let mut v = vec![snap(&r, first)];
    for k in 1..=plan.ctrl.len() {
        r.advance_to(plan, k)?;
        if r.steps() < k {
            break;
        }
        v.push(snap(&r, plan.ctrl[k - 1].clone()));
    }
    Ok((v, r.stopped().map(str::to_string)))
}

/// Column names of qpos: a 1-dof joint's name, `<joint>_0`.. for free and ball joints,
/// `q<i>` for unnamed ones.
pub fn qpos_names(model: &Model) -> Vec<String> {
    let mut names: Vec<String> = (0..model.nq()).map(|i| format!("q{i}")).collect();
    for j in 0..model.njnt() {
        let Some(name) = model.name(ObjType::Joint, j) else {
            continue;
        };
        let adr = model.joint_qpos_adr(j);
        let n = match model.joint_type(j) {
            JointType::Free => 7,
            JointType::Ball => 4,
            JointType::Slide | JointType::Hinge => 1,
        };
        for k in 0..n {
            if let Some(slot) = names.get_mut(adr + k) {
                *slot = if n == 1 {
                    name.to_string()
                } else {
                    format!("{name}_{k}")
                };
            }
        }
    }
    names
}

/// `qpos.csv`: `step,t,<qpos names>`, one row per row of trajectory.csv (the state after
/// that step; the initial state is plan.json's `initial_qpos`), round-trip precision.
pub fn qpos_csv(model: &Model, states: &[State]) -> String {
    let mut s = format!("step,t,{}\n", qpos_names(model).join(","));
    for st in states.iter().filter(|s| s.steps > 0) {
        s += &format!("{},{:?}", st.steps - 1, st.t);
        for q in &st.qpos {
            s += &format!(",{q:?}");
        }
        s.push('\n');
    }
    s
}

/// The states kept as keys: the initial one, the first at or after each multiple of
/// `every_s`, and the last.
pub fn every(states: &[State], every_s: f64) -> Vec<&State> {
    let mut v: Vec<&State> = Vec::new();
    let mut next = 0.0;
    for s in states {
        if s.t + 1e-9 >= next {
            v.push(s);
            while next <= s.t + 1e-9 {
                next += every_s;
            }
        }
    }
    if let Some(last) = states.last() {
        if v.last().map(|s| s.steps) != Some(last.steps) {
            v.push(last);
        }
    }
    v
}

fn numbers(v: &[f64]) -> String {
    v.iter()
        .map(|x| format!("{x:?}"))
        .collect::<Vec<_>>()
        .join(" ")
}

/// The comment that marks a scene written by `keyframes` (the first child of `<mujoco>`):
/// such a file may be replaced by the next run, and its keys named [`KEY_PREFIX`]`<step>`
/// are replaced when `keyframes` reads it as its scene.
pub const MARKER: &str = " written by contact-rrt keyframes: the keys named crrt_plan_step* are a plan's states; running keyframes on this file replaces them ";

/// The names of the keys `keyframes` writes: `crrt_plan_step<rows replayed>`.
pub const KEY_PREFIX: &str = "crrt_plan_step";

/// Where a scene's top-level `<keyframe>` is (byte offsets into the XML).
#[derive(Debug, Clone, Copy)]
enum KeyframeAt {
    /// `<keyframe>...</keyframe>`: where `</keyframe>` starts.
    Open { close: usize },
    /// `<keyframe/>`: its span.
    Empty { start: usize, end: usize },
}

/// What a scan of a scene's XML found (byte offsets into it).
#[derive(Debug, Default)]
struct Layout {
    /// The end of the `<mujoco ...>` start tag.
    root_open_end: Option<usize>,
    /// The start of `</mujoco>`.
    root_close: Option<usize>,
    /// The last top-level `<keyframe>`.
    keyframe: Option<KeyframeAt>,
    /// Start of the top-level `<keyframe>` being read.
    open_keyframe: Option<usize>,
    /// Spans of the keys named [`KEY_PREFIX`]..., written by an earlier run.
    ours: Vec<(usize, usize)>,
    /// Start of one of our keys written as `<key ...>...</key>`, being read.
    open_key: Option<usize>,
    /// The [`MARKER`] comment is there.
    marked: bool,
    /// Values of `file*` attributes (meshes, textures, includes).
    files: Vec<String>,
    /// `<compiler>`'s meshdir, texturedir, assetdir.
    dirs: Vec<String>,
}

/// The value of attribute `key` of a tag.
fn attr(e: &BytesStart, key: &str) -> Option<String> {
    e.try_get_attribute(key).ok().flatten().and_then(|a| {
        a.normalized_value(XmlVersion::Implicit1_0)
            .ok()
            .map(|v| v.into_owned())
    })
}

impl Layout {
    /// A start (`empty`: self-closing) tag at `depth` spanning `start..end`.
    fn element(
        &mut self,
        e: &BytesStart,
        depth: usize,
        span: (usize, usize),
        empty: bool,
    ) -> Result<(), String> {
        let name = e.name().as_ref().to_string();
        for a in e.attributes().flatten() {
            if a.key.as_ref().starts_with("file") {
                self.files.extend(
                    a.normalized_value(XmlVersion::Implicit1_0)
                        .ok()
                        .map(|v| v.into_owned()),
                );
            }
        }
        match (depth, name.as_str()) {
            (0, "mujoco") if !empty => self.root_open_end = Some(span.1),
            (0, other) => {
                return Err(format!(
                    "its root element is <{other}>, not <mujoco>...</mujoco>"
                ))
            }
            (1, "keyframe") if empty => {
                self.keyframe = Some(KeyframeAt::Empty {
                    start: span.0,
                    end: span.1,
                })
            }
            (1, "keyframe") => self.open_keyframe = Some(span.0),
            (1, "compiler") => {
                let dirs = ["meshdir", "texturedir", "assetdir"].map(|k| attr(e, k));
                self.dirs.extend(dirs.into_iter().flatten());
            }
            (2, "key") if self.open_keyframe.is_some() => {
                let ours = attr(e, "name").is_some_and(|n| n.starts_with(KEY_PREFIX));
                match (ours, empty) {
                    (true, true) => self.ours.push(span),
                    (true, false) => self.open_key = Some(span.0),
                    _ => {}
                }
            }
            _ => {}
        }
        Ok(())
    }

    /// An end tag at `depth` (that of its start tag) starting at `start`, ending at `end`.
    fn end(&mut self, name: &str, depth: usize, start: usize, end: usize) {
        match (depth, name) {
            (0, "mujoco") => self.root_close = Some(start),
            (1, "keyframe") => {
                self.open_keyframe = None;
                self.keyframe = Some(KeyframeAt::Open { close: start });
            }
            (2, "key") => {
                if let Some(s) = self.open_key.take() {
                    self.ours.push((s, end));
                }
            }
            _ => {}
        }
    }
}

/// Reads a scene's XML with an XML parser and notes where its parts are.
fn scan(xml: &str) -> Result<Layout, String> {
    let mut r = Reader::from_str(xml);
    let mut l = Layout::default();
    let mut depth = 0usize;
    loop {
        let start = r.buffer_position() as usize;
        let ev = r.read_event().map_err(|e| {
            format!(
                "it is not well-formed XML (at byte {}: {e})",
                r.error_position()
            )
        })?;
        let end = r.buffer_position() as usize;
        match ev {
            Event::Eof => break,
            Event::Start(e) => {
                l.element(&e, depth, (start, end), false)?;
                depth += 1;
            }
            Event::Empty(e) => l.element(&e, depth, (start, end), true)?,
            Event::End(e) => {
                depth = depth.saturating_sub(1);
                l.end(e.name().as_ref(), depth, start, end);
            }
            Event::Comment(c) => l.marked |= depth == 1 && &*c == MARKER,
            _ => {}
        }
    }
    if l.root_open_end.is_none() || l.root_close.is_none() {
        return Err("it has no <mujoco>...</mujoco> element".into());
    }
    Ok(l)
}

/// One event as XML text.
fn xml_text(events: &[Event]) -> String {
    let mut w = Writer::new(Vec::new());
    for e in events {
        // Writing into a Vec cannot fail.
        let _ = w.write_event(e.borrow());
    }
    String::from_utf8_lossy(&w.into_inner()).into_owned()
}

/// The `<key>` lines: one per state, indented four spaces, each ending a line.
fn key_lines(keys: &[&State]) -> String {
    let mut out = String::new();
    for s in keys {
        let (name, t) = (format!("{KEY_PREFIX}{}", s.steps), format!("{:?}", s.t));
        let (q, v, c) = (numbers(&s.qpos), numbers(&s.qvel), numbers(&s.ctrl));
        let key = BytesStart::new("key").with_attributes([
            ("name", name.as_str()),
            ("time", t.as_str()),
            ("qpos", q.as_str()),
            ("qvel", v.as_str()),
            ("ctrl", c.as_str()),
        ]);
        out += &format!("    {}\n", xml_text(&[Event::Empty(key)]));
    }
    out
}

/// The start of the line holding `pos` when only blanks precede it there.
fn line_start(xml: &str, pos: usize) -> Option<usize> {
    let s = xml[..pos].trim_end_matches([' ', '\t']).len();
    (s == 0 || xml[..s].ends_with('\n')).then_some(s)
}

/// A span widened to its whole line (indentation and line end) when it is alone on it.
fn whole_line(xml: &str, (start, end): (usize, usize)) -> (usize, usize) {
    let rest = xml[end..].trim_start_matches([' ', '\t', '\r']);
    match (line_start(xml, start), rest.strip_prefix('\n')) {
        (Some(s), Some(after)) => (s, xml.len() - after.len()),
        _ => (start, end),
    }
}

/// An insertion of whole lines `text` before `pos`: at the start of its line, or on a new
/// line.
fn insert_lines(xml: &str, pos: usize, text: String) -> (usize, usize, String) {
    match line_start(xml, pos) {
        Some(s) => (s, s, text),
        None => (pos, pos, format!("\n{text}")),
    }
}

/// The scene's XML with `keys` as `<key>` entries: inside its (last top-level)
/// `<keyframe>` element if it has one, after the keys already there, else in a new one at
/// the end; keys an earlier run wrote (named [`KEY_PREFIX`]...) are replaced, so that
/// running on its own output gives the same file. The scene is read with an XML parser and
/// edited only there: everything else (comments, formatting) stays as it was; the
/// [`MARKER`] comment is added after `<mujoco>`.
pub fn with_keyframes(xml: &str, keys: &[&State]) -> Result<String, String> {
    let l = scan(xml)?;
    let (open_end, root_close) = (l.root_open_end.unwrap_or(0), l.root_close.unwrap_or(0));
    let entries = key_lines(keys);
    let tag = |name: &str| {
        (
            xml_text(&[Event::Start(BytesStart::new(name))]),
            xml_text(&[Event::End(BytesEnd::new(name))]),
        )
    };
    let (open, close) = tag("keyframe");
    let mut edits: Vec<(usize, usize, String)> = l
        .ours
        .iter()
        .map(|&s| whole_line(xml, s))
        .map(|(a, b)| (a, b, String::new()))
        .collect();
    edits.push(match l.keyframe {
        Some(KeyframeAt::Open { close: at }) => insert_lines(xml, at, entries),
        Some(KeyframeAt::Empty { start, end }) => {
            let indent = &xml[line_start(xml, start).unwrap_or(start)..start];
            (start, end, format!("{open}\n{entries}{indent}{close}"))
        }
        None => insert_lines(xml, root_close, format!("  {open}\n{entries}  {close}\n")),
    });
    if !l.marked {
        let c = xml_text(&[Event::Comment(BytesText::from_escaped(MARKER))]);
        edits.push((open_end, open_end, format!("\n  {c}")));
    }
    edits.sort_by_key(|e| (e.0, e.1));
    let mut out = String::with_capacity(xml.len() + edits.iter().map(|e| e.2.len()).sum::<usize>());
    let mut at = 0;
    for (start, end, text) in edits {
        out += &xml[at..start.max(at)];
        out += &text;
        at = at.max(end);
    }
    out += &xml[at..];
    Ok(out)
}

/// True when the file at `path` is a scene `keyframes` wrote (it carries [`MARKER`]).
pub fn written_by_keyframes(path: &Path) -> bool {
    std::fs::read_to_string(path)
        .ok()
        .and_then(|x| scan(&x).ok())
        .is_some_and(|l| l.marked)
}

/// True when the file at `path` is a `qpos.csv` of this model (its header is ours).
pub fn is_qpos_csv(model: &Model, path: &Path) -> bool {
    let want = format!("step,t,{}", qpos_names(model).join(","));
    std::fs::read_to_string(path)
        .ok()
        .is_some_and(|t| t.lines().next().map(str::trim_end) == Some(want.as_str()))
}

/// The files a scene refers to (`file*` attributes) that exist, resolved against its
/// directory and `<compiler>`'s meshdir, texturedir and assetdir.
pub fn referenced_files(scene: &Path, xml: &str) -> Vec<PathBuf> {
    let Ok(l) = scan(xml) else {
        return Vec::new();
    };
    let dir = scene.parent().unwrap_or(Path::new(""));
    let mut dirs = vec![dir.to_path_buf()];
    dirs.extend(l.dirs.iter().map(|d| dir.join(d)));
    let mut v = Vec::new();
    for f in &l.files {
        v.extend(dirs.iter().map(|d| d.join(f)).filter(|p| p.exists()));
    }
    v
}

/// Compiles the keyframe scene with MuJoCo from a temporary next to `out` (where its
/// relative references resolve), then renames it to `out`; on failure nothing is left.
pub fn publish_scene(out: &Path, text: &str) -> Result<(), String> {
    let dir = match out.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let tmp = dir.join(crate::app::publish::temp_name("keyframes"));
    let result = (|| {
        let mut f = std::fs::File::options()
            .write(true)
            .create_new(true)
            .open(&tmp)?;
        std::io::Write::write_all(&mut f, text.as_bytes())?;
        f.sync_all()?;
        Ok::<_, std::io::Error>(())
    })()
    .map_err(|e| format!("cannot write {}: {e}", out.display()))
    .and_then(|()| match Model::from_xml(&tmp) {
        Ok(_) => Ok(()),
        Err(mujoco::Error::Load { message, .. }) => Err(format!(
            "the keyframe scene for {} does not compile, nothing written (MuJoCo: {message})",
            out.display()
        )),
        Err(e) => Err(format!(
            "the keyframe scene for {} does not compile: {e}",
            out.display()
        )),
    })
    .and_then(|()| {
        std::fs::rename(&tmp, out)
            .and_then(|()| crate::app::publish::sync_dir(dir))
            .map_err(|e| format!("cannot write {}: {e}", out.display()))
    });
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// Where the keyframe scene goes by default: next to the scene (so that its relative
/// file references, meshes and includes, still resolve), `<stem>.keyframes.xml`.
pub fn default_path(scene: &Path) -> PathBuf {
    let stem = scene
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "scene".into());
    scene.with_file_name(format!("{stem}.keyframes.xml"))
}

/// Refuses an output in another directory than the scene's when the scene refers to
/// other files (`file="..."`: meshes, textures, includes), which would no longer resolve.
pub fn check_output_dir(scene: &Path, xml: &str, out: &Path) -> Result<(), String> {
    let dir = |p: &Path| {
        let d = p
            .parent()
            .filter(|d| !d.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        std::fs::canonicalize(d).unwrap_or_else(|_| d.to_path_buf())
    };
    let refers = scan(xml).is_ok_and(|l| !l.files.is_empty());
    if refers && dir(scene) != dir(out) {
        return Err(format!(
            "{} refers to other files (file=\"...\"), which resolve relative to it: write the keyframe scene into its directory, {}",
            scene.display(),
            dir(scene).display()
        ));
    }
    Ok(())
}
