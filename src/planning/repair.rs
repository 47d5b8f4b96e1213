//! Tree repair for dynamic re-planning: keep what a map change left valid
//! and re-root the tree at the robot's new position.
//!
//! [`repair`] takes the previous run's tree and
//! 1. drops every node that is now in collision and every edge that is no
//!    longer free — only nodes and edges that touch a changed region are
//!    re-checked, everything else was valid before and still is;
//! 2. connects the new root (the robot) to the surviving nodes around it
//!    with checked edges;
//! 3. re-roots: a Dijkstra search from the new root over the surviving
//!    edges (taken as undirected, since an edge is free in both
//!    directions) gives every reachable node its cheapest parent and its
//!    cost-to-come; nodes it cannot reach are dropped with their subtrees.
//!
//! The result is a valid RRT* tree rooted at the robot that
//! [`super::rrt_star::plan_from`] grows further. It is a shortest-path tree
//! over the kept edges, so costs are consistent, and RRT*'s rewiring keeps
//! improving it as new samples arrive.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use super::checker::MotionValidator;
use super::tree::{Tree, NO_PARENT};
use super::{Bounds, Point};

/// Where the map changed since the tree was built.
#[derive(Debug, Clone, PartialEq)]
pub enum Changed<const D: usize> {
    /// Nothing: only the root moves.
    Nothing,
    /// Inside these boxes (world coordinates, already grown by the
    /// inflation radius); nodes and edges outside them are kept unchecked.
    Regions(Vec<Bounds<D>>),
    /// Anywhere: re-check every node and edge.
    Everywhere,
}

impl<const D: usize> Changed<D> {
    fn touches_point(&self, p: &Point<D>) -> bool {
        match self {
            Changed::Nothing => false,
            Changed::Everywhere => true,
            Changed::Regions(r) => r.iter().any(|b| b.contains(p)),
        }
    }

    fn touches_segment(&self, a: &Point<D>, b: &Point<D>) -> bool {
        match self {
            Changed::Nothing => false,
            Changed::Everywhere => true,
            // The segment's bounding box against each region.
            Changed::Regions(r) => r
                .iter()
                .any(|x| (0..D).all(|i| a[i].min(b[i]) <= x.hi[i] && a[i].max(b[i]) >= x.lo[i])),
        }
    }
}

/// What [`repair`] did.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct RepairStats {
    /// Nodes of the old tree kept (reachable from the new root).
    pub kept: usize,
    /// Nodes of the old tree dropped (in collision, cut off, unreachable).
    pub dropped: usize,
    /// State and motion checks made.
    pub collision_checks: u64,
}

/// Most edges from the new root into the old tree: enough to find a good
/// parent for the nodes around the robot, few enough to stay cheap.
const MAX_ROOT_EDGES: usize = 16;

