//! The executor's timeline: the plans in the order they take over, each with the rows
//! its prediction and commands come from.
use crate::sim::Row;
use crate::world::geometry::Point;

/// One plan of the timeline: its rows start at `t0`; it takes over at `from`.
#[derive(Debug, Clone)]
pub(super) struct Leg<const D: usize> {
    pub(super) rows: Vec<Row<D>>,
    pub(super) t0: f64,
    pub(super) from: f64,
    pub(super) tip0: Point<D>,
    pub(super) base0: Point<D>,
}

impl<const D: usize> Leg<D> {
    /// The row of time t (the one whose step starts at t), clamped to the plan's end.
    pub(super) fn row(&self, t: f64, dt: f64) -> &Row<D> {
        let k = ((t - self.t0) / dt).round().max(0.0) as usize;
        &self.rows[k.min(self.rows.len() - 1)]
    }

    /// Predicted tip and X_a at t (after the steps up to t).
    pub(super) fn predict(&self, t: f64, dt: f64) -> (Point<D>, Point<D>) {
        let k = ((t - self.t0) / dt).round();
        if k < 1.0 {
            return (self.tip0, self.base0);
        }
        let r = &self.rows[(k as usize - 1).min(self.rows.len() - 1)];
        (r.tip, r.base)
    }

    pub(super) fn end_s(&self, dt: f64) -> f64 {
        self.t0 + self.rows.len() as f64 * dt
    }
}

/// The leg of `legs` in force at t (the first before any took over).
pub(super) fn leg_at<const D: usize>(legs: &[Leg<D>], t: f64, dt: f64) -> &Leg<D> {
    legs.iter()
        .rev()
        .find(|l| l.from <= t + 0.5 * dt)
        .unwrap_or(&legs[0])
}
