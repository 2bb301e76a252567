//! Time laws for actuated motions: a polyline followed leg by leg, each leg a trapezoidal
//! speed profile from rest to rest (accelerate at `a_max`, cruise at `v_max`, decelerate).
//!
//! Stopping at every corner is what keeps the commanded reference within the speed and
//! acceleration limits at every step: a profile along the total arc length turns the
//! velocity's direction instantly at a corner (an unbounded acceleration). RRT paths are
//! shortcut to a few legs, so the stops cost little.
use crate::world::geometry::{dist, lerp, Point};
use crate::world::shaping::Shaper;

/// One leg: a straight motion from rest to rest.
#[derive(Debug, Clone)]
struct Leg<const D: usize> {
    from: Point<D>,
    to: Point<D>,
    length: f64,
    /// Peak speed (v_max, or lower for a leg too short to reach it: a triangle).
    v_peak: f64,
    a_max: f64,
    /// Start time of the leg.
    t0: f64,
    duration: f64,
}

/// A rest-to-rest trapezoidal speed profile over an arc of `length`: the formula of every
/// leg, shared with the arm's joint-limit check (`Actuation::leg_limits`).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Trapezoid {
    pub length: f64,
    /// Peak speed (v_max, or lower for an arc too short to reach it: a triangle).
    pub v_peak: f64,
    pub a_max: f64,
    pub duration: f64,
}

impl Trapezoid {
    pub fn new(length: f64, v_max: f64, a_max: f64) -> Trapezoid {
        let v_peak = v_max.min((length * a_max).sqrt());
        let duration = if length == 0.0 {
            0.0
        } else {
            v_peak / a_max + length / v_peak
        };
        Trapezoid {
            length,
            v_peak,
            a_max,
            duration,
        }
    }

    /// Arc length of each ramp (speeding up, slowing down).
    pub fn ramp(&self) -> f64 {
        0.5 * self.v_peak * self.v_peak / self.a_max
    }

    /// Speed at arc length `s`.
    pub fn speed_at(&self, s: f64) -> f64 {
        let a = self.a_max;
        self.v_peak
            .min((2.0 * a * s).sqrt())
            .min((2.0 * a * (self.length - s).max(0.0)).sqrt())
    }
}

impl<const D: usize> Leg<D> {
    fn new(from: Point<D>, to: Point<D>, v_max: f64, a_max: f64, t0: f64) -> Leg<D> {
        let p = Trapezoid::new(dist(from, to), v_max, a_max);
        Leg {
            from,
            to,
            length: p.length,
            v_peak: p.v_peak,
            a_max,
            t0,
            duration: p.duration,
        }
    }

    /// Arc length reached at local time t.
    fn s_at(&self, t: f64) -> f64 {
        let (v, a) = (self.v_peak, self.a_max);
        let t = t.clamp(0.0, self.duration);
        let t_acc = v / a;
        if t < t_acc {
            0.5 * a * t * t
        } else if t <= self.duration - t_acc {
            0.5 * v * t_acc + v * (t - t_acc)
        } else {
            let r = self.duration - t;
            self.length - 0.5 * a * r * r
        }
    }
}

/// A polyline with a rest-to-rest trapezoidal profile on each leg, optionally convolved
/// with an input shaper ([`Schedule::shaped`], [`Schedule::shaped_per_leg`]).
#[derive(Debug, Clone)]
pub struct Schedule<const D: usize = 2> {
    legs: Vec<Leg<D>>,
    start: Point<D>,
    end: Point<D>,
    /// Of the shaped motion.
    duration_s: f64,
    shaper: Shaper,
    /// Each leg shaped on its own (so the command stays on the polyline), or the whole.
    per_leg: bool,
}

impl<const D: usize> Schedule<D> {
    /// Follows `points` with speed limit `v_max` (m/s) and acceleration limit `a_max`
    /// (m/s²) on every leg.
    pub fn new(points: Vec<Point<D>>, v_max: f64, a_max: f64) -> Schedule<D> {
        let n = points.len().saturating_sub(1);
        Schedule::with_limits(points, &vec![(v_max, a_max); n])
    }

