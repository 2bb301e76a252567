//! RRT-underactuated from the real state at p (issue 34), the default: the search of
//! [`super::search`] with a policy that accepts a plan on the state its whole-plan
//! simulation actually reaches at p. The legs to p fly at the limits (shaped for a lightly
//! damped part, so that it arrives nearly still) and the contact phase starts on arrival,
//! with no wait for rest. Rollouts from rest at p only screen candidates; the plan is
//! accepted on its whole-plan simulation alone, which must also lay the part in place
//! gently, X_a on its path.
//!
//! A plan that misses leaves its state at p: the contact phase is tried again from there
//! ([`VARIANTS`]: slower, after the part calms, after it rests as the paper's rule) before
//! the next candidate. Candidates are drawn fast and ordered by the motion they make, the
//! shortest first (the sampler's motion order): the search prefers the quickest crossing
//! that lands.
use super::failure::{Problem, RobustHint};
use super::flown::Flown;
use super::plan::PlanError;
use super::policy::Policy;
pub use super::real_state_params::RealStateParams;
use super::verify::{self, into_verified, Approach, AtP, Started, Verified};
use crate::mujoco::{self, Data};
use crate::robust::RobustReport;
use crate::sim::{pool, Candidate, Deadline, Outcome, Sim, Stop};
use crate::world::geometry::Point;
use crate::world::rest::Rest;
use crate::world::scene::Scene;
use crate::world::shaping::{Mode, Shaper};

/// How a contact phase is tried again from the state its plan reached at p: the speed,
/// as a fraction of the candidate's, and the wait before the crossing starts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Variant {
    /// The crossing's speed over the candidate's.
    pub speed_factor: f64,
    /// The wait at p first.
    pub wait: Wait,
}

/// The wait at p before a variant's crossing.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Wait {
    /// None: the crossing starts at once.
    None,
    /// Until the part is calm ([`Rest::calm`]), at most the scene's dwell.
    Calm,
    /// Until at rest (the paper's rule), at most the scene's dwell.
    Rest,
}

/// The variants tried, in this order (the quickest motion first): slower at once, after
/// the part calms, after it rests as the paper's rule (at the candidate's speed and
/// slower).
pub const VARIANTS: [Variant; 6] = [
    Variant {
        speed_factor: 0.6,
        wait: Wait::None,
    },
    Variant {
        speed_factor: 1.0,
        wait: Wait::Calm,
    },
    Variant {
        speed_factor: 0.6,
        wait: Wait::Calm,
    },
    Variant {
        speed_factor: 1.0,
        wait: Wait::Rest,
    },
    Variant {
        speed_factor: 0.5,
        wait: Wait::Rest,
    },
    Variant {
        speed_factor: 0.3,
        wait: Wait::Rest,
    },
];

/// A landed plan's tip error, as a fraction of the tolerance, above which its end is
/// polished ([`RealState::polish`]).
pub const POLISH_ABOVE: f64 = 0.1;

/// The moves of the end tried, as fractions of the tip's error (against it), at most half
/// the tolerance: one round of a 2-thread pool. Of [1.0, 0.6, 1.6, 2.4] (two rounds), 1.6
/// laid the tip closest on 20 of 20 pendulum seeds (capped at half the tolerance, as 2.4)
/// and 6 of 10 UR5 seeds, 1.0 on the rest.
pub const POLISH_GAINS: [f64; 2] = [1.6, 1.0];

/// The least gain, as a fraction of the tip's error, for which a polished end is kept.
pub const POLISH_GAIN_MIN: f64 = 0.1;

/// The policy of the real-state search.
pub struct RealState {
    approach: Approach,
    threads: usize,
    /// The hardest a plan may press the part on the obstacles, N.
    gentle_n: f64,
    /// Whether the last plan verified was gentle and on its path.
    last_gentle: bool,
    /// [`RealStateParams::polish`].
    polish: bool,
    /// The scene's tolerance, m: a rollout whose X_a strayed farther from its contact
    /// phase's path (the part struck, not laid) is not tried.
    tolerance_m: f64,
}

