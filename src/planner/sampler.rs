//! The sampler of pseudo-goal candidates (p, via points, g, speed): p just outside the
//! contact region C, g = X_a(g), the speed of the contact phase, and up to two via points
//! (the paper's future work: contact phases that are not straight).
//!
//! Beyond the paper's blind resampling, it learns from each failed batch: a cross-entropy
//! refinement fits a Gaussian to the best quarter of the batch (by tip error) and draws the
//! next batch from it, so far fewer rollouts are needed than with uniform resampling. The
//! straight contact phase is tried alone first; after `straight_batches` batches without a
//! plan, every batch also holds one- and two-via candidates, each kind refined on its own.
//! Via points join from the first batch where no straight phase can trail the part in (or
//! none can be drawn), and after it where none came within [`STRAIGHT_HOPELESS`]
//! tolerances. Half the via candidates follow the part's corridor ([`Keepout::Part`]): the
//! free space it can pass through hanging, not the bounds at large.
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
use super::rrt::{self, RrtParams};
use crate::sim::{Candidate, Deadline, Outcome, Status};
use crate::world::geometry::{dist, norm, sub, Aabb, Grid, Point};
use crate::world::region::{Keepout, Region};
use rand::{Rng, SeedableRng};
use rand_distr::{Distribution, StandardNormal};

/// Sampler parameters.
#[derive(Debug, Clone, serde::Serialize)]
pub struct SamplerParams {
    /// Candidates per batch. Default 8.
    pub batch_size: usize,
    /// Batches between widenings of the draw ([`Sampler::widen`]; the search itself goes
    /// on until the time limit or the rollout cap). Default 40.
    pub max_batches: usize,
    /// p lies at most this far outside C, m. Default 0.2.
    pub band_m: f64,
    /// Range of the contact phase's speed, m/s. Default 0.1 .. 0.6.
    pub speed_range_mps: [f64; 2],
    /// Fraction of a batch kept as elite for the refinement. Default 0.25.
    pub elite_fraction: f64,
    /// Use the cross-entropy refinement (false: the paper's uniform resampling). Default true.
    pub refine: bool,
    /// Batches of straight contact phases only, before via points join. Default 4. They
    /// join after the first batch if no straight phase landed within
    /// [`STRAIGHT_HOPELESS`] tolerances of the goal tip.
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

/// The most via points a contact phase gets, however wide the draw grows
/// ([`Sampler::widen`]).
pub const MAX_VIA: usize = 4;

/// Draws of a corridor's end w before giving up on it ([`Sampler::corridor_via`]).
const CORRIDOR_END_DRAWS: usize = 400;

/// Ends w found, of which the one the part trails best from is kept.
const CORRIDOR_ENDS: usize = 8;

/// What the straight contact phases of a scene can do ([`Sampler::probe_straight`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Straight {
    /// Some trail the part into place: they go first, via points join later.
    Trailing,
    /// None does: via points join from the first batch.
    Untrailing,
    /// None can be drawn (the leg p -> g is blocked from every p): only via points.
    None,
}

/// Straight draws judged by [`Sampler::probe_straight`].
pub const UNTRAILING_PROBES: usize = 16;

/// The seed of [`Sampler::probe_straight`]'s stream: the scene's judgement, not a plan's.
const PROBE_SEED: u64 = 16;

/// A straight contact phase whose tip ends farther than this many tolerances off says
/// the goal needs via points: they join after the first batch (the cubby's straight
/// phases all end with the lean mirrored, 0.73 m off).
pub const STRAIGHT_HOPELESS: f64 = 5.0;

/// The corridor's RRT: short, as its via points are only a draw.
fn corridor_rrt() -> RrtParams {
    RrtParams {
        step_m: 0.1,
        goal_bias: 0.2,
        max_iterations: 1000,
        shortcut_attempts: 0,
    }
}

