//! The methods a user would try first, beside RRT-underactuated in Table I: receding-horizon
//! sampling MPC as MuJoCo MPC runs it ([`mpc`]: predictive sampling, CEM, MPPI), the
//! offline cross-entropy optimiser with its last knot at X_a(g) ([`offline`]), and the
//! control-space RRT and SST of OMPL's control planners ([`kinodynamic`]).
//!
//! All plan over one control, servo targets for X_a as knots ([`knots`]), simulated in
//! MuJoCo with the scene's own time law; all batch their rollouts over the worker pool
//! (results by index: a seed gives the same plan at any thread count); all end in the same
//! whole-plan simulation as our planner, which alone decides success.
pub mod kinodynamic;
pub mod knots;
pub mod mpc;
pub mod offline;
pub mod params;

pub use params::PeerParams;

use super::failure::Failure;
use super::plan::{Method, Plan, PlanConfig, PlanError};
use super::rrt::Tree;
use super::streams::{stream, PEER_STREAM};
use crate::sim::{pool, Deadline};
use crate::world::geometry::{dist, Point};
use crate::world::scene::Scene;
use knots::{Knots, Worker};
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use std::time::Instant;

/// What a peer's search returns: the knots from the path's first point (X_a(g) last) and
/// the tree it grew (X_a of its nodes; the executed knots for an MPC).
pub(crate) struct Found<const D: usize> {
    pub knots: Vec<Point<D>>,
    pub tree: Tree<D>,
}

/// Counters a peer's search keeps.
#[derive(Debug, Default)]
pub(crate) struct Count {
    pub rollouts: usize,
    pub steps: usize,
    pub batches: usize,
}

/// Why a peer's search ended without a path.
pub(crate) enum Ended {
    /// The deadline passed (or the plan was cancelled).
    TimeLimit { best_tip_m: f64 },
    /// It gave up: why, in words.
    GaveUp(String),
}

/// Plans with one of the peers (`cfg.method`, which [`crate::planner::plan`] dispatches
/// here only for a peer), stopping at `deadline`.
pub(crate) fn plan<const D: usize>(
    scene: &Scene<D>,
    cfg: &PlanConfig,
    deadline: Deadline,
) -> Result<Plan<D>, PlanError> {
    let mut plan = Plan::empty(cfg);
    let mut rng = stream(cfg.seed, PEER_STREAM);
    let k = Knots { scene, deadline };
    let p = &cfg.peers;
    let mut count = Count::default();
    let t = Instant::now();
    let found = match cfg.method {
        Method::PredictiveSampling => {
            mpc::plan(k, cfg, &p.mpc, mpc::Update::Best, &mut rng, &mut count)
        }
        Method::Cem => mpc::plan(k, cfg, &p.mpc, mpc::Update::Cem, &mut rng, &mut count),
        Method::Mppi => mpc::plan(k, cfg, &p.mpc, mpc::Update::Mppi, &mut rng, &mut count),
        Method::CemPinned => offline::plan(k, cfg, &p.offline, &mut rng, &mut count),
        Method::KinoRrt => kinodynamic::plan(k, cfg, &p.kinodynamic, false, &mut rng, &mut count),
        Method::Sst => kinodynamic::plan(k, cfg, &p.kinodynamic, true, &mut rng, &mut count),
        Method::Underactuated | Method::UnderactuatedRest | Method::Baseline => {
            unreachable!("not a peer")
        }
    };
    plan.timings.rollouts_s = t.elapsed().as_secs_f64();
    plan.stats.rollouts = count.rollouts;
    plan.stats.rollout_steps = count.steps;
    plan.stats.batches = count.batches;
    let found = match found {
        Ok(f) => f,
        Err(Ended::TimeLimit { best_tip_m }) => {
            plan.failure = Some(Failure::PeerTimeLimit {
                limit_s: cfg.time_limit_s,
                rollouts: count.rollouts,
                best_tip_m,
            });
            return Ok(plan);
        }
        Err(Ended::GaveUp(why)) => {
            plan.failure = Some(Failure::PeerGaveUp {
                rollouts: count.rollouts,
                why,
            });
            return Ok(plan);
        }
    };
    super::baseline::verify_path(&mut plan, scene, cfg, found.knots, found.tree, deadline)?;
    Ok(plan)
}

/// A worker and the state at the path's first point ([`Knots::initial`]), or why there
/// is none.
pub(crate) fn start<'s, const D: usize>(
    k: &Knots<'s, D>,
    count: &mut Count,
) -> Result<(Worker<'s>, knots::Node<D>), Ended> {
    let mut w = Worker::new(k.scene).map_err(|e| Ended::GaveUp(e.to_string()))?;
    let (first, steps) = k.initial(&mut w);
    count.steps += steps;
    match first {
        knots::Reached::Node(n) => Ok((w, n)),
        knots::Reached::Stopped(crate::sim::Stop::TimeLimit) => Err(Ended::TimeLimit {
            best_tip_m: f64::NAN,
        }),
        knots::Reached::Stopped(s) => Err(Ended::GaveUp(format!(
            "the start could not be simulated: {s:?}"
        ))),
    }
}

/// `f(k, worker, i)` for i in 0..n over the pool, in index order; stops at the first
/// index for which `done` holds (later ones dropped), whatever the thread count.
pub(crate) fn batch<'s, const D: usize, T: Send>(
    k: Knots<'s, D>,
    threads: usize,
    n: usize,
    f: impl Fn(&mut Worker<'s>, usize) -> T + Sync,
    done: impl Fn(&T) -> bool + Sync,
) -> Vec<T> {
    let scene = k.scene;
    pool::map_until_with(
        n,
        threads,
        || Worker::new(scene),
        |w, i, _| match w {
            Ok(w) => Some(f(w, i)),
            Err(_) => None,
        },
        |prefix: &[Option<T>]| prefix.last().is_some_and(|r| r.as_ref().is_none_or(&done)),
    )
    .into_iter()
    .flatten()
    .flatten()
    .collect()
}

/// A standard normal draw.
pub(crate) fn normal(rng: &mut ChaCha8Rng) -> f64 {
    rng.sample(StandardNormal)
}

/// `to` pulled back to at most `max_len` from `from`.
pub(crate) fn cap_leg<const D: usize>(from: Point<D>, to: Point<D>, max_len: f64) -> Point<D> {
    let d = dist(from, to);
    if d <= max_len {
        return to;
    }
    std::array::from_fn(|i| from[i] + (to[i] - from[i]) * max_len / d)
}

/// A chain of points as a tree (each node the child of the one before).
pub(crate) fn chain<const D: usize>(points: &[Point<D>]) -> Tree<D> {
    Tree {
        nodes: points.to_vec(),
        parent: (0..points.len()).map(|i| i.saturating_sub(1)).collect(),
    }
}

/// The median of a non-empty sample.
pub(crate) fn median(v: &[f64]) -> f64 {
    let mut v = v.to_vec();
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}