impl RealState {
    /// The policy for `scene` with `params`, its refinements over `threads` workers.
    pub fn new<const D: usize>(scene: &Scene<D>, params: &RealStateParams, threads: usize) -> Self {
        let light: Vec<Mode> = scene
            .modes
            .iter()
            .copied()
            .filter(|m| m.zeta < params.shape_below_zeta)
            .collect();
        let shaper = Shaper::zv_all(&light);
        RealState {
            approach: Approach {
                blend: shaper.is_none(),
                shaper,
                wait_at_p: false,
            },
            threads,
            gentle_n: (params.gentle_weights * scene.part_weight_n()).max(params.gentle_floor_n),
            last_gentle: true,
            polish: params.polish,
            tolerance_m: scene.tolerance_m,
        }
    }

    /// Whether `v` landed with X_a flown within the tolerance of its commanded `waypoints`
    /// (a part struck into place knocks the carrier off its path; one laid there does
    /// not), and, if `gentle`, pressing the part on the obstacles at most `gentle_n`.
    fn accepts<const D: usize>(
        &self,
        v: &Verified<D>,
        waypoints: &[Point<D>],
        tol: f64,
        gentle: bool,
    ) -> bool {
        let landed = v.outcome.within(tol, tol) && v.outcome.robot_contact_n == 0.0;
        landed
            && (!gentle || v.effort.part_obstacle_peak_n <= self.gentle_n)
            && Flown::measure(
                waypoints,
                v.path_curve.as_deref(),
                &v.rows,
                v.phases,
                v.effort.clone(),
            )
            .max_deviation_m
                <= tol
    }

    /// `c`'s contact phase tried again from the state `v` reached at p ([`VARIANTS`],
    /// over the pool, up to the first accepted): that simulation, with the candidate as
    /// flown.
    fn refine<const D: usize>(
        &self,
        scene: &Scene<D>,
        c: &Candidate<D>,
        v: &Verified<D>,
        waypoints: &[Point<D>],
        deadline: Deadline,
    ) -> Option<(Verified<D>, Wait)> {
        let at = v.at_p.as_ref()?;
        let tol = scene.tolerance_m;
        let runs: Vec<(Candidate<D>, Variant)> = VARIANTS
            .iter()
            .map(|&variant| (c.clone(), variant))
            .collect();
        let runs = self.each_from_p(scene, at, &runs, &v.initial_qpos, deadline, |prefix| {
            matches!(prefix.last(), Some(Some(v)) if self.accepts(v, waypoints, tol, true))
        });
        // The first gentle run; else the first on its path (a scene whose part must press
        // hard, as into a cubby, still plans, its force reported).
        let runs: Vec<(usize, Verified<D>)> = runs
            .into_iter()
            .enumerate()
            .filter_map(|(i, r)| Some((i, r??)))
            .collect();
        let pick = runs
            .iter()
            .position(|(_, r)| self.accepts(r, waypoints, tol, true))
            .or_else(|| {
                runs.iter()
                    .position(|(_, r)| self.accepts(r, waypoints, tol, false))
            })?;
        let tried = runs[..pick].iter().fold((0, 0), |(n, s), (_, r)| {
            (n + 1, s + r.rows.len() - at.path_end)
        });
        let (i, mut r) = runs.into_iter().nth(pick)?;
        r.refined = Some(Candidate {
            speed_mps: c.speed_mps * VARIANTS[i].speed_factor,
            ..c.clone()
        });
        r.retries = tried;
        Some((r, VARIANTS[i].wait))
    }

    /// The whole-plan simulation from its state at p `at`, gone on as each of `runs`
    /// (a candidate and its variant), over the pool, up to the first prefix `stop` takes.
    fn each_from_p<const D: usize>(
        &self,
        scene: &Scene<D>,
        at: &AtP<D>,
        runs: &[(Candidate<D>, Variant)],
        initial_qpos: &[f64],
        deadline: Deadline,
        stop: impl Fn(&[Option<Verified<D>>]) -> bool + Sync,
    ) -> Vec<Option<Option<Verified<D>>>> {
        pool::map_until_with(
            runs.len(),
            self.threads,
            || None,
            |data: &mut Option<Data>, i, cut| {
                if data.is_none() {
                    *data = Data::new(&scene.model).ok();
                }
                let passed = || cut.passed();
                let (c, variant) = &runs[i];
                let initial = initial_qpos.to_vec();
                Some(from_p(
                    scene,
                    data.as_mut()?,
                    at,
                    c,
                    *variant,
                    initial,
                    deadline,
                    &passed,
                ))
            },
            stop,
        )
    }

