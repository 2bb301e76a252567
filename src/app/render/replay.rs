//! A saved plan (`plan.json` + `trajectory.csv`, docs/outputs.md) read back and replayed
//! in MuJoCo exactly as docs/outputs.md prescribes: `mj_resetData`, `qpos = initial_qpos`, then
//! for each row `ctrl = row; mj_step`.
use crate::mujoco::{self, Data, Model};
use crate::world::scene::Scene;
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// The fields of `plan.json` that a replay and its overlays need. Points are as plan.json
/// writes them: (x, z) for a planar scene, (x, y, z) for a 3-D one ([`world`]).
#[derive(Debug, Clone, Deserialize)]
pub struct PlanInfo {
    /// True for a verified plan.
    pub success: bool,
    /// Goal tip, m.
    pub goal_tip: Vec<f64>,
    /// Tolerance on the tip, m.
    pub tolerance_m: f64,
    /// Tip at the end of the verifying simulation.
    pub final_tip: Option<Vec<f64>>,
    /// X_a(p).
    pub pseudo_goal: Option<Vec<f64>>,
    /// The actuated path.
    pub waypoints: Vec<Vec<f64>>,
    /// Simulation timestep, s.
    pub timestep_s: f64,
    /// qpos after mj_resetData.
    pub initial_qpos: Vec<f64>,
    /// qvel then (absent from plans made before it was written: zeros).
    #[serde(default)]
    pub initial_qvel: Vec<f64>,
    /// The ctrl columns of trajectory.csv.
    pub actuator_names: Vec<String>,
    /// The scene file, as the `plan` command was given it.
    #[serde(default)]
    pub scene: Option<String>,
    /// Tip site name (a site tip).
    #[serde(default)]
    pub tip_site: Option<String>,
    /// A body or geom tip (`tip_frame`).
    #[serde(default)]
    pub tip_frame: Option<TipInfo>,
    /// Obstacle geoms: name and MuJoCo shape.
    #[serde(default)]
    pub obstacles: Option<Vec<ObstacleInfo>>,
    /// Rows of trajectory.csv.
    #[serde(default)]
    pub sim_steps: Option<usize>,
}

/// A body or geom tip of `plan.json` (`tip_frame`).
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct TipInfo {
    /// `body` or `geom`.
    pub kind: String,
    /// The body's or geom's name.
    pub name: String,
}

/// One obstacle of `plan.json`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct ObstacleInfo {
    /// Geom name.
    pub name: String,
    /// MuJoCo shape.
    pub shape: String,
}

/// How far the replayed final tip may be from plan.json's `final_tip` (and from the last
/// row of trajectory.csv), m. The replay is bit for bit on the same MuJoCo; a different
/// scene or a mixed set misses by far more.
pub const REPLAY_TOLERANCE_M: f64 = 1e-6;

/// A plan read from its output directory.
#[derive(Debug, Clone)]
pub struct PlanFiles {
    /// `plan.json`.
    pub info: PlanInfo,
    /// `trajectory.csv`: the ctrl applied before each step.
    pub ctrl: Vec<Vec<f64>>,
    /// `trajectory.csv`: t after each step, s.
    pub t: Vec<f64>,
    /// `trajectory.csv`: the tip after each step ((x, z) or (x, y, z)).
    pub tip: Vec<Vec<f64>>,
}

/// The world point of a plan's point: (x, z) at world y = `y`, or (x, y, z) as it is.
pub fn world(p: &[f64], y: f64) -> [f64; 3] {
    match *p {
        [x, z] => [x, y, z],
        [x, py, z, ..] => [x, py, z],
        _ => [f64::NAN; 3],
    }
}

impl PlanFiles {
    /// Reads `dir/plan.json` and `dir/trajectory.csv` of a complete set: `manifest.json`
    /// present, naming both, every file it lists matching its length and hash (the reader's
    /// rule of [`crate::app::publish`]).
    pub fn read(dir: &Path) -> Result<PlanFiles, String> {
        Self::read_set(dir, false).map(|(p, _)| p)
    }