/// Mean and standard deviation of (p, speed, via_1, ...), each point's D coordinates.
type Gaussian = (Vec<f64>, Vec<f64>);

/// Draws batches of candidates and refines its distribution from their outcomes.
#[derive(Debug, Clone)]
pub struct Sampler<const D: usize = 2> {
    params: SamplerParams,
    goal: Point<D>,
    /// One Gaussian per number of via points, once refined.
    gaussians: [Option<Gaussian>; MAX_VIA + 1],
    batches: usize,
    /// Unit vector from the actuated goal towards the goal tip: where the part should lie.
    trail: Option<Point<D>>,
    /// The least tip error of a straight contact phase rolled out so far, m.
    straight_best_m: f64,
    /// [`Sampler::probe_straight`], judged before the first batch and after a widening.
    straight: Straight,
    /// Whether `straight` was judged for the draw as it is.
    probed: bool,
    /// Where a path from the start outside C reaches, once a failed RRT to a p in one of
    /// its pockets showed it of use ([`Sampler::avoid_pockets`]).
    reached: Option<Grid<D>>,
    /// That map, computed at the first failed RRT.
    flood: Option<Grid<D>>,
    /// [`STRAIGHT_HOPELESS`] tolerances, m (set by [`Sampler::update`]): a kind of
    /// candidate whose best came no nearer is not refined (its Gaussian would centre on
    /// misses), but drawn afresh.
    hopeless_m: f64,
    /// Where the motion starts and the speed limit: with it, uniform candidates are
    /// ordered by the motion they would make, the shortest first ([`Sampler::with_motion`]).
    motion: Option<(Point<D>, f64)>,
}

/// In a motion-ordered batch, uniform candidates trailing the part at least this well (the
/// cosine, [`Sampler::trail_score`]) go first, shortest motion first: of them 94 of 94
/// landed on the pendulum (the module notes), and they lay the part in place where the
/// ones arriving from above strike it (on the pendulum from rest at p at 0.8 m/s: 12-24 N
/// at cosines 0.45-0.75, 150-600 N at 0-0.35).
pub const TRAILING: f64 = 0.5;

/// A uniform candidate whose contact phase arrives from farther than this against the
/// part's trail goes last in a motion-ordered batch: of such candidates 4 of 706 landed.
pub const AGAINST_TRAIL: f64 = -0.5;

impl<const D: usize> Sampler<D> {
    /// A sampler aiming at the actuated goal `goal`.
    pub fn new(params: SamplerParams, goal: Point<D>) -> Sampler<D> {
        Sampler {
            params,
            goal,
            gaussians: Default::default(),
            batches: 0,
            straight_best_m: f64::INFINITY,
            straight: Straight::Trailing,
            probed: false,
            reached: None,
            flood: None,
            hopeless_m: f64::INFINITY,
            trail: None,
            motion: None,
        }
    }

    /// The sampler, ordering uniform candidates by the motion they would make from `from`
    /// at speed limit `v` ([`motion_estimate_s`]), the shortest first, in three tiers of
    /// trail: trailing ([`TRAILING`]) first, those far against the trail
    /// ([`AGAINST_TRAIL`]) last. Before anything is learned, every other uniform slot keeps
    /// the first of a few draws in that order.
    pub fn with_motion(mut self, from: Point<D>, v: f64) -> Sampler<D> {
        self.motion = Some((from, v));
        self
    }

    /// The key a uniform candidate is ordered by (lower first): with
    /// [`Sampler::with_motion`] its motion (s) behind its [`Sampler::tier`]; else the
    /// trail score, negated.
    fn order_key(&self, c: &Candidate<D>) -> f64 {
        match self.motion {
            Some((from, v)) => motion_estimate_s(c, from, v) + self.tier(c),
            None => -self.trail_score(c),
        }
    }

