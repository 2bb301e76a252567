//! What a rendered plan shows besides the scene: the goal tip (a green disc of the
//! tolerance's radius), the pseudo goal X_a(p) (an orange disc), the planned path of X_a
//! (cyan), the tip's trace so far (magenta) and the tip now (a yellow ball). Discs and
//! lines stand a little behind the plane of motion (the robot passes in front of them);
//! the tip ball a little in front of it (it is never hidden).
use super::replay::{world, PlanFiles};
use crate::geometry::Aabb;
use crate::mujoco::Marker;

/// Goal tip colour (translucent green).
pub const GOAL_RGBA: [f32; 4] = [0.1, 0.85, 0.2, 0.7];
/// Pseudo goal colour (translucent orange).
pub const PSEUDO_GOAL_RGBA: [f32; 4] = [1.0, 0.55, 0.0, 0.6];
/// Planned X_a path colour (cyan).
pub const PATH_RGBA: [f32; 4] = [0.0, 0.75, 0.95, 1.0];
/// Tip trace colour (magenta).
pub const TRACE_RGBA: [f32; 4] = [0.9, 0.1, 0.85, 1.0];
/// Current tip colour (yellow).
pub const TIP_RGBA: [f32; 4] = [1.0, 0.9, 0.0, 1.0];

/// The overlays of one plan, in world coordinates.
#[derive(Debug, Clone)]
pub struct Overlay {
    goal: [f64; 3],
    goal_radius: f64,
    pseudo_goal: Option<[f64; 3]>,
    path: Vec<[f64; 3]>,
    /// Tip after each step (trajectory.csv), with the index of the step.
    trace: Vec<(usize, [f64; 3])>,
    /// Size unit: 1% of the framed height, m.
    unit: f64,
    /// The framed region (x, z).
    frame: Aabb<2>,
    /// A 3-D plan: nothing is drawn behind a plane of motion, everything a little towards
    /// the camera (the goal tip lies on an obstacle's surface).
    spatial: bool,
}

impl Overlay {
    /// The overlays of `plan`: planar X_a points at `plane_y`, the planar tip at `tip_y`
    /// (3-D points are where they are); `frame` is the x-z region the camera shows (sizes
    /// scale with it).
    pub fn new(plan: &PlanFiles, plane_y: f64, tip_y: f64, frame: &Aabb<2>) -> Overlay {
        let unit = 0.01 * (frame.max[1] - frame.min[1]).max(frame.max[0] - frame.min[0]) * 0.75;
        let at = |p: &[f64], y: f64| world(p, y);
        // The trace as a polyline whose points are at least half a unit apart.
        let mut trace: Vec<(usize, [f64; 3])> = Vec::new();
        for (i, p) in plan.tip.iter().enumerate() {
            let q = at(p, tip_y);
            let far = trace.last().is_none_or(|(_, l)| dist3(*l, q) >= 0.5 * unit);
            if far || i + 1 == plan.tip.len() {
                trace.push((i, q));
            }
        }
        Overlay {
            goal: at(&plan.info.goal_tip, tip_y),
            goal_radius: plan.info.tolerance_m.max(2.2 * unit),
            pseudo_goal: plan.info.pseudo_goal.as_deref().map(|p| at(p, plane_y)),
            path: plan.info.waypoints.iter().map(|p| at(p, plane_y)).collect(),
            trace,
            unit,
            frame: *frame,
            spatial: plan.info.goal_tip.len() == 3,
        }
    }

    /// The markers after `steps` rows of trajectory.csv, the tip now at `tip`, the camera
    /// looking along `forward` (unit vector).
    pub fn markers(&self, steps: usize, tip: [f64; 3], forward: [f64; 3]) -> Vec<Marker> {
        let shift = |p: [f64; 3], d: f64| [0, 1, 2].map(|i| p[i] + d * forward[i]);
        let back = if self.spatial {
            -self.unit
        } else {
            3.0 * self.unit
        };
        let facing = forward.map(|x| -x);
        // Labels start right of their point, or left of it near the frame's right edge.
        let width = self.frame.max[0] - self.frame.min[0];
        let above = |p: [f64; 3], d: f64| {
            let dx = if p[0] > self.frame.max[0] - 0.2 * width {
                -0.2 * width
            } else {
                0.5 * d
            };
            [p[0] + dx, p[1], p[2] + d]
        };
        let mut v = vec![
            Marker::Disc {
                center: shift(self.goal, back),
                normal: facing,
                radius: self.goal_radius,
                rgba: GOAL_RGBA,
            },
            Marker::Label {
                at: above(self.goal, 2.0 * self.goal_radius),
                text: "goal".into(),
            },
        ];
        if let Some(p) = self.pseudo_goal {
            v.push(Marker::Disc {
                center: shift(p, back),
                normal: facing,
                radius: 2.5 * self.unit,
                rgba: PSEUDO_GOAL_RGBA,
            });
            v.push(Marker::Label {
                at: above(p, 4.0 * self.unit),
                text: "pseudo goal".into(),
            });
        }
        for w in self.path.windows(2) {
            v.push(Marker::Line {
                from: shift(w[0], 0.8 * back),
                to: shift(w[1], 0.8 * back),
                rgba: PATH_RGBA,
            });
        }
        let shown: Vec<[f64; 3]> = self
            .trace
            .iter()
            .take_while(|(i, _)| *i < steps)
            .map(|(_, p)| *p)
            .chain(std::iter::once(tip))
            .collect();
        for w in shown.windows(2) {
            v.push(Marker::Line {
                from: shift(w[0], 0.3 * back),
                to: shift(w[1], 0.3 * back),
                rgba: TRACE_RGBA,
            });
        }
        v.push(Marker::Sphere {
            center: shift(tip, -3.0 * self.unit),
            radius: if self.spatial { 1.2 } else { 0.8 } * self.unit,
            rgba: TIP_RGBA,
        });
        v
    }
}

fn dist3(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}
