//! RRT-underactuated (Algorithm 1 of the paper) and the RRT baseline, each ending in one
//! simulation of the whole plan from the start: success is decided by that simulation only.
pub mod rrt;
pub mod sampler;
pub mod verify;

use crate::mujoco;
use crate::robust::{Ensemble, RobustConfig, RobustReport, Screen};
use crate::sim::{batch, Candidate, Outcome, RolloutParams, Row, Status};
use crate::world::geometry::{dist, Point};
use crate::world::region::{Keepout, Region};
use crate::world::scene::Scene;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rrt::{RrtParams, Tree};
use sampler::{Sampler, SamplerParams};
use std::time::{Duration, Instant};
use verify::{verify, MemberRollout, RobustVerdict, Verified};

/// Which planner.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// Pseudo goal just outside C, validated in simulation, then RRT to it (the paper's).
    Underactuated,
    /// RRT over X_a alone straight to X_a(g), ignoring the part (the paper's baseline).
    Baseline,
}

impl Method {
    /// Name as in the paper's Table I.
    pub fn label(self) -> &'static str {
        match self {
            Method::Underactuated => "RRT-underactuated",
            Method::Baseline => "RRT-baseline",
        }
    }
}

/// Everything a plan depends on besides the scene.
#[derive(Debug, Clone)]
pub struct PlanConfig {
    /// Planner.
    pub method: Method,
    /// Seed of every random choice.
    pub seed: u64,
    /// Rollout worker threads (results do not depend on it).
    pub threads: usize,
    /// Wall-clock limit for the whole plan, s, counted from the start of [`plan`].
    pub time_limit_s: f64,
    /// An absolute deadline instead (the CLI counts from the process start).
    pub deadline: Option<Instant>,
    /// RRT parameters.
    pub rrt: RrtParams,
    /// Pseudo-goal sampler parameters.
    pub sampler: SamplerParams,
    /// Rollout parameters.
    pub rollout: RolloutParams,
    /// A rollout counts as a success when its tip error is within the tolerance less a
    /// margin for the drift between rollout and whole-plan simulation. The margin starts
    /// at this fraction of the tolerance and grows with the drift measured on this plan's
    /// verifications (1.25 times the largest gap under the tolerance, at most half the
    /// tolerance). Default 0.1.
    pub initial_margin_fraction: f64,
    /// Verified attempts (RRT + whole-plan simulation) before giving up. Default 8.
    pub max_verifications: usize,
    /// Stop each batch at its first accepted candidate instead of rolling it out whole.
    /// Default true.
    pub early_exit: bool,
    /// Run the first candidate's RRT and whole-plan simulation up to its contact phase
    /// beside its rollout (plans are the same either way). Default true.
    pub ahead: bool,
    /// Robust planning over an ensemble of perturbed models (members 0: off).
    pub robust: RobustConfig,
}

impl Default for PlanConfig {
    fn default() -> Self {
        PlanConfig {
            method: Method::Underactuated,
            seed: 0,
            threads: std::thread::available_parallelism().map_or(1, |n| n.get()),
            time_limit_s: 60.0,
            deadline: None,
            rrt: RrtParams::default(),
            sampler: SamplerParams::default(),
            rollout: RolloutParams::default(),
            initial_margin_fraction: 0.1,
            max_verifications: 8,
            early_exit: true,
            ahead: true,
            robust: RobustConfig::default(),
        }
    }
}

/// Wall-clock time per phase, s.
#[derive(Debug, Clone, Default, serde::Serialize)]
pub struct Timings {
    /// Pseudo-goal sampling and batched rollouts.
    pub rollouts_s: f64,
    /// RRT and shortcutting.
    pub rrt_s: f64,
    /// Simulating the whole plan.
    pub verify_s: f64,
    /// Everything, scene loading excluded.
    pub total_s: f64,
}

