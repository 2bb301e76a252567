//! The sampler of pseudo-goal candidates (p, via points, g, speed): p just outside the
//! contact region C, g = X_a(g), the speed of the contact phase, and up to two via points
//! (the paper's future work: contact phases that are not straight).
//!
//! Beyond the paper's blind resampling, it learns from each failed batch: a cross-entropy
//! refinement fits a Gaussian to the best quarter of the batch (by tip error) and draws the
//! next batch from it, so far fewer rollouts are needed than with uniform resampling. The
//! straight contact phase is tried alone first; after `straight_batches` batches without a
//! plan, every batch also holds one- and two-via candidates, each kind refined on its own.
//!
//! A batch is rolled out in order and stops at its first accepted candidate, so the order
//! matters. Candidates drawn from a refined Gaussian go first (they carry what was learned);
//! uniform draws follow, the ones whose contact phase ends moving *away* from where the part
//! should lie first: a dragged or swung part trails its carrier, so it comes to rest on the
//! side the carrier came from. Over the first batches of 12-40 seeds (full settles), of the
//! uniform candidates whose last leg arrives from within 60° of the goal's tip direction
//! (cos >= 0.5), 32 of 32 passed on the UR5 strip, 94 of 94 on the pendulum and 539 of 540
//! on eight suite scenes; of those arriving from the opposite side (cos < -0.5), 4 of 706
//! did. So before anything is learned, every other uniform slot also keeps the most
//! trailing of [`TRAIL_DRAWS`] draws: most first batches then hold such a candidate.
use crate::sim::{Candidate, Outcome, Status};
use crate::world::geometry::{dist, norm, sub, Point};
use crate::world::region::{Keepout, Region};
use rand::Rng;
use rand_distr::{Distribution, StandardNormal};

/// Sampler parameters.
#[derive(Debug, Clone, serde::Serialize)]
pub struct SamplerParams {
    /// Candidates per batch. Default 8.
    pub batch_size: usize,
    /// Batches before giving up. Default 40.
    pub max_batches: usize,
    /// p lies at most this far outside C, m. Default 0.2.
    pub band_m: f64,
    /// Range of the contact phase's speed, m/s. Default 0.1 .. 0.6.
    pub speed_range_mps: [f64; 2],
    /// Fraction of a batch kept as elite for the refinement. Default 0.25.
    pub elite_fraction: f64,
    /// Use the cross-entropy refinement (false: the paper's uniform resampling). Default true.
    pub refine: bool,
    /// Batches of straight contact phases only, before via points join. Default 4.
    pub straight_batches: usize,
    /// Most via points per contact phase (0 ..= 2). Default 2.
    pub max_via: usize,
    /// Try uniform candidates whose contact phase trails the part into place first, and
    /// draw some of them on purpose before anything is learned (see the module notes;
    /// needs [`Sampler::with_trail`]). Default true.
    pub trail_first: bool,
}

impl Default for SamplerParams {
    fn default() -> Self {
        SamplerParams {
            batch_size: 8,
            max_batches: 40,
            band_m: 0.2,
            speed_range_mps: [0.1, 0.6],
            elite_fraction: 0.25,
            refine: true,
            straight_batches: 4,
            max_via: 2,
            trail_first: true,
        }
    }
}

/// Uniform draws of a slot that keeps the most trailing one (see the module notes).
pub const TRAIL_DRAWS: usize = 4;

/// Mean and standard deviation of (p, speed, via_1, ...), each point's D coordinates.
type Gaussian = (Vec<f64>, Vec<f64>);

/// Draws batches of candidates and refines its distribution from their outcomes.
#[derive(Debug, Clone)]
pub struct Sampler<const D: usize = 2> {
    params: SamplerParams,
    goal: Point<D>,
    /// One Gaussian per number of via points, once refined.
    gaussians: [Option<Gaussian>; 3],
    batches: usize,
    /// Unit vector from the actuated goal towards the goal tip: where the part should lie.
    trail: Option<Point<D>>,
}

impl<const D: usize> Sampler<D> {
    /// A sampler aiming at the actuated goal `goal`.
    pub fn new(params: SamplerParams, goal: Point<D>) -> Sampler<D> {
        Sampler {
            params,
            goal,
            gaussians: [None, None, None],
            batches: 0,
            trail: None,
        }
    }

    /// The sampler, told where the part should lie at the goal (the goal tip), so that it
    /// orders uniform candidates by how well their contact phase trails the part there
    /// (see the module notes). A goal tip at the actuated goal gives no order.
    pub fn with_trail(mut self, goal_tip: Point<D>) -> Sampler<D> {
        let d = sub(goal_tip, self.goal);
        let n = norm(d);
        self.trail = (n > 1e-9).then(|| d.map(|x| x / n));
        self
    }

