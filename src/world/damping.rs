//! The active damping hold at a pseudo goal: the carrier moves against the part's swing
//! (a crane's anti-sway rule) until it is calm, within the scene's speed and acceleration
//! limits and a bounded distance from p. Pure: it sees the part's relative position, the
//! simulator applies the offset it returns.
use super::geometry::Point;

/// How the carrier damps a swinging part: it accelerates along the tip's horizontal
/// velocity relative to X_a (`gain`), held near p by a weak spring (`center`), within the
/// scene's speed and acceleration limits and `max_offset_m` of p. For a pendulum of
/// frequency ω the gain adds a damping ratio of gain / (2ω) whatever its length.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActiveDamping {
    /// Carrier acceleration per m/s of the tip's relative velocity, 1/s. Default 3: a
    /// damping ratio of about 0.3 for a 0.4 m pendulum (ω ≈ 5 rad/s).
    pub gain_per_s: f64,
    /// Frequency of the spring that keeps X_a near p (critically damped), rad/s. Default 1.
    pub center_radps: f64,
    /// The largest offset of X_a from p, m. Default 0.05.
    pub max_offset_m: f64,
    /// Time constant of the way back to p once the part is calm, s. Default 0.05.
    pub return_s: f64,
    /// The hold at p is passive this long first: a part that comes to rest by itself is
    /// never moved (s). Default 4.
    pub after_s: f64,
}

impl Default for ActiveDamping {
    fn default() -> Self {
        ActiveDamping {
            gain_per_s: 3.0,
            center_radps: 1.0,
            max_offset_m: 0.05,
            return_s: 0.05,
            after_s: 4.0,
        }
    }
}

/// The carrier's offset from p while damping, step by step.
#[derive(Debug, Clone)]
pub struct SwingDamper<const D: usize> {
    rule: ActiveDamping,
    dt: f64,
    max_speed: f64,
    max_accel: f64,
    offset: Point<D>,
    speed: Point<D>,
    last_rel: Option<Point<D>>,
    /// The slow mean of `rel` (the swing's centre).
    mean: Option<Point<D>>,
    /// The swing's horizontal amplitude about it (a decaying peak), m.
    amp_m: f64,
}

/// The slowest swing the gain's fit assumes, rad/s (a pendulum of 1.1 m).
pub const MIN_RADPS: f64 = 3.0;
/// Time constant of the swing's mean and of its amplitude's decay, s.
const MEAN_S: f64 = 1.0;
/// The fit's share of the bound: on pendulums of 0.2 .. 1 m swinging 0.1 .. 1 rad the
/// offset then peaks at 0.4 .. 1.6 x the bound (the driver gives half its room as bound).
const GAIN_ROOM: f64 = 0.2;

impl<const D: usize> SwingDamper<D> {
    /// A damper for steps of `dt` s that keeps the carrier within `max_speed_mps` and
    /// `max_accel_mps2`.
    pub fn new(rule: ActiveDamping, dt: f64, max_speed_mps: f64, max_accel_mps2: f64) -> Self {
        SwingDamper {
            rule,
            dt,
            max_speed: max_speed_mps,
            max_accel: max_accel_mps2,
            offset: [0.0; D],
            speed: [0.0; D],
            last_rel: None,
            mean: None,
            amp_m: 0.0,
        }
    }

    /// Keeps the offset within `room_m` (the distance from p to the contact region C or to
    /// the workspace bounds, if nearer than the rule's largest offset; none: no damping).
    pub fn with_room(mut self, room_m: f64) -> Self {
        self.rule.max_offset_m = self.rule.max_offset_m.min(room_m.max(0.0));
        self
    }

    /// The offset of X_a from p for the next step, given the tip's position relative to X_a
    /// now (`rel`, X_a's coordinates, the last one vertical). Only the horizontal axes move.
    ///
    /// A saturated damper pumps energy in (measured: a 0.4 m pendulum at 0.3 rad with a
    /// 5 cm bound ends at 1.1 rad), so the gain is lowered instead, to what keeps the
    /// offset within its bound for the swing measured (its amplitude about a slow mean): the
    /// offset of the rule is about gain · amplitude / ω, and ω is at least [`MIN_RADPS`].
    pub fn update(&mut self, rel: Point<D>) -> Point<D> {
        let h = D - 1;
        let mean = self.mean.get_or_insert(rel);
        let k = self.dt / MEAN_S;
        let mut dev = 0.0;
        for i in 0..h {
            mean[i] += (rel[i] - mean[i]) * k;
            dev += (rel[i] - mean[i]).powi(2);
        }
        self.amp_m = dev.sqrt().max(self.amp_m * (-k).exp());
        let fit = GAIN_ROOM * self.rule.max_offset_m * MIN_RADPS / self.amp_m.max(1e-12);
        let gain = self.rule.gain_per_s.min(fit);
        let (w, o, v) = (self.rule.center_radps, self.offset, self.speed);
        let mut a = [0.0; D];
        for i in 0..h {
            let v_rel = self
                .last_rel
                .map_or(0.0, |last| (rel[i] - last[i]) / self.dt);
            a[i] = gain * v_rel - w * w * o[i] - 2.0 * w * v[i];
        }
        self.last_rel = Some(rel);
        self.accelerate(a)
    }