    /// Follows `points` with its own (speed, acceleration) limits on each leg
    /// (`limits[i]` for the leg from `points[i]`).
    pub fn with_limits(points: Vec<Point<D>>, limits: &[(f64, f64)]) -> Schedule<D> {
        assert!(!points.is_empty(), "a schedule needs a point");
        assert_eq!(limits.len(), points.len() - 1, "one limit per leg");
        assert!(limits.iter().all(|&(v, a)| v > 0.0 && a > 0.0));
        let mut legs = Vec::new();
        let mut t = 0.0;
        for (w, &(v, a)) in points.windows(2).zip(limits) {
            let leg = Leg::new(w[0], w[1], v, a, t);
            if leg.length > 0.0 {
                t += leg.duration;
                legs.push(leg);
            }
        }
        Schedule {
            legs,
            start: points[0],
            end: *points.last().expect("not empty"),
            duration_s: t,
            shaper: Shaper::none(),
            per_leg: false,
        }
    }

    /// The motion convolved with `shaper` as a whole: it ends `shaper.length_s()` later,
    /// within the same speed and acceleration limits, but across a corner the command is
    /// a mean of points on both legs, so it cuts the corner (by up to the distance flown
    /// in the shaper's length).
    pub fn shaped(mut self, shaper: Shaper) -> Schedule<D> {
        self.duration_s = self.unshaped_s() + shaper.length_s();
        self.shaper = shaper;
        self.per_leg = false;
        self
    }

    /// Each leg convolved with `shaper` on its own: the command stays on the polyline (a
    /// mean of points of one straight leg), and every leg ends `shaper.length_s()` later.
    pub fn shaped_per_leg(mut self, shaper: Shaper) -> Schedule<D> {
        self.duration_s = self.unshaped_s() + self.legs.len() as f64 * shaper.length_s();
        self.shaper = shaper;
        self.per_leg = true;
        self
    }

    /// The motion's duration without its shaper, s.
    fn unshaped_s(&self) -> f64 {
        self.legs.last().map_or(0.0, |l| l.t0 + l.duration)
    }

    /// Total time of the motion, s.
    pub fn duration_s(&self) -> f64 {
        self.duration_s
    }

    /// Length of the path, m.
    pub fn length_m(&self) -> f64 {
        self.legs.iter().map(|l| l.length).sum()
    }

    /// The commanded position at time t (clamped to the ends).
    pub fn at(&self, t: f64) -> Point<D> {
        if self.shaper.is_none() {
            return self.unshaped_at(t);
        }
        if t >= self.duration_s {
            return self.end;
        }
        let mean = |at: &dyn Fn(f64) -> Point<D>| {
            let mut p = [0.0; D];
            for &(ti, w) in &self.shaper.impulses {
                let q = at(t - ti);
                for k in 0..D {
                    p[k] += w * q[k];
                }
            }
            p
        };
        if !self.per_leg {
            return mean(&|u| self.unshaped_at(u));
        }
        // Leg i runs from its own start shifted by i shaper lengths, for its duration
        // and one shaper length more.
        let ls = self.shaper.length_s();
        let start_of = |i: usize| self.legs[i].t0 + i as f64 * ls;
        let i = self
            .legs
            .partition_point(|l| t >= l.t0)
            .saturating_sub(1)
            .min(self.legs.len().saturating_sub(1));
        let i = (0..=i).rev().find(|&j| t >= start_of(j)).unwrap_or(0);
        let Some(leg) = self.legs.get(i) else {
            return self.start;
        };
        let t0 = start_of(i);
        mean(&|u| {
            let local = u - t0;
            lerp(
                leg.from,
                leg.to,
                (leg.s_at(local) / leg.length).clamp(0.0, 1.0),
            )
        })
    }