    /// `v`, a plan of `c` (after `wait` at p) that landed with its tip off the goal tip,
    /// flown again from its state at p `at` with its end moved against the tip's error
    /// ([`POLISH_GAINS`], at most half the tolerance): the one accepted whose tip lands
    /// closest, if closer by a tenth. With X_a held at g the part's pose is fixed by what
    /// it leans on, so the tip's error there is the scene's (7 mm on the pendulum); a
    /// base a few millimetres off g, within its tolerance, lays it nearer.
    #[allow(clippy::too_many_arguments)]
    fn polish<const D: usize>(
        &self,
        scene: &Scene<D>,
        c: &Candidate<D>,
        wait: Wait,
        v: &Verified<D>,
        at: &AtP<D>,
        path: &[Point<D>],
        deadline: Deadline,
    ) -> Option<Verified<D>> {
        let tol = scene.tolerance_m;
        let e: Point<D> = std::array::from_fn(|k| v.outcome.tip[k] - scene.goal_tip[k]);
        let err = crate::world::geometry::norm(e);
        if !self.polish || err <= POLISH_ABOVE * tol {
            return None;
        }
        let ends: Vec<Candidate<D>> = POLISH_GAINS
            .iter()
            .map(|&k| {
                let scale = (k * err).min(0.5 * tol) / err;
                Candidate {
                    g: std::array::from_fn(|i| c.g[i] - scale * e[i]),
                    ..c.clone()
                }
            })
            .collect();
        let variant = Variant {
            speed_factor: 1.0,
            wait,
        };
        let runs: Vec<(Candidate<D>, Variant)> =
            ends.iter().map(|e| (e.clone(), variant)).collect();
        let runs = self.each_from_p(scene, at, &runs, &v.initial_qpos, deadline, |_| false);
        let (i, mut best) = runs
            .into_iter()
            .enumerate()
            .filter_map(|(i, r)| Some((i, r??)))
            .filter(|(i, r)| self.accepts(r, &plan_waypoints(scene, path, &ends[*i]), tol, true))
            .min_by(|a, b| a.1.outcome.tip_error_m.total_cmp(&b.1.outcome.tip_error_m))?;
        if best.outcome.tip_error_m > (1.0 - POLISH_GAIN_MIN) * v.outcome.tip_error_m {
            return None;
        }
        best.refined = Some(ends[i].clone());
        best.retries = v.retries;
        best.unpolished_tip = Some(v.outcome.tip);
        Some(best)
    }
}

impl<const D: usize> Policy<D> for RealState {
    fn robust(&self) -> bool {
        false
    }

    fn admits(&self, o: &Outcome<D>) -> bool {
        !o.struck(self.tolerance_m)
    }

    fn rank_key(&self, _scene: &Scene<D>, o: &Outcome<D>) -> f64 {
        o.tip_error_m
    }

    fn approach(&self) -> Approach {
        self.approach.clone()
    }