#[derive(PartialEq)]
struct Entry(f64, usize);
impl Eq for Entry {}
impl Ord for Entry {
    fn cmp(&self, other: &Self) -> Ordering {
        // Min-heap on cost.
        other.0.total_cmp(&self.0).then(other.1.cmp(&self.1))
    }
}
impl PartialOrd for Entry {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

/// Repairs `old` for the current map (as `validator` sees it) and re-roots
/// it at `root` (see the module docs). `connect_radius` bounds the edges
/// from the new root; when no surviving node within it is visible, the
/// nearest visible ones are tried. `root` must be a valid state.
///
/// Linear in the tree's size apart from the Dijkstra heap; only nodes and
/// edges inside `changed` are collision-checked.
pub fn repair<const D: usize, V: MotionValidator<D> + ?Sized>(
    old: &Tree<D>,
    root: Point<D>,
    validator: &V,
    changed: &Changed<D>,
    connect_radius: f64,
) -> (Tree<D>, RepairStats) {
    let n = old.id_count();
    let mut stats = RepairStats::default();
    // Surviving nodes, and whether the edge from each node's parent does.
    let mut valid = vec![false; n];
    for (id, ok) in valid.iter_mut().enumerate() {
        let node = old.node(id as u32);
        *ok = node.alive
            && (!changed.touches_point(&node.pos) || {
                stats.collision_checks += 1;
                validator.is_state_valid(&node.pos)
            });
    }
    let mut edge_ok = vec![false; n];
    for id in 0..n {
        let node = old.node(id as u32);
        if !valid[id] || node.parent == NO_PARENT || !valid[node.parent as usize] {
            continue;
        }
        let from = old.pos(node.parent);
        edge_ok[id] = !changed.touches_segment(&from, &node.pos) || {
            stats.collision_checks += 1;
            validator.is_motion_valid(&from, &node.pos)
        };
    }
    // Edges from the new root: the closest surviving nodes first.
    let mut near: Vec<(f64, u32)> = (0..n as u32)
        .filter(|&i| valid[i as usize])
        .map(|i| ((old.pos(i) - root).norm(), i))
        .collect();
    if near.iter().any(|&(d, _)| d <= connect_radius) {
        near.retain(|&(d, _)| d <= connect_radius);
    } else if near.len() > MAX_ROOT_EDGES {
        // Nothing within the radius: the nearest few anywhere.
        near.select_nth_unstable_by(MAX_ROOT_EDGES, |a, b| a.0.total_cmp(&b.0));
        near.truncate(MAX_ROOT_EDGES);
    }
    near.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));

    // Dijkstra from the new root over the surviving edges, taken both
    // ways; nodes join the new tree in the order they are settled, so a
    // parent always exists before its child. `came_from[i]` is the new id
    // of i's parent in the new tree.
    let mut cost = vec![f64::INFINITY; n];
    let mut came_from = vec![u32::MAX; n];
    let mut new_id = vec![u32::MAX; n];
    let mut heap = BinaryHeap::new();
    let mut root_edges = 0;
    for &(d, i) in &near {
        if d < 1e-9 {
            // The robot stands on this node: it becomes the root.
            cost[i as usize] = 0.0;
            came_from[i as usize] = 0;
            heap.push(Entry(0.0, i as usize));
            continue;
        }
        if root_edges >= MAX_ROOT_EDGES {
            break;
        }
        stats.collision_checks += 1;
        if validator.is_motion_valid(&root, &old.pos(i)) {
            root_edges += 1;
            if d < cost[i as usize] {
                cost[i as usize] = d;
                came_from[i as usize] = 0;
                heap.push(Entry(d, i as usize));
            }
        }
    }
    let mut tree = Tree::new(root);
    while let Some(Entry(c, i)) = heap.pop() {
        if new_id[i] != u32::MAX || c > cost[i] {
            continue;
        }
        let pos = old.pos(i as u32);
        new_id[i] = if (pos - root).norm() < 1e-9 {
            0 // merged with the root
        } else {
            tree.add(pos, came_from[i])
        };
        let node = old.node(i as u32);
        let parent = (edge_ok[i] && node.parent != NO_PARENT).then_some(node.parent);
        let children = node
            .children
            .iter()
            .copied()
            .filter(|&k| edge_ok[k as usize]);
        for k in parent.into_iter().chain(children) {
            let k = k as usize;
            if new_id[k] != u32::MAX {
                continue;
            }
            let via = c + (old.pos(k as u32) - pos).norm();
            if via < cost[k] {
                cost[k] = via;
                came_from[k] = new_id[i];
                heap.push(Entry(via, k));
            }
        }
    }
    let alive_before = old.len();
    stats.kept = tree.len() - 1;
    stats.dropped = alive_before - stats.kept;
    (tree, stats)
}

