//! RRT over the actuated space (any dimension D), with goal bias, a step length, nearest neighbours from
//! a k-d tree (kiddo) and path shortcutting. The RNG is always an argument.
use crate::sim::Deadline;
use crate::world::geometry::{de, dist, lerp, ser, Aabb, Point};
use kiddo::{KdTree, SquaredEuclidean};
use rand::Rng;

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
#[derive(Debug, Clone, Default, serde::Serialize, serde::Deserialize)]
pub struct Tree<const D: usize = 2> {
    /// Node positions.
    #[serde(serialize_with = "ser::points", deserialize_with = "de::points")]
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
    deadline: Deadline,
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
        return Ok(extract_path(tree, 0, 0, goal, free, params, rng));
    }
    for it in 1..=params.max_iterations {
        if it.is_multiple_of(64) && deadline.passed() {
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
            return Ok(extract_path(tree, id, it, goal, free, params, rng));
        }
    }
    Err(RrtError::Exhausted {
        iterations: params.max_iterations,
        nodes: tree.nodes.len(),
        closest_m: closest,
    })
}

/// Walks back from `last` to the root, appends the goal, and shortcuts the path.
fn extract_path<R: Rng, const D: usize>(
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

/// Rounds of [`simplify`]'s pulling.
const TAUT_ROUNDS: usize = 24;

/// A path made short and of few legs, as OMPL's path simplifier does, deterministically:
/// the waypoints no later one needs are dropped (from each waypoint, straight to the
/// farthest one it sees), then each inner waypoint is pulled towards the chord of its
/// neighbours while both its edges stay free (a string pulled taut round the keep-out),
/// and the waypoints that became unneeded are dropped again. Every edge it returns is
/// `free`; the ends are kept.
pub fn simplify<const D: usize>(
    path: Vec<Point<D>>,
    free: &impl Fn(Point<D>, Point<D>) -> bool,
) -> Vec<Point<D>> {
    let mut path = reduce(path, free);
    for _ in 0..TAUT_ROUNDS {
        let mut moved = false;
        for i in 1..path.len().saturating_sub(1) {
            let (a, v, b) = (path[i - 1], path[i], path[i + 1]);
            let local = |w: Point<D>| dist(a, w) + dist(w, b);
            // Towards the chord, its middle, or either neighbour: the free move that
            // shortens the two edges most.
            let targets = [nearest_on_segment(v, a, b), lerp(a, b, 0.5), a, b];
            let best = targets
                .iter()
                .flat_map(|&to| [0.5, 0.25, 0.125, 0.0625].map(|t| lerp(v, to, t)))
                .filter(|&w| local(w) < local(v) - 1e-9 && free(a, w) && free(w, b))
                .min_by(|&x, &y| local(x).total_cmp(&local(y)));
            if let Some(w) = best {
                path[i] = w;
                moved = true;
            }
        }
        path = reduce(path, free);
        if !moved {
            break;
        }
    }
    path
}

/// From each waypoint, straight to the farthest later one it sees.
pub(super) fn reduce<const D: usize>(
    path: Vec<Point<D>>,
    free: &impl Fn(Point<D>, Point<D>) -> bool,
) -> Vec<Point<D>> {
    if path.len() < 3 {
        return path;
    }
    let mut out = vec![path[0]];
    let mut i = 0;
    while i + 1 < path.len() {
        let j = (i + 1..path.len())
            .rev()
            .find(|&j| j == i + 1 || free(path[i], path[j]))
            .expect("the next waypoint is always reached");
        out.push(path[j]);
        i = j;
    }
    out
}

/// The point of segment ab nearest `p`.
fn nearest_on_segment<const D: usize>(p: Point<D>, a: Point<D>, b: Point<D>) -> Point<D> {
    let ab: Point<D> = std::array::from_fn(|k| b[k] - a[k]);
    let len2: f64 = ab.iter().map(|x| x * x).sum();
    if len2 < 1e-18 {
        return a;
    }
    let t = (0..D).map(|k| (p[k] - a[k]) * ab[k]).sum::<f64>() / len2;
    lerp(a, b, t.clamp(0.0, 1.0))
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    /// The unit square.
    const BOX: Aabb<2> = Aabb {
        min: [0.0, 0.0],
        max: [1.0, 1.0],
    };

    /// True if segment ab meets the vertical wall piece x = `x`, y in `ys`.
    fn meets_wall(a: Point<2>, b: Point<2>, x: f64, ys: [f64; 2]) -> bool {
        if a[0].min(b[0]) > x || a[0].max(b[0]) < x {
            return false;
        }
        if a[0] == b[0] {
            // On the wall's line: the y intervals overlap.
            return a[1].max(b[1]) >= ys[0] && a[1].min(b[1]) <= ys[1];
        }
        let y = a[1] + (x - a[0]) / (b[0] - a[0]) * (b[1] - a[1]);
        (ys[0]..=ys[1]).contains(&y)
    }

    /// A wall at x = 0.5 across the square, open for y in (0.4, 0.6).
    fn wall_with_gap(a: Point<2>, b: Point<2>) -> bool {
        BOX.contains(a)
            && BOX.contains(b)
            && !meets_wall(a, b, 0.5, [0.0, 0.4])
            && !meets_wall(a, b, 0.5, [0.6, 1.0])
    }

    /// A wall at x = 0.5 across the whole square.
    fn closed_wall(a: Point<2>, b: Point<2>) -> bool {
        BOX.contains(a) && BOX.contains(b) && !meets_wall(a, b, 0.5, [0.0, 1.0])
    }

    fn length(path: &[Point<2>]) -> f64 {
        path.windows(2).map(|w| dist(w[0], w[1])).sum()
    }

    const START: Point<2> = [0.1, 0.1];
    const GOAL: Point<2> = [0.9, 0.1];

    fn plan_wall(seed: u64, params: &RrtParams) -> RrtPath<2> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        plan(
            START,
            GOAL,
            &BOX,
            &wall_with_gap,
            params,
            &mut rng,
            Deadline::NONE,
        )
        .unwrap_or_else(|e| panic!("seed {seed}: {e}"))
    }

    #[test]
    fn an_empty_box_is_crossed_in_one_edge_without_iterating() {
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        let free = |a: Point<2>, b: Point<2>| BOX.contains(a) && BOX.contains(b);
        let p = plan(
            [0.05, 0.05],
            [0.95, 0.95],
            &BOX,
            &free,
            &RrtParams::default(),
            &mut rng,
            Deadline::NONE,
        )
        .unwrap();
        assert_eq!(p.waypoints, vec![[0.05, 0.05], [0.95, 0.95]]);
        assert_eq!(p.iterations, 0);
        assert_eq!(p.tree.nodes.len(), 1);
    }

    #[test]
    fn a_three_dimensional_box_with_a_slab_is_crossed() {
        // A slab at z = 0.5 with a hole over x, y in (0.4, 0.6).
        let b3 = Aabb {
            min: [0.0; 3],
            max: [1.0; 3],
        };
        let free = |a: Point<3>, b: Point<3>| {
            if !(b3.contains(a) && b3.contains(b)) {
                return false;
            }
            if (a[2] - 0.5) * (b[2] - 0.5) > 0.0 {
                return true;
            }
            if a[2] == b[2] {
                return false; // along the slab's plane
            }
            let t = (0.5 - a[2]) / (b[2] - a[2]);
            let q = lerp(a, b, t);
            (0.4..0.6).contains(&q[0]) && (0.4..0.6).contains(&q[1])
        };
        let (start, goal) = ([0.1, 0.1, 0.1], [0.9, 0.1, 0.9]);
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let p = plan(
            start,
            goal,
            &b3,
            &free,
            &RrtParams::default(),
            &mut rng,
            Deadline::NONE,
        )
        .unwrap();
        assert!(p.iterations > 0);
        assert_eq!(p.waypoints.first(), Some(&start));
        assert_eq!(p.waypoints.last(), Some(&goal));
        assert!(p.waypoints.windows(2).all(|w| free(w[0], w[1])));
        // The straight line is walled, so the path bends.
        assert!(!free(start, goal));
        assert!(p.waypoints.len() >= 3);
    }

    #[test]
    fn paths_around_a_wall_start_and_end_right_pass_the_gap_and_every_edge_is_free() {
        for seed in 0..10 {
            let p = plan_wall(seed, &RrtParams::default());
            let w = &p.waypoints;
            assert_eq!(w.first(), Some(&START), "seed {seed}");
            assert_eq!(w.last(), Some(&GOAL), "seed {seed}");
            assert!(p.iterations > 0, "the straight line is walled");
            for s in w.windows(2) {
                assert!(wall_with_gap(s[0], s[1]), "seed {seed}: {s:?}");
                assert!(!meets_wall(s[0], s[1], 0.5, [0.0, 0.4]), "seed {seed}");
                assert!(!meets_wall(s[0], s[1], 0.5, [0.6, 1.0]), "seed {seed}");
            }
            // Some leg goes through the gap.
            assert!(
                w.windows(2)
                    .any(|s| meets_wall(s[0], s[1], 0.5, [0.4, 0.6])),
                "seed {seed}: {w:?}"
            );
            // The tree's edges are free too, and none is longer than a step.
            for (a, b) in p.tree.edges() {
                assert!(wall_with_gap(a, b));
                assert!(dist(a, b) <= 0.15 + 1e-12);
            }
        }
    }

    #[test]
    fn without_shortcuts_the_path_is_a_chain_of_steps_through_the_tree() {
        let params = RrtParams {
            shortcut_attempts: 0,
            ..RrtParams::default()
        };
        let p = plan_wall(4, &params);
        assert!(
            p.waypoints.len() >= 7,
            "0.8 m around a wall in 0.15 m steps"
        );
        for s in p.waypoints.windows(2) {
            assert!(dist(s[0], s[1]) <= params.step_m + 1e-12, "{s:?}");
        }
        // Every waypoint but the goal is a tree node.
        let n = p.waypoints.len();
        assert!(p.waypoints[..n - 1]
            .iter()
            .all(|w| p.tree.nodes.contains(w)));
    }

    #[test]
    fn a_goal_walled_off_exhausts_the_iterations() {
        let params = RrtParams {
            max_iterations: 3000,
            ..RrtParams::default()
        };
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let r = plan(
            START,
            GOAL,
            &BOX,
            &closed_wall,
            &params,
            &mut rng,
            Deadline::NONE,
        );
        match r {
            Err(RrtError::Exhausted {
                iterations,
                nodes,
                closest_m,
            }) => {
                assert_eq!(iterations, 3000);
                assert!(nodes > 1 && nodes <= 3001, "{nodes}");
                // The tree stays left of the wall: at least 0.4 m from the goal.
                assert!((0.4..0.5).contains(&closest_m), "{closest_m}");
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn a_deadline_already_passed_stops_at_the_first_clock_check() {
        let params = RrtParams {
            max_iterations: usize::MAX,
            ..RrtParams::default()
        };
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let deadline = Deadline::at(std::time::Instant::now());
        let r = plan(START, GOAL, &BOX, &closed_wall, &params, &mut rng, deadline);
        match r {
            Err(RrtError::TimeLimit {
                iterations,
                closest_m,
            }) => {
                assert_eq!(iterations, 64);
                assert!(closest_m >= 0.4, "{closest_m}");
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn a_start_or_goal_outside_free_space_is_refused() {
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        let params = RrtParams::default();
        let on_wall = [0.5, 0.2];
        assert!(matches!(
            plan(on_wall, GOAL, &BOX, &wall_with_gap, &params, &mut rng, Deadline::NONE),
            Err(RrtError::StartNotFree(p)) if p == on_wall
        ));
        let outside = [1.5, 0.2];
        assert!(matches!(
            plan(START, outside, &BOX, &wall_with_gap, &params, &mut rng, Deadline::NONE),
            Err(RrtError::GoalNotFree(p)) if p == outside
        ));
    }

    #[test]
    fn the_same_seed_gives_the_same_path_and_other_seeds_other_trees() {
        let params = RrtParams::default();
        let a = plan_wall(7, &params);
        let b = plan_wall(7, &params);
        assert_eq!(a.waypoints, b.waypoints);
        assert_eq!(a.tree.nodes, b.tree.nodes);
        assert_eq!(a.tree.parent, b.tree.parent);
        assert_eq!(a.iterations, b.iterations);
        let mut paths_differ = 0;
        for seed in [8, 9, 10, 11, 12] {
            let c = plan_wall(seed, &params);
            assert_ne!(c.tree.nodes, a.tree.nodes, "seed {seed}");
            paths_differ += usize::from(c.waypoints != a.waypoints);
        }
        assert!(paths_differ >= 4, "{paths_differ} of 5");
    }

    #[test]
    fn shortcutting_keeps_the_ends_and_free_edges_and_never_lengthens() {
        let raw = RrtParams {
            shortcut_attempts: 0,
            ..RrtParams::default()
        };
        let mut shortened = 0;
        for seed in 0..20 {
            let before = plan_wall(seed, &raw).waypoints;
            let mut rng = ChaCha8Rng::seed_from_u64(100 + seed);
            let after = shortcut(before.clone(), &wall_with_gap, 60, &mut rng);
            assert_eq!(after.first(), before.first());
            assert_eq!(after.last(), before.last());
            assert!(length(&after) <= length(&before) + 1e-12, "seed {seed}");
            assert!(after.windows(2).all(|s| wall_with_gap(s[0], s[1])));
            // A subsequence of the input: waypoints are only dropped.
            let mut it = before.iter();
            assert!(after.iter().all(|w| it.any(|v| v == w)), "seed {seed}");
            shortened += usize::from(after.len() < before.len());
        }
        assert!(shortened >= 18, "{shortened} of 20 shortened");
    }

    #[test]
    fn shortcutting_in_open_space_leaves_one_edge_and_in_closed_space_nothing_changes() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let zigzag: Vec<Point<2>> = (0..10)
            .map(|k| [0.1 * k as f64, if k % 2 == 0 { 0.2 } else { 0.8 }])
            .collect();
        let open = |a: Point<2>, b: Point<2>| BOX.contains(a) && BOX.contains(b);
        // Every attempt succeeds and drops at least one of the 8 inner points.
        let s = shortcut(zigzag.clone(), &open, 8, &mut rng);
        assert_eq!(s, vec![zigzag[0], zigzag[9]]);
        let s = shortcut(zigzag.clone(), &open, 3, &mut rng);
        assert!(s.len() <= 7 && s.len() >= 2, "{}", s.len());
        let closed = |_: Point<2>, _: Point<2>| false;
        assert_eq!(shortcut(zigzag.clone(), &closed, 100, &mut rng), zigzag);
    }

    #[test]
    fn simplify_pulls_a_detour_taut_round_a_wall_and_keeps_every_edge_free() {
        // A wall at x = 0.5 from y = 0 to 0.6; the detour climbs far above it.
        let free = |a: Point<2>, b: Point<2>| !meets_wall(a, b, 0.5, [0.0, 0.6]);
        let detour = vec![
            [0.1, 0.1],
            [0.2, 0.9],
            [0.3, 0.95],
            [0.6, 0.97],
            [0.8, 0.5],
            [0.9, 0.1],
        ];
        let length = |p: &[Point<2>]| p.windows(2).map(|w| dist(w[0], w[1])).sum::<f64>();
        let s = simplify(detour.clone(), &free);
        assert_eq!(s.first(), detour.first());
        assert_eq!(s.last(), detour.last());
        assert!(s.windows(2).all(|w| free(w[0], w[1])), "{s:?}");
        // Over the wall's top once: start, one corner just above (0.5, 0.6), goal.
        assert_eq!(s.len(), 3, "{s:?}");
        assert!(length(&s) < 0.65 * length(&detour), "{s:?}");
        assert!(
            (s[1][0] - 0.5).abs() < 0.05 && s[1][1] > 0.6 && s[1][1] < 0.7,
            "{s:?}"
        );
        // A straight path stays as it is.
        assert_eq!(simplify(vec![[0.1, 0.8], [0.9, 0.8]], &free).len(), 2);
    }
}
