//! A saved plan (`plan.json` + `trajectory.csv`, docs/outputs.md) read back and replayed
//! in MuJoCo exactly as docs/outputs.md prescribes: `mj_resetData`, `qpos = initial_qpos`, then
//! for each row `ctrl = row; mj_step`.
use crate::mujoco::{self, Data, Model};
use crate::world::scene::Scene;
use serde::Deserialize;
use std::path::Path;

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
    /// The ctrl columns of trajectory.csv.
    pub actuator_names: Vec<String>,
}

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
    /// Reads `dir/plan.json` and `dir/trajectory.csv`, through the manifest when there is
    /// one (the reader's rule of [`crate::app::publish`]), else the files as they are.
    pub fn read(dir: &Path) -> Result<PlanFiles, String> {
        let shown = dir.display();
        if !dir.is_dir() {
            return Err(format!(
                "{shown} is not a directory; give the --out DIR of a `plan` run (it holds plan.json and trajectory.csv)"
            ));
        }
        let (json, csv) = match crate::app::publish::read_set(dir) {
            Ok(Some((m, contents))) => {
                let get = |name: &str| {
                    m.files
                        .iter()
                        .position(|f| f.name == name)
                        .map(|i| contents[i].clone())
                        .ok_or_else(|| format!("{shown}/manifest.json names no {name}"))
                };
                (get("plan.json")?, get("trajectory.csv")?)
            }
            Ok(None) => {
                let read = |name: &str| {
                    std::fs::read(dir.join(name))
                        .map_err(|e| format!("cannot read {shown}/{name}: {e}"))
                };
                (read("plan.json")?, read("trajectory.csv")?)
            }
            Err(e) => return Err(format!("cannot read the plan in {shown}: {e}")),
        };
        let info: PlanInfo = serde_json::from_slice(&json)
            .map_err(|e| format!("{shown}/plan.json is not a contact-rrt plan: {e}"))?;
        let text = String::from_utf8(csv)
            .map_err(|_| format!("{shown}/trajectory.csv is not UTF-8 text"))?;
        let (ctrl, t, tip) = parse_trajectory(&text, &info.actuator_names)
            .map_err(|e| format!("{shown}/trajectory.csv: {e}"))?;
        Ok(PlanFiles { info, ctrl, t, tip })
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
        let dt = scene.model.timestep_s();
        if self.info.timestep_s != dt {
            return Err(format!(
                "the plan was simulated with timestep {} s, the scene has {dt} s; render a plan with the scene it was made on",
                self.info.timestep_s
            ));
        }
        Ok(())
    }

    /// Simulated duration of the plan, s.
    pub fn duration_s(&self) -> f64 {
        self.t.last().copied().unwrap_or(0.0)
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
