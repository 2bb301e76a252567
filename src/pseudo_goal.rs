//! The sampler of pseudo-goal candidates (p, g, speed): p just outside the contact region C,
//! g = X_a(g), and the speed of the p -> g motion.
//!
//! Beyond the paper's blind resampling, it learns from each failed batch: a cross-entropy
//! refinement fits a Gaussian to the best quarter of the batch (by tip error) and draws the
//! next batch from it, so far fewer rollouts are needed than with uniform resampling.
use crate::geometry::Point;
use crate::region::Region;
use crate::rollout::{Candidate, Outcome, Status};
use rand::Rng;
use rand_distr::{Distribution, StandardNormal};

/// Sampler parameters.
#[derive(Debug, Clone, serde::Serialize)]
pub struct SamplerParams {
    /// Candidates per batch. Default 16.
    pub batch_size: usize,
    /// Batches before giving up. Default 40.
    pub max_batches: usize,
    /// p lies at most this far outside C, m. Default 0.2.
    pub band_m: f64,
    /// Range of the p -> g speed, m/s. Default 0.1 .. 0.6.
    pub speed_range_mps: [f64; 2],
    /// Fraction of a batch kept as elite for the refinement. Default 0.25.
    pub elite_fraction: f64,
    /// Use the cross-entropy refinement (false: the paper's uniform resampling). Default true.
    pub refine: bool,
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
        }
    }
}

/// Draws batches of candidates and refines its distribution from their outcomes.
#[derive(Debug, Clone)]
pub struct Sampler {
    params: SamplerParams,
    goal: Point,
    /// Mean and standard deviation of (p_x, p_z, speed) once refined.
    gaussian: Option<([f64; 3], [f64; 3])>,
}

impl Sampler {
    /// A sampler aiming at the actuated goal `goal`.
    pub fn new(params: SamplerParams, goal: Point) -> Sampler {
        Sampler {
            params,
            goal,
            gaussian: None,
        }
    }

    fn in_band(&self, region: &Region, p: Point) -> bool {
        let d = region.obstacle_distance(p);
        region.in_bounds(p)
            && d > region.reach_m
            && d <= region.reach_m + self.params.band_m
            && region.segment_reachable(p, self.goal)
    }

    fn uniform<R: Rng>(&self, region: &Region, rng: &mut R) -> Option<Candidate> {
        let b = &region.bounds;
        let [lo, hi] = self.params.speed_range_mps;
        for _ in 0..10_000 {
            let p = [
                rng.gen_range(b.min[0]..=b.max[0]),
                rng.gen_range(b.min[1]..=b.max[1]),
            ];
            if self.in_band(region, p) {
                return Some(Candidate {
                    p,
                    g: self.goal,
                    speed_mps: rng.gen_range(lo..=hi),
                });
            }
        }
        None
    }

    fn gaussian<R: Rng>(
        &self,
        region: &Region,
        mean: [f64; 3],
        std: [f64; 3],
        rng: &mut R,
    ) -> Option<Candidate> {
        let [lo, hi] = self.params.speed_range_mps;
        for _ in 0..200 {
            let mut x = [0.0; 3];
            for k in 0..3 {
                let n: f64 = StandardNormal.sample(rng);
                x[k] = mean[k] + std[k] * n;
            }
            let p = [x[0], x[1]];
            if self.in_band(region, p) {
                return Some(Candidate {
                    p,
                    g: self.goal,
                    speed_mps: x[2].clamp(lo, hi),
                });
            }
        }
        self.uniform(region, rng)
    }

    /// The next batch. `None` if the band just outside C holds no admissible point (C
    /// covers the whole workspace). Once refined, a quarter of each batch is still drawn
    /// uniformly, so a misleading elite cannot trap the search.
    pub fn next_batch<R: Rng>(&self, region: &Region, rng: &mut R) -> Option<Vec<Candidate>> {
        let explore = self.params.batch_size / 4;
        (0..self.params.batch_size)
            .map(|i| match self.gaussian {
                Some((m, s)) if self.params.refine && i >= explore => {
                    self.gaussian(region, m, s, rng)
                }
                _ => self.uniform(region, rng),
            })
            .collect()
    }

    /// Learns from a batch: refits the Gaussian to its elite (lowest tip + base error; an
    /// outcome that never came to rest scores a further `tolerance_m` worse).
    pub fn update(&mut self, batch: &[Candidate], outcomes: &[Outcome], tolerance_m: f64) {
        if !self.params.refine || batch.is_empty() {
            return;
        }
        let mut order: Vec<usize> = (0..batch.len()).collect();
        let score = |i: usize| {
            let o = &outcomes[i];
            let unsettled = if o.status == Status::Settled {
                0.0
            } else {
                tolerance_m
            };
            o.tip_error_m + o.base_error_m + unsettled
        };
        order.sort_by(|&a, &b| score(a).total_cmp(&score(b)).then(a.cmp(&b)));
        let n = ((batch.len() as f64 * self.params.elite_fraction).ceil() as usize)
            .max(2)
            .min(batch.len());
        let elite: Vec<[f64; 3]> = order[..n]
            .iter()
            .filter(|&&i| score(i).is_finite())
            .map(|&i| [batch[i].p[0], batch[i].p[1], batch[i].speed_mps])
            .collect();
        if elite.is_empty() {
            return;
        }
        let k = elite.len() as f64;
        let mut mean = [0.0; 3];
        let mut std = [0.0; 3];
        for e in &elite {
            for j in 0..3 {
                mean[j] += e[j] / k;
            }
        }
        for e in &elite {
            for j in 0..3 {
                std[j] += (e[j] - mean[j]).powi(2) / k;
            }
        }
        // Floors keep the search alive; smoothing keeps one lucky batch from collapsing it.
        let floor = [0.02, 0.02, 0.03];
        let (old_m, old_s) = self.gaussian.unwrap_or((mean, [0.15, 0.15, 0.15]));
        for j in 0..3 {
            std[j] = (0.7 * std[j].sqrt() + 0.3 * old_s[j]).max(floor[j]);
            mean[j] = 0.7 * mean[j] + 0.3 * old_m[j];
        }
        self.gaussian = Some((mean, std));
    }
}
