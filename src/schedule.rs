//! Time laws for actuated motions: a polyline followed at a trapezoidal speed profile
//! (accelerate at `a_max`, cruise at `v_max`, decelerate), so the path starts and ends at
//! rest and the commanded targets stay smooth enough for position actuators.
use crate::geometry::{dist, lerp, Point};

/// A polyline with a trapezoidal speed profile along its arc length.
#[derive(Debug, Clone)]
pub struct Schedule {
    points: Vec<Point>,
    /// Arc length at each point.
    cumulative: Vec<f64>,
    v_max: f64,
    a_max: f64,
    duration_s: f64,
}

impl Schedule {
    /// Follows `points` with speed limit `v_max` (m/s) and acceleration limit `a_max` (m/s²).
    pub fn new(points: Vec<Point>, v_max: f64, a_max: f64) -> Schedule {
        assert!(!points.is_empty() && v_max > 0.0 && a_max > 0.0);
        let mut cumulative = vec![0.0];
        for w in points.windows(2) {
            let last = *cumulative.last().unwrap_or(&0.0);
            cumulative.push(last + dist(w[0], w[1]));
        }
        let length = *cumulative.last().unwrap_or(&0.0);
        // Triangle profile when the path is too short to reach v_max.
        let v_peak = v_max.min((length * a_max).sqrt());
        let duration_s = if length == 0.0 {
            0.0
        } else {
            v_peak / a_max + length / v_peak
        };
        Schedule {
            points,
            cumulative,
            v_max: v_peak,
            a_max,
            duration_s,
        }
    }

    /// Total time of the motion, s.
    pub fn duration_s(&self) -> f64 {
        self.duration_s
    }

    /// Length of the path, m.
    pub fn length_m(&self) -> f64 {
        *self.cumulative.last().unwrap_or(&0.0)
    }

    /// Arc length reached at time t.
    fn s_at(&self, t: f64) -> f64 {
        let (v, a, total) = (self.v_max, self.a_max, self.length_m());
        let t = t.clamp(0.0, self.duration_s);
        let t_acc = v / a;
        if t < t_acc {
            0.5 * a * t * t
        } else if t <= self.duration_s - t_acc {
            0.5 * v * t_acc + v * (t - t_acc)
        } else {
            let r = self.duration_s - t;
            total - 0.5 * a * r * r
        }
    }

    /// The commanded position at time t (clamped to the ends).
    pub fn at(&self, t: f64) -> Point {
        let s = self.s_at(t);
        let i = self
            .cumulative
            .partition_point(|&c| c < s)
            .clamp(1, self.points.len().max(2) - 1);
        if self.points.len() == 1 {
            return self.points[0];
        }
        let (s0, s1) = (self.cumulative[i - 1], self.cumulative[i]);
        let f = if s1 > s0 { (s - s0) / (s1 - s0) } else { 1.0 };
        lerp(self.points[i - 1], self.points[i], f.clamp(0.0, 1.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn starts_and_ends_on_the_path_ends_and_respects_the_speed_limit() {
        let s = Schedule::new(vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]], 0.5, 2.0);
        assert_eq!(s.at(0.0), [0.0, 0.0]);
        assert_eq!(s.at(s.duration_s()), [1.0, 1.0]);
        let dt = 0.001;
        let mut t = 0.0;
        while t < s.duration_s() {
            let v = dist(s.at(t), s.at(t + dt)) / dt;
            assert!(v <= 0.5 + 1e-6, "speed {v} at {t}");
            t += dt;
        }
        // 2 m at 0.5 m/s plus the ramps: 4 s + 0.25 s.
        assert!((s.duration_s() - 4.25).abs() < 1e-9);
    }
}