/// What a planner did and how it ended.
#[derive(Debug, Clone)]
pub struct Plan<const D: usize = 2> {
    /// Planner used.
    pub method: Method,
    /// Seed used.
    pub seed: u64,
    /// True only if the whole-plan simulation put tip and base within tolerance.
    pub success: bool,
    /// Why there is no plan (None on success).
    pub failure: Option<String>,
    /// The chosen pseudo goal, via points and contact-phase speed (RRT-underactuated).
    pub candidate: Option<Candidate<D>>,
    /// The actuated path: the start, the escape point out of C (if the start is in C),
    /// the RRT waypoints, then (RRT-underactuated) the via points and g.
    pub waypoints: Vec<Point<D>>,
    /// The part's final pose in the verifying simulation, as segments in X_a's coordinates.
    pub final_part: Vec<[Point<D>; 2]>,
    /// The RRT tree that found the path.
    pub tree: Tree<D>,
    /// The verifying simulation's result.
    pub outcome: Option<Outcome<D>>,
    /// Every step of the verifying simulation.
    pub trajectory: Vec<Row<D>>,
    /// qpos before the first step of the verifying simulation.
    pub initial_qpos: Vec<f64>,
    /// Rollouts simulated.
    pub rollouts: usize,
    /// Rollouts that touched an obstacle with a robot geom (and were discarded).
    pub rollouts_robot_contact: usize,
    /// MuJoCo steps over all rollouts.
    pub rollout_steps: usize,
    /// Those steps by phase: waiting at p, the contact phase, the settle.
    pub rollout_phase_steps: [usize; 3],
    /// MuJoCo steps over all whole-plan simulations kept (the nominal ones).
    pub verify_steps: usize,
    /// Those steps by phase: to the end of the path, the wait at p, the contact phase, the
    /// settle at the goal.
    pub verify_phase_steps: [usize; 4],
    /// The acceptance margin in force at the end, m (see `initial_margin_fraction`).
    pub accept_margin_m: f64,
    /// Rollout batches simulated.
    pub batches: usize,
    /// Whole-plan simulations run.
    pub verifications: usize,
    /// RRT iterations over all attempts.
    pub rrt_iterations: usize,
    /// Wall-clock time per phase.
    pub timings: Timings,
    /// What the robust planner did (None without an ensemble).
    pub robust: Option<RobustReport>,
}

