//! Where `plan` starts (issue 35): a measured state from a JSON file (`--start`), a
//! keyframe of the scene (`--start-key`), or the state an earlier plan's verifying
//! simulation reached at a time (`--from DIR --at T`, replayed from its files). The world
//! layer checks the state itself ([`Scene::set_start_state`]).
use crate::app::render::replay::{PlanFiles, Replay};
use crate::mujoco::ObjType;
use crate::world::scene::{Scene, StartState};
use std::path::{Path, PathBuf};

/// Where a plan's start state comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum StartSource {
    /// A JSON file `{"qpos": [...], "qvel": [...]}`.
    File(PathBuf),
    /// A `<key>` of the scene, by name.
    Key(String),
    /// An earlier plan set made on the scene, and the time into it, s.
    Plan {
        /// Its `--out` directory.
        dir: PathBuf,
        /// The time, s.
        at_s: f64,
    },
}

impl StartSource {
    /// The files it reads (never to be written over).
    pub fn inputs(&self) -> Vec<PathBuf> {
        match self {
            StartSource::File(f) => vec![f.clone()],
            StartSource::Key(_) => Vec::new(),
            StartSource::Plan { dir, .. } => crate::app::render::replay::set_paths(dir),
        }
    }

    /// The state it names, for `scene`; an error in one line says what is wrong.
    pub fn state<const D: usize>(&self, scene: &Scene<D>) -> Result<StartState, String> {
        match self {
            StartSource::File(f) => from_file(f),
            StartSource::Key(name) => from_key(scene, name),
            StartSource::Plan { dir, at_s } => from_plan(scene, dir, *at_s),
        }
    }
}

/// `--start FILE`.
fn from_file(f: &Path) -> Result<StartState, String> {
    let shown = f.display();
    let text = std::fs::read(f).map_err(|e| format!("cannot read the start state {shown}: {e}"))?;
    serde_json::from_slice(&text).map_err(|e| {
        format!(r#"{shown} is not a start state ({{"qpos": [...], "qvel": [...]}}): {e}"#)
    })
}

/// `--start-key NAME`.
fn from_key<const D: usize>(scene: &Scene<D>, name: &str) -> Result<StartState, String> {
    let m = &scene.model;
    let Some(k) = m.id(ObjType::Key, name) else {
        let names: Vec<String> = (0..m.nkey())
            .filter_map(|k| m.name(ObjType::Key, k).filter(|n| !n.is_empty()))
            .map(|n| format!("`{n}`"))
            .collect();
        let has = if names.is_empty() {
            "it has no named <key>".to_string()
        } else {
            format!("it has {}", names.join(", "))
        };
        return Err(format!(
            "the scene has no <key> named `{name}` ({has}); --start-key takes a key's name"
        ));
    };
    let qpos = m.key(k).map(|(_, q)| q.to_vec()).unwrap_or_default();
    let qvel = m.key_qvel(k).map(<[f64]>::to_vec).unwrap_or_default();
    Ok(StartState { qpos, qvel })
}

/// `--from DIR --at T`: the plan's rows replayed on the scene up to T.
fn from_plan<const D: usize>(
    scene: &Scene<D>,
    dir: &Path,
    at_s: f64,
) -> Result<StartState, String> {
    if !at_s.is_finite() || at_s < 0.0 {
        return Err(format!("--at {at_s}: give a time in seconds, 0 or more"));
    }
    let plan = PlanFiles::read(dir)?;
    plan.check_scene(scene, dir)?;
    let end = plan.duration_s();
    if at_s > end + 1e-9 {
        return Err(format!(
            "--at {at_s} s is past the end of the plan in {} ({end:.3} s)",
            dir.display()
        ));
    }
    let dt = scene.model.timestep_s();
    let steps = (at_s / dt).round() as usize;
    let mut replay = Replay::new(&scene.model, &plan)
        .map_err(|e| format!("replaying {}: {e}", dir.display()))?;
    replay
        .advance_to(&plan, steps)
        .map_err(|e| format!("replaying {}: {e}", dir.display()))?;
    if let Some(why) = replay.stopped() {
        return Err(format!("replaying {}: {why}", dir.display()));
    }
    Ok(StartState {
        qpos: replay.data.qpos().to_vec(),
        qvel: replay.data.qvel().to_vec(),
    })
}