    /// [`Schedule::at`] of the unshaped motion.
    fn unshaped_at(&self, t: f64) -> Point<D> {
        // With no legs every point coincides: start == end.
        if t <= 0.0 || self.legs.is_empty() {
            return self.start;
        }
        let end = self.unshaped_s();
        if t >= end {
            return self.end;
        }
        let i = self
            .legs
            .partition_point(|l| l.t0 + l.duration <= t)
            .min(self.legs.len() - 1);
        let leg = &self.legs[i];
        let s = leg.s_at(t - leg.t0);
        lerp(leg.from, leg.to, (s / leg.length).clamp(0.0, 1.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The largest first and second differences (per dt and dt²) of the sampled
    /// reference, held at its ends before and after, as a controller would see it.
    fn sampled_limits(s: &Schedule, dt: f64) -> (f64, f64) {
        let n = (s.duration_s() / dt).ceil() as usize;
        let mut pts = vec![s.at(0.0), s.at(0.0)];
        pts.extend((0..n).map(|k| s.at(k as f64 * dt)));
        pts.extend([s.at(s.duration_s()), s.at(s.duration_s())]);
        let (mut v, mut a) = (0.0f64, 0.0f64);
        for w in pts.windows(3) {
            v = v.max(dist(w[1], w[2]) / dt);
            let d2 = [
                w[2][0] - 2.0 * w[1][0] + w[0][0],
                w[2][1] - 2.0 * w[1][1] + w[0][1],
            ];
            a = a.max(d2[0].hypot(d2[1]) / (dt * dt));
        }
        (v, a)
    }

    #[test]
    fn starts_and_ends_on_the_path_ends_and_respects_the_speed_limit() {
        let s = Schedule::new(vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]], 0.5, 2.0);
        assert_eq!(s.at(0.0), [0.0, 0.0]);
        assert_eq!(s.at(s.duration_s()), [1.0, 1.0]);
        // Two legs of 1 m at 0.5 m/s, each with its ramps: 2 x (2 s + 0.25 s).
        assert!((s.duration_s() - 4.5).abs() < 1e-9, "{}", s.duration_s());
        // The corner is passed at rest.
        assert_eq!(s.at(2.25), [1.0, 0.0]);
    }

    #[test]
    fn the_sampled_reference_keeps_both_limits_through_corners() {
        // A zig-zag with a sharp reversal and a leg too short to cruise.
        let pts = vec![
            [0.0, 0.0],
            [1.0, 0.3],
            [0.2, 0.35],
            [0.21, 0.36],
            [1.5, -0.4],
        ];
        for (v_max, a_max) in [(0.8, 3.0), (0.3, 0.5), (2.0, 10.0)] {
            let s = Schedule::new(pts.clone(), v_max, a_max);
            let (v, a) = sampled_limits(&s, 0.005);
            assert!(v <= v_max + 1e-9, "speed {v} > {v_max}");
            assert!(a <= a_max * (1.0 + 1e-6), "accel {a} > {a_max}");
        }
    }

    #[test]
    fn legs_keep_their_own_limits_and_a_point_is_a_still_schedule() {
        let s = Schedule::with_limits(
            vec![[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]],
            &[(1.0, 1.0), (0.1, 1.0)],
        );
        // Leg 1: 1 + 1 s; leg 2: 0.1 + 10 s.
        assert!((s.duration_s() - 12.1).abs() < 1e-9, "{}", s.duration_s());
        let p = Schedule::new(vec![[0.3, 0.4]], 1.0, 1.0);
        assert_eq!(p.duration_s(), 0.0);
        assert_eq!(p.at(0.0), [0.3, 0.4]);
        assert_eq!(p.at(5.0), [0.3, 0.4]);
    }

    #[test]
    fn a_leg_shaped_on_its_own_stays_on_the_polyline_within_the_limits() {
        use crate::world::shaping::{Mode, Shaper};
        let pts = vec![[0.0, 0.0], [1.0, 0.0], [1.0, 0.6]];
        let shaper = Shaper::zv(Mode {
            omega: 4.0,
            zeta: 0.05,
        });
        let plain = Schedule::new(pts.clone(), 0.6, 2.0);
        let s = Schedule::new(pts, 0.6, 2.0).shaped_per_leg(shaper.clone());
        // Each of the two legs ends one shaper length later.
        let longer = s.duration_s() - plain.duration_s();
        assert!((longer - 2.0 * shaper.length_s()).abs() < 1e-9, "{longer}");
        assert_eq!(s.at(0.0), [0.0, 0.0]);
        assert_eq!(s.at(s.duration_s()), [1.0, 0.6]);
        // On a leg at every instant: z = 0 on the first, x = 1 on the second.
        let n = (s.duration_s() / 0.01) as usize;
        for k in 0..=n {
            let p = s.at(k as f64 * 0.01);
            let on_first = p[1].abs() < 1e-12 && (-1e-12..=1.0 + 1e-12).contains(&p[0]);
            let on_second = (p[0] - 1.0).abs() < 1e-12;
            assert!(on_first || on_second, "{p:?} at {} s", k as f64 * 0.01);
        }
        let (v, a) = sampled_limits(&s, 0.005);
        assert!(v <= 0.6 + 1e-9, "speed {v}");
        assert!(a <= 2.0 * (1.0 + 1e-6), "accel {a}");
    }
}