/// The input made planning impossible before it started.
#[derive(Debug, thiserror::Error)]
pub enum PlanError {
    /// The start is not usable.
    #[error("the start X_a = {0} is {1}; move it (crrt_start) out of there")]
    BadStart(String, &'static str),
    /// The goal is impossible as given.
    #[error("{0}")]
    BadGoal(String),
    /// MuJoCo failed outside any rollout (allocating the data).
    #[error(transparent)]
    Mujoco(#[from] mujoco::Error),
}

/// Plans on `scene` with `cfg`.
pub fn plan<const D: usize>(scene: &Scene<D>, cfg: &PlanConfig) -> Result<Plan<D>, PlanError> {
    let region = &scene.region;
    validate(scene, region, cfg.method)?;
    let t0 = Instant::now();
    let deadline = cfg
        .deadline
        .unwrap_or(t0 + Duration::from_secs_f64(cfg.time_limit_s));
    let mut plan = match cfg.method {
        Method::Underactuated => underactuated(scene, region, cfg, deadline)?,
        Method::Baseline => baseline(scene, region, cfg, deadline)?,
    };
    plan.timings.total_s = t0.elapsed().as_secs_f64();
    Ok(plan)
}

/// Rejects goals no plan can serve, saying which and why. (Starts are checked when the
/// scene loads; a start inside C gets a move out of it there.)
pub fn validate<const D: usize>(
    scene: &Scene<D>,
    region: &Region<D>,
    _method: Method,
) -> Result<(), PlanError> {
    let (tip, base, reach) = (scene.goal_tip, scene.goal_base, region.reach_m);
    let fmt = crate::world::geometry::fmt_point::<D>;
    let far = region.distance_to_workspace(tip);
    if far > reach {
        return Err(PlanError::BadGoal(format!(
            "the goal tip {} is {far:.3} m from every reachable actuated state, but the part reaches only {reach:.3} m; move the goal (--goal) closer",
            fmt(tip)
        )));
    }
    let surface = scene
        .obstacles
        .iter()
        .map(|o| (o.solid.signed_distance(tip).abs(), o.name.as_str()))
        .min_by(|a, b| a.0.total_cmp(&b.0));
    if let Some((d, name)) = surface {
        if d > scene.tolerance_m {
            return Err(PlanError::BadGoal(format!(
                "the goal tip {} lies on no obstacle surface (the nearest, `{name}`, is {d:.3} m away; tolerance {} m); put it on an obstacle's surface (--goal)",
                fmt(tip),
                scene.tolerance_m
            )));
        }
    }
    scene
        .actuation
        .check_holds(&scene.model, base, "X_a(g)", "")
        .map_err(|e| PlanError::BadGoal(format!("{e} (crrt_goal_base / --goal-base)")))?;
    if !region.bounds.contains(base) {
        return Err(PlanError::BadGoal(format!(
            "X_a(g) = {} is outside crrt_bounds; change --goal-base",
            fmt(base)
        )));
    }
    if !region.in_bounds(base) {
        return Err(PlanError::BadGoal(format!(
            "X_a(g) = {} is out of the arm's reach; change --goal-base",
            fmt(base)
        )));
    }
    if region.in_obstacle(base) {
        return Err(PlanError::BadGoal(format!(
            "X_a(g) = {} puts the actuated body inside an obstacle; change --goal-base",
            fmt(base)
        )));
    }
    let gap = crate::world::geometry::dist(tip, base);
    if gap > reach + scene.tolerance_m {
        return Err(PlanError::BadGoal(format!(
            "the goal tip {} is {gap:.3} m from X_a(g) = {}, but the part reaches only {reach:.3} m; change --goal or --goal-base",
            fmt(tip),
            fmt(base)
        )));
    }
    Ok(())
}

fn empty<const D: usize>(cfg: &PlanConfig) -> Plan<D> {
    Plan {
        method: cfg.method,
        seed: cfg.seed,
        success: false,
        failure: None,
        candidate: None,
        waypoints: Vec::new(),
        final_part: Vec::new(),
        tree: Tree::default(),
        outcome: None,
        trajectory: Vec::new(),
        initial_qpos: Vec::new(),
        rollouts: 0,
        rollouts_robot_contact: 0,
        rollout_steps: 0,
        rollout_phase_steps: [0; 3],
        verify_steps: 0,
        verify_phase_steps: [0; 4],
        accept_margin_m: 0.0,
        batches: 0,
        verifications: 0,
        rrt_iterations: 0,
        timings: Timings::default(),
        robust: None,
    }
}

/// An RNG stream of its own for each use, derived from the seed.
fn stream(seed: u64, id: u64) -> ChaCha8Rng {
    let mut r = ChaCha8Rng::seed_from_u64(seed);
    r.set_stream(id);
    r
}

const SAMPLER_STREAM: u64 = 1;
const RRT_STREAM: u64 = 2;
const ENSEMBLE_STREAM: u64 = 3;

fn underactuated<'s, const D: usize>(
    scene: &'s Scene<D>,
    region: &Region<D>,
    cfg: &PlanConfig,
    deadline: Instant,
) -> Result<Plan<D>, PlanError> {
    let mut plan = empty(cfg);
    // The contact phase obeys the scene's speed limit like every other motion.
    let mut sampler_params = cfg.sampler.clone();
    let v = scene.limits.max_speed_mps;
    sampler_params.speed_range_mps = sampler_params.speed_range_mps.map(|s| s.min(v));
    let mut sampler = Sampler::new(sampler_params, scene.goal_base).with_trail(scene.goal_tip);
    let mut sample_rng = stream(cfg.seed, SAMPLER_STREAM);
    let mut rrt_rng = stream(cfg.seed, RRT_STREAM);
    let tol = scene.tolerance_m;
    let mut margin = cfg.initial_margin_fraction * tol;
    let mut best = Best::default();
    let mut last_problem = String::new();
    let free = |a, b| region.segment_free(a, b, Keepout::ContactRegion);
    let rrt_start = scene.escape.unwrap_or(scene.start);
    // The RRT from the start (or the point outside C it moves to) to a pseudo goal.
    let rrt_to = |p: Point<D>, rng: &mut ChaCha8Rng| {
        rrt::plan(
            rrt_start,
            p,
            &region.bounds,
            &free,
            &cfg.rrt,
            rng,
            Some(deadline),
        )
    };
    // Robust mode: an ensemble of perturbed models, drawn once from the seed, and the
    // funnel rule (the tip within the arrival tolerance when the motion ends).
    let robust = cfg.robust.members > 0;
    let ensemble = if robust {
        let mut rng = stream(cfg.seed, ENSEMBLE_STREAM);
        Ensemble::draw(scene, &cfg.robust.uncertainty, cfg.robust.members, &mut rng)?
    } else {
        Ensemble::default()
    };
    if robust {
        plan.robust = Some(RobustReport {
            config: Some(cfg.robust.clone()),
            member_rollout_passes: ensemble
                .members
                .iter()
                .map(|m| (m.perturbation, 0))
                .collect(),
            ..RobustReport::default()
        });
    }
    let arrival_tol = cfg.robust.arrival_tolerance_m.unwrap_or(tol);
    let needed = cfg.robust.needed(ensemble.len());
    let in_funnel = |o: &Outcome<D>| !robust || o.arrival_tip_error_m <= arrival_tol;
    // A member landed: settled within tolerance, in the funnel at arrival (NaN: unmeasured).
    let lands = |o: &Outcome<D>| {
        o.within(tol, tol)
            && (o.arrival_tip_error_m.is_nan() || o.arrival_tip_error_m <= arrival_tol)
    };
    // Misses per member so far: checks run the likeliest to fail first.
    let mut misses = vec![0usize; ensemble.len()];

    for _ in 0..cfg.sampler.max_batches {
        if Instant::now() >= deadline {
            plan.failure = Some(format!(
                "time limit of {} s reached after {} rollouts in {} batches ({}){}",
                cfg.time_limit_s,
                plan.rollouts,
                plan.batches,
                best.describe(),
                last_problem
            ));
            plan.accept_margin_m = margin;
            return Ok(plan);
        }
        let t = Instant::now();
        let Some(whole_batch) = sampler.next_batch(region, &mut sample_rng) else {
            plan.failure = Some("no pseudo goal can be sampled: the band just outside the contact region C lies outside crrt_bounds, or every contact phase from it drives the robot into an obstacle".into());
            return Ok(plan);
        };
        plan.batches += 1;
        plan.timings.rollouts_s += t.elapsed().as_secs_f64();
        let (mut seen, mut seen_outcomes) = (Vec::new(), Vec::new());
        // Without an ensemble a batch is rolled out once (stopping at its first accepted
        // candidate); with one, a cut batch whose accepted candidate the ensemble rejects
        // resumes after it.
        let mut from = 0;
        while from < whole_batch.len() {
            let t = Instant::now();
            // With early exit the batch stops at its first accepted candidate (the same one
            // at any thread count); what follows sees the finished prefix only.
            let accept_now = tol - margin;
            let accept =
                |o: &Outcome<D>| cfg.early_exit && o.within(accept_now, tol) && in_funnel(o);
            // Without an ensemble, the first candidate's RRT and whole-plan simulation up to
            // its contact phase run beside its rollout: they are of use if it is accepted
            // (the verified candidate is then candidate 0), which on the pendulum is half
            // the time. They start from a copy of the RRT's random stream, so the plan is
            // the same as if they ran after.
            let first = &whole_batch[from];
            let ahead = |cancelled: &(dyn Fn() -> bool + Sync)| -> Option<Ahead<'s, D>> {
                if cancelled() || plan.verifications >= cfg.max_verifications {
                    return None;
                }
                let t = Instant::now();
                let mut rng = rrt_rng.clone();
                let path = rrt_to(first.p, &mut rng);
                let rrt_s = t.elapsed().as_secs_f64();
                let prefix = match &path {
                    Ok(p) => Some(crate::planner::verify::prefix(
                        scene,
                        &p.waypoints,
                        Some(first),
                        deadline,
                        Some(cancelled),
                    )),
                    Err(_) => None,
                };
                // Stopped part way: of no use.
                (!cancelled()).then_some(Ahead {
                    path,
                    rng,
                    rrt_s,
                    prefix,
                })
            };
            let ahead_job: Option<&batch::Beside<'_, Option<Ahead<'s, D>>>> =
                (!robust && cfg.early_exit && cfg.ahead).then_some(&ahead);
            let (outcomes, ahead) = batch::rollout_batch_beside(
                scene,
                &whole_batch[from..],
                &cfg.rollout,
                cfg.threads,
                Some(deadline),
                &accept,
                ahead_job,
            )?;
            let mut ahead = ahead.flatten();
            let finished = outcomes.iter().take_while(|o| o.is_some()).count();
            let batch: Vec<Candidate<D>> = whole_batch[from..from + finished].to_vec();
            let mut outcomes: Vec<Outcome<D>> = outcomes.into_iter().flatten().collect();
            from += finished.max(1);
            plan.rollouts += batch.len();
            plan.rollout_steps += outcomes.iter().map(|o| o.steps).sum::<usize>();
            for o in &outcomes {
                for (sum, n) in plan.rollout_phase_steps.iter_mut().zip(o.phase_steps) {
                    *sum += n;
                }
            }
            plan.rollouts_robot_contact += outcomes
                .iter()
                .filter(|o| matches!(o.status, Status::RobotContact(_)))
                .count();
            plan.timings.rollouts_s += t.elapsed().as_secs_f64();
            for o in &outcomes {
                best.see(o, tol);
            }
            if let Some(Status::Failed(first)) = outcomes.first().map(|o| &o.status) {
                if outcomes
                    .iter()
                    .all(|o| matches!(o.status, Status::Failed(_)))
                {
                    // MuJoCo itself fails on every candidate: more batches cannot help.
                    plan.failure = Some(format!(
                        "every rollout of a batch of {} failed inside MuJoCo: {first}",
                        batch.len()
                    ));
                    return Ok(plan);
                }
            }
            if let Some(Status::Unstable(r)) = outcomes
                .iter()
                .map(|o| &o.status)
                .find(|s| matches!(s, Status::Unstable(_)))
            {
                if outcomes
                    .iter()
                    .all(|o| matches!(o.status, Status::Unstable(_) | Status::Failed(_)))
                {
                    last_problem = format!("; every rollout of the last batch diverged: {r}");
                }
            }

            // Successful candidates, best first (ties broken by index: thread-independent):
            // by final tip error, or with an ensemble by risk (arrival and settle).
            let mut ok: Vec<usize> = (0..batch.len())
                .filter(|&i| outcomes[i].within(tol - margin, tol))
                .collect();
            if let Some(r) = plan.robust.as_mut() {
                let before = ok.len();
                ok.retain(|&i| in_funnel(&outcomes[i]));
                r.rejected_by_arrival += before - ok.len();
            }
            let key = |i: usize| {
                if robust {
                    outcomes[i].risk(tol, scene.limits.max_settle_s)
                } else {
                    outcomes[i].tip_error_m
                }
            };
            ok.sort_by(|&a, &b| key(a).total_cmp(&key(b)).then(a.cmp(&b)));
            for &i in &ok {
                if plan.verifications >= cfg.max_verifications {
                    break;
                }
                // A candidate that now falls outside the grown margin waits for a better one.
                if !outcomes[i].within(tol - margin, tol) {
                    continue;
                }
                let c = batch[i].clone();
                let t = Instant::now();
                // Candidate 0's RRT and the start of its simulation may have run already.
                let ready = if i == 0 { ahead.take() } else { None };
                let mut prefix = None;
                let path = match ready {
                    Some(a) => {
                        rrt_rng = a.rng;
                        plan.timings.rrt_s += a.rrt_s;
                        prefix = a.prefix;
                        a.path
                    }
                    None => {
                        let path = rrt_to(c.p, &mut rrt_rng);
                        plan.timings.rrt_s += t.elapsed().as_secs_f64();
                        path
                    }
                };
                let path = match path {
                    Ok(p) => p,
                    Err(e) => {
                        last_problem = format!("; RRT to the pseudo goal failed: {e}");
                        continue;
                    }
                };
                plan.rrt_iterations += path.iterations;
                let t = Instant::now();
                let mut replays = None;
                let verified = if robust {
                    // The candidate's rollout on the members, beside the whole-plan
                    // simulation, whose wait at p is timed for the slowest member.
                    let law = c.contact_phase_law(scene)?;
                    let order = likeliest_misses_first(&misses);
                    let screen = Screen {
                        order: &order,
                        allowed_misses: ensemble.len() - needed,
                        tolerance_m: tol,
                        arrival_tolerance_m: arrival_tol,
                        threads: cfg.threads,
                    };
                    let job = MemberRollout {
                        candidate: &c,
                        law: &law,
                        dwell_steps: outcomes[i].dwell_steps,
                        params: &cfg.rollout,
                    };
                    let verdict = crate::planner::verify::verify_robust(
                        scene,
                        &ensemble,
                        &path.waypoints,
                        job,
                        screen,
                        needed,
                        deadline,
                    )?;
                    plan.timings.verify_s += t.elapsed().as_secs_f64();
                    let (members, verified) = match verdict {
                        RobustVerdict::Rejected { member_rollouts } => (member_rollouts, None),
                        RobustVerdict::Simulated {
                            verified,
                            member_rollouts,
                            replays: r,
                            nominal_dwell_s,
                            dwell_s,
                        } => {
                            replays = r;
                            let report = plan.robust.as_mut().expect("robust");
                            report.nominal_dwell_s = nominal_dwell_s;
                            report.dwell_s = dwell_s;
                            (member_rollouts, Some(*verified))
                        }
                    };
                    let r = plan.robust.as_mut().expect("robust");
                    let mut worst = outcomes[i].clone();
                    for (k, o) in members.iter().enumerate() {
                        let Some(o) = o else { continue };
                        r.member_rollouts += 1;
                        r.member_steps += o.steps;
                        if lands(o) {
                            r.member_rollout_passes[k].1 += 1;
                        } else {
                            misses[k] += 1;
                        }
                        worst.tip_error_m = worst.tip_error_m.max(o.tip_error_m);
                        worst.base_error_m = worst.base_error_m.max(o.base_error_m);
                        if o.status != Status::Settled {
                            worst.status = o.status.clone();
                        }
                    }
                    // The sampler learns from the worst member, not from the nominal luck.
                    outcomes[i] = worst;
                    let Some(verified) = verified else {
                        r.rejected_by_rollouts += 1;
                        let ran = members.iter().flatten().count();
                        let pass = members.iter().flatten().filter(|o| lands(o)).count();
                        let first_miss =
                            first_miss(&ensemble, members.iter().map(Option::as_ref), &lands, tol);
                        last_problem = format!(
                            "; the last candidate's rollout landed within tolerance on {pass} of the {ran} perturbed models tried ({needed} of {} needed; {first_miss})",
                            ensemble.len()
                        );
                        continue;
                    };
                    verified
                } else {
                    let v = match prefix {
                        Some(p) => crate::planner::verify::finish(scene, p?, Some(&c), deadline),
                        None => verify(scene, &path.waypoints, Some(&c), deadline)?,
                    };
                    plan.timings.verify_s += t.elapsed().as_secs_f64();
                    v
                };
                let mut waypoints = Vec::new();
                if scene.escape.is_some() {
                    waypoints.push(scene.start);
                }
                waypoints.extend_from_slice(&path.waypoints);
                waypoints.extend_from_slice(&c.via);
                waypoints.push(c.g);
                // The margin is what rollout and whole-plan simulation were seen to drift
                // apart by. A gap beyond the tolerance is not drift but a different outcome
                // (a fragile candidate), which no margin fixes; the margin never exceeds
                // half the tolerance.
                let gap = dist(verified.outcome.tip, outcomes[i].tip);
                if gap < tol {
                    margin = margin.max(1.25 * gap).min(0.5 * tol);
                }
                plan.candidate = Some(c);
                plan.accept_margin_m = margin;
                if plan.record(waypoints, path.tree, verified, tol) {
                    if !robust {
                        return Ok(plan);
                    }
                    // The verified plan, replayed open loop on every member.
                    let replays = replays.expect("a nominal success is replayed");
                    let r = plan.robust.as_mut().expect("robust");
                    r.record(&ensemble, &replays, &lands);
                    let pass = replays.iter().filter(|o| lands(o)).count();
                    if pass >= needed {
                        return Ok(plan);
                    }
                    for (k, o) in replays.iter().enumerate() {
                        if !lands(o) {
                            misses[k] += 1;
                        }
                    }
                    r.rejected_whole_plans += 1;
                    plan.success = false;
                    let worst = first_miss(&ensemble, replays.iter().map(Some), &lands, tol);
                    last_problem = format!(
                        "; the verified plan landed within tolerance on {pass} of the {} perturbed models tried ({needed} of {} needed; {worst})",
                        r.members.len(),
                        ensemble.len()
                    );
                    continue;
                }
                let o = verified_outcome(&plan);
                last_problem = format!("; the whole-plan simulation missed: {}", miss(&o, tol));
            }
            seen.extend(batch);
            seen_outcomes.extend(outcomes);
            if !robust || plan.verifications >= cfg.max_verifications {
                break;
            }
        }
        if plan.verifications >= cfg.max_verifications {
            break;
        }
        sampler.update(&seen, &seen_outcomes, tol, robust);
    }
    plan.accept_margin_m = margin;
    // With an ensemble, name the worlds no candidate served, and what to change.
    let hint = match &plan.robust {
        Some(r) if r.rejected_by_rollouts + r.rejected_whole_plans > 0 => {
            let never: Vec<String> = r
                .member_rollout_passes
                .iter()
                .filter(|(_, n)| *n == 0)
                .map(|(p, _)| p.label())
                .collect();
            let never = if never.is_empty() {
                String::new()
            } else {
                format!(" no candidate landed on: {};", never.join(" | "))
            };
            format!(
                ";{never} narrow crrt_uncertainty (or --uncertainty), lower --robust-pass, or plan with --robust 0"
            )
        }
        _ => String::new(),
    };
    plan.failure = Some(format!(
        "no verified plan after {} rollouts in {} batches and {} whole-plan simulations ({}, tolerance {} m){}{hint}",
        plan.rollouts, plan.batches, plan.verifications, best.describe(), tol, last_problem
    ));
    Ok(plan)
}

