//! Timing one straight leg of an arm: its joint path sampled by IK, and the fastest
//! rest-to-rest trapezoid along it that keeps every joint within its speed and
//! acceleration limits ([`super::Actuation::leg_limits`]).
use super::ik::{solve_ik, Ik};
use crate::mujoco::Data;
use crate::world::geometry::{lerp, lift, Point};
use crate::world::schedule::Trapezoid;

/// An arm leg's joint path: |q'| and |q''| (derivatives along the arc length s) at each
/// of its samples, about one a centimetre.
pub(super) struct JointPath {
    /// The leg's length, m.
    len: f64,
    /// Spacing of the samples, m.
    h: f64,
    /// Samples 0..=m.
    m: usize,
    /// Joints per sample.
    nj: usize,
    /// |q'| per sample and joint (row-major).
    d1: Vec<f64>,
    /// |q''| per sample and joint (row-major).
    d2: Vec<f64>,
}

/// The joints' limits the leg must keep: (rad/s, rad/s²).
#[derive(Clone, Copy)]
pub(super) struct JointCaps {
    pub(super) qd_max: f64,
    pub(super) qdd_max: f64,
}

impl JointPath {
    /// Samples the leg from `from` to `to` (`len` apart, > 0) by IK, each solve warm-started
    /// from the one before in `data`.
    pub(super) fn sample<const D: usize>(
        ik: &Ik,
        data: &mut Data,
        from: Point<D>,
        to: Point<D>,
        len: f64,
    ) -> JointPath {
        let m = (len / 0.01).ceil().max(4.0) as usize;
        let h = len / m as f64;
        let mut qs = Vec::with_capacity(m + 1);
        for k in 0..=m {
            solve_ik(
                ik,
                data,
                lift(lerp(from, to, k as f64 / m as f64), ik.y),
                10,
                1e-9,
            );
            qs.push(ik.joints.iter().map(|j| data.ctrl()[j.actuator]).collect());
        }
        let nj = ik.joints.len();
        let (d1, d2) = derivatives(&qs, m, nj, h);
        JointPath {
            len,
            h,
            m,
            nj,
            d1,
            d2,
        }
    }

    /// True if the joints keep `caps` at every sample on the profile with cruise speed vc
    /// and ramps at ac (at a ramp's end s̈ jumps; the sample takes the ramp's ac).
    fn fits(&self, vc: f64, ac: f64, caps: JointCaps) -> bool {
        let (len, h, nj) = (self.len, self.h, self.nj);
        let profile = Trapezoid::new(len, vc, ac);
        let ramp = profile.ramp();
        (0..=self.m).all(|k| {
            let s = k as f64 * h;
            let sd = profile.speed_at(s);
            let on_ramp = s <= ramp + 0.5 * h || s >= len - ramp - 0.5 * h;
            let sdd = if on_ramp { ac } else { 0.0 };
            (0..nj).all(|j| {
                let (q1, q2) = (self.d1[k * nj + j], self.d2[k * nj + j]);
                q1 * sd <= caps.qd_max && q2 * sd * sd + q1 * sdd <= caps.qdd_max
            })
        })
    }

    fn duration(&self, vc: f64, ac: f64) -> f64 {
        Trapezoid::new(self.len, vc, ac).duration
    }

    /// The bound of the leg's largest q' and q'' together, under (v, a): it always fits.
    fn largest_derivatives_bound(&self, v: f64, a: f64, caps: JointCaps) -> (f64, f64) {
        let (q1, q2) = (
            self.d1.iter().fold(1e-9f64, |x, &y| x.max(y)),
            self.d2.iter().fold(1e-9f64, |x, &y| x.max(y)),
        );
        let mut vl = v.min(caps.qd_max / q1);
        if q2 * vl * vl > 0.5 * caps.qdd_max {
            vl = (0.5 * caps.qdd_max / q2).sqrt();
        }
        (vl, a.min((caps.qdd_max - q2 * vl * vl) / q1))
    }

    /// The (cruise speed <= v, ramp acceleration <= a) of the shortest profile that fits:
    /// for each cruise speed of a geometric ladder below v, the largest ramp acceleration
    /// that fits (bisection: fitting only gets harder as either grows); the bound of the
    /// largest derivatives if none is shorter.
    pub(super) fn fastest_fit(&self, v: f64, a: f64, caps: JointCaps) -> (f64, f64) {
        let mut best = self.largest_derivatives_bound(v, a, caps);
        for i in 0..40 {
            let vc = v * 0.92f64.powi(i);
            let lo = self.largest_fitting_accel(vc, a, caps);
            if lo > 0.0 && self.duration(vc, lo) < self.duration(best.0, best.1) {
                best = (vc, lo);
            }
        }
        best
    }

    /// The largest ramp acceleration <= a that fits at cruise speed vc: a itself, or
    /// bisected (0 if none is found).
    fn largest_fitting_accel(&self, vc: f64, a: f64, caps: JointCaps) -> f64 {
        let (mut lo, mut hi) = (0.0, a);
        if self.fits(vc, a, caps) {
            lo = a;
        } else {
            for _ in 0..20 {
                let mid = 0.5 * (lo + hi);
                if self.fits(vc, mid, caps) {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
        }
        lo
    }
}

/// |q'| and |q''| at each of the samples `qs` (0..=m, `h` apart, `nj` joints each):
/// central differences inside, one-sided at the ends.
fn derivatives(qs: &[Vec<f64>], m: usize, nj: usize, h: f64) -> (Vec<f64>, Vec<f64>) {
    let (mut d1, mut d2) = (vec![0.0; (m + 1) * nj], vec![0.0; (m + 1) * nj]);
    for k in 0..=m {
        let (k0, k1, kc) = (k.saturating_sub(1), (k + 1).min(m), k.clamp(1, m - 1));
        for j in 0..nj {
            d1[k * nj + j] = ((qs[k1][j] - qs[k0][j]) / ((k1 - k0) as f64 * h)).abs();
            d2[k * nj + j] = ((qs[kc + 1][j] - 2.0 * qs[kc][j] + qs[kc - 1][j]) / (h * h)).abs();
        }
    }
    (d1, d2)
}
