//! Model correction: which perturbation of the model best explains what the closed loop
//! observed. Candidate worlds (obstacle shift, friction, mass) are simulated over the
//! window of observations, in segments that each restart from an observed state, with the
//! commands the executor sent, and scored by how far their tip and X_a stray from the
//! observed ones. A coordinate search (each parameter over a grid of its range, the others
//! held, then finer around the best) finds the best: a joint random draw over five
//! parameters rarely puts one candidate right in all of them. Ties (worlds the
//! observations cannot tell apart) go to the candidate nearest the current estimate: the
//! smallest correction that explains what was seen.
use super::plant::data_at;
use crate::mujoco::{self, Model};
use crate::robust::{perturbed_model, Perturbation, Uncertainty};
use crate::world::geometry::Point;
use crate::world::scene::Scene;

/// One observation with the tip and X_a it puts the model at.
#[derive(Debug, Clone)]
pub struct Seen<const D: usize> {
    /// The world's time, s.
    pub t: f64,
    /// Observed qpos.
    pub qpos: Vec<f64>,
    /// Observed qvel.
    pub qvel: Vec<f64>,
    /// The tip the model's kinematics give for `qpos`.
    pub tip: Point<D>,
    /// X_a likewise.
    pub base: Point<D>,
}

/// The fit's result.
#[derive(Debug, Clone, Copy)]
pub struct Fit {
    /// The best perturbation.
    pub best: Perturbation,
    /// Its RMS distance from the observed tips and X_a, m.
    pub rms_m: f64,
    /// The current estimate's, m.
    pub current_rms_m: f64,
    /// Candidate-world segments simulated by this fit.
    pub sims: usize,
}

/// What the fit searches and how hard.
#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct FitParams {
    /// The ranges of the correction (the obstacle shift, friction and mass are fitted; the
    /// other factors stay as estimated).
    pub ranges: Uncertainty,
    /// Values per parameter in the coarse pass (the fine pass takes as many within one
    /// coarse step of the best).
    pub grid: usize,
    /// Longest stretch of observations simulated from one observed state, s: each
    /// segment restarts from the world's own state, so a candidate's error does not
    /// compound over the window.
    pub segment_s: f64,
    /// Score per unit of normalized distance from the current estimate, m: the tie-break.
    pub prior_m: f64,
    /// The search stops once a candidate's RMS is at most this, m: it explains what was
    /// seen as well as the observations allow.
    pub good_m: f64,
}

impl Default for FitParams {
    fn default() -> Self {
        FitParams {
            ranges: Uncertainty {
                friction: [0.1, 20.0],
                mass: [0.5, 2.0],
                obstacle_mm: 80.0,
                ..Uncertainty::default()
            },
            grid: 9,
            segment_s: 0.5,
            prior_m: 1e-3,
            good_m: 1e-3,
        }
    }
}

/// One fitted parameter: its place in a [`Perturbation`], log-scaled or not.
#[derive(Debug, Clone, Copy)]
enum Axis {
    ShiftZ,
    ShiftX,
    ShiftY,
    Friction,
    Mass,
}

impl Axis {
    fn get(self, p: &Perturbation) -> f64 {
        match self {
            Axis::ShiftZ => p.obstacle_shift_m[1],
            Axis::ShiftX => p.obstacle_shift_m[0],
            Axis::ShiftY => p.obstacle_shift_y_m,
            Axis::Friction => p.friction.ln(),
            Axis::Mass => p.mass.ln(),
        }
    }

    fn set(self, p: &mut Perturbation, v: f64) {
        match self {
            Axis::ShiftZ => p.obstacle_shift_m[1] = v,
            Axis::ShiftX => p.obstacle_shift_m[0] = v,
            Axis::ShiftY => p.obstacle_shift_y_m = v,
            Axis::Friction => p.friction = v.exp(),
            Axis::Mass => p.mass = v.exp(),
        }
    }

