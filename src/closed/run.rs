//! A closed-loop run against a simulated world, and the open-loop run of the first plan
//! in the same world, for comparison.
use super::executor::Executor;
use super::plant::{Plant, WorldResult};
use super::settings::{ExecConfig, ExecError, Replan};
use crate::planner::{Plan, PlanError};
use crate::robust::Perturbation;
use crate::world::scene::Scene;

/// A closed-loop run.
#[derive(Debug)]
pub struct Execution<const D: usize> {
    /// The first plan, made on the model.
    pub first: Plan<D>,
    /// The closed loop's result in the world (None without a first plan).
    pub closed: Option<WorldResult<D>>,
    /// The first plan played open loop in the same world.
    pub open: Option<WorldResult<D>>,
    /// Every replan.
    pub replans: Vec<Replan>,
    /// Every correction that kept the plan.
    pub kept: Vec<Replan>,
    /// The model correction at the end.
    pub estimate: Perturbation,
}

/// What stops a run: the model's plan could not start, or a step failed.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// Planning could not start.
    #[error(transparent)]
    Plan(#[from] PlanError),
    /// A step of the loop failed.
    #[error(transparent)]
    Exec(#[from] ExecError),
    /// MuJoCo failed in the world.
    #[error("the world: {0}")]
    World(#[from] crate::mujoco::Error),
}

/// Plans on `model`, then runs it on `world` in closed loop, observing every
/// 1/`cfg.rate_hz` s with noise `cfg.noise_sigma` (drawn from `noise_seed`); stops once
/// the executor is done, or at the settle cap after its last plan ends.
pub fn execute<const D: usize>(
    model: &Scene<D>,
    world: &Scene<D>,
    cfg: ExecConfig,
    noise_seed: u64,
) -> Result<Execution<D>, RunError> {
    let first = crate::planner::plan(model, &cfg.plan)?;
    execute_plan(model, world, cfg, first, noise_seed)
}

/// [`execute`] with its first plan given (made on `model` from its start).
pub fn execute_plan<const D: usize>(
    model: &Scene<D>,
    world: &Scene<D>,
    cfg: ExecConfig,
    first: Plan<D>,
    noise_seed: u64,
) -> Result<Execution<D>, RunError> {
    let rate = cfg.rate_hz;
    let noise = cfg.noise_sigma;
    let mut ex = Executor::with_plan(model, cfg, first)?;
    if !ex.first_plan().success {
        return Ok(Execution {
            first: ex.first_plan().clone(),
            closed: None,
            open: None,
            replans: Vec::new(),
            kept: Vec::new(),
            estimate: Perturbation::default(),
        });
    }
    let mut plant = Plant::new(world, noise, noise_seed)?;
    let dt = plant.timestep_s();
    let every = ((1.0 / (rate * dt)).round() as usize).max(1);
    let settle = 2.0 * model.limits.max_settle_s;
    let mut k = 0usize;
    loop {
        let t = plant.time_s();
        // Done, the executor holds its last command; the world is judged once it rests
        // by its own rule (an observation every 20 ms can look calm between swings).
        if ex.done() && plant.at_rest() {
            break;
        }
        if k.is_multiple_of(every) && !ex.done() {
            let obs = plant.observe();
            ex.step(&obs)?;
        }
        if t > ex.end_s() + settle {
            break;
        }
        let ctrl = ex.command(t);
        plant.step(&ctrl)?;
        k += 1;
    }
    let closed = plant.finish();
    let open = open_loop(world, &ex.first_plan().trajectory, settle)?;
    Ok(Execution {
        first: ex.first_plan().clone(),
        closed: Some(closed),
        open: Some(open),
        replans: ex.replans().to_vec(),
        kept: ex.kept().to_vec(),
        estimate: *ex.estimate(),
    })
}

/// `rows`' ctrl played open loop on `world` from the task's start, then the last ctrl held
/// until rest or for `settle_s`.
pub fn open_loop<const D: usize>(
    world: &Scene<D>,
    rows: &[crate::sim::Row<D>],
    settle_s: f64,
) -> crate::mujoco::Result<WorldResult<D>> {
    let mut plant = Plant::new(world, 0.0, 0)?;
    for r in rows {
        plant.step(&r.ctrl)?;
    }
    let Some(last) = rows.last() else {
        return Ok(plant.finish());
    };
    let end = plant.time_s() + settle_s;
    while !plant.at_rest() && plant.time_s() < end {
        plant.step(&last.ctrl)?;
    }
    Ok(plant.finish())
}