/// Candidate 0's RRT path and the start of its whole-plan simulation, run beside its
/// rollout.
struct Ahead<'m, const D: usize> {
    path: Result<rrt::RrtPath<D>, rrt::RrtError<D>>,
    /// The RRT's random stream after it.
    rng: ChaCha8Rng,
    rrt_s: f64,
    /// None: the RRT found no path.
    prefix: Option<mujoco::Result<crate::planner::verify::Prefix<'m, D>>>,
}

/// "<member's parameters>: <why it missed>" for the first member in `outcomes` (by
/// member index; `None`: not simulated) that did not land.
fn first_miss<'o, const D: usize>(
    ensemble: &Ensemble,
    outcomes: impl Iterator<Item = Option<&'o Outcome<D>>>,
    lands: &dyn Fn(&Outcome<D>) -> bool,
    tol: f64,
) -> String {
    ensemble
        .members
        .iter()
        .zip(outcomes)
        .find_map(|(m, o)| {
            o.filter(|o| !lands(o))
                .map(|o| format!("{}: {}", m.perturbation.label(), miss(o, tol)))
        })
        .unwrap_or_default()
}

/// Member indices by misses so far, most first (ties by index).
fn likeliest_misses_first(misses: &[usize]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..misses.len()).collect();
    order.sort_by(|&a, &b| misses[b].cmp(&misses[a]).then(a.cmp(&b)));
    order
}