    /// How far `hint` (the tip's stray, world x, y, z) moves this axis's aim.
    fn hint(self, hint: [f64; 3]) -> f64 {
        match self {
            Axis::ShiftZ => hint[2],
            Axis::ShiftX => hint[0],
            Axis::ShiftY => hint[1],
            Axis::Friction | Axis::Mass => 0.0,
        }
    }

    /// Its range, in the units of [`Axis::get`].
    fn range(self, r: &Uncertainty) -> [f64; 2] {
        let s = r.obstacle_mm * 1e-3;
        match self {
            Axis::ShiftZ | Axis::ShiftX | Axis::ShiftY => [-s, s],
            Axis::Friction => [r.friction[0].ln(), r.friction[1].ln()],
            Axis::Mass => [r.mass[0].ln(), r.mass[1].ln()],
        }
    }
}

/// The perturbation that best explains `window` (observations in time order, the
/// commands sent at t being `ctrl_at(t)`), found by coordinate search from `current`: the
/// obstacle shift (z, then x, then y in space), friction and mass, each over a coarse grid
/// of its range with the others held, then once more on a fine grid around the best.
/// Within an axis the values nearest its aim go first, `threads` at a time, and the search
/// stops at the first candidate as good as [`FitParams::good_m`]: a shift's aim is the best
/// so far moved by `hint`, how far the observed tip strayed from the prediction (world x,
/// y, z), since a part resting on a moved obstacle moved with it.
pub fn fit<const D: usize>(
    nominal: &Scene<D>,
    current: &Perturbation,
    window: &[Seen<D>],
    ctrl_at: &(dyn Fn(f64) -> Vec<f64> + Sync),
    params: &FitParams,
    hint: [f64; 3],
    threads: usize,
) -> mujoco::Result<Fit> {
    let segments = split(window, params.segment_s);
    let points: usize = segments.iter().map(|s| s.len() - 1).sum();
    let rms = |p: &Perturbation| -> mujoco::Result<f64> {
        let model = perturbed_model(nominal, p)?;
        let mut sum = 0.0;
        for seg in &segments {
            sum += sse(nominal, &model, seg, ctrl_at)?;
        }
        Ok((sum / (2 * points.max(1)) as f64).sqrt())
    };
    let score =
        |p: &Perturbation, e: f64| e + params.prior_m * distance(p, current, &params.ranges);
    let mut axes = vec![Axis::ShiftZ, Axis::ShiftX];
    if D == 3 {
        axes.push(Axis::ShiftY);
    }
    axes.extend([Axis::Friction, Axis::Mass]);
    let threads = threads.max(1);
    let (mut best, mut best_rms) = (*current, f64::INFINITY);
    let mut current_rms_m = f64::NAN;
    let mut sims = 0;
    let n = params.grid.max(2);
    'search: for fine in [false, true] {
        for &axis in &axes {
            let [lo, hi] = axis.range(&params.ranges);
            let step = (hi - lo) / (n - 1) as f64;
            let at = axis.get(&best);
            let mut values: Vec<f64> = if fine {
                (0..n)
                    .map(|i| at - step + 2.0 * step * i as f64 / (n - 1) as f64)
                    .collect()
            } else {
                (0..n).map(|i| lo + step * i as f64).collect()
            };
            let aim = at + axis.hint(hint);
            values.sort_by(|a, b| (a - aim).abs().total_cmp(&(b - aim).abs()));
            let mut candidates: Vec<Perturbation> = values
                .iter()
                .map(|&v| {
                    let mut p = best;
                    axis.set(&mut p, v);
                    p
                })
                .collect();
            if sims == 0 {
                // The current estimate goes in the first batch, for its own RMS.
                candidates.insert(0, *current);
            }
            for batch in candidates.chunks(threads) {
                let errors = crate::sim::pool::map(batch.len(), threads, |i| rms(&batch[i]));
                for (p, e) in batch.iter().zip(errors) {
                    let e = e?;
                    if sims == 0 {
                        current_rms_m = e;
                    }
                    sims += 1;
                    if score(p, e) < score(&best, best_rms) {
                        (best, best_rms) = (*p, e);
                    }
                }
                if best_rms <= params.good_m {
                    break 'search;
                }
            }
        }
    }
    // A shift the search picked up before friction (an axis it fits later) may explain
    // the observations no better than none: dropped, if nearly as good without it.
    for axis in axes.iter().copied().filter(|a| a.hint([1.0; 3]) != 0.0) {
        if axis.get(&best) == 0.0 {
            continue;
        }
        let mut p = best;
        axis.set(&mut p, 0.0);
        let e = rms(&p)?;
        sims += 1;
        if e <= best_rms * DROP_SHIFT_WITHIN {
            (best, best_rms) = (p, e);
        }
    }
    Ok(Fit {
        best,
        rms_m: best_rms,
        current_rms_m,
        sims,
    })
}