    /// [`PlanFiles::read`]; with `force`, an incomplete set (no manifest, a file missing
    /// or not matching it) is read as its files are, and the note says what was wrong.
    pub fn read_set(dir: &Path, force: bool) -> Result<(PlanFiles, Option<String>), String> {
        let shown = dir.display();
        if !dir.is_dir() {
            return Err(format!(
                "{shown} is not a directory; give the --out DIR of a `plan` run (it holds plan.json and trajectory.csv)"
            ));
        }
        let (json, csv, note) = match complete_set(dir) {
            Ok((json, csv)) => (json, csv, None),
            Err(SetError::Other(e)) => return Err(e),
            Err(SetError::Incomplete(why)) if !force => {
                return Err(format!(
                    "{shown} holds no complete plan set: {why}; run `plan --out {shown}` again (--force uses the files as they are)"
                ))
            }
            Err(SetError::Incomplete(why)) => {
                let read = |name: &str| {
                    std::fs::read(dir.join(name))
                        .map_err(|e| format!("cannot read {shown}/{name}: {e}"))
                };
                let note = format!("{shown} holds no complete plan set ({why}): used as it is (--force)");
                (read("plan.json")?, read("trajectory.csv")?, Some(note))
            }
        };
        let info: PlanInfo = serde_json::from_slice(&json)
            .map_err(|e| format!("{shown}/plan.json is not a contact-rrt plan: {e}"))?;
        let text = String::from_utf8(csv)
            .map_err(|_| format!("{shown}/trajectory.csv is not UTF-8 text"))?;
        let (ctrl, t, tip) = parse_trajectory(&text, &info.actuator_names)
            .map_err(|e| format!("{shown}/trajectory.csv: {e}"))?;
        Ok((PlanFiles { info, ctrl, t, tip }, note))
    }

    /// Checks that the plan belongs to this scene's model: actuators, qpos size, timestep,
    /// dimension.
    pub fn check_against<const D: usize>(&self, scene: &Scene<D>) -> Result<(), String> {
        if self.info.goal_tip.len() != D {
            return Err(format!(
                "the plan's points have {} coordinates, the scene's X_a {D}; render a plan with the scene it was made on",
                self.info.goal_tip.len()
            ));
        }
        let names = scene.actuator_names();
        if names != self.info.actuator_names {
            return Err(format!(
                "the plan's actuators {:?} are not the scene's {:?}; render a plan with the scene it was made on",
                self.info.actuator_names, names
            ));
        }
        let nq = scene.model.nq();
        if self.info.initial_qpos.len() != nq {
            return Err(format!(
                "the plan's initial_qpos has {} values, the scene's model nq = {nq}; render a plan with the scene it was made on",
                self.info.initial_qpos.len()
            ));
        }
        let nv = scene.model.nv();
        if !self.info.initial_qvel.is_empty() && self.info.initial_qvel.len() != nv {
            return Err(format!(
                "the plan's initial_qvel has {} values, the scene's model nv = {nv}; render a plan with the scene it was made on",
                self.info.initial_qvel.len()
            ));
        }
        let dt = scene.model.timestep_s();
        if self.info.timestep_s != dt {
            return Err(format!(
                "the plan was simulated with timestep {} s, the scene has {dt} s; render a plan with the scene it was made on",
                self.info.timestep_s
            ));
        }
        Ok(())
    }

