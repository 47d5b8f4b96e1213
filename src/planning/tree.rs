//! The search tree: nodes with parent links, children lists and
//! cost-to-come, kept consistent under rewiring and pruning.

use super::Point;

/// Sentinel parent of the root.
pub const NO_PARENT: u32 = u32::MAX;

/// One tree node.
#[derive(Debug, Clone)]
pub struct Node<const D: usize> {
    /// Position in world coordinates.
    pub pos: Point<D>,
    /// Parent id, [`NO_PARENT`] for the root.
    pub parent: u32,
    /// Cost-to-come: the summed Euclidean length of the branch from the root.
    pub cost: f64,
    /// Child ids (alive children only).
    pub children: Vec<u32>,
    /// False once pruned; ids are never reused.
    pub alive: bool,
}

/// A rooted tree; node 0 is the root.
#[derive(Debug, Clone)]
pub struct Tree<const D: usize> {
    nodes: Vec<Node<D>>,
    alive: usize,
}

impl<const D: usize> Tree<D> {
    /// A tree holding only `root`.
    pub fn new(root: Point<D>) -> Self {
        Self {
            nodes: vec![Node {
                pos: root,
                parent: NO_PARENT,
                cost: 0.0,
                children: Vec::new(),
                alive: true,
            }],
            alive: 1,
        }
    }

    /// Number of alive nodes, root included.
    pub fn len(&self) -> usize {
        self.alive
    }

    /// Always false: the root is never removed.
    pub fn is_empty(&self) -> bool {
        self.alive == 0
    }

    /// Number of node ids handed out so far, alive or pruned: ids are
    /// `0..id_count()` (pruning never reuses or compacts ids).
    pub fn id_count(&self) -> usize {
        self.nodes.len()
    }

    /// A node by id (alive or not).
    #[inline]
    pub fn node(&self, id: u32) -> &Node<D> {
        &self.nodes[id as usize]
    }

    /// Position of a node.
    #[inline]
    pub fn pos(&self, id: u32) -> Point<D> {
        self.nodes[id as usize].pos
    }

    /// Cost-to-come of a node.
    #[inline]
    pub fn cost(&self, id: u32) -> f64 {
        self.nodes[id as usize].cost
    }

    /// Adds a leaf under `parent`, its edge costing the Euclidean length,
    /// and returns its id.
    pub fn add(&mut self, pos: Point<D>, parent: u32) -> u32 {
        let edge = (pos - self.nodes[parent as usize].pos).norm();
        self.add_with_cost(pos, parent, edge)
    }

    /// Adds a leaf under `parent` whose edge costs `edge` (the objective's
    /// motion cost) and returns its id.
    pub fn add_with_cost(&mut self, pos: Point<D>, parent: u32, edge: f64) -> u32 {
        let id = self.nodes.len() as u32;
        let cost = self.nodes[parent as usize].cost + edge;
        self.nodes.push(Node {
            pos,
            parent,
            cost,
            children: Vec::new(),
            alive: true,
        });
        self.nodes[parent as usize].children.push(id);
        self.alive += 1;
        id
    }

    /// Moves `id` under `new_parent` and propagates the cost change to every
    /// descendant. The caller guarantees `new_parent` is not a descendant of
    /// `id` (true in RRT*: rewiring only happens when it lowers the cost, and
    /// costs strictly grow along a branch).
    pub fn reparent(&mut self, id: u32, new_parent: u32, stack: &mut Vec<u32>) {
        let edge = (self.nodes[id as usize].pos - self.nodes[new_parent as usize].pos).norm();
        self.reparent_with_cost(id, new_parent, edge, stack);
    }

    /// [`Tree::reparent`] with the new edge costing `edge`.
    pub fn reparent_with_cost(
        &mut self,
        id: u32,
        new_parent: u32,
        edge: f64,
        stack: &mut Vec<u32>,
    ) {
        let old_parent = self.nodes[id as usize].parent;
        if old_parent != NO_PARENT {
            let siblings = &mut self.nodes[old_parent as usize].children;
            if let Some(pos) = siblings.iter().position(|&c| c == id) {
                siblings.swap_remove(pos);
            }
        }
        self.nodes[new_parent as usize].children.push(id);
        self.nodes[id as usize].parent = new_parent;
        let new_cost = self.nodes[new_parent as usize].cost + edge;
        let delta = new_cost - self.nodes[id as usize].cost;
        self.nodes[id as usize].cost = new_cost;
        stack.clear();
        stack.extend_from_slice(&self.nodes[id as usize].children);
        while let Some(n) = stack.pop() {
            self.nodes[n as usize].cost += delta;
            stack.extend_from_slice(&self.nodes[n as usize].children);
        }
    }

    /// Positions from the root to `id`, inclusive.
    pub fn branch(&self, id: u32) -> Vec<Point<D>> {
        let mut out = Vec::new();
        let mut cur = id;
        while cur != NO_PARENT {
            out.push(self.nodes[cur as usize].pos);
            cur = self.nodes[cur as usize].parent;
        }
        out.reverse();
        out
    }

