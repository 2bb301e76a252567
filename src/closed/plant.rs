//! The world the closed loop runs on, behind a type that yields only observations: the
//! executor gets qpos and qvel (with the sensor's noise), never the world's model, its
//! obstacles or its goal. Only the judge, [`Plant::finish`], reads those, once the run is
//! over.
use crate::mujoco::{self, Data, Model};
use crate::sim::Row;
use crate::world::geometry::{dist, ser};
use crate::world::rest::{Rest, RestWatch};
use crate::world::scene::Scene;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

/// What a sensor reports of the world at one time.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Observation {
    /// The world's time, s.
    pub t: f64,
    /// Generalized positions (the model's nq).
    pub qpos: Vec<f64>,
    /// Generalized velocities (the model's nv).
    pub qvel: Vec<f64>,
}

/// A Data of `model` in the state (`qpos`, `qvel`), forwarded: where every simulation of
/// the closed loop starts from an observation.
pub(crate) fn data_at<'m>(
    model: &'m Model,
    qpos: &[f64],
    qvel: &[f64],
) -> mujoco::Result<Data<'m>> {
    let mut data = Data::new(model)?;
    data.reset()?;
    data.qpos_mut().copy_from_slice(qpos);
    data.qvel_mut().copy_from_slice(qvel);
    data.forward()?;
    Ok(data)
}

/// The world, stepped with commands and observed; nothing else of it is visible. Its
/// scene and state are private, so no caller can read the world's obstacles, goal or
/// parameters:
///
/// ```compile_fail
/// fn peek(p: &contact_rrt::closed::Plant<'_, 2>) -> f64 {
///     p.world.goal_tip[0] // error: field `world` is private
/// }
/// ```
pub struct Plant<'w, const D: usize> {
    world: &'w Scene<D>,
    data: Data<'w>,
    noise: Option<Normal<f64>>,
    rng: ChaCha8Rng,
    rows: Vec<Row<D>>,
    initial_qpos: Vec<f64>,
    robot_contact_n: f64,
    robot_touch: Option<String>,
    rest: RestWatch,
    at_rest: bool,
}

/// How a run on the world ended, judged in the world alone.
#[derive(Debug, Clone, serde::Serialize)]
pub struct WorldResult<const D: usize> {
    /// Landed: the tip within tolerance of the world's goal, at rest, and no robot geom
    /// ever touched an obstacle.
    pub success: bool,
    /// The world's goal tip (moved with the obstacle it lies on).
    #[serde(serialize_with = "ser::point")]
    pub goal_tip: [f64; D],
    /// The final tip.
    #[serde(serialize_with = "ser::point")]
    pub final_tip: [f64; D],
    /// Its distance from the world's goal tip, m.
    pub tip_error_m: f64,
    /// The final X_a's distance from the world's X_a(g), m.
    pub base_error_m: f64,
    /// At rest at the end.
    pub at_rest: bool,
    /// The largest robot-obstacle contact force, N (0: none).
    pub robot_contact_n: f64,
    /// The first robot-obstacle touch, described.
    pub robot_touch: Option<String>,
    /// World time at the end, s.
    pub duration_s: f64,
    /// Every step: the ctrl applied and the tip and X_a after it.
    #[serde(skip)]
    pub rows: Vec<Row<D>>,
    /// qpos before the first step.
    #[serde(skip)]
    pub initial_qpos: Vec<f64>,
}

impl<'w, const D: usize> Plant<'w, D> {
    /// The world at the task's start (X_a at crrt_start, the part at rest as the world
    /// holds it), observed with Gaussian noise of `noise_sigma` on every qpos and qvel
    /// (0: exact), the noise drawn from `seed`.
    pub fn new(world: &'w Scene<D>, noise_sigma: f64, seed: u64) -> mujoco::Result<Self> {
        let mut data = Data::new(&world.model)?;
        world.start_initial(&mut data)?;
        let initial_qpos = data.qpos().to_vec();
        let dt = world.model.timestep_s();
        Ok(Plant {
            world,
            noise: (noise_sigma > 0.0).then(|| Normal::new(0.0, noise_sigma).expect("sigma > 0")),
            rng: ChaCha8Rng::seed_from_u64(seed),
            rows: Vec::new(),
            initial_qpos,
            robot_contact_n: 0.0,
            robot_touch: None,
            rest: Rest::default().watch(dt),
            at_rest: false,
            data,
        })
    }

    /// The world's time, s.
    pub fn time_s(&self) -> f64 {
        self.data.time_s()
    }

    /// The world's timestep, s.
    pub fn timestep_s(&self) -> f64 {
        self.world.model.timestep_s()
    }

    /// What the sensor reports now.
    pub fn observe(&mut self) -> Observation {
        let mut noisy = |v: &[f64]| -> Vec<f64> {
            match &self.noise {
                None => v.to_vec(),
                Some(n) => v.iter().map(|x| x + n.sample(&mut self.rng)).collect(),
            }
        };
        let qpos = noisy(self.data.qpos());
        let qvel = noisy(self.data.qvel());
        Observation {
            t: self.data.time_s(),
            qpos,
            qvel,
        }
    }

    /// One world step with `ctrl`.
    pub fn step(&mut self, ctrl: &[f64]) -> mujoco::Result<()> {
        self.data.ctrl_mut().copy_from_slice(ctrl);
        self.data.step()?;
        if let Some(t) = self.world.contacts.touch(&self.data) {
            self.robot_contact_n = self.robot_contact_n.max(t.force_n);
            self.robot_touch
                .get_or_insert_with(|| self.world.describe_touch(&t));
        }
        self.at_rest = self.rest.update(self.data.qvel());
        self.data.poses()?;
        self.rows.push(Row {
            t: self.data.time_s(),
            ctrl: ctrl.to_vec(),
            tip: self.world.tip(&self.data),
            base: self.world.actuation.measure(&self.data),
        });
        Ok(())
    }

    /// True once the world has been at rest for the rest rule's hold time.
    pub fn at_rest(&self) -> bool {
        self.at_rest
    }

    /// The judgement, in the world's terms.
    pub fn finish(self) -> WorldResult<D> {
        let w = self.world;
        let tip = w.tip(&self.data);
        let base = w.actuation.measure::<D>(&self.data);
        let tip_error_m = dist(tip, w.goal_tip);
        WorldResult {
            success: tip_error_m <= w.tolerance_m && self.at_rest && self.robot_touch.is_none(),
            goal_tip: w.goal_tip,
            final_tip: tip,
            tip_error_m,
            base_error_m: dist(base, w.goal_base),
            at_rest: self.at_rest,
            robot_contact_n: self.robot_contact_n,
            robot_touch: self.robot_touch,
            duration_s: self.data.time_s(),
            rows: self.rows,
            initial_qpos: self.initial_qpos,
        }
    }
}