    /// Checks that the plan was made on this scene and that its files belong together:
    /// trajectory.csv has plan.json's `sim_steps` rows, the tip site and the obstacles
    /// (names and shapes) are the scene's, and replaying trajectory.csv in the scene ends
    /// where plan.json's `final_tip` and the last row's tip say (within
    /// [`REPLAY_TOLERANCE_M`]). plan.json records the scene only by the path `plan` was
    /// given, so a plan moved with its scene, or drawn on a copy of it, passes: what counts
    /// is what the scene does. Call after [`PlanFiles::check_against`].
    pub fn check_scene<const D: usize>(&self, scene: &Scene<D>, dir: &Path) -> Result<(), String> {
        let made_on = self.made_on(scene);
        if let Some(n) = self.info.sim_steps.filter(|&n| n != self.ctrl.len()) {
            return Err(format!(
                "{}/trajectory.csv has {} rows, plan.json's sim_steps says {n}: the plan's files do not belong together",
                dir.display(),
                self.ctrl.len()
            ));
        }
        let plan_tip = match (&self.info.tip_site, &self.info.tip_frame) {
            (Some(site), _) => Some(("site", site.as_str())),
            (None, Some(t)) => Some((t.kind.as_str(), t.name.as_str())),
            (None, None) => None,
        };
        let spec = scene.tip.spec();
        let ours = (spec.kind().1, spec.name());
        if let Some((kind, name)) = plan_tip.filter(|t| *t != ours) {
            return Err(format!(
                "plan.json's tip {kind} `{name}` is not the scene's {} `{}`: {made_on}",
                ours.0, ours.1
            ));
        }
        let ours: Vec<ObstacleInfo> = scene
            .obstacles
            .iter()
            .map(|o| ObstacleInfo {
                name: o.name.clone(),
                shape: o.solid.kind.to_string(),
            })
            .collect();
        if let Some(o) = self.info.obstacles.as_ref().filter(|o| **o != ours) {
            let list = |v: &[ObstacleInfo]| {
                v.iter()
                    .map(|o| format!("{} ({})", o.name, o.shape))
                    .collect::<Vec<_>>()
                    .join(", ")
            };
            return Err(format!(
                "plan.json's obstacles [{}] are not the scene's [{}]: {made_on}",
                list(o),
                list(&ours)
            ));
        }
        self.check_replay(scene, dir, &made_on)
    }

    /// Where plan.json says the plan was made, against the scene given.
    fn made_on<const D: usize>(&self, scene: &Scene<D>) -> String {
        let given = scene.path.display();
        match &self.info.scene {
            Some(s) => format!("the plan was made on `{s}`, not on {given} (or not as it is now)"),
            None => format!("the plan was not made on {given}"),
        }
    }

    /// Replays trajectory.csv in the scene: it must end where plan.json and the last row
    /// say.
    fn check_replay<const D: usize>(
        &self,
        scene: &Scene<D>,
        dir: &Path,
        made_on: &str,
    ) -> Result<(), String> {
        let mujoco = |e: mujoco::Error| format!("replaying {}/trajectory.csv: {e}", dir.display());
        let mut r = Replay::new(&scene.model, self).map_err(mujoco)?;
        r.advance_to(self, self.ctrl.len()).map_err(mujoco)?;
        if let Some(s) = r.stopped() {
            return Err(format!(
                "replaying {}/trajectory.csv in {} stopped at {s}: {made_on}",
                dir.display(),
                scene.path.display()
            ));
        }
        let tip = scene.tip.position(&r.data);
        let targets = [
            ("plan.json's final_tip", self.info.final_tip.as_deref()),
            ("the last row's tip", self.tip.last().map(Vec::as_slice)),
        ];
        for (what, p) in targets {
            let Some(p) = p else { continue };
            let want = world(p, tip[1]);
            let err = (0..3)
                .map(|i| (tip[i] - want[i]).powi(2))
                .sum::<f64>()
                .sqrt();
            if err.is_nan() || err > REPLAY_TOLERANCE_M {
                let ours: Vec<f64> = match p.len() {
                    2 => vec![tip[0], tip[2]],
                    _ => tip.to_vec(),
                };
                let show = |v: &[f64]| {
                    v.iter()
                        .map(|x| format!("{x:.6}"))
                        .collect::<Vec<_>>()
                        .join(", ")
                };
                return Err(format!(
                    "replaying {}/trajectory.csv in {} ends with the tip at ({}), {err:.2e} m from {what} ({}): {made_on}",
                    dir.display(),
                    scene.path.display(),
                    show(&ours),
                    show(p)
                ));
            }
        }
        Ok(())
    }

