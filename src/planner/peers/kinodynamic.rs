//! Control-space RRT and SST over the full state, as OMPL's control planners: a tree of
//! simulated states; each iteration samples a target state (X_a, tip, at rest; X_a(g) and
//! the goal tip with the goal bias), picks a node (RRT: the nearest on a weighted state
//! distance; SST: the cheapest within `select_radius`, else the nearest), propagates it by
//! `controls` random target segments in MuJoCo (batched over the pool) and keeps the one
//! that ends nearest the target (OMPL's directed control sampler). SST keeps a node only if
//! it is the cheapest (least simulated time) near its witness, and never selects one
//! superseded. A node within a leg of X_a(g) is tried against the success rule: the leg
//! to X_a(g) and the settle.
use super::knots::{Knots, Node, Worker};
use super::params::KinoParams;
use super::{batch, cap_leg, start, Count, Ended, Found};
use crate::planner::plan::PlanConfig;
use crate::planner::rrt::Tree;
use crate::world::geometry::{dist, Point};
use rand::Rng;
use rand_chacha::ChaCha8Rng;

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
    let (mut w, root) = start(&k, count)?;
    let mut best_tip = k.tip_error(&root);
    let mut tree = vec![TreeNode {
        node: root,
        parent: 0,
        active: true,
    }];
    // SST's witnesses, each the index of the node that represents it.
    let mut witnesses: Vec<usize> = vec![0];
    while tree.len() < p.max_nodes {
        if k.deadline.passed() {
            return Err(Ended::TimeLimit {
                best_tip_m: best_tip,
            });
        }
        let target = sample_target(&k, p, rng);
        let from = select(p, &tree, &target, sst, p.select_radius * scale);
        let Some(node) = propagate(k, cfg, p, &tree[from].node, &target, rng, count) else {
            continue;
        };
        let slot = if sst {
            match witness_of(p, &mut tree, &witnesses, &node, p.witness_radius * scale) {
                Some(slot) => Some(slot),
                None => continue,
            }
        } else {
            None
        };
        best_tip = best_tip.min(k.tip_error(&node));
        let near_goal = k.base_error(&node) <= p.leg * scale;
        tree.push(TreeNode {
            node,
            parent: from,
            active: true,
        });
        let last = tree.len() - 1;
        match slot {
            Some(Witness::Replace(j)) => witnesses[j] = last,
            Some(Witness::New) => witnesses.push(last),
            None => {}
        }
        if near_goal {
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

/// A target state: the goal with the goal bias, else X_a and the tip uniform in the bounds.
fn sample_target<const D: usize>(
    k: &Knots<'_, D>,
    p: &KinoParams,
    rng: &mut ChaCha8Rng,
) -> Target<D> {
    if rng.gen::<f64>() < p.goal_bias {
        return Target {
            at: k.scene.goal_base,
            tip: k.scene.goal_tip,
        };
    }
    let b = k.scene.region.bounds;
    let at: Point<D> = std::array::from_fn(|i| rng.gen_range(b.min[i]..=b.max[i]));
    let tip: Point<D> = std::array::from_fn(|i| rng.gen_range(b.min[i]..=b.max[i]));
    Target { at, tip }
}

/// `controls` random target segments from `base`, simulated over the pool; the end state
/// nearest `target` of those that hit nothing (OMPL's directed control sampler).
fn propagate<const D: usize>(
    k: Knots<'_, D>,
    cfg: &PlanConfig,
    p: &KinoParams,
    base: &Node<D>,
    target: &Target<D>,
    rng: &mut ChaCha8Rng,
    count: &mut Count,
) -> Option<Node<D>> {
    let leg = p.leg * k.scale();
    let knots: Vec<Point<D>> = (0..p.controls.max(1))
        .map(|_| {
            let to: Point<D> =
                std::array::from_fn(|i| base.at[i] + rng.gen_range(-1.0..=1.0) * leg);
            k.clamp(cap_leg(base.at, to, leg))
        })
        .collect();
    let out = batch(
        k,
        cfg.threads,
        knots.len(),
        |w: &mut Worker<'_>, i| {
            let (nodes, stop, steps) = k.legs(w, base, &knots[i..=i]);
            let reached = nodes.into_iter().next().filter(|_| stop.is_none());
            (reached, steps)
        },
        |_| false,
    );
    count.batches += 1;
    count.rollouts += out.len();
    count.steps += out.iter().map(|(_, s)| s).sum::<usize>();
    out.into_iter()
        .filter_map(|(n, _)| n)
        .map(|n| (distance(p, &n, target), n))
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, n)| n)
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

/// Where a new node goes among SST's witnesses.
enum Witness {
    /// It represents witness j from now on (the node before it is superseded).
    Replace(usize),
    /// It is a new witness.
    New,
}

/// SST's pruning: a new node is kept if no witness is within `radius` (a new witness) or
/// it is cheaper than that witness's node, which it supersedes; None: discarded.
fn witness_of<const D: usize>(
    p: &KinoParams,
    tree: &mut [TreeNode<D>],
    witnesses: &[usize],
    n: &Node<D>,
    radius: f64,
) -> Option<Witness> {
    match nearest_witness(p, tree, witnesses, n) {
        Some((j, d)) if d <= radius => {
            let rep = witnesses[j];
            (n.time_s < tree[rep].node.time_s).then(|| {
                tree[rep].active = false;
                Witness::Replace(j)
            })
        }
        _ => Some(Witness::New),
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
