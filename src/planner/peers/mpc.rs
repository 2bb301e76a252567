//! Receding-horizon sampling MPC as MuJoCo MPC runs it: a nominal sequence of knots over a
//! horizon; each step, noisy copies of it rolled out from the simulated state (the nominal
//! itself among them), the nominal updated by predictive sampling (the best sample), CEM
//! (the elites' mean and spread, a few rounds) or MPPI (the cost-weighted mean), its first
//! knot executed, the rest shifted on. Re-optimised at every knot: a knot's leg is the
//! time law's unit, from rest to rest.
//!
//! The cost of a rollout: the tip's distance from the goal tip at each knot (running),
//! and at the last the tip's and X_a's distances from the goal and the fastest joint
//! speed; a robot-obstacle contact costs far more than any miss. The episode ends in the
//! success rule: once the executed knots are within a leg of X_a(g), the leg to it and the
//! settle are simulated from the real state.
use super::knots::{Knots, Node, Worker};
use super::params::{MpcParams, Weights};
use super::{batch, cap_leg, chain, normal, Count, Ended, Found};
use crate::planner::plan::PlanConfig;
use crate::sim::Stop;
use crate::world::geometry::Point;
use rand_chacha::ChaCha8Rng;

/// How the nominal is updated from a step's samples.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Update {
    /// Predictive sampling: the best sample.
    Best,
    /// The cross-entropy method: the elites' mean and spread, `cem_rounds` rounds.
    Cem,
    /// MPPI: the mean weighted by exp(-cost / temperature).
    Mppi,
}

/// A contact, or MuJoCo failing, costs this plus the miss (worse than any miss).
pub(crate) const STOPPED_COST: f64 = 1e3;

/// The cost of the nodes a rollout reached over a horizon of `horizon` knots.
pub(crate) fn cost<const D: usize>(
    k: &Knots<'_, D>,
    w: &Weights,
    nodes: &[Node<D>],
    stop: &Option<Stop>,
    horizon: usize,
) -> f64 {
    let Some(last) = nodes.last() else {
        return f64::INFINITY;
    };
    let running: f64 = nodes[..nodes.len() - 1]
        .iter()
        .map(|n| k.tip_error(n))
        .sum::<f64>()
        / horizon.max(1) as f64;
    let c = w.running * running
        + k.tip_error(last)
        + w.base * k.base_error(last)
        + w.speed * last.speed;
    match stop {
        None => c,
        Some(Stop::TimeLimit) => f64::INFINITY,
        Some(_) => STOPPED_COST + c,
    }
}

/// A sequence of knots from `from`, each leg at most `max_len`, inside the bounds.
pub(crate) fn feasible<const D: usize>(
    k: &Knots<'_, D>,
    from: Point<D>,
    knots: &mut [Point<D>],
    max_len: f64,
) {
    let mut prev = from;
    for p in knots.iter_mut() {
        *p = k.clamp(cap_leg(prev, *p, max_len));
        prev = *p;
    }
}

/// `mean` with Gaussian noise of `sigma[i]` on each coordinate, made feasible.
pub(crate) fn perturbed<const D: usize>(
    k: &Knots<'_, D>,
    from: Point<D>,
    mean: &[Point<D>],
    sigma: &[Point<D>],
    max_len: f64,
    rng: &mut ChaCha8Rng,
) -> Vec<Point<D>> {
    let mut s: Vec<Point<D>> = mean
        .iter()
        .zip(sigma)
        .map(|(m, sd)| std::array::from_fn(|i| m[i] + sd[i] * normal(rng)))
        .collect();
    feasible(k, from, &mut s, max_len);
    s
}

/// The elites' per-coordinate mean and spread (at least `floor`).
pub(crate) fn elite_stats<const D: usize>(
    seqs: &[Vec<Point<D>>],
    costs: &[f64],
    elites: usize,
    floor: f64,
) -> (Vec<Point<D>>, Vec<Point<D>>) {
    let mut order: Vec<usize> = (0..seqs.len()).collect();
    order.sort_by(|&a, &b| costs[a].total_cmp(&costs[b]).then(a.cmp(&b)));
    let e = &order[..elites.clamp(1, seqs.len())];
    let h = seqs[0].len();
    let n = e.len() as f64;
    let mean: Vec<Point<D>> = (0..h)
        .map(|j| std::array::from_fn(|i| e.iter().map(|&s| seqs[s][j][i]).sum::<f64>() / n))
        .collect();
    let sd = (0..h)
        .map(|j| {
            std::array::from_fn(|i| {
                let var = e
                    .iter()
                    .map(|&s| (seqs[s][j][i] - mean[j][i]).powi(2))
                    .sum::<f64>()
                    / n;
                var.sqrt().max(floor)
            })
        })
        .collect();
    (mean, sd)
}