    /// Simulated duration of the plan, s.
    pub fn duration_s(&self) -> f64 {
        self.t.last().copied().unwrap_or(0.0)
    }
}

/// Why a plan directory's set could not be read.
enum SetError {
    /// No complete set: no manifest, a listed file missing or not matching (`--force`
    /// may read the files as they are).
    Incomplete(String),
    /// Anything else (unreadable directory, a bad manifest).
    Other(String),
}

/// plan.json and trajectory.csv of the complete set in `dir`.
fn complete_set(dir: &Path) -> Result<(Vec<u8>, Vec<u8>), SetError> {
    use crate::app::publish::{self, MANIFEST};
    use std::io::ErrorKind;
    let shown = dir.display();
    let (m, contents) = match publish::read_set(dir) {
        Ok(Some(set)) => set,
        Ok(None) => {
            return Err(SetError::Incomplete(format!(
                "there is no {MANIFEST} (none was published, or a run was killed while publishing)"
            )))
        }
        Err(e) if e.kind() == ErrorKind::NotFound => {
            return Err(SetError::Incomplete(missing_listed(dir)))
        }
        Err(e) if e.kind() == ErrorKind::InvalidData => {
            return Err(SetError::Incomplete(e.to_string()))
        }
        Err(e) => {
            return Err(SetError::Other(format!(
                "cannot read the plan in {shown}: {e}"
            )))
        }
    };
    let get = |name: &str| {
        m.files
            .iter()
            .position(|f| f.name == name)
            .map(|i| contents[i].clone())
            .ok_or_else(|| SetError::Incomplete(format!("{MANIFEST} lists no {name}")))
    };
    Ok((get("plan.json")?, get("trajectory.csv")?))
}

/// Which file the manifest of `dir` lists that is missing.
fn missing_listed(dir: &Path) -> String {
    let listed = std::fs::read(dir.join(crate::app::publish::MANIFEST))
        .ok()
        .and_then(|t| serde_json::from_slice::<crate::app::publish::Manifest>(&t).ok());
    let missing = listed
        .into_iter()
        .flat_map(|m| m.files)
        .find(|f| !dir.join(&f.name).is_file());
    match missing {
        Some(f) => format!("manifest.json lists {}, which is missing", f.name),
        None => "a file manifest.json lists is missing".to_string(),
    }
}

/// The files of a plan directory that a command reads or that belong to its set:
/// plan.json, trajectory.csv, plan.svg, manifest.json and whatever the manifest lists.
pub fn set_paths(dir: &Path) -> Vec<PathBuf> {
    let mut names: Vec<String> = ["plan.json", "trajectory.csv", "plan.svg", "manifest.json"]
        .map(String::from)
        .to_vec();
    if let Some(m) = std::fs::read(dir.join(crate::app::publish::MANIFEST))
        .ok()
        .and_then(|t| serde_json::from_slice::<crate::app::publish::Manifest>(&t).ok())
    {
        names.extend(m.files.into_iter().map(|f| f.name));
    }
    names.into_iter().map(|n| dir.join(n)).collect()
}

/// Refuses an output (`flag` names it) that is one of the command's inputs.
pub fn refuse_input(flag: &str, out: &Path, inputs: &[(&str, PathBuf)]) -> Result<(), String> {
    match inputs
        .iter()
        .find(|(_, p)| crate::app::publish::same_file(out, p))
    {
        Some((what, p)) => Err(format!(
            "{flag} {} is {what} {}, an input of this command: write it elsewhere",
            out.display(),
            p.display()
        )),
        None => Ok(()),
    }
}