    /// Cosine between the part's goal direction and where the contact phase's last leg
    /// comes from (seen from g): 1 when the carrier arrives moving straight away from
    /// where the part should lie, so the part trails into place; 0 without
    /// [`Sampler::with_trail`].
    pub fn trail_score(&self, c: &Candidate<D>) -> f64 {
        let Some(t) = self.trail else { return 0.0 };
        let from = sub(*c.via.last().unwrap_or(&c.p), self.goal);
        let n = norm(from);
        if n < 1e-12 {
            return 0.0;
        }
        (0..D).map(|k| from[k] * t[k]).sum::<f64>() / n
    }

    /// True if p is in the band just outside C and the contact phase through `via` keeps
    /// the carrier off the obstacles (the part may enter C; the robot may not).
    fn admissible(&self, region: &Region<D>, p: Point<D>, via: &[Point<D>]) -> bool {
        let d = region.obstacle_distance(p);
        if !(region.in_bounds(p) && d > region.reach_m && d <= region.reach_m + self.params.band_m)
        {
            return false;
        }
        let mut path = vec![p];
        path.extend_from_slice(via);
        path.push(self.goal);
        region.path_free(&path, Keepout::Obstacles)
    }

    /// Via points drawn uniformly in the bounds, each closer to g than the point before.
    fn uniform_via<R: Rng>(
        &self,
        region: &Region<D>,
        p: Point<D>,
        n: usize,
        rng: &mut R,
    ) -> Vec<Point<D>> {
        let mut via = Vec::with_capacity(n);
        let mut from = p;
        for _ in 0..n {
            let w = region.bounds.sample(rng);
            via.push(w);
            if dist(w, self.goal) > dist(from, self.goal) {
                break; // rejected below: the list is then short
            }
            from = w;
        }
        via
    }

    fn uniform<R: Rng>(
        &self,
        region: &Region<D>,
        n_via: usize,
        rng: &mut R,
    ) -> Option<Candidate<D>> {
        let [lo, hi] = self.params.speed_range_mps;
        for _ in 0..10_000 {
            let p = region.bounds.sample(rng);
            let via = if n_via > 0 {
                let v = self.uniform_via(region, p, n_via, rng);
                if v.len() != n_via
                    || dist(*v.last().expect("n_via > 0"), self.goal) > dist(p, self.goal)
                {
                    continue;
                }
                v
            } else {
                Vec::new()
            };
            if self.admissible(region, p, &via) {
                return Some(Candidate {
                    p,
                    via,
                    g: self.goal,
                    speed_mps: rng.gen_range(lo..=hi),
                });
            }
        }
        None
    }

    fn gaussian<R: Rng>(
        &self,
        region: &Region<D>,
        g: &Gaussian,
        n_via: usize,
        rng: &mut R,
    ) -> Option<Candidate<D>> {
        let [lo, hi] = self.params.speed_range_mps;
        let (mean, std) = g;
        for _ in 0..200 {
            let x: Vec<f64> = (0..mean.len())
                .map(|k| {
                    let n: f64 = StandardNormal.sample(rng);
                    mean[k] + std[k] * n
                })
                .collect();
            // (p, speed, via 1, via 2): D, 1, D, D numbers.
            let p: Point<D> = std::array::from_fn(|k| x[k]);
            let via: Vec<Point<D>> = (0..n_via)
                .map(|i| std::array::from_fn(|k| x[D + 1 + D * i + k]))
                .collect();
            if self.admissible(region, p, &via) {
                return Some(Candidate {
                    p,
                    via,
                    g: self.goal,
                    speed_mps: x[D].clamp(lo, hi),
                });
            }
        }
        self.uniform(region, n_via, rng)
    }

    /// How many via points slot `i` of the next batch has.
    fn via_count(&self, i: usize) -> usize {
        if self.batches < self.params.straight_batches || self.params.max_via == 0 {
            return 0;
        }
        // Half straight, a quarter with one via point, a quarter with two.
        match i % 4 {
            0 | 1 => 0,
            2 => 1,
            _ => self.params.max_via.min(2),
        }
    }

