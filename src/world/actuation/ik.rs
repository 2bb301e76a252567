//! Cartesian actuation of an arm: a site's (x, z) in the arm's plane with its y held, or
//! its (x, y, z), its orientation held, reached by damped least-squares IK on the site's
//! Jacobian, both computed on the arm's chain ([`super::chain`]).
use super::chain::{Chain, Frames};
use super::joint::ActuatedJoint;
use crate::mujoco::{self, Data, Model};
use crate::world::geometry::{lift, Aabb, Grid};
use nalgebra::{DMatrix, Matrix3, Matrix6, Vector3, Vector6};

/// Cartesian actuation through inverse kinematics.
#[derive(Debug, Clone)]
pub struct Ik {
    /// The site whose position ((x, z) or (x, y, z)) is X_a.
    pub site: usize,
    /// The arm's joints, in the order of `crrt_actuators`.
    pub joints: Vec<ActuatedJoint>,
    /// Joint values the IK starts from when placing (`crrt_home`).
    pub home: Vec<f64>,
    /// The bodies from the world to the site, whose poses the IK computes itself.
    pub chain: Chain,
    /// The site's y at `home`, held by a planar task (the arm's plane).
    pub y: f64,
    /// The site's orientation, held (row-major 3x3), taken at `home`.
    pub rotation: [f64; 9],
    /// Damping of the least squares (m). Default 0.02.
    pub lambda: f64,
    /// Dimension of X_a: 2 (x, z; y held) or 3 (`crrt_task_dims xyz`).
    pub task_dims: usize,
}

/// Residual under which a cell's centre counts as reached (m and rad).
const REACHED: f64 = 1e-4;
/// Smallest singular value of the task Jacobian a reachable cell needs.
const MIN_SIGMA: f64 = 0.05;
/// Iterations and tolerance of each solve of the reachability grid.
const GRID_ITERATIONS: usize = 60;
const GRID_TOL: f64 = 1e-10;
/// Side of a reachability grid cell that a scene computes at load, m.
pub const REACH_CELL_M: f64 = 0.02;
/// Most cells a scene's reachability grid may have: 10^6 (20 m x 20 m of 2 cm cells in a
/// plane, 2 m x 2 m x 2 m in space, beyond an arm's reach either way). Each cell costs a
/// few IK solves and its solution is kept: about 25 MB and a minute of solving at the
/// limit, where bounds of +-5 m held 2.9 GB and +-10^4 m aborted allocating.
pub const MAX_REACH_CELLS: f64 = 1e6;

/// The number of cells of a grid of `cell_m` cells covering `bounds`, as
/// [`Grid::covering`] makes it (in floating point: it may be far beyond `usize`).
pub fn grid_cells<const D: usize>(bounds: &Aabb<D>, cell_m: f64) -> f64 {
    (0..D)
        .map(|i| ((bounds.max[i] - bounds.min[i]) / cell_m).ceil().max(1.0))
        .product()
}

/// Largest joint change of one IK iteration (rad).
const MAX_STEP: f64 = 0.5;
/// Seeds within this of a solution (largest joint difference, rad) converge to it.
const SAME_BRANCH: f64 = 0.1;

/// The range the IK keeps one joint in: the joint's `range` if it is limited, narrowed to
/// its actuator's `ctrlrange` if that is limited too (MuJoCo clamps a position actuator's
/// target to it); `None` if neither is.
pub fn joint_limits(model: &Model, joint: &ActuatedJoint) -> Option<[f64; 2]> {
    let range = model
        .actuator_joint(joint.actuator)
        .and_then(|j| model.joint_range(j));
    match (range, model.actuator_ctrlrange(joint.actuator)) {
        (Some([lo, hi]), Some([clo, chi])) => Some([lo.max(clo), hi.min(chi)]),
        (r, c) => r.or(c),
    }
}

/// Clamps joint values (in the order of `ik.joints`) to [`joint_limits`].
fn clamp_to_limits(ik: &Ik, model: &Model, q: &mut [f64]) {
    for (j, qi) in ik.joints.iter().zip(q.iter_mut()) {
        if let Some([lo, hi]) = joint_limits(model, j) {
            // Not clamp(): it panics on an empty range (a joint range and ctrlrange that
            // do not overlap), which within_limits then reports instead.
            *qi = qi.max(lo).min(hi);
        }
    }
}

/// True if joint values (in the order of `ik.joints`) lie within [`joint_limits`].
pub fn within_limits(ik: &Ik, model: &Model, q: &[f64]) -> bool {
    ik.joints
        .iter()
        .zip(q)
        .all(|(j, &v)| joint_limits(model, j).is_none_or(|[lo, hi]| v >= lo && v <= hi))
}