    /// How well `c` trails the part, as an offset to order by: 0 for trailing candidates
    /// ([`TRAILING`]), 1000 for the middle, a million far against the trail
    /// ([`AGAINST_TRAIL`]).
    pub fn tier(&self, c: &Candidate<D>) -> f64 {
        let trail = self.trail_score(c);
        if trail >= TRAILING {
            0.0
        } else if trail >= AGAINST_TRAIL {
            1e3
        } else {
            1e6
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
        self.trail_from(*c.via.last().unwrap_or(&c.p))
    }

    /// [`Sampler::trail_score`] of a last leg from `w`.
    fn trail_from(&self, w: Point<D>) -> f64 {
        let Some(t) = self.trail else { return 0.0 };
        let from = sub(w, self.goal);
        let n = norm(from);
        if n < 1e-12 {
            return 0.0;
        }
        (0..D).map(|k| from[k] * t[k]).sum::<f64>() / n
    }

    /// True if p is in the band just outside C and the contact phase through `via` keeps
    /// the carrier off the obstacles (the part may enter C; the robot may not).
    fn admissible(&self, region: &Region<D>, p: Point<D>, via: &[Point<D>]) -> bool {
        if !self.in_band(region, p) {
            return false;
        }
        let mut path = vec![p];
        path.extend_from_slice(via);
        path.push(self.goal);
        region.path_free(&path, Keepout::Obstacles)
    }

    /// True if p is in the band just outside C, and not in a pocket the path from the
    /// start cannot enter ([`Sampler::avoid_pockets`]).
    fn in_band(&self, region: &Region<D>, p: Point<D>) -> bool {
        let d = region.obstacle_distance(p);
        region.in_bounds(p)
            && d > region.reach_m
            && d <= region.reach_m + self.params.band_m
            && self
                .reached
                .as_ref()
                .is_none_or(|g| !region.in_pocket(g, p))
    }

    /// From now on, draws no p in a pocket outside C that no path from `from` enters
    /// ([`Region::reached_outside_c`]): told when an RRT to a pseudo goal found no path
    /// (where a drawn p lies beyond C from the start, each such RRT runs to its cap).
    pub fn avoid_pockets(&mut self, region: &Region<D>, from: Point<D>, failed: Point<D>) {
        let grid = self
            .flood
            .get_or_insert_with(|| region.reached_outside_c(from));
        // Only a failure the map explains turns it on: a p of a pocket it did not reach,
        // with somewhere reached (a start on C's edge reaches no cell's centre).
        if self.reached.is_none() && grid.ok.iter().any(|&ok| ok) && region.in_pocket(grid, failed)
        {
            self.reached = Some(grid.clone());
        }
    }

    /// How much farther from g than the point before a via point may lie: half the
    /// part's reach (a rope carried over a bar to the far side of the goal first).
    fn via_slack(region: &Region<D>) -> f64 {
        0.5 * region.reach_m
    }

    /// Via points drawn uniformly in the bounds, each no farther from g than the point
    /// before, give or take [`Sampler::via_slack`].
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
            if dist(w, self.goal) > dist(from, self.goal) + Self::via_slack(region) {
                break; // rejected below: the list is then short
            }
            from = w;
        }
        via
    }

    /// Via points through the corridor the part can pass hanging ([`Keepout::Part`]), the
    /// part's free space inside C rather than the bounds at large: an end w in C with the
    /// part clear of the obstacles and a carrier-free leg on to g, reached from p straight
    /// or by a short RRT inside the corridor, its path reduced. None if no such w was
    /// drawn or reached, or its path needs more than [`MAX_VIA`] points.
    fn corridor_via<R: Rng>(
        &self,
        region: &Region<D>,
        p: Point<D>,
        rng: &mut R,
    ) -> Option<Vec<Point<D>>> {
        let free = |a: Point<D>, b: Point<D>| region.segment_free(a, b, Keepout::Part);
        // Within two reaches of g, where the part is laid in place from.
        let r = 2.0 * region.reach_m;
        let near = Aabb {
            min: std::array::from_fn(|k| (self.goal[k] - r).max(region.bounds.min[k])),
            max: std::array::from_fn(|k| (self.goal[k] + r).min(region.bounds.max[k])),
        };
        let w = (0..CORRIDOR_END_DRAWS)
            .map(|_| near.sample(rng))
            .filter(|&w| {
                region.in_contact_region(w)
                    && free(w, w)
                    && region.segment_free(w, self.goal, Keepout::Obstacles)
            })
            .take(CORRIDOR_ENDS)
            .max_by(|&a, &b| self.trail_from(a).total_cmp(&self.trail_from(b)))?;
        if free(p, w) {
            return Some(vec![w]);
        }
        // The tree grows in the box round p and the ends' box, not the whole workspace.
        let grow = Aabb {
            min: std::array::from_fn(|k| near.min[k].min(p[k])),
            max: std::array::from_fn(|k| near.max[k].max(p[k])),
        };
        let path = rrt::plan(p, w, &grow, &free, &corridor_rrt(), rng, Deadline::NONE).ok()?;
        let points = rrt::reduce(path.waypoints, &free);
        (points.len() - 1 <= MAX_VIA).then(|| points[1..].to_vec())
    }

    fn uniform<R: Rng>(
        &self,
        region: &Region<D>,
        n_via: usize,
        rng: &mut R,
    ) -> Option<Candidate<D>> {
        let [lo, hi] = self.params.speed_range_mps;
        // Half the via candidates follow the part's corridor, half are drawn blind (a
        // corridor of the rest posture misses a part that swings or drapes through).
        let mut corridor = n_via > 0 && !region.part.is_empty() && rng.gen_bool(0.5);

        for _ in 0..10_000 {
            let p = region.bounds.sample(rng);
            if corridor {
                // The straight leg p -> g may be blocked: the corridor goes round.
                if !self.in_band(region, p) {
                    continue;
                }
                // One try; on a miss the slot is drawn blind.
                corridor = false;
                match self.corridor_via(region, p, rng) {
                    Some(via) if self.admissible(region, p, &via) => {
                        return Some(Candidate {
                            p,
                            via,
                            g: self.goal,
                            speed_mps: rng.gen_range(lo..=hi),
                        });
                    }
                    _ => continue,
                }
            }
            let via = if n_via > 0 {
                let v = self.uniform_via(region, p, n_via, rng);
                let last = *v.last().expect("n_via > 0");
                if v.len() != n_via
                    || dist(last, self.goal) > dist(p, self.goal) + Self::via_slack(region)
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
        let most = self.params.max_via.min(MAX_VIA);
        let hopeless = self.straight_hopeless();
        let early = self.straight != Straight::Trailing;
        if (self.batches < self.params.straight_batches && !early) || most == 0 {
            return 0;
        }
        if self.straight == Straight::None {
            // No straight phase can be drawn: every slot goes round.
            return 1 + i % most;
        }
        // Half straight (a quarter if no straight phase came near), a quarter with one via
        // point (half), a quarter with two; with more allowed (a widened draw), the last
        // quarter takes 2.. of them in turn.
        match i % 4 {
            0 => 0,
            1 if !hopeless => 0,
            1 | 2 => 1,
            _ if most <= 2 => most,
            _ => 2 + (i / 4) % (most - 1),
        }
    }

    /// True once a batch was rolled out and no straight contact phase came within
    /// [`STRAIGHT_HOPELESS`] tolerances of the goal tip.
    fn straight_hopeless(&self) -> bool {
        self.straight_best_m.is_finite() && self.straight_best_m > self.hopeless_m
    }

    /// What straight contact phases can be drawn: whether none trails the part into place
    /// ([`TRAILING`]; the trailing ones are those that land), or none can be drawn at all
    /// (the leg p -> g blocked from every p, as under a deep lip): judged on up to
    /// [`UNTRAILING_PROBES`] uniform draws of a fixed stream (the scene's, not the seed's).
    /// Via points then join from the first batch (the cubby, whose opening faces the wrong
    /// way).
    fn probe_straight(&self, region: &Region<D>) -> Straight {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(PROBE_SEED);
        for _ in 0..UNTRAILING_PROBES {
            match self.uniform(region, 0, &mut rng) {
                None => return Straight::None,
                Some(c) if self.trail.is_none() || self.trail_score(&c) >= TRAILING => {
                    return Straight::Trailing
                }
                Some(_) => {}
            }
        }
        Straight::Untrailing
    }

    /// Widens the draw, for a search that found nothing in its batches so far and has
    /// time left: p up to half as far out again from C, the speeds down to a sixth of the
    /// lowest and up to `v_max`, one via point more (at most [`MAX_VIA`]) from the next
    /// batch on, and what was learned forgotten (the search starts afresh wider).
    pub fn widen(&mut self, v_max: f64) {
        let p = &mut self.params;
        p.band_m *= 1.5;
        p.speed_range_mps = [p.speed_range_mps[0] / 6.0, v_max.max(p.speed_range_mps[1])];
        p.max_via = (p.max_via + 1).min(MAX_VIA);
        p.straight_batches = self.batches;
        self.gaussians = Default::default();
        self.probed = false;
    }

    /// The next batch. `None` if the band just outside C holds no admissible point (C
    /// covers the whole workspace). Once refined, a quarter of each batch is still drawn
    /// uniformly, so a misleading elite cannot trap the search.
    pub fn next_batch<R: Rng>(
        &mut self,
        region: &Region<D>,
        rng: &mut R,
    ) -> Option<Vec<Candidate<D>>> {
        if !self.probed {
            // Before the first batch, and again once the draw widened.
            self.straight = self.probe_straight(region);
            self.probed = true;
        }
        let explore = self.params.batch_size / 4;
        let trail_first =
            self.params.trail_first && (self.trail.is_some() || self.motion.is_some());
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
                        // Straight slots only: a via draw costs more, and a corridor's end
                        // is already the best trailing of several.
                        let tries = if trail_first
                            && n_via == 0
                            && self.gaussians[n_via].is_none()
                            && i % 2 == 1
                        {
                            TRAIL_DRAWS
                        } else {
                            1
                        };
                        (0..tries)
                            .filter_map(|_| self.uniform(region, n_via, rng))
                            // (max of the negated key: the last of equal ones, as ever.)
                            .max_by(|a, b| (-self.order_key(a)).total_cmp(&-self.order_key(b)))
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
                    self.order_key(c)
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
        for (c, o) in batch.iter().zip(outcomes) {
            // A straight phase rolled out; one that never ended counts as far.
            if c.via.is_empty() {
                let e = if o.tip_error_m.is_finite() {
                    o.tip_error_m
                } else {
                    f64::MAX
                };
                self.straight_best_m = self.straight_best_m.min(e);
            }
        }
        self.hopeless_m = STRAIGHT_HOPELESS * tolerance_m;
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
            // A contact phase that knocked the carrier off its path struck the part.
            let struck = if o.struck(tolerance_m) {
                tolerance_m
            } else {
                0.0
            };
            tip + o.base_error_m + unsettled + struck
        };
        for n_via in 0..=MAX_VIA {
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
            // No candidate of this kind came near: its Gaussian would centre on misses.
            let near = tolerance_m <= 0.0
                || order
                    .iter()
                    .any(|&i| outcomes[i].tip_error_m <= self.hopeless_m);
            if elite.is_empty() || !near {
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

/// The motion `c` makes from `from` at speed limit `v` (a lower bound: straight to p at
/// `v`, then its contact phase at its own speed), s: what the sampler orders by.
pub fn motion_estimate_s<const D: usize>(c: &Candidate<D>, from: Point<D>, v: f64) -> f64 {
    let cross: f64 = c.polyline().windows(2).map(|w| dist(w[0], w[1])).sum();
    dist(from, c.p) / v + cross / c.speed_mps.max(1e-9)
}

// A `Region` with obstacles needs a `Solid`, which only `Solid::of_geom` (a MuJoCo model
// and data) can make: these tests cover the sampler's pure parts, and `next_batch` only
// where the band is empty.
#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::Stop;
    use crate::world::geometry::Aabb;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    const GOAL: Point<2> = [0.0, 0.0];

    fn cand(p: Point<2>, via: Vec<Point<2>>, speed_mps: f64) -> Candidate<2> {
        Candidate {
            p,
            via,
            g: GOAL,
            speed_mps,
        }
    }

    /// An outcome with these errors and status.
    fn outcome(tip: f64, arrival: f64, status: Status) -> Outcome<2> {
        Outcome {
            steps: 100,
            phases: crate::sim::RolloutPhases {
                dwell: 0,
                contact: 50,
                settle: 50,
            },
            ..Outcome::measured(status, tip, 0.0, arrival, 0.1)
        }
    }

    fn settled(tip: f64) -> Outcome<2> {
        outcome(tip, tip, Status::Settled)
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-12
    }

    /// The square [-1, 1]² with no obstacles: C is empty, and so is the band around it.
    fn open_region() -> Region<2> {
        Region {
            bounds: Aabb {
                min: [-1.0, -1.0],
                max: [1.0, 1.0],
            },
            obstacles: Vec::new(),
            reach_m: 0.05,
            carrier: Vec::new(),
            reachable: None,
            part: Vec::new(),
        }
    }

    #[test]
    fn the_trail_score_is_the_cosine_from_the_part_direction_to_the_last_leg_start() {
        // The part should hang below g.
        let s = Sampler::new(SamplerParams::default(), GOAL).with_trail([0.0, -0.3]);
        let score = |p: Point<2>, via: Vec<Point<2>>| s.trail_score(&cand(p, via, 0.3));
        assert!(close(score([0.0, -0.5], vec![]), 1.0));
        assert!(close(score([0.0, 0.5], vec![]), -1.0));
        assert!(close(score([0.7, 0.0], vec![]), 0.0));
        assert!(close(score([0.2, -0.2], vec![]), 0.5f64.sqrt()));
        // The last via point, not p, is where the last leg comes from.
        assert!(close(score([0.0, 0.5], vec![[0.3, 0.0], [0.0, -0.1]]), 1.0));
        // A last leg starting at g itself has no direction.
        assert_eq!(score([0.0, 0.5], vec![GOAL]), 0.0);
    }

    #[test]
    fn without_a_trail_every_candidate_scores_zero() {
        let plain = Sampler::new(SamplerParams::default(), GOAL);
        let at_goal = Sampler::new(SamplerParams::default(), GOAL).with_trail(GOAL);
        for p in [[0.0, -0.5], [0.3, 0.4], [-1.0, 0.0]] {
            assert_eq!(plain.trail_score(&cand(p, vec![], 0.3)), 0.0);
            assert_eq!(at_goal.trail_score(&cand(p, vec![], 0.3)), 0.0);
        }
    }

    #[test]
    fn via_points_join_after_the_straight_batches_half_one_and_two() {
        let mut s = Sampler::new(SamplerParams::default(), GOAL);
        let counts = |s: &Sampler<2>| (0..8).map(|i| s.via_count(i)).collect::<Vec<_>>();
        assert_eq!(counts(&s), vec![0; 8]);
        s.batches = 3;
        assert_eq!(counts(&s), vec![0; 8]);
        s.batches = 4;
        assert_eq!(counts(&s), vec![0, 0, 1, 2, 0, 0, 1, 2]);
        let mut one = Sampler::new(
            SamplerParams {
                max_via: 1,
                ..SamplerParams::default()
            },
            GOAL,
        );
        one.batches = 10;
        assert_eq!(counts(&one), vec![0, 0, 1, 1, 0, 0, 1, 1]);
        let mut none = Sampler::new(
            SamplerParams {
                max_via: 0,
                ..SamplerParams::default()
            },
            GOAL,
        );
        none.batches = 10;
        assert_eq!(counts(&none), vec![0; 8]);
    }

    #[test]
    fn uniform_via_points_stay_in_bounds_approach_g_and_repeat_per_seed() {
        let region = open_region();
        let s = Sampler::new(SamplerParams::default(), GOAL);
        let p = [0.9, 0.9];
        let (mut full, mut short) = (0, 0);
        for seed in 0..200 {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let via = s.uniform_via(&region, p, 2, &mut rng);
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            assert_eq!(via, s.uniform_via(&region, p, 2, &mut rng));
            assert!(!via.is_empty() && via.len() <= 2);
            assert!(via.iter().all(|&v| region.bounds.contains(v)));
            let mut chain = vec![p];
            chain.extend(&via);
            // Half the reach farther is allowed (the open region's reach is 0.05 m).
            let slack = 0.5 * region.reach_m;
            let closer: Vec<bool> = chain
                .windows(2)
                .map(|w| dist(w[1], GOAL) <= dist(w[0], GOAL) + slack)
                .collect();
            if via.len() == 2 && closer[1] {
                full += 1;
            } else {
                short += 1;
            }
            // Every via point but a last, rejected one is closer to g than the one before.
            let last = closer.len() - 1;
            assert!(closer[..last].iter().all(|&c| c), "seed {seed}: {via:?}");
            if via.len() < 2 {
                assert!(!closer[last], "a short list ends with a farther point");
            }
        }
        assert!(full > 20 && short > 20, "{full} full, {short} short");
    }

    #[test]
    fn a_workspace_without_obstacles_has_no_band_and_so_no_batch() {
        let region = open_region();
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        let mut s = Sampler::new(SamplerParams::default(), GOAL).with_trail([0.0, -0.3]);
        assert!(s.next_batch(&region, &mut rng).is_none());
        // Nor once a Gaussian is learned (its draws fall back on uniform ones).
        let batch = vec![cand([0.1, 0.1], vec![], 0.3), cand([0.2, 0.1], vec![], 0.3)];
        s.update(&batch, &[settled(0.01), settled(0.02)], 0.03, false);
        assert!(s.gaussians[0].is_some());
        assert!(s.next_batch(&region, &mut rng).is_none());
    }

    #[test]
    fn a_lone_success_centres_the_refined_gaussian_on_it() {
        let mut s = Sampler::new(SamplerParams::default(), GOAL);
        let batch: Vec<Candidate<2>> = (0..8)
            .map(|k| {
                cand(
                    [0.1 * k as f64, 0.5 - 0.05 * k as f64],
                    vec![],
                    0.2 + 0.02 * k as f64,
                )
            })
            .collect();
        // Candidate 5 lands; the others stopped early (infinitely far, left out).
        let outcomes: Vec<Outcome<2>> = (0..8)
            .map(|k| {
                if k == 5 {
                    settled(0.004)
                } else {
                    Outcome::stopped(Stop::TimeLimit, 10)
                }
            })
            .collect();
        s.update(&batch, &outcomes, 0.03, true);
        let (mean, std) = s.gaussians[0].clone().expect("refined");
        assert!(s.gaussians[1].is_none() && s.gaussians[2].is_none());
        assert_eq!(mean.len(), 3);
        assert!(close(mean[0], 0.5) && close(mean[1], 0.25) && close(mean[2], 0.3));
        // One elite: no spread of its own, 0.3 of the initial 0.15 is kept.
        assert!(std.iter().all(|&v| close(v, 0.045)), "{std:?}");
        // A second lone success elsewhere: 0.7 new + 0.3 old, spreads at their floors.
        let batch2 = vec![cand([-0.5, 0.5], vec![], 0.5)];
        s.update(&batch2, &[settled(0.001)], 0.03, true);
        let (mean, std) = s.gaussians[0].clone().unwrap();
        assert!(close(mean[0], -0.2) && close(mean[1], 0.425) && close(mean[2], 0.44));
        assert!(close(std[0], 0.02) && close(std[1], 0.02) && close(std[2], 0.03));
    }

    #[test]
    fn the_elite_is_the_best_two_and_unsettled_ones_rank_a_tolerance_worse() {
        let batch = vec![
            cand([0.1, 0.0], vec![], 0.3),
            cand([0.2, 0.0], vec![], 0.3),
            cand([0.4, 0.0], vec![], 0.3),
            cand([0.8, 0.0], vec![], 0.3),
        ];
        let outcomes = vec![
            outcome(0.01, 0.01, Status::StillMoving),
            settled(0.02),
            settled(0.025),
            settled(0.5),
        ];
        let elite_x = |tolerance: f64| {
            let mut s = Sampler::new(SamplerParams::default(), GOAL);
            s.update(&batch, &outcomes, tolerance, false);
            s.gaussians[0].clone().unwrap().0[0]
        };
        // Unsettled counts 0.03 worse: the elite is candidates 1 and 2.
        assert!(close(elite_x(0.03), 0.3));
        // With no penalty, candidates 0 and 1.
        assert!(close(elite_x(0.0), 0.15));
    }

    #[test]
    fn the_funnel_ranks_by_the_worse_of_the_final_and_arrival_tip_errors() {
        let batch = vec![
            cand([0.1, 0.0], vec![], 0.3),
            cand([0.2, 0.0], vec![], 0.3),
            cand([0.4, 0.0], vec![], 0.3),
        ];
        // Candidate 0 ends best but arrived far: a late creep.
        let outcomes = vec![
            outcome(0.01, 0.2, Status::Settled),
            settled(0.02),
            settled(0.03),
        ];
        let elite_x = |funnel: bool| {
            let mut s = Sampler::new(SamplerParams::default(), GOAL);
            s.update(&batch, &outcomes, 0.03, funnel);
            s.gaussians[0].clone().unwrap().0[0]
        };
        assert!(close(elite_x(true), 0.3));
        assert!(close(elite_x(false), 0.15));
    }

    #[test]
    fn each_via_count_is_refined_on_its_own_and_uniform_resampling_learns_nothing() {
        let batch = vec![
            cand([0.1, 0.1], vec![], 0.2),
            cand([0.3, 0.1], vec![], 0.4),
            cand([0.5, 0.5], vec![[0.2, 0.2]], 0.3),
            cand([0.7, 0.5], vec![[0.4, 0.2]], 0.5),
        ];
        let outcomes: Vec<Outcome<2>> = [0.01, 0.02, 0.01, 0.02].map(settled).to_vec();
        let mut s = Sampler::new(SamplerParams::default(), GOAL);
        s.update(&batch, &outcomes, 0.03, false);
        let (m0, _) = s.gaussians[0].clone().unwrap();
        let (m1, _) = s.gaussians[1].clone().unwrap();
        assert!(s.gaussians[2].is_none());
        assert_eq!(m0.len(), 3);
        assert_eq!(m1.len(), 5);
        assert!(close(m0[0], 0.2) && close(m0[2], 0.3));
        // (p, speed, via): only the one-via candidates.
        assert!(close(m1[0], 0.6) && close(m1[1], 0.5) && close(m1[2], 0.4));
        assert!(close(m1[3], 0.3) && close(m1[4], 0.2));
        let mut blind = Sampler::new(
            SamplerParams {
                refine: false,
                ..SamplerParams::default()
            },
            GOAL,
        );
        blind.update(&batch, &outcomes, 0.03, false);
        assert!(blind.gaussians.iter().all(Option::is_none));
    }
}
