//! What a rendered plan shows besides the scene: the goal tip (a green disc of the
//! tolerance's radius), the pseudo goal X_a(p) (an orange disc), the planned path of X_a
//! (cyan), the tip's trace so far (magenta) and the tip now (a yellow ball). Discs and
//! lines stand a little behind the plane of motion (the robot passes in front of them);
//! the tip ball a little in front of it (it is never hidden). Labels are placed on the
//! screen, not in the world, since MuJoCo draws their text over everything: beside their
//! disc in the camera's up and right directions, on the first side where the text stays in
//! the frame and clear of the discs, the final tip and the other label, from any camera.
use super::replay::{world, PlanFiles};
use crate::mujoco::Marker;
use crate::world::geometry::{cross, dist, norm, Aabb};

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

/// Clearance between a label's baseline and the top of its disc, pixels.
const LABEL_LIFT_PX: f64 = 4.0;
/// Width of a label's character, pixels (MuJoCo's normal font, shadowed), with a margin.
const LABEL_CHAR_PX: f64 = 8.0;
/// Height of a label's text above its baseline, pixels (with the shadow).
const LABEL_HEIGHT_PX: f64 = 12.0;
/// Depth of a label's text below its baseline, pixels (with the shadow).
const LABEL_DESCENT_PX: f64 = 3.0;

/// The camera of one frame, as the overlays need it.
pub struct View<'a> {
    /// Where the camera looks (unit vector).
    pub forward: [f64; 3],
    /// The frame's up (unit vector).
    pub up: [f64; 3],
    /// Width of a pixel at a world point's depth, m.
    pub pixel_m: &'a dyn Fn([f64; 3]) -> f64,
    /// Where a world point appears in the frame, pixels from the top-left corner.
    pub project: &'a dyn Fn([f64; 3]) -> Option<[f64; 2]>,
    /// The frame's width and height, pixels.
    pub size: (f64, f64),
}

/// A label's text box on the screen: (left, top, right, bottom), pixels.
type TextBox = [f64; 4];

/// Where the label `text` of the disc of radius `r` (m) at `p` goes: its anchor in the
/// world, and its text box on the screen (`None` if `p` is not in view). Tried in turn: above
/// right, above left, below right, below left; the first whose box lies in the frame and
/// clear of the `avoid` discs and the `taken` boxes wins, else the first in the frame.
#[allow(clippy::too_many_arguments)]
fn place_label(
    view: &View<'_>,
    right: [f64; 3],
    up: [f64; 3],
    p: [f64; 3],
    r: f64,
    text: &str,
    avoid: &[([f64; 3], f64)],
    taken: &[TextBox],
) -> ([f64; 3], Option<TextBox>) {
    let px = (view.pixel_m)(p);
    let above = [0, 1, 2].map(|i| p[i] + (r + (LABEL_LIFT_PX + LABEL_DESCENT_PX) * px) * up[i]);
    let Some(c) = (view.project)(p).filter(|_| px > 0.0) else {
        return (above, None);
    };
    let (w, h) = (LABEL_CHAR_PX * text.len() as f64, LABEL_HEIGHT_PX);
    let r_px = r / px;
    // Clear of the disc by LABEL_LIFT_PX, above (the text's descent included) or below.
    let lift = r_px + LABEL_LIFT_PX + LABEL_DESCENT_PX;
    // Anchor offsets from c, pixels (y down): the text runs right of and above its anchor.
    let tries = [
        (0.5 * r_px, -lift),
        (-w - 0.5 * r_px, -lift),
        (0.5 * r_px, lift + h),
        (-w - 0.5 * r_px, lift + h),
    ];
    let boxed = |(dx, dy): (f64, f64)| -> TextBox {
        let (x, y) = (c[0] + dx, c[1] + dy);
        [x, y - h, x + w, y + LABEL_DESCENT_PX]
    };
    let inside =
        |b: &TextBox| b[0] >= 0.0 && b[1] >= 0.0 && b[2] <= view.size.0 && b[3] <= view.size.1;
    let clear = |b: &TextBox| {
        let hits_disc = avoid.iter().any(|(q, rq)| {
            let Some(qc) = (view.project)(*q) else {
                return false;
            };
            let rq = rq / (view.pixel_m)(*q).max(1e-12) + 1.0;
            let nx = qc[0].clamp(b[0], b[2]);
            let ny = qc[1].clamp(b[1], b[3]);
            (nx - qc[0]).hypot(ny - qc[1]) < rq
        });
        let hits_box = taken
            .iter()
            .any(|t| b[0] < t[2] && t[0] < b[2] && b[1] < t[3] && t[1] < b[3]);
        !hits_disc && !hits_box
    };
    let pick = tries
        .iter()
        .copied()
        .find(|&o| inside(&boxed(o)) && clear(&boxed(o)))
        .or_else(|| tries.iter().copied().find(|&o| inside(&boxed(o))))
        .unwrap_or(tries[0]);
    let b = boxed(pick);
    // Screen offsets back to the world, at p's depth (screen y is down, `up` is up).
    let at = [0, 1, 2].map(|i| p[i] + pick.0 * px * right[i] - pick.1 * px * up[i]);
    (at, Some(b))
}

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
            let far = trace.last().is_none_or(|(_, l)| dist(*l, q) >= 0.5 * unit);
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
            spatial: plan.info.goal_tip.len() == 3,
        }
    }

    /// The markers after `steps` rows of trajectory.csv, the tip now at `tip`, seen by
    /// `view`.
    pub fn markers(&self, steps: usize, tip: [f64; 3], view: &View<'_>) -> Vec<Marker> {
        let forward = view.forward;
        let shift = |p: [f64; 3], d: f64| [0, 1, 2].map(|i| p[i] + d * forward[i]);
        let back = if self.spatial {
            -self.unit
        } else {
            3.0 * self.unit
        };
        let facing = forward.map(|x| -x);
        let side = cross(forward, view.up);
        let right = side.map(|x| x / norm(side));
        let up = cross(right, forward);
        // Labels are placed once per frame from fixed things only (the discs and the final
        // tip), so that they stand still through a video.
        let final_tip = self.trace.last().map(|(_, p)| *p);
        let mut avoid: Vec<([f64; 3], f64)> = vec![(self.goal, self.goal_radius)];
        avoid.extend(self.pseudo_goal.map(|p| (p, 2.5 * self.unit)));
        avoid.extend(final_tip.map(|p| (p, 1.5 * self.unit)));
        let mut taken = Vec::new();
        let mut label = |p: [f64; 3], r: f64, text: &str| {
            let (at, b) = place_label(view, right, up, p, r, text, &avoid, &taken);
            taken.extend(b);
            at
        };
        let goal_label = label(self.goal, self.goal_radius, "goal");
        let pseudo_label = self
            .pseudo_goal
            .map(|p| label(p, 2.5 * self.unit, "pseudo goal"));
        let mut v = vec![
            Marker::Disc {
                center: shift(self.goal, back),
                normal: facing,
                radius: self.goal_radius,
                rgba: GOAL_RGBA,
            },
            Marker::Label {
                at: goal_label,
                text: "goal".into(),
            },
        ];
        if let (Some(p), Some(at)) = (self.pseudo_goal, pseudo_label) {
            v.push(Marker::Disc {
                center: shift(p, back),
                normal: facing,
                radius: 2.5 * self.unit,
                rgba: PSEUDO_GOAL_RGBA,
            });
            v.push(Marker::Label {
                at,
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