/// `tree` cut down to at most about `max_nodes` nodes: those with the
/// smallest `cost-to-come + distance to goal` (the informed core around the
/// best paths; the value never decreases along a branch, so the kept set is
/// closed under ancestors), compacted. A tree within the limit is returned
/// as it is. Sessions keep trees this size so that repairing one stays
/// cheap.
pub fn thin<const D: usize>(tree: Tree<D>, goal: Point<D>, max_nodes: usize) -> Tree<D> {
    if tree.len() <= max_nodes.max(1) {
        return tree;
    }
    let mut f: Vec<f64> = (0..tree.id_count() as u32)
        .filter(|&i| tree.node(i).alive)
        .map(|i| tree.cost(i) + (goal - tree.pos(i)).norm())
        .collect();
    let k = max_nodes.max(1) - 1;
    let (_, &mut threshold, _) = f.select_nth_unstable_by(k, f64::total_cmp);
    let mut tree = tree;
    tree.prune(|n| n.cost + (goal - n.pos).norm() > threshold);
    tree.compact()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::map::Grid;
    use crate::planning::GridChecker;

    fn p(x: f64, y: f64) -> Point<2> {
        Point::<2>::new(x, y)
    }

    /// A chain 0 → 1 → 2 → 3 along y = 5, and a side branch 1 → 4 → 5.
    fn chain() -> Tree<2> {
        let mut t = Tree::new(p(1.0, 5.0));
        let a = t.add(p(4.0, 5.0), 0);
        let b = t.add(p(7.0, 5.0), a);
        t.add(p(10.0, 5.0), b);
        let c = t.add(p(4.0, 8.0), a);
        t.add(p(7.0, 8.0), c);
        t
    }

    fn assert_consistent(t: &Tree<2>, checker: &GridChecker<'_, 2>) {
        for id in 1..t.id_count() as u32 {
            let node = t.node(id);
            let parent = t.node(node.parent);
            assert!(checker.is_motion_valid(&parent.pos, &node.pos));
            let want = parent.cost + (node.pos - parent.pos).norm();
            assert!((node.cost - want).abs() < 1e-9);
        }
    }

    #[test]
    fn a_blocked_edge_cuts_its_subtree_and_keeps_the_rest() {
        let mut grid = Grid::<2>::empty([12, 10], 1.0, [0.0, 0.0]).unwrap();
        grid.set_blocked([8, 5], true); // on the edge (7,5) → (10,5)
        let checker = GridChecker::new(&grid);
        let changed = Changed::Regions(vec![Bounds::new([8.0, 5.0], [9.0, 6.0])]);
        let (t, s) = repair(&chain(), p(1.0, 5.0), &checker, &changed, 2.0);
        assert_eq!(t.len(), 5, "node (10, 5) is cut off");
        assert_eq!((s.kept, s.dropped), (4, 2));
        assert!(!t.edges().any(|(_, b)| b == p(10.0, 5.0)));
        assert_consistent(&t, &checker);
        // Only the edge into the changed box was motion-checked (plus the
        // new root's edges).
        assert!(s.collision_checks < 6, "{s:?}");
    }

    #[test]
    fn rerooting_reverses_edges_and_recomputes_costs() {
        let grid = Grid::<2>::empty([12, 10], 1.0, [0.0, 0.0]).unwrap();
        let checker = GridChecker::new(&grid);
        // The robot moved to (7, 6): the old root is now behind it.
        let (t, _) = repair(&chain(), p(7.0, 6.0), &checker, &Changed::Nothing, 1.5);
        assert_eq!(t.len(), 7, "every node kept, plus the new root");
        assert_eq!(t.pos(0), p(7.0, 6.0));
        assert_consistent(&t, &checker);
        // The old root is reached through (7,5) → (4,5) → (1,5).
        let old_root = (0..t.id_count() as u32)
            .find(|&i| t.pos(i) == p(1.0, 5.0))
            .unwrap();
        assert!((t.cost(old_root) - (1.0 + 3.0 + 3.0)).abs() < 1e-9);
    }

    #[test]
    fn a_robot_standing_on_a_node_merges_with_it() {
        let grid = Grid::<2>::empty([12, 10], 1.0, [0.0, 0.0]).unwrap();
        let checker = GridChecker::new(&grid);
        let (t, s) = repair(&chain(), p(4.0, 5.0), &checker, &Changed::Nothing, 1.0);
        assert_eq!(t.len(), 6, "(4, 5) became the root");
        assert_eq!(s.kept, 5);
        assert!(t.edges().all(|(a, b)| (a - b).norm() > 1e-9));
        assert_consistent(&t, &checker);
    }

    #[test]
    fn thinning_keeps_the_informed_core_and_its_ancestors() {
        let goal = p(10.0, 5.0);
        let t = chain();
        // f: root 9, (4,5) 9, (7,5) 9, (10,5) 9, (4,8) 9.24, (7,8) 10.6.
        let thin4 = thin(t.clone(), goal, 4);
        assert_eq!(thin4.len(), 4);
        assert!(
            thin4.edges().all(|(_, b)| b.y == 5.0),
            "the branch to the goal"
        );
        let empty = Grid::<2>::empty([12, 10], 1.0, [0.0, 0.0]).unwrap();
        assert_consistent(&thin4, &GridChecker::new(&empty));
        assert_eq!(thin(t.clone(), goal, 100).len(), t.len());
    }

    #[test]
    fn a_robot_that_sees_no_node_keeps_only_itself() {
        let mut grid = Grid::<2>::empty([12, 10], 1.0, [0.0, 0.0]).unwrap();
        for y in 0..10 {
            grid.set_blocked([10, y], true);
        }
        let checker = GridChecker::new(&grid);
        let (t, s) = repair(&chain(), p(11.5, 5.0), &checker, &Changed::Everywhere, 3.0);
        assert_eq!(t.len(), 1);
        assert_eq!(s.kept, 0);
    }
}
