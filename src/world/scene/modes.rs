//! The part's swing modes, identified by simulation when the scene loads: a quick move of
//! the carrier along each horizontal axis, then the tip's swing about X_a timed (its zero
//! crossings give the period, its successive peaks the damping). What the input shaper of
//! a swing-free transit is designed from ([`crate::world::shaping`]).
use super::Scene;
use crate::mujoco::{self, Data};
use crate::world::geometry::{world_axis, Point};
use crate::world::region::Keepout;
use crate::world::shaping::Mode;

/// The carrier's test move, m.
const STEP_M: f64 = 0.05;
/// The longest the swing is watched after the move, s.
const WATCH_S: f64 = 6.0;
/// Half periods timed (zero crossings) before the watch ends early.
const CROSSINGS: usize = 7;
/// A swing smaller than this (m of the tip about X_a) is no mode: the part is stiff or
/// resting on something.
const SMALLEST_M: f64 = 1e-4;

impl<const D: usize> Scene<D> {
    /// The part's dominant swing mode along each horizontal axis that shows one (modes
    /// within 10% of each other merged), from a simulated test move at the start (or at
    /// the point outside C it moves to first).
    pub(super) fn identify_modes(&self) -> mujoco::Result<Vec<Mode>> {
        let mut data = Data::new(&self.model)?;
        let mut modes: Vec<Mode> = Vec::new();
        for axis in (0..D).filter(|&i| world_axis::<D>(i) != 2) {
            let Some(m) = self.swing_along(&mut data, axis)? else {
                continue;
            };
            match modes
                .iter_mut()
                .find(|k| (k.omega - m.omega).abs() < 0.1 * k.omega)
            {
                Some(k) => {
                    k.omega = 0.5 * (k.omega + m.omega);
                    k.zeta = 0.5 * (k.zeta + m.zeta);
                }
                None => modes.push(m),
            }
        }
        Ok(modes)
    }

    /// The swing after a quick move of `STEP_M` along coordinate `axis` (towards the
    /// side with room), or None if none shows.
    fn swing_along(&self, data: &mut Data, axis: usize) -> mujoco::Result<Option<Mode>> {
        let from = self.outside_c_start();
        let to = [1.0, -1.0].into_iter().find_map(|sign| {
            let mut p: Point<D> = from;
            p[axis] += sign * STEP_M;
            (self.region.in_bounds(p) && self.region.segment_free(from, p, Keepout::Obstacles))
                .then_some(p)
        });
        let Some(to) = to else { return Ok(None) };
        self.start_initial(data)?;
        let dt = self.model.timestep_s();
        if let Some(e) = self.escape {
            // The escape's state at rest (as the plans start from it).
            if self.simulate_escape(data, e)?.is_err() {
                return Ok(None);
            }
        }
        let law = self.law(
            vec![from, to],
            self.limits.max_speed_mps,
            self.limits.max_accel_mps2,
        )?;
        let n = (law.duration_s() / dt).ceil() as usize;
        for k in 0..n {
            self.actuation.command(data, law.at(k as f64 * dt))?;
            data.step()?;
        }
        self.actuation.command(data, to)?;
        let mut swing = Vec::new();
        for _ in 0..(WATCH_S / dt).ceil() as usize {
            data.step()?;
            data.poses()?;
            let tip = self.tip(data);
            let base: Point<D> = self.actuation.measure(data);
            swing.push(tip[axis] - base[axis]);
            if swing.len() % 16 == 0 && crossings(&swing).len() > CROSSINGS {
                break;
            }
        }
        Ok(mode_of(&swing, dt))
    }
}

/// The indices where `y`, less its mean, changes sign.
fn crossings(y: &[f64]) -> Vec<usize> {
    let mean = y.iter().sum::<f64>() / y.len().max(1) as f64;
    (1..y.len())
        .filter(|&i| (y[i - 1] - mean) * (y[i] - mean) < 0.0)
        .collect()
}

/// The mode of a free swing sampled every `dt`: the period from its zero crossings, the
/// damping from the decay of its half-period peaks; None without three crossings or with
/// a swing under [`SMALLEST_M`].
pub fn mode_of(y: &[f64], dt: f64) -> Option<Mode> {
    let z = crossings(y);
    if z.len() < 3 {
        return None;
    }
    let mean = y.iter().sum::<f64>() / y.len() as f64;
    // The crossing instants, interpolated between samples.
    let at = |i: usize| {
        let (a, b) = (y[i - 1] - mean, y[i] - mean);
        (i as f64 - 1.0 + a / (a - b)) * dt
    };
    let times: Vec<f64> = z.iter().map(|&i| at(i)).collect();
    let half = (times[times.len() - 1] - times[0]) / (times.len() - 1) as f64;
    // The largest |y - mean| between successive crossings: one peak per half period.
    let peaks: Vec<f64> = z
        .windows(2)
        .map(|w| {
            y[w[0]..w[1]]
                .iter()
                .fold(0.0f64, |m, &v| m.max((v - mean).abs()))
        })
        .collect();
    if peaks.iter().fold(0.0f64, |m, &p| m.max(p)) < SMALLEST_M {
        return None;
    }
    // Log decrement per half period, over the peaks measured.
    let (first, last) = (peaks[0], peaks[peaks.len() - 1]);
    let delta = if peaks.len() > 1 && last > 0.0 && first > last {
        2.0 * (first / last).ln() / (peaks.len() - 1) as f64
    } else {
        0.0
    };
    let zeta = delta / (4.0 * std::f64::consts::PI.powi(2) + delta * delta).sqrt();
    let wd = std::f64::consts::PI / half;
    Some(Mode {
        omega: wd / (1.0 - zeta * zeta).max(1e-9).sqrt(),
        zeta: zeta.min(0.9),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_decaying_sine_gives_its_frequency_and_damping() {
        let (w, zeta, dt) = (5.5f64, 0.03f64, 0.005);
        let wd = w * (1.0 - zeta * zeta).sqrt();
        let y: Vec<f64> = (0..1000)
            .map(|k| {
                let t = k as f64 * dt;
                0.02 * (-zeta * w * t).exp() * (wd * t + 0.4).cos() + 0.3
            })
            .collect();
        let m = mode_of(&y, dt).unwrap();
        assert!((m.omega - w).abs() < 0.02 * w, "{m:?}");
        assert!((m.zeta - zeta).abs() < 0.01, "{m:?}");
        // Too small, or too few crossings: none.
        let tiny: Vec<f64> = y.iter().map(|v| (v - 0.3) * 1e-3).collect();
        assert!(mode_of(&tiny, dt).is_none());
        assert!(mode_of(&y[..50], dt).is_none());
    }
}