/// The ctrl rows, times and tips of trajectory.csv.
type Columns = (Vec<Vec<f64>>, Vec<f64>, Vec<Vec<f64>>);

/// Parses trajectory.csv: `step,t,<actuators>,tip_x,tip_z` (or `tip_x,tip_y,tip_z`).
fn parse_trajectory(text: &str, actuators: &[String]) -> Result<Columns, String> {
    let mut lines = text.lines();
    let header = lines.next().ok_or("empty file")?;
    let mut want = vec!["step".to_string(), "t".to_string()];
    want.extend(actuators.iter().cloned());
    let tips: &[&str] = if header.trim_end().ends_with("tip_y,tip_z") {
        &["tip_x", "tip_y", "tip_z"]
    } else {
        &["tip_x", "tip_z"]
    };
    want.extend(tips.iter().map(|t| t.to_string()));
    if header
        .split(',')
        .map(str::trim)
        .ne(want.iter().map(String::as_str))
    {
        return Err(format!(
            "header `{header}` is not `{}` (the actuators of plan.json)",
            want.join(",")
        ));
    }
    let nu = actuators.len();
    let (mut ctrl, mut t, mut tip) = (Vec::new(), Vec::new(), Vec::new());
    for (i, line) in lines.enumerate().filter(|(_, l)| !l.trim().is_empty()) {
        let v: Vec<f64> = line
            .split(',')
            .map(|x| x.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| format!("line {}: not numbers", i + 2))?;
        if v.len() != nu + 2 + tips.len() {
            return Err(format!(
                "line {}: {} values, expected {}",
                i + 2,
                v.len(),
                nu + 2 + tips.len()
            ));
        }
        t.push(v[1]);
        ctrl.push(v[2..2 + nu].to_vec());
        tip.push(v[2 + nu..].to_vec());
    }
    Ok((ctrl, t, tip))
}

/// Steps a fresh Data through a plan's rows.
pub struct Replay<'m> {
    /// The state: after [`Replay::new`] the initial state, after [`Replay::advance_to`]
    /// the state after the last step taken, with its poses computed.
    pub data: Data<'m>,
    steps: usize,
    stopped: Option<String>,
}

impl<'m> Replay<'m> {
    /// The plan's initial state (reset, `initial_qpos`, poses computed).
    pub fn new(model: &'m Model, plan: &PlanFiles) -> mujoco::Result<Replay<'m>> {
        let mut data = Data::new(model)?;
        data.reset()?;
        data.qpos_mut().copy_from_slice(&plan.info.initial_qpos);
        if plan.info.initial_qvel.len() == data.qvel().len() {
            data.qvel_mut().copy_from_slice(&plan.info.initial_qvel);
        }
        data.poses()?;
        Ok(Replay {
            data,
            steps: 0,
            stopped: None,
        })
    }

    /// Steps taken so far (rows of trajectory.csv replayed).
    pub fn steps(&self) -> usize {
        self.steps
    }

    /// Why the replay stopped before the last row (a MuJoCo error or warning the
    /// verifying simulation also met), if it did.
    pub fn stopped(&self) -> Option<&str> {
        self.stopped.as_deref()
    }

    /// Replays rows until `steps` rows have been replayed (or the plan ends, or a step
    /// fails), then computes the poses. Never goes back.
    pub fn advance_to(&mut self, plan: &PlanFiles, steps: usize) -> mujoco::Result<()> {
        let target = steps.min(plan.ctrl.len());
        if self.stopped.is_some() || target <= self.steps {
            return Ok(());
        }
        while self.steps < target {
            self.data.ctrl_mut().copy_from_slice(&plan.ctrl[self.steps]);
            if let Err(e) = self.data.step() {
                self.stopped = Some(format!("step {} of the replay: {e}", self.steps));
                break;
            }
            self.steps += 1;
        }
        self.data.poses()
    }
}
