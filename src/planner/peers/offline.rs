//! Offline trajectory optimisation by the cross-entropy method over the whole horizon: a
//! few free knots from the path's first point, the last knot pinned at X_a(g), each sample
//! simulated whole from the initial state through the settle at the goal, scored by the
//! tip's and X_a's final distances (a robot contact or a part still moving costs more);
//! the elites' mean and spread drawn from again until a sample meets the success rule.
use super::knots::{Knots, Worker};
use super::mpc::{elite_stats, feasible, perturbed, STOPPED_COST};
use super::params::OfflineParams;
use super::{batch, chain, Count, Ended, Found};
use crate::planner::plan::PlanConfig;
use crate::sim::{Outcome, Status, Stop};
use crate::world::geometry::{lerp, Point};
use rand_chacha::ChaCha8Rng;

/// A sample's score from its final outcome.
fn score<const D: usize>(o: &Outcome<D>) -> f64 {
    let miss = o.tip_error_m + o.base_error_m;
    match &o.status {
        Status::Settled => miss,
        Status::TimeLimit => f64::INFINITY,
        Status::StillMoving | Status::StoppedAway(_) => 0.1 + miss,
        _ if miss.is_finite() => STOPPED_COST + miss,
        _ => f64::INFINITY,
    }
}

/// Plans with the offline CEM, the last knot at X_a(g).
pub(crate) fn plan<const D: usize>(
    k: Knots<'_, D>,
    cfg: &PlanConfig,
    p: &OfflineParams,
    rng: &mut ChaCha8Rng,
    count: &mut Count,
) -> Result<Found<D>, Ended> {
    let scale = k.scale();
    let (leg, sigma) = (p.leg * scale, p.sigma * scale);
    let (_, start) = super::start(&k, count)?;
    let goal = k.scene.goal_base;
    let n = p.knots.max(1);
    // The straight line to the goal, knots evenly spaced before it.
    let line: Vec<Point<D>> = (1..=n)
        .map(|i| lerp(start.at, goal, i as f64 / (n + 1) as f64))
        .collect();
    let (mut mean, mut sd) = (line.clone(), vec![[sigma; D]; n]);
    let mut best_tip = f64::INFINITY;
    let (mut best_cost, mut stale) = (f64::INFINITY, 0);
    for _ in 0..p.rounds {
        if k.deadline.passed() {
            return Err(Ended::TimeLimit {
                best_tip_m: best_tip,
            });
        }
        let mut seqs = vec![mean.clone()];
        seqs.extend((1..p.population).map(|_| perturbed(&k, start.at, &mean, &sd, leg, rng)));
        let outcomes = batch(
            k,
            cfg.threads,
            seqs.len(),
            |w: &mut Worker<'_>, i| {
                let (nodes, stop, mut steps) = k.legs(w, &start, &seqs[i]);
                let o = match (stop, nodes.last()) {
                    (None, Some(last)) => {
                        let (o, s) = k.finish(w, last);
                        steps += s;
                        o
                    }
                    (Some(stop), _) => Outcome::stopped(stop, steps),
                    (None, None) => Outcome::stopped(Stop::TimeLimit, steps),
                };
                (o, steps)
            },
            |(o, _)| k.passes(o),
        );
        count.batches += 1;
        count.rollouts += outcomes.len();
        count.steps += outcomes.iter().map(|(_, s)| s).sum::<usize>();
        if let Some(i) = outcomes.iter().position(|(o, _)| k.passes(o)) {
            let mut knots = vec![start.at];
            knots.extend_from_slice(&seqs[i]);
            knots.push(goal);
            let tree = chain(&knots);
            return Ok(Found { knots, tree });
        }
        let costs: Vec<f64> = outcomes.iter().map(|(o, _)| score(o)).collect();
        best_tip = outcomes
            .iter()
            .map(|(o, _)| o.tip_error_m)
            .filter(|e| e.is_finite())
            .fold(best_tip, f64::min);
        let round_best = costs.iter().copied().fold(f64::INFINITY, f64::min);
        if round_best < best_cost {
            (best_cost, stale) = (round_best, 0);
        } else {
            stale += 1;
        }
        if stale >= p.restart_after {
            // Start again: the line, a wider spread, a fresh best.
            (mean, sd) = (line.clone(), vec![[2.0 * sigma; D]; n]);
            (best_cost, stale) = (f64::INFINITY, 0);
            continue;
        }
        (mean, sd) = elite_stats(&seqs, &costs, p.elites, 0.05 * sigma);
        feasible(&k, start.at, &mut mean, leg);
    }
    Err(Ended::GaveUp(format!(
        "{} rounds found no sample that passes (closest tip {best_tip:.3} m)",
        p.rounds
    )))
}
