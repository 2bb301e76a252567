//! The peers' shared control and simulator: servo targets for X_a as knots, each leg from
//! knot to knot followed by the scene's own time law (rest to rest, within its speed,
//! acceleration, joint and force limits, as our plans are), simulated in MuJoCo from a
//! saved state ([`Node`]). A leg is sampled exactly as the whole path's simulation samples
//! it ([`Sim::follow_leg`]), so a path built knot by knot steps as [`verify`] then steps
//! it: the peers' predictions are the whole-plan simulation's, bar an arm's inverse
//! kinematics warm start.
//!
//! [`verify`]: crate::planner::verify::verify
use crate::mujoco::{self, Data, State};
use crate::planner::verify::to_path_end;
use crate::sim::decisive::Decisive;
use crate::sim::{Deadline, Outcome, Sim, Status, Stop};
use crate::world::geometry::{dist, Point};
use crate::world::rest::{Rest, RestWatch};
use crate::world::scene::Scene;
use crate::world::schedule::Schedule;

/// A state the knots reached: X_a commanded to rest at `at`, the part as it is.
#[derive(Debug, Clone)]
pub struct Node<const D: usize> {
    /// The simulation state.
    pub state: State,
    /// The last knot (X_a's target now).
    pub at: Point<D>,
    /// The path's schedule time at `at`, s (where the next leg starts).
    pub path_t: f64,
    /// Steps taken along the path (the next leg's first step).
    pub path_steps: usize,
    /// The tip now.
    pub tip: Point<D>,
    /// The fastest joint speed now (rad/s or m/s).
    pub speed: f64,
    /// Simulated time since the start, s.
    pub time_s: f64,
}

/// A worker's MuJoCo data: one to simulate in, one for an arm's time law.
pub struct Worker<'m> {
    sim: Data<'m>,
    law: Data<'m>,
}

impl<'m> Worker<'m> {
    /// Two Data of `scene`'s model.
    pub fn new<const D: usize>(scene: &'m Scene<D>) -> mujoco::Result<Worker<'m>> {
        Ok(Worker {
            sim: Data::new(&scene.model)?,
            law: Data::new(&scene.model)?,
        })
    }
}

/// How a leg (or several) went.
#[derive(Debug, Clone)]
pub enum Reached<const D: usize> {
    /// The last knot's state.
    Node(Node<D>),
    /// A robot geom touched an obstacle, MuJoCo failed, the time law had no fit (an
    /// unreachable knot) or the deadline passed.
    Stopped(Stop),
}

/// The knots' simulator on one scene.
#[derive(Clone, Copy)]
pub struct Knots<'s, const D: usize> {
    /// The scene.
    pub scene: &'s Scene<D>,
    /// Every simulation stops there.
    pub deadline: Deadline,
}

impl<'s, const D: usize> Knots<'s, D> {
    /// The first point of every peer's path: the start, or the point outside C it moves
    /// to first (the whole-plan simulation does the same).
    pub fn first_point(&self) -> Point<D> {
        self.scene.outside_c_start()
    }

    /// The state at the path's first point, simulated as [`verify`] simulates it (the
    /// move out of C and the wait there, if the start is in C); with its steps.
    ///
    /// [`verify`]: crate::planner::verify::verify
    pub fn initial(&self, w: &mut Worker<'_>) -> (Reached<D>, usize) {
        if let Err(e) = self.scene.start_initial(&mut w.sim) {
            return (Reached::Stopped(Stop::Mujoco(e)), 0);
        }
        let mut sim = Sim::go_on(self.scene, &mut w.sim, self.deadline);
        let first = self.first_point();
        let r = to_path_end(self.scene, &mut sim, &[first]);
        let steps = sim.steps;
        drop(sim);
        let reached = match r {
            Ok(()) => self.node_now(w, first, 0.0, 0),
            Err(stop) => Reached::Stopped(stop),
        };
        (reached, steps)
    }

    /// The node of the state in `w` now.
    fn node_now(&self, w: &mut Worker<'_>, at: Point<D>, path_t: f64, steps: usize) -> Reached<D> {
        if let Err(e) = w.sim.poses() {
            return Reached::Stopped(Stop::Mujoco(e));
        }
        Reached::Node(Node {
            state: w.sim.state(),
            at,
            path_t,
            path_steps: steps,
            tip: self.scene.tip(&w.sim),
            speed: RestWatch::fastest(w.sim.qvel()),
            time_s: w.sim.time_s(),
        })
    }