    /// Every alive edge as (parent position, child position).
    pub fn edges(&self) -> impl Iterator<Item = (Point<D>, Point<D>)> + '_ {
        self.nodes
            .iter()
            .filter(|n| n.alive && n.parent != NO_PARENT)
            .map(|n| (self.nodes[n.parent as usize].pos, n.pos))
    }

    /// A copy holding only the alive nodes, with fresh ids in breadth-first
    /// order (parents before children); costs are kept.
    pub fn compact(&self) -> Tree<D> {
        let mut out = Tree::new(self.nodes[0].pos);
        let mut queue = std::collections::VecDeque::from([(0u32, 0u32)]);
        while let Some((old, new)) = queue.pop_front() {
            for &c in &self.nodes[old as usize].children {
                let id = out.add_with_cost(self.nodes[c as usize].pos, new, 0.0);
                out.nodes[id as usize].cost = self.nodes[c as usize].cost;
                queue.push_back((c, id));
            }
        }
        out
    }

    /// Recomputes every alive node's cost-to-come from the root with
    /// `edge(parent, child)` (a tree grown or repaired under another
    /// objective, reused under this one).
    pub fn recompute_costs(&mut self, edge: impl Fn(&Point<D>, &Point<D>) -> f64) {
        let mut stack = vec![0u32];
        while let Some(n) = stack.pop() {
            let (pos, cost) = (self.nodes[n as usize].pos, self.nodes[n as usize].cost);
            for i in 0..self.nodes[n as usize].children.len() {
                let c = self.nodes[n as usize].children[i] as usize;
                self.nodes[c].cost = cost + edge(&pos, &self.nodes[c].pos);
                stack.push(c as u32);
            }
        }
    }

    /// Removes every node for which `prunable` holds *and* whose whole
    /// subtree is prunable (a node with a kept descendant is kept). Returns
    /// the removed ids. The root is never removed.
    pub fn prune(&mut self, prunable: impl Fn(&Node<D>) -> bool) -> Vec<u32> {
        // Rewiring breaks any id order, so walk the tree explicitly; children
        // are decided before their parents by iterating the pre-order backwards.
        let mut order = Vec::with_capacity(self.alive);
        let mut stack = vec![0u32];
        while let Some(n) = stack.pop() {
            order.push(n);
            stack.extend_from_slice(&self.nodes[n as usize].children);
        }
        let mut keep = vec![false; self.nodes.len()];
        for &n in order.iter().rev() {
            let node = &self.nodes[n as usize];
            keep[n as usize] =
                n == 0 || !prunable(node) || node.children.iter().any(|&c| keep[c as usize]);
        }
        let mut removed = Vec::new();
        for &n in &order {
            if !keep[n as usize] {
                removed.push(n);
            }
        }
        for &n in &removed {
            self.nodes[n as usize].alive = false;
            self.nodes[n as usize].children.clear();
        }
        for &n in &order {
            if keep[n as usize] {
                self.nodes[n as usize]
                    .children
                    .retain(|&c| keep[c as usize]);
            }
        }
        self.alive -= removed.len();
        removed
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(x: f64, y: f64) -> Point<2> {
        Point::<2>::new(x, y)
    }

    #[test]
    fn reparent_propagates_cost_to_all_descendants() {
        let mut t = Tree::new(p(0.0, 0.0));
        let a = t.add(p(0.0, 10.0), 0); // cost 10
        let b = t.add(p(10.0, 10.0), a); // 20
        let c = t.add(p(20.0, 10.0), b); // 30
        let d = t.add(p(10.0, 20.0), b); // 30
        let shortcut = t.add(p(10.0, 0.0), 0); // 10
        let mut stack = Vec::new();
        t.reparent(b, shortcut, &mut stack); // b: 20 → 20 (10 + 10)
        assert!((t.cost(b) - 20.0).abs() < 1e-12);
        let e = t.add(p(10.0, 5.0), shortcut); // 15
        t.reparent(b, e, &mut stack); // b: 15 + 5 = 20 → same; use closer one
        let f = t.add(p(10.0, 9.0), e); // 19
        t.reparent(b, f, &mut stack); // b: 19 + 1 = 20
        let g = t.add(p(1.0, 1.0), 0);
        let _ = g;
        // A real improvement: move b under a node at (9.5, 9.5) with low cost.
        let h = t.add(p(9.0, 9.0), 0); // cost 9√2 ≈ 12.73
        let before = t.cost(c);
        t.reparent(b, h, &mut stack);
        let nb = 9.0 * 2f64.sqrt() + 2f64.sqrt();
        assert!((t.cost(b) - nb).abs() < 1e-9);
        assert!((t.cost(c) - (nb + 10.0)).abs() < 1e-9);
        assert!((t.cost(d) - (nb + 10.0)).abs() < 1e-9);
        assert!(t.cost(c) < before);
        assert_eq!(
            t.branch(c),
            vec![p(0.0, 0.0), p(9.0, 9.0), p(10.0, 10.0), p(20.0, 10.0)]
        );
        assert!(!t.node(f).children.contains(&b));
        assert!(t.node(h).children.contains(&b));
    }

    #[test]
    fn prune_keeps_ancestors_of_kept_nodes() {
        let mut t = Tree::new(p(0.0, 0.0));
        let a = t.add(p(50.0, 0.0), 0);
        let b = t.add(p(1.0, 1.0), a);
        let c = t.add(p(60.0, 0.0), 0);
        let removed = t.prune(|n| n.pos.x > 40.0);
        assert_eq!(removed, vec![c]);
        assert!(t.node(a).alive && t.node(b).alive && !t.node(c).alive);
        assert_eq!(t.len(), 3);
        assert!(t.node(0).children.iter().all(|&x| x != c));
    }
}