/// One rollout's result: its cost and the node after its first knot.
struct Sample<const D: usize> {
    cost: f64,
    first: Option<Node<D>>,
}

/// Plans with receding-horizon MPC updated by `update`.
pub(crate) fn plan<const D: usize>(
    k: Knots<'_, D>,
    cfg: &PlanConfig,
    p: &MpcParams,
    update: Update,
    rng: &mut ChaCha8Rng,
    count: &mut Count,
) -> Result<Found<D>, Ended> {
    let scale = k.scale();
    let (leg, sigma) = (p.leg * scale, p.sigma * scale);
    let (mut w, mut node) = super::start(&k, count)?;
    let goal = k.scene.goal_base;
    let mut nominal = vec![goal; p.horizon.max(1)];
    feasible(&k, node.at, &mut nominal, leg);
    let mut executed = vec![node.at];
    let mut best_tip = k.tip_error(&node);
    for _ in 0..p.max_knots {
        if k.deadline.passed() {
            return Err(Ended::TimeLimit {
                best_tip_m: best_tip,
            });
        }
        let step = Step {
            k,
            cfg,
            p,
            node: &node,
            leg,
            sigma,
        };
        let (chosen, next) = match update {
            Update::Best => step.best(&nominal, rng, count),
            Update::Cem => step.cem(&nominal, rng, count),
            Update::Mppi => step.mppi(&nominal, rng, count),
        };
        let Some(next) = next else {
            if k.deadline.passed() {
                return Err(Ended::TimeLimit {
                    best_tip_m: best_tip,
                });
            }
            return Err(Ended::GaveUp(format!(
                "every sample hit an obstacle or failed after {} knots",
                executed.len() - 1
            )));
        };
        node = next;
        executed.push(node.at);
        best_tip = best_tip.min(k.tip_error(&node));
        // Shift: drop the executed knot, repeat the last.
        nominal = chosen[1..].to_vec();
        nominal.push(*chosen.last().expect("a horizon of at least one knot"));
        if k.base_error(&node) <= leg {
            let (o, steps) = k.finish(&mut w, &node);
            count.rollouts += 1;
            count.steps += steps;
            if k.passes(&o) {
                executed.push(goal);
                let tree = chain(&executed);
                return Ok(Found {
                    knots: executed,
                    tree,
                });
            }
        }
    }
    Err(Ended::GaveUp(format!(
        "the episode's {} knots ended without the goal (closest tip {best_tip:.3} m)",
        p.max_knots
    )))
}

/// One MPC step's fixed inputs: where it starts, and the scales.
struct Step<'a, 's, const D: usize> {
    k: Knots<'s, D>,
    cfg: &'a PlanConfig,
    p: &'a MpcParams,
    node: &'a Node<D>,
    /// The longest leg, m.
    leg: f64,
    /// The noise, m.
    sigma: f64,
}

impl<const D: usize> Step<'_, '_, D> {
    /// The nominal and `samples - 1` noisy copies of it.
    fn samples(
        &self,
        mean: &[Point<D>],
        spread: &[Point<D>],
        rng: &mut ChaCha8Rng,
    ) -> Vec<Vec<Point<D>>> {
        let mut seqs = vec![mean.to_vec()];
        seqs.extend(
            (1..self.p.samples)
                .map(|_| perturbed(&self.k, self.node.at, mean, spread, self.leg, rng)),
        );
        seqs
    }

