//! Corners blended on the way to p: a leg starts while the one before it slows down, so
//! that X_a turns a corner at speed instead of stopping there ([`Schedule::blended`]).
//! A blend cuts the corner, so each corner keeps the largest blend whose command stays
//! outside C, checked step by step; where none does, X_a stops there as before.
use super::Scene;
use crate::mujoco;
use crate::world::geometry::Point;
use crate::world::region::Keepout;
use crate::world::schedule::Schedule;

/// The blends tried at each corner, as fractions of its ramps, the largest first (0: a
/// stop). The cut shrinks with the square of the fraction.
pub const BLENDS: [f64; 4] = [1.0, 0.5, 0.25, 0.0];

/// Chords a blend is checked by, and measured by ([`Schedule::curve`]).
pub const CHORDS: usize = 16;

impl<const D: usize> Scene<D> {
    /// The time law along `points` (a path outside C) at the scene's limits, its corners
    /// blended wherever the blended command stays outside C. An arm's legs, or a
    /// force-limited carrier's, are timed leg by leg for its joints and forces
    /// ([`Scene::law`]), which a blend would not keep: they stop at each corner.
    pub fn blended_law(&self, points: Vec<Point<D>>) -> mujoco::Result<Schedule<D>> {
        let (v, a) = (self.limits.max_speed_mps, self.limits.max_accel_mps2);
        if self.actuation.is_arm() || self.actuation.force_limited(&self.model) {
            return self.law(points, v, a);
        }
        let corners = points.len().saturating_sub(2);
        let mut fractions = vec![0.0; corners];
        let stops = Schedule::blended(points.clone(), v, a, &fractions);
        // Corners of legs of no length are not corners of the schedule.
        let real = stops.corners();
        fractions.truncate(real);
        for i in 0..real {
            fractions[i] = 0.0;
            let stop_s = Schedule::blended(points.clone(), v, a, &fractions).duration_s();
            for f in BLENDS {
                fractions[i] = f;
                let law = Schedule::blended(points.clone(), v, a, &fractions);
                // A part blend of a sharp turn ramps slower than it saves: a stop is then
                // quicker.
                let quicker = law.duration_s() < stop_s;
                if f == 0.0 || quicker && self.span_outside_c(&law, law.corner_span(i)) {
                    break;
                }
            }
        }
        Ok(Schedule::blended(points, v, a, &fractions))
    }

    /// Whether the command of `law` stays outside C over the times `span`: its chords, of
    /// [`CHORDS`] (their sagitta at most 0.2 mm round a right angle at 0.8 m/s and 3 m/s²).
    fn span_outside_c(&self, law: &Schedule<D>, (t0, t1): (f64, f64)) -> bool {
        let mut last = law.at(t0);
        (1..=CHORDS).all(|k| {
            let p = law.at(t0 + (t1 - t0) * k as f64 / CHORDS as f64);
            let free = self.region.segment_free(last, p, Keepout::ContactRegion);
            last = p;
            free
        })
    }
}