    /// The next batch. `None` if the band just outside C holds no admissible point (C
    /// covers the whole workspace). Once refined, a quarter of each batch is still drawn
    /// uniformly, so a misleading elite cannot trap the search.
    pub fn next_batch<R: Rng>(
        &mut self,
        region: &Region<D>,
        rng: &mut R,
    ) -> Option<Vec<Candidate<D>>> {
        let explore = self.params.batch_size / 4;
        let trail_first = self.params.trail_first && self.trail.is_some();
        // A slot that finds no admissible candidate (a via-point kind, say) is dropped.
        // Each is (candidate, drawn uniformly).
        let mut drawn: Vec<(Candidate<D>, bool)> = (0..self.params.batch_size)
            .filter_map(|i| {
                let n_via = self.via_count(i);
                match &self.gaussians[n_via] {
                    Some(g)
                        if self.params.refine
                            && (n_via > 0 || i >= explore)
                            && !(n_via > 0 && rng.gen::<f64>() < 0.25) =>
                    {
                        self.gaussian(region, g, n_via, rng).map(|c| (c, false))
                    }
                    _ => {
                        // Before anything is learned, every other uniform slot keeps the
                        // best trailing of a few draws, so the first batch holds some.
                        let tries = if trail_first && self.gaussians[n_via].is_none() && i % 2 == 1
                        {
                            TRAIL_DRAWS
                        } else {
                            1
                        };
                        (0..tries)
                            .filter_map(|_| self.uniform(region, n_via, rng))
                            .max_by(|a, b| self.trail_score(a).total_cmp(&self.trail_score(b)))
                            .map(|c| (c, true))
                    }
                }
            })
            .collect();
        if trail_first {
            // Refined draws first, in draw order; then uniform ones, best trailing first.
            // A stable sort: ties keep draw order, so the order is the seed's alone.
            let key = |(c, uniform): &(Candidate<D>, bool)| {
                if *uniform {
                    -self.trail_score(c)
                } else {
                    f64::NEG_INFINITY
                }
            };
            drawn.sort_by(|a, b| key(a).total_cmp(&key(b)));
        }
        self.batches += 1;
        let batch: Vec<Candidate<D>> = drawn.into_iter().map(|(c, _)| c).collect();
        (!batch.is_empty()).then_some(batch)
    }

    /// Learns from a batch: refits each kind's Gaussian to its elite (lowest tip + base
    /// error; an outcome that never came to rest scores a further `tolerance_m` worse).
    /// With `funnel`, the tip error counted is the worse of the final one and the one when
    /// the motion ended, so the search moves towards contact phases that arrive in place.
    pub fn update(
        &mut self,
        batch: &[Candidate<D>],
        outcomes: &[Outcome<D>],
        tolerance_m: f64,
        funnel: bool,
    ) {
        if !self.params.refine || batch.is_empty() {
            return;
        }
        let score = |i: usize| {
            let o = &outcomes[i];
            let unsettled = if o.status == Status::Settled {
                0.0
            } else {
                tolerance_m
            };
            let tip = if funnel {
                o.tip_error_m.max(o.arrival_tip_error_m)
            } else {
                o.tip_error_m
            };
            tip + o.base_error_m + unsettled
        };
        for n_via in 0..3 {
            let mut order: Vec<usize> = (0..batch.len())
                .filter(|&i| batch[i].via.len() == n_via)
                .collect();
            if order.is_empty() {
                continue;
            }
            order.sort_by(|&a, &b| score(a).total_cmp(&score(b)).then(a.cmp(&b)));
            let n = ((order.len() as f64 * self.params.elite_fraction).ceil() as usize)
                .max(2)
                .min(order.len());
            let elite: Vec<Vec<f64>> = order[..n]
                .iter()
                .filter(|&&i| score(i).is_finite())
                .map(|&i| {
                    let c = &batch[i];
                    let mut v = c.p.to_vec();
                    v.push(c.speed_mps);
                    v.extend(c.via.iter().flatten());
                    v
                })
                .collect();
            if elite.is_empty() {
                continue;
            }
            let dim = elite[0].len();
            let k = elite.len() as f64;
            let mut mean = vec![0.0; dim];
            let mut std = vec![0.0; dim];
            for e in &elite {
                for j in 0..dim {
                    mean[j] += e[j] / k;
                }
            }
            for e in &elite {
                for j in 0..dim {
                    std[j] += (e[j] - mean[j]).powi(2) / k;
                }
            }
            // Floors keep the search alive; smoothing keeps one lucky batch from collapsing it.
            let floor = |j: usize| if j == D { 0.03 } else { 0.02 };
            let (old_m, old_s) = self.gaussians[n_via]
                .clone()
                .unwrap_or((mean.clone(), vec![0.15; dim]));
            for j in 0..dim {
                std[j] = (0.7 * std[j].sqrt() + 0.3 * old_s[j]).max(floor(j));
                mean[j] = 0.7 * mean[j] + 0.3 * old_m[j];
            }
            self.gaussians[n_via] = Some((mean, std));
        }
    }
}
