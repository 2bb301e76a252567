//! A replayed plan exported for other tools: `qpos.csv` (the state after each step) and a
//! copy of the scene with `<keyframe>` entries (qpos, qvel, ctrl) every S seconds, so that
//! the stock `simulate` viewer steps through the plan with its key slider.
use super::replay::{PlanFiles, Replay};
use crate::mujoco::{self, JointType, Model, ObjType};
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

/// The scene's XML with `keys` appended as `<key>` entries: inside its `<keyframe>`
/// element if it has one (after the keys already there), else in a new one at the end.
pub fn with_keyframes(xml: &str, keys: &[&State]) -> Result<String, String> {
    let mut entries = String::new();
    for s in keys {
        entries += &format!(
            "    <key name=\"crrt_plan_step{}\" time=\"{:?}\" qpos=\"{}\" qvel=\"{}\" ctrl=\"{}\"/>\n",
            s.steps,
            s.t,
            numbers(&s.qpos),
            numbers(&s.qvel),
            numbers(&s.ctrl)
        );
    }
    let xml_no_comments = blank_comments(xml);
    if let Some(i) = xml_no_comments.rfind("</keyframe>") {
        return Ok(format!("{}\n{entries}  {}", &xml[..i], &xml[i..]));
    }
    if let Some(i) = xml_no_comments.find("<keyframe") {
        let end = xml_no_comments[i..]
            .find('>')
            .map(|e| i + e)
            .ok_or("the scene's <keyframe> tag is not closed")?;
        if xml_no_comments[..end].ends_with('/') {
            return Ok(format!(
                "{}<keyframe>\n{entries}  </keyframe>{}",
                &xml[..i],
                &xml[end + 1..]
            ));
        }
    }
    let i = xml_no_comments
        .rfind("</mujoco>")
        .ok_or("the scene has no </mujoco> end tag")?;
    Ok(format!(
        "{}  <!-- The plan's states, written by contact-rrt keyframes. -->\n  <keyframe>\n{entries}  </keyframe>\n{}",
        &xml[..i],
        &xml[i..]
    ))
}

/// The XML with every comment's characters replaced by spaces (same byte offsets).
fn blank_comments(xml: &str) -> String {
    let mut out = String::with_capacity(xml.len());
    let mut rest = xml;
    while let Some(i) = rest.find("<!--") {
        out += &rest[..i];
        let end = rest[i..]
            .find("-->")
            .map(|e| i + e + 3)
            .unwrap_or(rest.len());
        for c in rest[i..end].chars() {
            if c == '\n' {
                out.push('\n');
            } else {
                out.extend(std::iter::repeat_n(' ', c.len_utf8()));
            }
        }
        rest = &rest[end..];
    }
    out += rest;
    out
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
    let refers = blank_comments(xml).contains("file=");
    if refers && dir(scene) != dir(out) {
        return Err(format!(
            "{} refers to other files (file=\"...\"), which resolve relative to it: write the keyframe scene into its directory, {}",
            scene.display(),
            dir(scene).display()
        ));
    }
    Ok(())
}