    /// Follows the legs from `from` through `knots`, one [`Node`] a knot (as far as they
    /// got), and the steps simulated.
    pub fn legs(
        &self,
        w: &mut Worker<'_>,
        from: &Node<D>,
        knots: &[Point<D>],
    ) -> (Vec<Node<D>>, Option<Stop>, usize) {
        let mut out = Vec::with_capacity(knots.len());
        if let Err(e) = w.sim.set_state(&from.state) {
            return (out, Some(Stop::Mujoco(e)), 0);
        }
        let dt = self.scene.model.timestep_s();
        let (mut at, mut t, mut j) = (from.at, from.path_t, from.path_steps);
        let mut steps = 0;
        for &k in knots {
            let leg = match self.leg(w, at, k) {
                Ok(l) => l,
                Err(e) => return (out, Some(Stop::Mujoco(e)), steps),
            };
            // As Schedule::with_limits does: a leg of no length takes no time.
            if dist(at, k) > 0.0 {
                let t1 = t + leg.duration_s();
                let j1 = ((t1 / dt).ceil() as usize).max(j);
                let mut sim = Sim::go_on(self.scene, &mut w.sim, self.deadline);
                let r = sim.follow_leg(&leg, t, j..j1);
                steps += sim.steps;
                drop(sim);
                if let Err(stop) = r {
                    return (out, Some(stop), steps);
                }
                (t, j) = (t1, j1);
            }
            at = k;
            match self.node_now(w, at, t, j) {
                Reached::Node(n) => out.push(n),
                Reached::Stopped(s) => return (out, Some(s), steps),
            }
        }
        (out, None, steps)
    }

    /// One leg's time law: the scene's, with its limits for this leg alone.
    fn leg(&self, w: &mut Worker<'_>, from: Point<D>, to: Point<D>) -> mujoco::Result<Schedule<D>> {
        let l = &self.scene.limits;
        self.scene.law_in(
            Some(&mut w.law),
            vec![from, to],
            l.max_speed_mps,
            l.max_accel_mps2,
        )
    }

    /// The success rule from `node`: the leg to X_a(g), then the hold there until at rest
    /// (stopped early once it can no longer pass, as our rollouts are), as the whole-plan
    /// simulation ends a path; the outcome and the steps simulated.
    pub fn finish(&self, w: &mut Worker<'_>, node: &Node<D>) -> (Outcome<D>, usize) {
        let g = self.scene.goal_base;
        let (_, stop, mut steps) = self.legs(w, node, &[g]);
        if let Some(stop) = stop {
            return (Outcome::stopped(stop, steps), steps);
        }
        let mut sim = Sim::go_on(self.scene, &mut w.sim, self.deadline);
        let settled = sim.hold_until_decided(
            g,
            self.scene.limits.max_settle_s,
            &Rest::default(),
            &Decisive::default(),
        );
        steps += sim.steps;
        let o = sim.conclude(settled);
        (o, steps)
    }

    /// True if `o` meets the success rule: tip and X_a within tolerance, at rest, no robot
    /// contact.
    pub fn passes(&self, o: &Outcome<D>) -> bool {
        let tol = self.scene.tolerance_m;
        o.within(tol, tol) && o.status == Status::Settled
    }

    /// The tip's distance from the goal tip at `n`.
    pub fn tip_error(&self, n: &Node<D>) -> f64 {
        dist(n.tip, self.scene.goal_tip)
    }

    /// X_a's distance from X_a(g) at `n`.
    pub fn base_error(&self, n: &Node<D>) -> f64 {
        dist(n.at, self.scene.goal_base)
    }

    /// `p` moved into the workspace bounds.
    pub fn clamp(&self, p: Point<D>) -> Point<D> {
        let b = &self.scene.region.bounds;
        std::array::from_fn(|i| p[i].clamp(b.min[i], b.max[i]))
    }

    /// The diagonal of the workspace bounds, m: the peers' length scale.
    pub fn scale(&self) -> f64 {
        let b = &self.scene.region.bounds;
        dist(b.min, b.max)
    }
}