/// The reachability grid with, for each reachable cell, the joint solution that reaches
/// its centre.
#[derive(Debug, Clone)]
pub struct Reach<const D: usize> {
    /// Which cells are reachable.
    pub grid: Grid<D>,
    /// Per cell (row-major, as `grid.ok`): the joint values (order of `ik.joints`) that
    /// reach its centre; `Some` exactly for reachable cells.
    pub solutions: Vec<Option<Vec<f64>>>,
}

/// Which cells of `bounds` the IK can reach: a grid of `cell_m` cells whose centres the IK
/// reaches (residual under 0.1 mm / 1 mrad) with the joints within their limits
/// ([`joint_limits`]) at a healthy distance from singularities (smallest singular value
/// of the task Jacobian at least 0.05). See [`reachability_solved`].
pub fn reachability<const D: usize>(
    ik: &Ik,
    data: &mut Data,
    bounds: &Aabb<D>,
    cell_m: f64,
) -> mujoco::Result<Grid<D>> {
    reachability_solved(ik, data, bounds, cell_m).map(|r| r.grid)
}

/// [`reachability`] with each reachable cell's joint solution. Cells are visited along a
/// serpentine (rows of x from the lowest z, then y); each is solved from `crrt_home` and from the
/// solutions of its already solved reachable neighbours, every solve clamped to the joint
/// limits, so that no cell inherits a bad configuration. Of the valid solutions (converged,
/// within limits, away from singularities) the cell keeps the one of lowest residual, then
/// the one closest to the configuration it started from.
pub fn reachability_solved<const D: usize>(
    ik: &Ik,
    data: &mut Data,
    bounds: &Aabb<D>,
    cell_m: f64,
) -> mujoco::Result<Reach<D>> {
    let mut grid = Grid::covering(bounds, cell_m);
    let n = grid.n;
    let mut solutions: Vec<Option<Vec<f64>>> = vec![None; grid.ok.len()];
    data.reset()?;
    let model = data.model();
    let mut home = ik.home.clone();
    clamp_to_limits(ik, model, &mut home);
    let mut seeds: Vec<Vec<f64>> = Vec::with_capacity(D + 2);
    // (residual, distance to the seed, joint values)
    let mut found: Vec<(f64, f64, Vec<f64>)> = Vec::with_capacity(D + 2);
    // Rows of cells along the first axis, in the order of the other axes' flat index.
    let rows = grid.ok.len() / n[0];
    for row in 0..rows {
        for k in 0..n[0] {
            // Even rows run up the first axis, odd rows down.
            let up = row % 2 == 0;
            let ix = if up { k } else { n[0] - 1 - k };
            let cell = grid.cell(row * n[0] + ix);
            let at = grid.index(cell);
            seeds.clear();
            seeds.push(home.clone());
            for nb in solved_neighbours(&grid, up, ix, cell).into_iter().flatten() {
                if let Some(q) = &solutions[nb] {
                    seeds.push(q.clone());
                }
            }
            let target = lift(grid.center(cell), ik.y);
            if let Some(q) = solve_cell(ik, data, target, &seeds, &mut found) {
                grid.ok[at] = true;
                solutions[at] = Some(q);
            }
        }
    }
    Ok(Reach { grid, solutions })
}

/// The neighbours of `cell` (at `ix` in a row running `up` the first axis or down it)
/// already solved: the row's previous cell and the cell below along each other axis
/// (later rows and the row's next cell are not solved yet).
fn solved_neighbours<const D: usize>(
    grid: &Grid<D>,
    up: bool,
    ix: usize,
    cell: [usize; D],
) -> Vec<Option<usize>> {
    let n = grid.n;
    let at = grid.index(cell);
    let prev = if up {
        ix.checked_sub(1)
    } else {
        (ix + 1 < n[0]).then_some(ix + 1)
    };
    let mut neighbours = vec![prev.map(|x| at - ix + x)];
    for axis in 1..D {
        neighbours.push(cell[axis].checked_sub(1).map(|c| {
            let mut below = cell;
            below[axis] = c;
            grid.index(below)
        }));
    }
    neighbours
}

/// The solution of one cell, whose centre is the world point `target`: solved from each
/// seed (skipping seeds close to a solution already found), the valid solutions
/// (converged, within limits) ordered by residual, then distance to their seed; the first
/// away from singularities. `found` is scratch space.
fn solve_cell(
    ik: &Ik,
    data: &mut Data,
    target: [f64; 3],
    seeds: &[Vec<f64>],
    found: &mut Vec<(f64, f64, Vec<f64>)>,
) -> Option<Vec<f64>> {
    let model = data.model();
    found.clear();
    for seed in seeds {
        // A seed this close to a solution already found would converge to it.
        if found.iter().any(|(_, _, q)| linf(q, seed) < SAME_BRANCH) {
            continue;
        }
        for (j, &q) in ik.joints.iter().zip(seed) {
            data.ctrl_mut()[j.actuator] = q;
        }
        let r = solve(ik, data, target, GRID_ITERATIONS, GRID_TOL, true);
        let q: Vec<f64> = ik.joints.iter().map(|j| data.ctrl()[j.actuator]).collect();
        if r.error < REACHED && within_limits(ik, model, &q) {
            let d = q
                .iter()
                .zip(seed)
                .map(|(a, b)| (a - b).powi(2))
                .sum::<f64>()
                .sqrt();
            // Residuals at the solver's tolerance are equally good.
            found.push((r.error.max(10.0 * GRID_TOL), d, q));
        }
    }
    found.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    found
        .drain(..)
        .find(|(_, _, q)| sigma_min_at(ik, data, q) >= MIN_SIGMA)
        .map(|(_, _, q)| q)
}

