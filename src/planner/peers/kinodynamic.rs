//! Control-space RRT and SST over the full state, as OMPL's control planners: a tree of
//! simulated states; each iteration samples a target state (X_a, tip, at rest; X_a(g) and
//! the goal tip with the goal bias), picks a node (RRT: the nearest on a weighted state
//! distance; SST: the cheapest within `select_radius`, else the nearest), propagates it by
//! `controls` random target segments in MuJoCo (batched over the pool) and keeps the one
//! that ends nearest the target (OMPL's directed control sampler). SST keeps a node only if
//! it is the cheapest (least simulated time) near its witness, and never selects one
//! superseded. A node within a leg of X_a(g) is tried against the success rule: the leg
//! to X_a(g) and the settle.
use super::knots::{Knots, Node, Reached, Worker};
use super::{batch, cap_leg, Count, Ended, Found};
use crate::planner::plan::PlanConfig;
use crate::planner::rrt::Tree;
use crate::sim::Stop;
use crate::world::geometry::{dist, Point};
use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// The kinodynamic planners' parameters.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct KinoParams {
    /// Random target segments tried per extension.
    pub controls: usize,
    /// Probability of sampling the goal.
    pub goal_bias: f64,
    /// The longest segment, as a fraction of the workspace diagonal.
    pub leg: f64,
    /// The tip's weight in the state distance (X_a's is 1).
    pub tip_weight: f64,
    /// The joint speed's weight in the state distance, m per rad/s.
    pub speed_weight: f64,
    /// SST: the selection radius, a fraction of the workspace diagonal.
    pub select_radius: f64,
    /// SST: the witness radius, a fraction of the workspace diagonal.
    pub witness_radius: f64,
    /// Nodes before it gives up.
    pub max_nodes: usize,
}

impl Default for KinoParams {
    fn default() -> Self {
        KinoParams {
            controls: 4,
            goal_bias: 0.2,
            leg: 0.25,
            tip_weight: 1.0,
            speed_weight: 0.05,
            select_radius: 0.08,
            witness_radius: 0.04,
            max_nodes: 20_000,
        }
    }
}

/// A tree node: its state, parent and cost (simulated time from the start).
struct TreeNode<const D: usize> {
    node: Node<D>,
    parent: usize,
    /// Still selectable (SST marks a node superseded by a cheaper one near its witness).
    active: bool,
}

/// A target state: X_a and tip positions, at rest.
#[derive(Clone, Copy)]
struct Target<const D: usize> {
    at: Point<D>,
    tip: Point<D>,
}

/// The weighted state distance from a node to a target.
fn distance<const D: usize>(p: &KinoParams, n: &Node<D>, t: &Target<D>) -> f64 {
    dist(n.at, t.at) + p.tip_weight * dist(n.tip, t.tip) + p.speed_weight * n.speed
}

/// The distance between two nodes' states (SST's witnesses).
fn node_distance<const D: usize>(p: &KinoParams, a: &Node<D>, b: &Node<D>) -> f64 {
    dist(a.at, b.at)
        + p.tip_weight * dist(a.tip, b.tip)
        + p.speed_weight * (a.speed - b.speed).abs()
}