    fn verify<'s>(
        &mut self,
        scene: &'s Scene<D>,
        c: &Candidate<D>,
        _outcome: &mut Outcome<D>,
        path: &[Point<D>],
        started: Option<mujoco::Result<Started<'s, D>>>,
        deadline: Deadline,
    ) -> Result<Result<Verified<D>, Problem>, PlanError> {
        let v = match started.transpose()? {
            Some(Started::Prefix(p)) => verify::complete(scene, p, Some(c), deadline),
            Some(Started::Whole(v)) => v,
            Some(Started::RobustToP(_)) | None => {
                verify::verify_approach(scene, path, Some(c), deadline, &self.approach)?
            }
        };
        let tol = scene.tolerance_m;
        let waypoints = plan_waypoints(scene, path, c);
        let Some(at) = v.at_p.clone() else {
            self.last_gentle = self.accepts(&v, &waypoints, tol, false);
            return Ok(Ok(v));
        };
        let polished = |this: &Self, c: &Candidate<D>, wait, v: Verified<D>| {
            this.polish(scene, c, wait, &v, &at, path, deadline)
                .unwrap_or(v)
        };
        if self.accepts(&v, &waypoints, tol, true) {
            self.last_gentle = true;
            return Ok(Ok(polished(self, c, Wait::None, v)));
        }
        let refined = self.refine(scene, c, &v, &waypoints, deadline);
        // A plan on its path but pressing harder than gentle is kept over its refinements
        // only when none of them is gentle.
        let gentle_refined = refined
            .as_ref()
            .is_some_and(|(r, _)| self.accepts(r, &waypoints, tol, true));
        if !gentle_refined && self.accepts(&v, &waypoints, tol, false) {
            self.last_gentle = true;
            return Ok(Ok(v));
        }
        if let Some((r, wait)) = refined {
            self.last_gentle = true;
            let flown = r.refined.clone().unwrap_or_else(|| c.clone());
            return Ok(Ok(polished(self, &flown, wait, r)));
        }
        // Judged by the search as it is: a miss, or (within the tolerance) a strike.
        self.last_gentle = false;
        Ok(Ok(v))
    }

    fn accept_plan(&mut self, _tolerance_m: f64) -> Result<(), Problem> {
        if self.last_gentle {
            return Ok(());
        }
        Err(Problem::WholePlanMissed(
            "the part was struck into place (harder than it may press on the obstacles, or X_a knocked off its commanded path), and no contact phase tried again from its state at p laid it there".into(),
        ))
    }

    fn report(&self) -> Option<RobustReport> {
        None
    }

    fn hint(&self) -> Option<RobustHint> {
        None
    }
}

/// The plan's commanded polyline: the start if it moves out of C first, the path to p,
/// the via points, g.
fn plan_waypoints<const D: usize>(
    scene: &Scene<D>,
    path: &[Point<D>],
    c: &Candidate<D>,
) -> Vec<Point<D>> {
    let mut w = Vec::new();
    if scene.escape.is_some() {
        w.push(scene.start);
    }
    w.extend_from_slice(path);
    w.extend_from_slice(&c.via);
    w.push(c.g);
    w
}

/// A whole-plan simulation gone on from its state at p `at` (on `data`): `variant`'s wait,
/// `c`'s contact phase at its speed, the settle.
#[allow(clippy::too_many_arguments)]
fn from_p<const D: usize>(
    scene: &Scene<D>,
    data: &mut Data,
    at: &AtP<D>,
    c: &Candidate<D>,
    variant: Variant,
    initial_qpos: Vec<f64>,
    deadline: Deadline,
    cancel: &(dyn Fn() -> bool + Sync),
) -> Verified<D> {
    let restored = data.set_state(&at.state);
    let mut sim = Sim::resume(scene, data, at.sim.clone(), deadline);
    sim.cancel = Some(cancel);
    let (mut dwell_end, mut contact_end) = (None, None);
    let settled = restored.map_err(Stop::from).and_then(|_| {
        let max = scene.limits.max_dwell_s;
        match variant.wait {
            Wait::None => {}
            Wait::Calm => {
                sim.hold_until_rest(c.p, max, &Rest::calm())?;
            }
            Wait::Rest => {
                sim.hold_until_rest(c.p, max, &Rest::default())?;
            }
        }
        dwell_end = Some(sim.steps);
        let law = scene.law(
            c.polyline(),
            c.speed_mps * variant.speed_factor,
            scene.limits.max_accel_mps2,
        )?;
        sim.follow(&law)?;
        contact_end = Some(sim.steps);
        sim.hold_until_rest(c.g, scene.limits.max_settle_s, &Rest::default())
    });
    let mut v = into_verified(scene, sim, settled, initial_qpos);
    v.split_at([Some(at.path_end), dwell_end, contact_end]);
    v.path_curve = at.path_curve.clone();
    v
}
