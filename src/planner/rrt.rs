//! RRT over the actuated space (any dimension D), with goal bias, a step length, nearest neighbours from
//! a k-d tree (kiddo) and path shortcutting. The RNG is always an argument.
use crate::world::geometry::{dist, lerp, Aabb, Point};
use kiddo::{KdTree, SquaredEuclidean};
use rand::Rng;
use std::time::Instant;

/// RRT parameters.
#[derive(Debug, Clone, serde::Serialize)]
pub struct RrtParams {
    /// Longest edge added per iteration, m. Default 0.15.
    pub step_m: f64,
    /// Probability of sampling the goal instead of a uniform point. Default 0.15.
    pub goal_bias: f64,
    /// Iterations before giving up. Default 20 000.
    pub max_iterations: usize,
    /// Shortcutting attempts on the found path. Default 60.
    pub shortcut_attempts: usize,
}

impl Default for RrtParams {
    fn default() -> Self {
        RrtParams {
            step_m: 0.15,
            goal_bias: 0.15,
            max_iterations: 20_000,
            shortcut_attempts: 60,
        }
    }
}

/// A tree grown by RRT: nodes and each node's parent (the root is its own parent).
#[derive(Debug, Clone, Default)]
pub struct Tree<const D: usize = 2> {
    /// Node positions.
    pub nodes: Vec<Point<D>>,
    /// Parent index of each node.
    pub parent: Vec<usize>,
}

impl<const D: usize> Tree<D> {
    /// Edges as (parent, child) point pairs.
    pub fn edges(&self) -> impl Iterator<Item = (Point<D>, Point<D>)> + '_ {
        (1..self.nodes.len()).map(|i| (self.nodes[self.parent[i]], self.nodes[i]))
    }
}

/// A path found by RRT.
#[derive(Debug, Clone)]
pub struct RrtPath<const D: usize = 2> {
    /// Waypoints from start to goal, after shortcutting.
    pub waypoints: Vec<Point<D>>,
    /// The tree that found it.
    pub tree: Tree<D>,
    /// Iterations used.
    pub iterations: usize,
}

/// Why no path was found.
#[derive(Debug, Clone, thiserror::Error)]
pub enum RrtError<const D: usize = 2> {
    /// The start itself is not free.
    #[error("the start {0:?} is not in free space")]
    StartNotFree(Point<D>),
    /// The goal itself is not free.
    #[error("the goal {0:?} is not in free space")]
    GoalNotFree(Point<D>),
    /// Iterations ran out.
    #[error("no path after {iterations} iterations ({nodes} nodes, closest {closest_m:.3} m from the goal)")]
    Exhausted {
        /// Iterations done.
        iterations: usize,
        /// Tree size.
        nodes: usize,
        /// Closest approach to the goal, m.
        closest_m: f64,
    },
    /// The deadline passed.
    #[error("time limit reached after {iterations} RRT iterations (closest {closest_m:.3} m from the goal)")]
    TimeLimit {
        /// Iterations done.
        iterations: usize,
        /// Closest approach to the goal, m.
        closest_m: f64,
    },
}

/// Grows an RRT from `start` to `goal` in `bounds`; `free(a, b)` says whether the edge ab
/// is valid (it is always asked about whole edges, and about the point a == b).
pub fn plan<R: Rng, const D: usize>(
    start: Point<D>,
    goal: Point<D>,
    bounds: &Aabb<D>,
    free: &impl Fn(Point<D>, Point<D>) -> bool,
    params: &RrtParams,
    rng: &mut R,
    deadline: Option<Instant>,
) -> Result<RrtPath<D>, RrtError<D>> {
    if !free(start, start) {
        return Err(RrtError::StartNotFree(start));
    }
    if !free(goal, goal) {
        return Err(RrtError::GoalNotFree(goal));
    }
    let mut tree = Tree {
        nodes: vec![start],
        parent: vec![0],
    };
    let mut kd: KdTree<f64, D> = KdTree::new();
    kd.add(&start, 0);
    let mut closest = dist(start, goal);
    if free(start, goal) {
        return Ok(finish(tree, 0, 0, goal, free, params, rng));
    }
    for it in 1..=params.max_iterations {
        if it.is_multiple_of(64) && deadline.is_some_and(|d| Instant::now() >= d) {
            return Err(RrtError::TimeLimit {
                iterations: it,
                closest_m: closest,
            });
        }
        let sample = if rng.gen::<f64>() < params.goal_bias {
            goal
        } else {
            bounds.sample(rng)
        };
        let near = kd.nearest_one::<SquaredEuclidean>(&sample).item as usize;
        let from = tree.nodes[near];
        let d = dist(from, sample);
        if d < 1e-9 {
            continue;
        }
        let new = if d > params.step_m {
            lerp(from, sample, params.step_m / d)
        } else {
            sample
        };
        if !free(from, new) {
            continue;
        }
        let id = tree.nodes.len();
        tree.nodes.push(new);
        tree.parent.push(near);
        kd.add(&new, id as u64);
        let to_goal = dist(new, goal);
        closest = closest.min(to_goal);
        if to_goal <= params.step_m && free(new, goal) {
            return Ok(finish(tree, id, it, goal, free, params, rng));
        }
    }
    Err(RrtError::Exhausted {
        iterations: params.max_iterations,
        nodes: tree.nodes.len(),
        closest_m: closest,
    })
}

/// Walks back from `last` to the root, appends the goal, and shortcuts the path.
fn finish<R: Rng, const D: usize>(
    tree: Tree<D>,
    last: usize,
    iterations: usize,
    goal: Point<D>,
    free: &impl Fn(Point<D>, Point<D>) -> bool,
    params: &RrtParams,
    rng: &mut R,
) -> RrtPath<D> {
    let mut path = vec![goal];
    let mut i = last;
    loop {
        path.push(tree.nodes[i]);
        if i == 0 {
            break;
        }
        i = tree.parent[i];
    }
    path.reverse();
    let waypoints = shortcut(path, free, params.shortcut_attempts, rng);
    RrtPath {
        waypoints,
        tree,
        iterations,
    }
}

/// Random shortcutting: joins two random waypoints directly when the edge is free.
pub fn shortcut<R: Rng, const D: usize>(
    mut path: Vec<Point<D>>,
    free: &impl Fn(Point<D>, Point<D>) -> bool,
    attempts: usize,
    rng: &mut R,
) -> Vec<Point<D>> {
    for _ in 0..attempts {
        if path.len() < 3 {
            break;
        }
        let i = rng.gen_range(0..path.len() - 2);
        let j = rng.gen_range(i + 2..path.len());
        if free(path[i], path[j]) {
            path.drain(i + 1..j);
        }
    }
    path
}