/// What the best rollouts got to, for a failure message.
#[derive(Default)]
struct Best {
    /// Lowest tip error among rollouts that settled with the base at X_a(g).
    tip_m: Option<f64>,
    /// Lowest base error among rollouts that finished.
    base_m: Option<f64>,
    /// Rollouts that touched an obstacle with the robot.
    touched: usize,
    /// Rollouts in all.
    seen: usize,
}

impl Best {
    fn see<const D: usize>(&mut self, o: &Outcome<D>, tol: f64) {
        self.seen += 1;
        if matches!(o.status, Status::RobotContact(_)) {
            self.touched += 1;
        }
        if o.base_error_m.is_finite() {
            self.base_m = Some(
                self.base_m
                    .map_or(o.base_error_m, |b| b.min(o.base_error_m)),
            );
        }
        if o.status == Status::Settled && o.base_error_m <= tol {
            self.tip_m = Some(self.tip_m.map_or(o.tip_error_m, |b| b.min(o.tip_error_m)));
        }
    }

    fn describe(&self) -> String {
        let touched = if self.touched > 0 {
            format!(
                "; {} of {} rollouts drove the robot into an obstacle or other static geom",
                self.touched, self.seen
            )
        } else {
            String::new()
        };
        match (self.tip_m, self.base_m) {
            (Some(t), _) => format!("best rollout tip error {t:.3} m{touched}"),
            (None, Some(b)) => format!(
                "no rollout settled with the base at X_a(g) (closest base error {b:.3} m){touched}"
            ),
            (None, None) => format!("no rollout finished{touched}"),
        }
    }
}

