//! Time laws for actuated motions: a polyline followed leg by leg, each leg a trapezoidal
//! speed profile from rest to rest (accelerate at `a_max`, cruise at `v_max`, decelerate).
//!
//! Stopping at every corner is what keeps the commanded reference within the speed and
//! acceleration limits at every step: a profile along the total arc length turns the
//! velocity's direction instantly at a corner (an unbounded acceleration). RRT paths are
//! shortcut to a few legs, so the stops cost little. Where a corner may be cut, the next
//! leg may start while the one before slows down ([`Schedule::blended`]): both ramp gentler
//! there, so that their sum keeps the limits, and X_a turns at speed.
use crate::world::geometry::{dist, lerp, unit, Point};
use crate::world::shaping::Shaper;

/// One leg: a straight motion from rest to rest, speeding up at `a_in` and slowing down at
/// `a_out` (the same but where a corner is blended, [`Schedule::blended`]).
#[derive(Debug, Clone)]
struct Leg<const D: usize> {
    from: Point<D>,
    to: Point<D>,
    length: f64,
    /// Peak speed (v_max, or lower for a leg too short to reach it: a triangle).
    v_peak: f64,
    a_in: f64,
    a_out: f64,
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
            a_in: a_max,
            a_out: a_max,
            t0,
            duration: p.duration,
        }
    }

    /// A leg whose ramps differ: up at `a_in`, down at `a_out`.
    fn ramped(from: Point<D>, to: Point<D>, v_max: f64, [a_in, a_out]: [f64; 2]) -> Leg<D> {
        if a_in == a_out {
            return Leg::new(from, to, v_max, a_in, 0.0);
        }
        let length = dist(from, to);
        // The triangle's peak: v²/2a_in + v²/2a_out = length.
        let v_peak = v_max.min((2.0 * length * a_in * a_out / (a_in + a_out)).sqrt());
        let duration = if length == 0.0 {
            0.0
        } else {
            length / v_peak + 0.5 * v_peak / a_in + 0.5 * v_peak / a_out
        };
        Leg {
            from,
            to,
            length,
            v_peak,
            a_in,
            a_out,
            t0: 0.0,
            duration,
        }
    }

    /// Duration of the ramp down at the end, s.
    fn ramp_out_s(&self) -> f64 {
        self.v_peak / self.a_out
    }

    /// Arc length reached at local time t.
    fn s_at(&self, t: f64) -> f64 {
        let v = self.v_peak;
        let t = t.clamp(0.0, self.duration);
        let t_acc = v / self.a_in;
        if t < t_acc {
            0.5 * self.a_in * t * t
        } else if t <= self.duration - v / self.a_out {
            0.5 * v * t_acc + v * (t - t_acc)
        } else {
            let r = self.duration - t;
            self.length - 0.5 * self.a_out * r * r
        }
    }

    /// The point reached at global time t.
    fn at(&self, t: f64) -> Point<D> {
        let s = self.s_at(t - self.t0);
        lerp(self.from, self.to, (s / self.length).clamp(0.0, 1.0))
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
    /// Whether a leg may start before the one before it ends ([`Schedule::blended`]).
    overlapping: bool,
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
        Schedule::of_legs(legs, &points, t, false)
    }

    /// The unshaped schedule of `legs` along `points`, `duration_s` long.
    fn of_legs(legs: Vec<Leg<D>>, points: &[Point<D>], duration_s: f64, overlapping: bool) -> Self {
        Schedule {
            legs,
            start: points[0],
            end: *points.last().expect("not empty"),
            duration_s,
            shaper: Shaper::none(),
            per_leg: false,
            overlapping,
        }
    }

    /// Follows `points` at `v_max` and `a_max` with its corners blended: at corner i (the
    /// end of leg i) the next leg starts `fractions[i]` of a ramp before the leg ends (0:
    /// a stop there, as [`Schedule::new`]). Across a blended corner both legs ramp at
    /// `a_max / |d_i+1 - d_i|` (at most `a_max`), so that the command, their sum, keeps
    /// within both limits while it turns; the corner is cut by up to
    /// `fraction² v² |d_i+1 - d_i|² / 8 a` (5 cm at 0.8 m/s and 3 m/s² round a right angle).
    /// A whole blend saves a ramp of `a_max` at every corner; a part blend of a turn
    /// sharper than 60° may ramp slower than it saves.
    pub fn blended(points: Vec<Point<D>>, v_max: f64, a_max: f64, fractions: &[f64]) -> Self {
        assert!(v_max > 0.0 && a_max > 0.0);
        let mut pts = points.clone();
        pts.dedup_by(|a, b| dist(*a, *b) == 0.0);
        assert!(!pts.is_empty(), "a schedule needs a point");
        let n = pts.len() - 1;
        assert!(
            fractions.len() >= n.saturating_sub(1),
            "one fraction per corner"
        );
        let f = |i: usize| fractions[i].clamp(0.0, 1.0);
        // Corner i's ramp acceleration, if blended.
        let corner_a: Vec<f64> = (0..n.saturating_sub(1))
            .map(|i| {
                let turn = dist(unit(pts[i], pts[i + 1]), unit(pts[i + 1], pts[i + 2]));
                a_max.min(a_max / turn.max(1e-12))
            })
            .collect();
        let mut legs: Vec<Leg<D>> = Vec::with_capacity(n);
        let mut t = 0.0;
        for i in 0..n {
            let a_in = if i > 0 && f(i - 1) > 0.0 {
                corner_a[i - 1]
            } else {
                a_max
            };
            let a_out = if i + 1 < n && f(i) > 0.0 {
                corner_a[i]
            } else {
                a_max
            };
            let mut leg = Leg::ramped(pts[i], pts[i + 1], v_max, [a_in, a_out]);
            if let Some(prev) = legs.last() {
                // Both ramps at the corner's acceleration: the overlap stays within the
                // shorter, so that at most two legs move at once and their speeds sum to
                // at most the slower's peak.
                let ramp_in = leg.v_peak / leg.a_in;
                t -= f(i - 1) * prev.ramp_out_s().min(ramp_in);
            }
            leg.t0 = t;
            t += leg.duration;
            legs.push(leg);
        }
        Schedule::of_legs(legs, &points, t, true)
    }

    /// The times, s, between which corner i (the end of leg i) is blended: the next leg
    /// already moves and this one still does (an empty span at a stop).
    pub fn corner_span(&self, i: usize) -> (f64, f64) {
        let (a, b) = (&self.legs[i], &self.legs[i + 1]);
        (b.t0, (a.t0 + a.duration).max(b.t0))
    }

    /// The curve the command follows, as a polyline: the points, or with blended corners
    /// each blend in `chords` chords.
    pub fn curve(&self, chords: usize) -> Vec<Point<D>> {
        let mut c = vec![self.start];
        for i in 0..self.corners() {
            let (t0, t1) = self.corner_span(i);
            if t1 > t0 {
                let at = |k: usize| self.unshaped_at(t0 + (t1 - t0) * k as f64 / chords as f64);
                c.extend((0..=chords).map(at));
            } else {
                c.push(self.legs[i].to);
            }
        }
        c.push(self.end);
        c
    }

    /// Whether some corner is blended: the command then leaves the polyline there.
    pub fn cuts_corners(&self) -> bool {
        (0..self.corners()).any(|i| {
            let (t0, t1) = self.corner_span(i);
            t1 > t0
        })
    }

    /// The corners of the path (its legs less one).
    pub fn corners(&self) -> usize {
        self.legs.len().saturating_sub(1)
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
        assert!(!self.overlapping, "legs shaped on their own do not overlap");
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
        let mut p = self.legs[i].at(t);
        if self.overlapping {
            // The next legs already under way add their own displacement.
            for leg in self.legs[i + 1..].iter().take_while(|l| t > l.t0) {
                let q = leg.at(t);
                for k in 0..D {
                    p[k] += q[k] - leg.from[k];
                }
            }
        }
        p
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

    /// A zig-zag with a sharp reversal and a leg too short to cruise.
    fn zigzag() -> Vec<Point<2>> {
        vec![
            [0.0, 0.0],
            [1.0, 0.3],
            [0.2, 0.35],
            [0.21, 0.36],
            [1.5, -0.4],
        ]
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
        let pts = zigzag();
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

    #[test]
    fn blended_corners_keep_both_limits_and_save_a_ramp_each() {
        let pts = zigzag();
        for (v_max, a_max) in [(0.8, 3.0), (0.3, 0.5), (2.0, 10.0)] {
            let stops = Schedule::new(pts.clone(), v_max, a_max);
            // No blend at all is the schedule that stops at every corner, bit for bit.
            let none = Schedule::blended(pts.clone(), v_max, a_max, &[0.0; 3]);
            assert_eq!(none.duration_s(), stops.duration_s());
            for k in 0..100 {
                let t = stops.duration_s() * k as f64 / 99.0;
                assert_eq!(none.at(t), stops.at(t));
            }
            for f in [1.0, 0.5, 0.25] {
                let s = Schedule::blended(pts.clone(), v_max, a_max, &[f; 3]);
                let (v, a) = sampled_limits(&s, 0.002);
                assert!(
                    v <= v_max * (1.0 + 1e-6),
                    "speed {v} > {v_max} at blend {f}"
                );
                assert!(
                    a <= a_max * (1.0 + 1e-3),
                    "accel {a} > {a_max} at blend {f}"
                );
                // A partial blend of a sharp turn ramps slower than it saves.
                assert!(f < 1.0 || s.duration_s() < stops.duration_s(), "blend {f}");
                assert_eq!(s.at(s.duration_s()), [1.5, -0.4]);
                assert_eq!(s.at(0.0), [0.0, 0.0]);
            }
        }
    }

    #[test]
    fn a_blended_right_angle_cuts_the_corner_by_the_bound_and_follows_its_curve() {
        let pts = vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]];
        let (v, a) = (0.8, 3.0);
        let stops = Schedule::new(pts.clone(), v, a);
        for f in [1.0, 0.5] {
            let s = Schedule::blended(pts.clone(), v, a, &[f]);
            // Both ramps at a / sqrt(2), the overlap one ramp of theirs: the corner is
            // passed without slowing, a whole ramp of `stops` saved.
            let ramp = v / (a / 2f64.sqrt());
            let saved = stops.duration_s() - s.duration_s();
            let expected = v / a - (1.0 - f) * ramp;
            assert!(
                (saved - expected).abs() < 1e-9,
                "saved {saved}, expected {expected}"
            );
            let (t0, t1) = s.corner_span(0);
            assert!((t1 - t0 - f * ramp).abs() < 1e-9);
            let bound = f * f * v * v * 2.0 / (8.0 * a);
            let curve = s.curve(16);
            let n = (s.duration_s() / 0.001) as usize;
            let mut cut = 0.0f64;
            for k in 0..=n {
                let p = s.at(k as f64 * 0.001);
                cut = cut.max(crate::world::geometry::dist_point_polyline(p, &pts));
                let off = crate::world::geometry::dist_point_polyline(p, &curve);
                assert!(off < 5e-4, "{off} off the curve at {p:?}");
            }
            assert!(
                cut > 0.5 * bound && cut <= bound + 1e-9,
                "cut {cut}, bound {bound}"
            );
        }
    }
}