    /// One step with acceleration `a`, at most the acceleration limit, the speed kept within
    /// the speed limit.
    fn accelerate(&mut self, mut a: Point<D>) -> Point<D> {
        let n = norm(a);
        if n > self.max_accel {
            a = a.map(|x| x * self.max_accel / n);
        }
        let mut v: Point<D> = std::array::from_fn(|i| self.speed[i] + a[i] * self.dt);
        let n = norm(v);
        if n > self.max_speed {
            // A projection onto the speed ball: the change stays within a * dt.
            v = v.map(|x| x * self.max_speed / n);
        }
        self.speed = v;
        self.offset = std::array::from_fn(|i| self.offset[i] + v[i] * self.dt);
        self.offset
    }

    /// The offset for the next step on the way back to p (0), once the part is calm.
    pub fn release(&mut self) -> Point<D> {
        self.follow([0.0; D])
    }

    /// True once the carrier is back at p and still (to 1e-9 m).
    pub fn released(&self) -> bool {
        norm(self.offset) < 1e-9 && norm(self.speed) * self.dt < 1e-9
    }

    /// One step towards `want`: the wanted speed (to it within `return_s`, at most the speed
    /// limit), reached within the acceleration limit.
    fn follow(&mut self, want: Point<D>) -> Point<D> {
        let mut v: Point<D> =
            std::array::from_fn(|i| (want[i] - self.offset[i]) / self.rule.return_s);
        let n = norm(v);
        if n > self.max_speed {
            v = v.map(|x| x * self.max_speed / n);
        }
        self.accelerate(std::array::from_fn(|i| (v[i] - self.speed[i]) / self.dt))
    }
}

fn norm<const D: usize>(v: Point<D>) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    const DT: f64 = 0.005;

    /// A pendulum of length `l` on a carrier that follows its command exactly: the largest
    /// swing angle over the last second of `t_s` with the damper on (or off).
    fn pendulum_swing(l: f64, t_s: f64, damp: bool) -> f64 {
        let g = 9.81;
        let (mut th, mut w) = (0.3f64, 0.0f64);
        let mut d = SwingDamper::<2>::new(ActiveDamping::default(), DT, 0.8, 3.0);
        let (mut x, mut xv) = (0.0f64, 0.0f64);
        let mut worst: f64 = 0.0;
        let n = (t_s / DT) as usize;
        for k in 0..n {
            let rel = [l * th.sin(), -l * th.cos()];
            let target = if damp { d.update(rel)[0] } else { 0.0 };
            let nxv = (target - x) / DT;
            let xa = (nxv - xv) / DT;
            (x, xv) = (target, nxv);
            // L θ'' = -g sin θ - x'' cos θ (semi-implicit Euler).
            w += DT * (-g * th.sin() - xa * th.cos()) / l;
            th += DT * w;
            if k + (1.0 / DT) as usize >= n {
                worst = worst.max(th.abs());
            }
        }
        worst
    }

    #[test]
    fn the_carrier_moving_against_the_swing_damps_a_pendulum() {
        let free = pendulum_swing(0.4, 10.0, false);
        let damped = pendulum_swing(0.4, 10.0, true);
        assert!(free > 0.29, "undamped swing {free}");
        assert!(damped < 0.01, "damped swing {damped} rad after 10 s");
    }

    #[test]
    fn the_offset_keeps_the_speed_acceleration_and_distance_limits_and_returns_to_zero() {
        let (v_max, a_max) = (0.8, 3.0);
        let mut d = SwingDamper::<3>::new(ActiveDamping::default(), DT, v_max, a_max);
        let mut offsets = vec![[0.0; 3]];
        for k in 0..400 {
            // A violent swing: 2 m/s relative speed reversing every 0.2 s.
            let x = 0.1 * ((k as f64) * DT * 15.0).sin();
            offsets.push(d.update([x, -x, 0.3 * x]));
        }
        while !d.released() {
            offsets.push(d.release());
            assert!(offsets.len() < 2000, "never back at p");
        }
        for w in offsets.windows(3) {
            let v = norm(std::array::from_fn::<f64, 3, _>(|i| {
                (w[2][i] - w[1][i]) / DT
            }));
            let dv = norm(std::array::from_fn::<f64, 3, _>(|i| {
                (w[2][i] - 2.0 * w[1][i] + w[0][i]) / (DT * DT)
            }));
            assert!(v <= v_max * (1.0 + 1e-9), "speed {v}");
            assert!(dv <= a_max * (1.0 + 1e-9), "acceleration {dv}");
            assert!(norm(w[2]) <= ActiveDamping::default().max_offset_m + 1e-9);
            // The vertical axis is left alone.
            assert_eq!(w[2][2], 0.0);
        }
    }

    #[test]
    fn the_carrier_accelerates_along_the_relative_velocity() {
        let mut d = SwingDamper::<2>::new(ActiveDamping::default(), DT, 0.8, 3.0);
        d.update([0.0, -0.4]);
        let o = d.update([0.001, -0.4]);
        assert!(o[0] > 0.0 && o[1] == 0.0, "{o:?}");
    }
}