/// Why a simulated plan missed, in words.
fn miss<const D: usize>(o: &Outcome<D>, tol: f64) -> String {
    match &o.status {
        Status::RobotContact(why) => why.clone(),
        Status::NotAtRest(why) | Status::StoppedAway(why) => why.clone(),
        Status::TimeLimit => "the time limit cut the simulation short".into(),
        Status::Unstable(why) | Status::Failed(why) => why.clone(),
        Status::StillMoving => format!(
            "the part was still moving at the end of the settle (tip error {:.3} m, base error {:.3} m)",
            o.tip_error_m, o.base_error_m
        ),
        Status::Settled if o.base_error_m > tol => format!(
            "the base stopped {:.3} m from X_a(g) (tolerance {tol} m; tip error {:.3} m)",
            o.base_error_m, o.tip_error_m
        ),
        Status::Settled => format!(
            "the base reached X_a(g) but the tip ended {:.3} m from the goal tip (tolerance {tol} m)",
            o.tip_error_m
        ),
    }
}

fn baseline<const D: usize>(
    scene: &Scene<D>,
    region: &Region<D>,
    cfg: &PlanConfig,
    deadline: Instant,
) -> Result<Plan<D>, PlanError> {
    let mut plan = empty(cfg);
    let mut rng = stream(cfg.seed, RRT_STREAM);
    let free = |a, b| region.segment_free(a, b, Keepout::Obstacles);
    let t = Instant::now();
    let path = rrt::plan(
        scene.start,
        scene.goal_base,
        &region.bounds,
        &free,
        &cfg.rrt,
        &mut rng,
        Some(deadline),
    );
    plan.timings.rrt_s = t.elapsed().as_secs_f64();
    let path = match path {
        Ok(p) => p,
        Err(e) => {
            plan.failure = Some(format!("RRT to the actuated goal failed: {e}"));
            return Ok(plan);
        }
    };
    plan.rrt_iterations = path.iterations;
    let t = Instant::now();
    let verified = verify(scene, &path.waypoints, None, deadline)?;
    plan.timings.verify_s = t.elapsed().as_secs_f64();
    plan.record(path.waypoints, path.tree, verified, scene.tolerance_m);
    let o = verified_outcome(&plan);
    if o.status == Status::TimeLimit {
        plan.failure = Some(format!(
            "time limit of {} s reached during the whole-plan simulation ({} of its steps done)",
            cfg.time_limit_s,
            plan.trajectory.len()
        ));
    } else if !plan.success {
        plan.failure = Some(format!(
            "the simulated plan missed: {}",
            miss(&o, scene.tolerance_m)
        ));
    }
    Ok(plan)
}

