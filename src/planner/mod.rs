//! RRT-underactuated (Algorithm 1 of the paper) and the RRT baseline, each ending in one
//! simulation of the whole plan from the start: success is decided by that simulation only.
//!
//! [`plan`] checks the goal ([`goal_check`]) and runs either the [`search`] for a pseudo
//! goal, with the acceptance [`policy`] of a nominal or an ensemble plan, or the
//! [`baseline`]. What a plan did is counted in [`PlanStats`]; why there is none is a
//! [`Failure`].
pub mod baseline;
pub mod failure;
pub mod flown;
pub mod goal_check;
pub mod peers;
pub mod plan;
pub mod policy;
pub mod real_state;
pub mod real_state_params;
pub mod rrt;
pub mod sampler;
pub mod search;
pub mod stats;
pub mod streams;
pub mod verify;
pub mod verify_robust;

pub use failure::Failure;
pub use goal_check::validate;
pub use plan::{Method, Plan, PlanConfig, PlanError, Timings};
pub use stats::PlanStats;

use crate::sim::Deadline;
use crate::world::scene::Scene;
use policy::{EnsemblePolicy, Nominal};
use std::time::{Duration, Instant};

/// Plans on `scene` with `cfg`.
pub fn plan<const D: usize>(scene: &Scene<D>, cfg: &PlanConfig) -> Result<Plan<D>, PlanError> {
    validate(scene, &scene.region, cfg.method)?;
    let _span = tracing::info_span!("plan", seed = cfg.seed).entered();
    let t0 = Instant::now();
    let deadline = Deadline::at(
        cfg.deadline
            .unwrap_or(t0 + Duration::from_secs_f64(cfg.time_limit_s)),
    )
    .cancelled_by(cfg.cancel);
    let mut plan = match cfg.method {
        // An ensemble's checks (member rollouts from rest at p, the wait timed for the
        // slowest member) are the rest-at-p search's.
        Method::Underactuated | Method::UnderactuatedRest if cfg.robust.members > 0 => {
            let policy = EnsemblePolicy::new(scene, cfg)?;
            search::Search::new(scene, cfg, deadline, policy).run()?
        }
        Method::Underactuated => {
            let policy = real_state::RealState::new(scene, &cfg.real_state, cfg.threads);
            let first = search::Search::new(scene, cfg, deadline, policy).run()?;
            // Out of whole-plan simulations, none of them laying the part in place from
            // its state at p: the paper's search, which waits for rest at p, with the time
            // left (a scene it plans is never lost to the faster one).
            if matches!(first.failure, Some(Failure::Exhausted { .. })) && !deadline.passed() {
                let mut rest = search::Search::new(scene, cfg, deadline, Nominal).run()?;
                rest.method = Method::Underactuated;
                rest.stats.absorb(&first.stats);
                rest.stats.rest_fallback = true;
                add_timings(&mut rest.timings, &first.timings);
                if rest.failure.is_some() {
                    // Its reason is the first search's, with both searches' counts.
                    let stats = rest.stats;
                    rest = first;
                    rest.stats = stats;
                }
                rest
            } else {
                first
            }
        }
        Method::UnderactuatedRest => search::Search::new(scene, cfg, deadline, Nominal).run()?,
        Method::Baseline => baseline::plan(scene, cfg, deadline)?,
        _ => peers::plan(scene, cfg, deadline)?,
    };
    if deadline.cancelled() && plan.failure.is_some() {
        plan.failure = Some(Failure::Cancelled {
            rollouts: plan.stats.rollouts,
            batches: plan.stats.batches,
        });
    }
    if !plan.initial_qpos.is_empty() {
        plan.initial_qvel = scene.initial_qvel.clone();
    }
    plan.measured_start = scene.measured_start;
    plan.timings.total_s = t0.elapsed().as_secs_f64();
    Ok(plan)
}

/// `earlier`'s phase times added to `t`'s.
fn add_timings(t: &mut Timings, earlier: &Timings) {
    t.rollouts_s += earlier.rollouts_s;
    t.rrt_s += earlier.rrt_s;
    t.verify_s += earlier.verify_s;
    t.verify_beside_s += earlier.verify_beside_s;
    t.members_s += earlier.members_s;
}
