//! Input shaping (Singer and Seering's ZV and ZVD shapers): a command convolved with a few
//! impulses, timed and weighted from a vibration mode's frequency and damping, moves a
//! crane's load without leaving it swinging. Several modes (a chain, a strip) take the
//! convolution of each mode's shaper.
//!
//! Every shaper here has positive impulses summing to 1, so a shaped reference is at each
//! instant a weighted mean of the reference at a few earlier instants: on a straight leg
//! it stays on the leg, and its speed and acceleration never exceed the reference's. The
//! cost is the shaper's length, added to the motion's.
use std::f64::consts::PI;

/// One vibration mode of the part, as the carrier's motion excites it.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Mode {
    /// Undamped natural frequency, rad/s.
    pub omega: f64,
    /// Damping ratio (0: undamped; below 1).
    pub zeta: f64,
}

impl Mode {
    /// The damped period, s.
    pub fn damped_period_s(&self) -> f64 {
        2.0 * PI / (self.omega * (1.0 - self.zeta * self.zeta).max(1e-12).sqrt())
    }

    /// The decay over half a damped period: the ratio of successive impulse weights.
    fn k(&self) -> f64 {
        let z = self.zeta.clamp(0.0, 0.99);
        (-z * PI / (1.0 - z * z).sqrt()).exp()
    }
}

/// Impulses (time s, weight) to convolve a command with; the weights are positive and sum
/// to 1, the first impulse is at time 0.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Shaper {
    /// (time, weight), by time.
    pub impulses: Vec<(f64, f64)>,
}

impl Shaper {
    /// The identity: one impulse of weight 1 at 0.
    pub fn none() -> Shaper {
        Shaper {
            impulses: vec![(0.0, 1.0)],
        }
    }

    /// Zero vibration (ZV) for `m`: two impulses half a damped period apart.
    pub fn zv(m: Mode) -> Shaper {
        let k = m.k();
        let half = 0.5 * m.damped_period_s();
        Shaper {
            impulses: vec![(0.0, 1.0 / (1.0 + k)), (half, k / (1.0 + k))],
        }
    }

    /// Zero vibration and derivative (ZVD) for `m`: three impulses, robust to a frequency
    /// off by about 20%, one damped period long.
    pub fn zvd(m: Mode) -> Shaper {
        let k = m.k();
        let half = 0.5 * m.damped_period_s();
        let s = (1.0 + k) * (1.0 + k);
        Shaper {
            impulses: vec![(0.0, 1.0 / s), (half, 2.0 * k / s), (2.0 * half, k * k / s)],
        }
    }

    /// The convolution of two shapers: a command shaped for both modes.
    pub fn then(&self, other: &Shaper) -> Shaper {
        let mut v: Vec<(f64, f64)> = Vec::new();
        for &(t1, a1) in &self.impulses {
            for &(t2, a2) in &other.impulses {
                v.push((t1 + t2, a1 * a2));
            }
        }
        v.sort_by(|a, b| a.0.total_cmp(&b.0));
        // Impulses at one time merge.
        let mut merged: Vec<(f64, f64)> = Vec::new();
        for (t, a) in v {
            match merged.last_mut() {
                Some(last) if (last.0 - t).abs() < 1e-12 => last.1 += a,
                _ => merged.push((t, a)),
            }
        }
        Shaper { impulses: merged }
    }

    /// The ZV shaper of every mode in `modes`, convolved (the identity for none).
    pub fn zv_all(modes: &[Mode]) -> Shaper {
        modes
            .iter()
            .fold(Shaper::none(), |s, &m| s.then(&Shaper::zv(m)))
    }

    /// How much later a shaped command ends than the reference, s.
    pub fn length_s(&self) -> f64 {
        self.impulses.last().map_or(0.0, |i| i.0)
    }

    /// Whether this is the identity.
    pub fn is_none(&self) -> bool {
        self.impulses.len() == 1
    }
}