impl<const D: usize> Plan<D> {
    /// Keeps one simulated attempt (its path, tree and verifying simulation) as the plan's
    /// latest; returns whether that simulation met the tolerance.
    fn record(
        &mut self,
        waypoints: Vec<Point<D>>,
        tree: Tree<D>,
        v: Verified<D>,
        tolerance_m: f64,
    ) -> bool {
        self.verifications += 1;
        self.verify_steps += v.rows.len();
        for (sum, n) in self.verify_phase_steps.iter_mut().zip(v.phase_steps) {
            *sum += n;
        }
        self.success = v.outcome.within(tolerance_m, tolerance_m);
        self.waypoints = waypoints;
        self.tree = tree;
        self.initial_qpos = v.initial_qpos;
        self.trajectory = v.rows;
        self.final_part = v.final_part;
        self.outcome = Some(v.outcome);
        self.success
    }

    /// The largest robot-obstacle contact force of the verifying simulation, N (0 for a
    /// good plan: any contact fails it).
    pub fn max_robot_contact_n(&self) -> f64 {
        self.outcome.as_ref().map_or(0.0, |o| o.robot_contact_n)
    }
}

/// The outcome [`Plan::record`] just stored.
fn verified_outcome<const D: usize>(plan: &Plan<D>) -> Outcome<D> {
    plan.outcome.clone().expect("set by Plan::record")
}