/// Plans with control-space RRT (`sst` false) or SST.
pub(crate) fn plan<const D: usize>(
    k: Knots<'_, D>,
    cfg: &PlanConfig,
    p: &KinoParams,
    sst: bool,
    rng: &mut ChaCha8Rng,
    count: &mut Count,
) -> Result<Found<D>, Ended> {
    let scale = k.scale();
    let leg = p.leg * scale;
    let mut w = Worker::new(k.scene).map_err(|e| Ended::GaveUp(e.to_string()))?;
    let (first, steps) = k.initial(&mut w);
    count.steps += steps;
    let root = match first {
        Reached::Node(n) => n,
        Reached::Stopped(Stop::TimeLimit) => {
            return Err(Ended::TimeLimit {
                best_tip_m: f64::NAN,
            })
        }
        Reached::Stopped(s) => return Err(Ended::GaveUp(format!("{s:?}"))),
    };
    let goal = Target {
        at: k.scene.goal_base,
        tip: k.scene.goal_tip,
    };
    let mut best_tip = k.tip_error(&root);
    let mut tree = vec![TreeNode {
        node: root,
        parent: 0,
        active: true,
    }];
    // SST's witnesses: (node index representing it, its state).
    let mut witnesses: Vec<usize> = vec![0];
    let b = k.scene.region.bounds;
    while tree.len() < p.max_nodes {
        if k.deadline.passed() {
            return Err(Ended::TimeLimit {
                best_tip_m: best_tip,
            });
        }
        let target = if rng.gen::<f64>() < p.goal_bias {
            goal
        } else {
            let at: Point<D> = std::array::from_fn(|i| rng.gen_range(b.min[i]..=b.max[i]));
            let tip: Point<D> = std::array::from_fn(|i| rng.gen_range(b.min[i]..=b.max[i]));
            Target { at, tip }
        };
        let from = select(p, &tree, &target, sst, p.select_radius * scale);
        let knots: Vec<Point<D>> = (0..p.controls.max(1))
            .map(|_| {
                let to: Point<D> = std::array::from_fn(|i| {
                    tree[from].node.at[i] + rng.gen_range(-1.0..=1.0) * leg
                });
                k.clamp(cap_leg(tree[from].node.at, to, leg))
            })
            .collect();
        let base = &tree[from].node;
        let out = batch(
            k,
            cfg.threads,
            knots.len(),
            |w: &mut Worker<'_>, i| {
                let (nodes, stop, steps) = k.legs(w, base, &knots[i..=i]);
                (
                    if stop.is_none() {
                        nodes.into_iter().next()
                    } else {
                        None
                    },
                    steps,
                )
            },
            |_| false,
        );
        count.batches += 1;
        count.rollouts += out.len();
        count.steps += out.iter().map(|(_, s)| s).sum::<usize>();
        let best = out
            .into_iter()
            .filter_map(|(n, _)| n)
            .map(|n| (distance(p, &n, &target), n))
            .min_by(|a, b| a.0.total_cmp(&b.0));
        let Some((_, node)) = best else { continue };
        if sst
            && !keep_in_sst(
                p,
                &mut tree,
                &mut witnesses,
                &node,
                p.witness_radius * scale,
            )
        {
            continue;
        }
        best_tip = best_tip.min(k.tip_error(&node));
        let near_goal = k.base_error(&node) <= leg;
        tree.push(TreeNode {
            node,
            parent: from,
            active: true,
        });
        if sst {
            // The new node represents the witness keep_in_sst chose or made.
            let last = tree.len() - 1;
            let wi = nearest_witness(p, &tree, &witnesses, &tree[last].node);
            if let Some((j, _)) = wi.filter(|&(_, d)| d <= p.witness_radius * scale) {
                witnesses[j] = last;
            } else {
                witnesses.push(last);
            }
        }
        if near_goal {
            let last = tree.len() - 1;
            let (o, steps) = k.finish(&mut w, &tree[last].node);
            count.rollouts += 1;
            count.steps += steps;
            if k.passes(&o) {
                return Ok(path_to(&tree, last, k.scene.goal_base));
            }
        }
    }
    Err(Ended::GaveUp(format!(
        "{} nodes grown without the goal (closest tip {best_tip:.3} m)",
        p.max_nodes
    )))
}

/// The node to extend: RRT's nearest; SST's cheapest within `radius` of the target, else
/// the nearest (active nodes only).
fn select<const D: usize>(
    p: &KinoParams,
    tree: &[TreeNode<D>],
    target: &Target<D>,
    sst: bool,
    radius: f64,
) -> usize {
    let d: Vec<(usize, f64)> = tree
        .iter()
        .enumerate()
        .filter(|(_, n)| n.active)
        .map(|(i, n)| (i, distance(p, &n.node, target)))
        .collect();
    let nearest = d
        .iter()
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map_or(0, |&(i, _)| i);
    if !sst {
        return nearest;
    }
    d.iter()
        .filter(|&&(_, dd)| dd <= radius)
        .min_by(|a, b| tree[a.0].node.time_s.total_cmp(&tree[b.0].node.time_s))
        .map_or(nearest, |&(i, _)| i)
}

/// The witness nearest `n`, with its distance.
fn nearest_witness<const D: usize>(
    p: &KinoParams,
    tree: &[TreeNode<D>],
    witnesses: &[usize],
    n: &Node<D>,
) -> Option<(usize, f64)> {
    witnesses
        .iter()
        .enumerate()
        .map(|(j, &r)| (j, node_distance(p, &tree[r].node, n)))
        .min_by(|a, b| a.1.total_cmp(&b.1))
}

/// SST's pruning: a new node is kept if no witness is within `radius` or it is cheaper
/// than that witness's node (which is then superseded).
fn keep_in_sst<const D: usize>(
    p: &KinoParams,
    tree: &mut [TreeNode<D>],
    witnesses: &mut [usize],
    n: &Node<D>,
    radius: f64,
) -> bool {
    match nearest_witness(p, tree, witnesses, n) {
        Some((j, d)) if d <= radius => {
            let rep = witnesses[j];
            if n.time_s < tree[rep].node.time_s {
                tree[rep].active = false;
                true
            } else {
                false
            }
        }
        _ => true,
    }
}

/// The knots from the root to node `i`, then X_a(g); and the tree's X_a.
fn path_to<const D: usize>(tree: &[TreeNode<D>], mut i: usize, goal: Point<D>) -> Found<D> {
    let mut knots = vec![goal];
    loop {
        knots.push(tree[i].node.at);
        if i == 0 {
            break;
        }
        i = tree[i].parent;
    }
    knots.reverse();
    let t = Tree {
        nodes: tree.iter().map(|n| n.node.at).collect(),
        parent: tree.iter().map(|n| n.parent).collect(),
    };
    Found { knots, tree: t }
}