/// The residual vibration, as a fraction of an unshaped step's, that `shaper` leaves in
/// mode `m` after a step command (Singer and Seering's V: 0 for a perfect shaper).
pub fn residual_vibration(shaper: &Shaper, m: Mode) -> f64 {
    let wd = m.omega * (1.0 - m.zeta * m.zeta).max(0.0).sqrt();
    let t_end = shaper.length_s();
    let (mut c, mut s) = (0.0, 0.0);
    for &(t, a) in &shaper.impulses {
        let e = a * (m.zeta * m.omega * (t - t_end)).exp();
        c += e * (wd * t).cos();
        s += e * (wd * t).sin();
    }
    c.hypot(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A damped oscillator x'' + 2 zeta w x' + w^2 x = -a(t) driven by a sampled
    /// acceleration, integrated with small steps: the amplitude left after it ends.
    fn residual_amplitude(m: Mode, accel: &dyn Fn(f64) -> f64, t_end: f64) -> f64 {
        let dt = 1e-4;
        let (mut x, mut v) = (0.0f64, 0.0f64);
        let mut t = 0.0;
        while t < t_end {
            let a = -accel(t) - 2.0 * m.zeta * m.omega * v - m.omega * m.omega * x;
            v += a * dt;
            x += v * dt;
            t += dt;
        }
        let wd = m.omega * (1.0 - m.zeta * m.zeta).sqrt();
        (x * x + ((v + m.zeta * m.omega * x) / wd).powi(2)).sqrt()
    }

    /// A rest-to-rest trapezoid's acceleration (ramps `a`, cruise `v`, length `l`) shaped
    /// by `s`: the sum of the shifted, weighted copies.
    fn shaped_accel(s: &Shaper, a: f64, v: f64, l: f64) -> impl Fn(f64) -> f64 + '_ {
        let ramp = v / a;
        let cruise = (l - v * ramp) / v;
        move |t: f64| {
            s.impulses
                .iter()
                .map(|&(ti, w)| {
                    let u = t - ti;
                    let acc = if (0.0..ramp).contains(&u) {
                        a
                    } else if (ramp + cruise..2.0 * ramp + cruise).contains(&u) {
                        -a
                    } else {
                        0.0
                    };
                    w * acc
                })
                .sum()
        }
    }

    #[test]
    fn weights_are_positive_and_sum_to_one() {
        let m = Mode {
            omega: 5.5,
            zeta: 0.02,
        };
        for s in [
            Shaper::zv(m),
            Shaper::zvd(m),
            Shaper::zv(m).then(&Shaper::zv(Mode {
                omega: 17.0,
                zeta: 0.05,
            })),
        ] {
            let sum: f64 = s.impulses.iter().map(|i| i.1).sum();
            assert!((sum - 1.0).abs() < 1e-12, "{s:?}");
            assert!(s.impulses.iter().all(|i| i.1 > 0.0 && i.0 >= 0.0));
            assert_eq!(s.impulses[0].0, 0.0);
        }
        assert!(Shaper::none().is_none() && Shaper::zv_all(&[]).is_none());
        // ZV is half a damped period long, ZVD a whole one.
        let half = 0.5 * m.damped_period_s();
        assert!((Shaper::zv(m).length_s() - half).abs() < 1e-12);
        assert!((Shaper::zvd(m).length_s() - 2.0 * half).abs() < 1e-12);
    }

    #[test]
    fn a_shaped_trapezoid_leaves_no_swing_and_an_unshaped_one_does() {
        // The pendulum of models/pendulum_shelf.xml: about 5.5 rad/s, lightly damped.
        let m = Mode {
            omega: 5.5,
            zeta: 0.01,
        };
        let (a, v, l) = (3.0, 0.8, 1.2);
        let duration = 2.0 * v / a + (l - v * v / a) / v;
        let plain = residual_amplitude(m, &shaped_accel(&Shaper::none(), a, v, l), duration);
        for s in [Shaper::zv(m), Shaper::zvd(m)] {
            let shaped = residual_amplitude(m, &shaped_accel(&s, a, v, l), duration + s.length_s());
            assert!(shaped < 0.01 * plain, "shaped {shaped} vs plain {plain}");
            assert!(residual_vibration(&s, m) < 1e-9);
        }
        assert!(plain > 1e-3, "{plain}");
        // ZVD still works with the frequency 10% off; ZV much less so.
        let off = Mode {
            omega: 1.1 * m.omega,
            ..m
        };
        let zvd = residual_vibration(&Shaper::zvd(m), off);
        let zv = residual_vibration(&Shaper::zv(m), off);
        assert!(zvd < 0.05 && zv > zvd, "ZVD {zvd}, ZV {zv}");
    }

    #[test]
    fn two_modes_need_both_shapers() {
        let (m1, m2) = (
            Mode {
                omega: 4.0,
                zeta: 0.02,
            },
            Mode {
                omega: 13.0,
                zeta: 0.05,
            },
        );
        let both = Shaper::zv_all(&[m1, m2]);
        assert!(residual_vibration(&both, m1) < 1e-9);
        assert!(residual_vibration(&both, m2) < 1e-9);
        assert!(residual_vibration(&Shaper::zv(m1), m2) > 0.1);
        assert_eq!(both.impulses.len(), 4);
    }
}
