//! How the verifying simulation flew the plan, against what it commanded: the actuators'
//! effort ([`Effort`]), how far X_a left the commanded polyline, and the speed it flew.
use super::verify::VerifyPhases;
use crate::sim::effort::{ActuatorEffort, Effort};
use crate::sim::Row;
use crate::world::geometry::{de, dist, dist_point_curve, dist_point_polyline, ser, Point};

/// Chords of a blended way's curve each row is measured on, from the last row's nearest
/// on: a step of X_a at the speed limit is shorter than a chord.
const CURSOR_CHORDS: usize = 8;

/// The flown motion's measures (all zero / empty before any verification).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Flown<const D: usize> {
    /// Per actuator, in actuator order.
    pub actuators: Vec<ActuatorEffort>,
    /// The largest distance from the simulated X_a to the commanded polyline (the
    /// waypoints: start, RRT path, via points, goal), m, outside the wait at p (where the
    /// carrier may move off p on purpose, to damp a swinging part).
    pub max_deviation_m: f64,
    /// Simulated time of that largest distance, s.
    pub max_deviation_at_s: f64,
    /// X_a there.
    #[serde(serialize_with = "ser::point", deserialize_with = "de::point")]
    pub max_deviation_x_a: Point<D>,
    /// The largest speed of the simulated X_a (over one step), m/s.
    pub peak_speed_mps: f64,
    /// The same in the contact phase (p to g; 0 without one), m/s.
    pub contact_peak_speed_mps: f64,
    /// The largest normal contact force between the part and a listed obstacle, N: a part
    /// laid on the obstacle presses with little more than its weight, one struck into it
    /// with far more.
    #[serde(default)]
    pub part_obstacle_peak_n: f64,
    /// Simulated time of it, s.
    #[serde(default)]
    pub part_obstacle_peak_at_s: f64,
}

impl<const D: usize> Default for Flown<D> {
    fn default() -> Self {
        Flown {
            actuators: Vec::new(),
            max_deviation_m: 0.0,
            max_deviation_at_s: 0.0,
            max_deviation_x_a: [0.0; D],
            peak_speed_mps: 0.0,
            contact_peak_speed_mps: 0.0,
            part_obstacle_peak_n: 0.0,
            part_obstacle_peak_at_s: 0.0,
        }
    }
}

impl<const D: usize> Flown<D> {
    /// Measures `rows` against the commanded `waypoints` (the way to p against
    /// `path_curve` instead, if its corners were blended), with the run's `effort`;
    /// `phases` split the rows.
    pub fn measure(
        waypoints: &[Point<D>],
        path_curve: Option<&[Point<D>]>,
        rows: &[Row<D>],
        phases: VerifyPhases,
        effort: Effort,
    ) -> Flown<D> {
        let dwell = phases.path..phases.path + phases.dwell;
        let contact = dwell.end..dwell.end + phases.contact;
        let mut f = Flown {
            actuators: effort.actuators,
            part_obstacle_peak_n: effort.part_obstacle_peak_n,
            part_obstacle_peak_at_s: effort.part_obstacle_peak_at_s,
            ..Flown::default()
        };
        // X_a goes along the curve: each row is measured on the chords from the last
        // row's nearest on (a dense curve measured whole would cost more than the flight).
        let mut cursor: usize = 0;
        let mut off = |k: usize, p: Point<D>| match path_curve {
            Some(curve) if k < phases.path && curve.len() > 1 => {
                let last = curve.len() - 1;
                let near = cursor.saturating_sub(1)..(cursor + CURSOR_CHORDS).min(last);
                let (i, d) = near
                    .map(|i| (i, dist_point_curve(p, &curve[i..i + 2])))
                    .fold(
                        (cursor, f64::INFINITY),
                        |a, b| if b.1 < a.1 { b } else { a },
                    );
                cursor = i;
                d
            }
            _ => dist_point_polyline(p, waypoints),
        };
        for (k, r) in rows.iter().enumerate() {
            let d = if dwell.contains(&k) {
                0.0
            } else {
                off(k, r.base)
            };
            if d > f.max_deviation_m {
                (f.max_deviation_m, f.max_deviation_at_s, f.max_deviation_x_a) = (d, r.t, r.base);
            }
            if let Some(prev) = k.checked_sub(1).map(|j| &rows[j]) {
                let dt = r.t - prev.t;
                let v = if dt > 0.0 {
                    dist(r.base, prev.base) / dt
                } else {
                    0.0
                };
                f.peak_speed_mps = f.peak_speed_mps.max(v);
                if contact.contains(&k) {
                    f.contact_peak_speed_mps = f.contact_peak_speed_mps.max(v);
                }
            }
        }
        f
    }

    /// Steps at a force limit, summed over the actuators.
    pub fn steps_at_limit(&self) -> usize {
        self.actuators.iter().map(|a| a.steps_at_limit).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(t: f64, base: Point<2>) -> Row<2> {
        Row {
            t,
            ctrl: vec![],
            tip: [0.0; 2],
            base,
        }
    }

    #[test]
    fn measures_the_largest_distance_off_the_polyline_and_the_peak_speed() {
        let path = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]];
        let rows = [
            row(0.1, [0.0, 0.0]),
            row(0.2, [0.5, 0.03]),
            row(0.3, [0.9, 0.5]),
            row(0.4, [1.0, 0.6]),
        ];
        let phases = |path, dwell, contact| VerifyPhases {
            path,
            dwell,
            contact,
            settle: 0,
        };
        let f = Flown::measure(&path, None, &rows, phases(2, 0, 2), Effort::default());
        assert!(
            (f.max_deviation_m - 0.1).abs() < 1e-12,
            "{}",
            f.max_deviation_m
        );
        assert_eq!(f.max_deviation_at_s, 0.3);
        assert_eq!(f.max_deviation_x_a, [0.9, 0.5]);
        let fastest = dist([0.5, 0.03], [0.9, 0.5]) / 0.1;
        assert!((f.peak_speed_mps - fastest).abs() < 1e-9);
        let in_contact = dist([0.9, 0.5], [1.0, 0.6]) / 0.1;
        assert!((f.contact_peak_speed_mps - fastest).abs() < 1e-9);
        // With row 2 in the wait at p, its distance does not count.
        let later = Flown::measure(&path, None, &rows, phases(2, 1, 1), Effort::default());
        assert!((later.contact_peak_speed_mps - in_contact).abs() < 1e-9);
        assert!(
            (later.max_deviation_m - 0.03).abs() < 1e-12,
            "{}",
            later.max_deviation_m
        );
    }
}