/// A fitted obstacle shift is dropped when the fit without it is at most this much worse
/// (RMS ratio): on the UR5 with friction x10, shifts of 60-80 mm along x came with the
/// friction and explained nothing more.
const DROP_SHIFT_WITHIN: f64 = 1.1;

/// `seen` cut into stretches of at most `len_s`, each starting where the last ended.
fn split<const D: usize>(seen: &[Seen<D>], len_s: f64) -> Vec<Vec<Seen<D>>> {
    let mut out = Vec::new();
    let mut start = 0;
    while start + 1 < seen.len() {
        let mut end = start + 1;
        while end + 1 < seen.len() && seen[end + 1].t - seen[start].t <= len_s + 1e-9 {
            end += 1;
        }
        out.push(seen[start..=end].to_vec());
        start = end;
    }
    out
}

/// How far apart two perturbations are, each parameter in units of its range.
fn distance(a: &Perturbation, b: &Perturbation, r: &Uncertainty) -> f64 {
    let log = |x: f64, y: f64, [lo, hi]: [f64; 2]| (x / y).ln() / (hi / lo).ln().max(1e-9);
    let shift = |x: f64, y: f64| (x - y) / (2e-3 * r.obstacle_mm).max(1e-9);
    [
        log(a.friction, b.friction, r.friction),
        log(a.mass, b.mass, r.mass),
        shift(a.obstacle_shift_m[0], b.obstacle_shift_m[0]),
        shift(a.obstacle_shift_m[1], b.obstacle_shift_m[1]),
        shift(a.obstacle_shift_y_m, b.obstacle_shift_y_m),
    ]
    .iter()
    .map(|v| v * v)
    .sum::<f64>()
    .sqrt()
}

/// The squared distance of the candidate world's tip and X_a from the observed ones over
/// `segment`, simulated from its first observation, m² (infinite if the simulation fails).
fn sse<const D: usize>(
    nominal: &Scene<D>,
    model: &Model,
    segment: &[Seen<D>],
    ctrl_at: &(dyn Fn(f64) -> Vec<f64> + Sync),
) -> mujoco::Result<f64> {
    let Some(first) = segment.first() else {
        return Ok(0.0);
    };
    let mut data = data_at(model, &first.qpos, &first.qvel)?;
    let dt = model.timestep_s();
    let mut sum = 0.0;
    let mut t = first.t;
    for seen in &segment[1..] {
        let steps = ((seen.t - t) / dt).round() as usize;
        for k in 0..steps {
            data.ctrl_mut().copy_from_slice(&ctrl_at(t + k as f64 * dt));
            if data.step().is_err() || data.warnings().unstable() {
                return Ok(f64::INFINITY);
            }
        }
        t = seen.t;
        data.poses()?;
        let (tip, base) = (nominal.tip(&data), nominal.actuation.measure::<D>(&data));
        for i in 0..D {
            sum += (tip[i] - seen.tip[i]).powi(2) + (base[i] - seen.base[i]).powi(2);
        }
    }
    Ok(sum)
}