    /// Rolls each sequence out from the step's node over the pool.
    fn roll(&self, seqs: &[Vec<Point<D>>], count: &mut Count) -> Vec<Sample<D>> {
        let (k, p) = (self.k, self.p);
        let out = batch(
            k,
            self.cfg.threads,
            seqs.len(),
            |w: &mut Worker<'_>, i| {
                let (nodes, stop, steps) = k.legs(w, self.node, &seqs[i]);
                let cost = cost(&k, &p.weights, &nodes, &stop, p.horizon);
                let first = nodes.into_iter().next();
                (Sample { cost, first }, steps)
            },
            |_| false,
        );
        count.rollouts += out.len();
        count.batches += 1;
        count.steps += out.iter().map(|(_, steps)| steps).sum::<usize>();
        out.into_iter().map(|(s, _)| s).collect()
    }

    /// Predictive sampling: the nominal and noisy copies, the best kept.
    fn best(&self, nominal: &[Point<D>], rng: &mut ChaCha8Rng, count: &mut Count) -> Chosen<D> {
        let seqs = self.samples(nominal, &self.spread(nominal), rng);
        let res = self.roll(&seqs, count);
        best_of(seqs, res)
    }

    /// The same noise on every knot coordinate.
    fn spread(&self, nominal: &[Point<D>]) -> Vec<Point<D>> {
        vec![[self.sigma; D]; nominal.len()]
    }

    /// CEM: rounds of samples about the elites' mean and spread; the best sample of all
    /// kept.
    fn cem(&self, nominal: &[Point<D>], rng: &mut ChaCha8Rng, count: &mut Count) -> Chosen<D> {
        let (mut mean, mut sd) = (nominal.to_vec(), self.spread(nominal));
        let (mut all_seqs, mut all_res) = (Vec::new(), Vec::new());
        for _ in 0..self.p.cem_rounds.max(1) {
            let seqs = self.samples(&mean, &sd, rng);
            let res = self.roll(&seqs, count);
            let costs: Vec<f64> = res.iter().map(|s| s.cost).collect();
            (mean, sd) = elite_stats(&seqs, &costs, self.p.elites, 0.1 * self.sigma);
            feasible(&self.k, self.node.at, &mut mean, self.leg);
            all_seqs.extend(seqs);
            all_res.extend(res);
            if self.k.deadline.passed() {
                break;
            }
        }
        best_of(all_seqs, all_res)
    }

    /// MPPI: the samples' mean weighted by exp(-(cost - best) / temperature), rolled out
    /// and executed (a sample only if the mean hit something).
    fn mppi(&self, nominal: &[Point<D>], rng: &mut ChaCha8Rng, count: &mut Count) -> Chosen<D> {
        let mut seqs = self.samples(nominal, &self.spread(nominal), rng);
        let mut res = self.roll(&seqs, count);
        let Some(mut mean) = weighted_mean(&seqs, &res, self.p.temperature) else {
            return best_of(seqs, res);
        };
        feasible(&self.k, self.node.at, &mut mean, self.leg);
        let res_mean = self.roll(std::slice::from_ref(&mean), count);
        let mean_ok = res_mean
            .first()
            .is_some_and(|s| s.first.is_some() && s.cost < STOPPED_COST);
        if mean_ok {
            let first = res_mean.into_iter().next().and_then(|s| s.first);
            return (mean, first);
        }
        seqs.push(mean);
        res.extend(res_mean);
        best_of(seqs, res)
    }
}

/// The chosen sequence and the node after its first knot (None: every sample failed).
type Chosen<const D: usize> = (Vec<Point<D>>, Option<Node<D>>);

/// MPPI's mean: the sequences weighted by exp(-(cost - best) / λ), λ `temperature` times
/// the spread from the best to the median cost (None: no finite cost).
fn weighted_mean<const D: usize>(
    seqs: &[Vec<Point<D>>],
    res: &[Sample<D>],
    temperature: f64,
) -> Option<Vec<Point<D>>> {
    let finite: Vec<f64> = res
        .iter()
        .map(|s| s.cost)
        .filter(|c| c.is_finite())
        .collect();
    if finite.is_empty() {
        return None;
    }
    let lo = finite.iter().copied().fold(f64::INFINITY, f64::min);
    let lambda = (temperature * (super::median(&finite) - lo)).max(1e-9);
    let wts: Vec<f64> = res
        .iter()
        .map(|s| {
            if s.cost.is_finite() {
                (-(s.cost - lo) / lambda).exp()
            } else {
                0.0
            }
        })
        .collect();
    let total: f64 = wts.iter().sum();
    Some(
        (0..seqs[0].len())
            .map(|j| {
                std::array::from_fn(|i| {
                    seqs.iter().zip(&wts).map(|(s, w)| w * s[j][i]).sum::<f64>() / total
                })
            })
            .collect(),
    )
}

/// The lowest-cost sequence with a first node (ties to the lower index).
fn best_of<const D: usize>(seqs: Vec<Vec<Point<D>>>, res: Vec<Sample<D>>) -> Chosen<D> {
    let best = res
        .iter()
        .enumerate()
        .filter(|(_, s)| s.first.is_some() && s.cost < STOPPED_COST)
        .min_by(|a, b| a.1.cost.total_cmp(&b.1.cost).then(a.0.cmp(&b.0)))
        .map(|(i, _)| i);
    match best {
        Some(i) => {
            let first = res.into_iter().nth(i).and_then(|s| s.first);
            (seqs.into_iter().nth(i).expect("same length"), first)
        }
        None => (seqs.into_iter().next().expect("the nominal"), None),
    }
}