/// Largest difference of two joint vectors (rad).
fn linf(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// How well an IK solve ended.
#[derive(Debug, Clone, Copy)]
pub(super) struct IkResidual {
    /// Norm of the last 6-D task error (m and rad).
    pub(super) error: f64,
}

/// Smallest singular value of the task Jacobian at joint values `q` (order of
/// `ik.joints`).
fn sigma_min_at(ik: &Ik, data: &Data, q: &[f64]) -> f64 {
    let mut frames = Frames::default();
    ik.chain.pose(data, q, &mut frames);
    let cols: Vec<Vector6<f64>> = (0..ik.joints.len())
        .map(|k| ik.chain.column(&frames, k))
        .collect();
    DMatrix::from_fn(6, cols.len(), |row, k| cols[k][row])
        .singular_values()
        .min()
}

/// Damped least squares on the 6-D task (the site at the world point `target`, its
/// orientation held), starting from the joint targets in `data.ctrl` and leaving the
/// solution there. No iteration moves a joint by more than 0.5 rad (far targets are
/// approached, not jumped at), and every iterate is clamped to the joint limits
/// ([`joint_limits`]), so the targets it leaves are always within them. Only the ctrl of
/// `data` is written.
pub(super) fn solve_ik(
    ik: &Ik,
    data: &mut Data,
    target: [f64; 3],
    iterations: usize,
    tol: f64,
) -> IkResidual {
    solve(ik, data, target, iterations, tol, false)
}

/// [`solve_ik`]; with `give_up`, it also stops once the error no longer shrinks (by a
/// quarter over five iterations, from the tenth on): the target is out of reach, or the
/// arm stuck at a limit.
fn solve(
    ik: &Ik,
    data: &mut Data,
    target: [f64; 3],
    iterations: usize,
    tol: f64,
    give_up: bool,
) -> IkResidual {
    let model = data.model();
    let mut q: Vec<f64> = ik.joints.iter().map(|j| data.ctrl()[j.actuator]).collect();
    clamp_to_limits(ik, model, &mut q);
    let want_p = Vector3::new(target[0], target[1], target[2]);
    let want_r = Matrix3::from_row_slice(&ik.rotation);
    // The arm's own chain, not MuJoCo's whole-model kinematics (see `chain`): the state
    // is only read, and the solve allocates nothing per iteration.
    let mut frames = Frames::default();
    let mut cols = vec![Vector6::zeros(); q.len()];
    let mut result = IkResidual {
        error: f64::INFINITY,
    };
    let mut history = [f64::INFINITY; 5];
    let damping = Matrix6::identity() * (ik.lambda * ik.lambda);
    for it in 0..iterations {
        ik.chain.pose(data, &q, &mut frames);
        let p = frames.site_pos;
        let r = Matrix3::from_row_slice(&frames.site_mat);
        let e_p = want_p - Vector3::new(p[0], p[1], p[2]);
        // Orientation error: half the sum of column cross products (small-angle axis).
        let e_r = 0.5
            * (0..3)
                .map(|c| r.column(c).cross(&want_r.column(c)))
                .sum::<Vector3<f64>>();
        let err = Vector6::new(e_p[0], e_p[1], e_p[2], e_r[0], e_r[1], e_r[2]);
        let e = err.norm();
        result.error = e;
        if e < tol {
            break;
        }
        if give_up && it >= 10 && e > 0.75 * history[it % 5] {
            break;
        }
        history[it % 5] = e;
        let mut jjt = damping;
        for (k, c) in cols.iter_mut().enumerate() {
            *c = ik.chain.column(&frames, k);
            jjt += *c * c.transpose();
        }
        let Some(y) = jjt.cholesky().map(|c| c.solve(&err)) else {
            break;
        };
        // A trust region: far targets are approached in steps of at most MAX_STEP.
        let largest = cols.iter().map(|c| c.dot(&y).abs()).fold(0.0, f64::max);
        let scale = (MAX_STEP / largest).min(1.0);
        for (qi, c) in q.iter_mut().zip(&cols) {
            *qi += scale * c.dot(&y);
        }
        clamp_to_limits(ik, model, &mut q);
    }
    for (j, &v) in ik.joints.iter().zip(&q) {
        data.ctrl_mut()[j.actuator] = v;
    }
    result
}
