//! Which node the learned draws extend: the tree's nodes ranked by their
//! distance to the goal — along the cost-to-go [`Guide`] for a guided
//! model, in a straight line otherwise (see the docs of [`super`]).

use std::cmp::Reverse;
use std::sync::Arc;

use super::{LearnedSampler, OrdF64};
use crate::learned::guide::Guide;
use crate::map::distance;
use crate::planning::{Point, Tree};

impl<const D: usize> LearnedSampler<D> {
    /// Switches the node ranking to `guide`: the candidates and the
    /// progress mark, measured the old way, start over (dead ends stay).
    pub(super) fn set_guide(&mut self, guide: Arc<Guide>) {
        self.guide = Some(guide);
        self.scanned = 0;
        self.candidates.clear();
        self.progress_mark = None;
    }

    /// How far `p` is from the goal, normalised units: the guide's cost to
    /// go (ties broken by straight-line distance) when there is one, the
    /// straight-line distance otherwise.
    pub(super) fn goal_distance(&self, p: &Point<D>, goal: &Point<D>) -> f64 {
        let (u, g) = (self.to_norm(p), self.to_norm(goal));
        let straight = distance(u, g);
        match &self.guide {
            Some(guide) => f64::from(guide.at(&u)) + 1e-3 * straight,
            None => straight,
        }
    }

    /// The alive node nearest the goal that is not a dead end (incremental
    /// over new node ids; the root is never a dead end).
    pub(super) fn nearest_to_goal(&mut self, tree: &Tree<D>, goal: &Point<D>) -> u32 {
        let ids = tree.id_count();
        if self.goal_seen != Some(*goal) || ids < self.scanned {
            self.head = None;
            self.scanned = 0;
            self.candidates.clear();
            self.dead_ends.clear();
            self.goal_seen = Some(*goal);
        }
        for id in self.scanned..ids {
            let d = self.goal_distance(&tree.node(id as u32).pos, goal);
            self.candidates.push(Reverse((OrdF64(d), id as u32)));
        }
        self.scanned = ids;
        while let Some(&Reverse((_, id))) = self.candidates.peek() {
            if id != 0 && (!tree.node(id).alive || self.dead_ends.contains(&id)) {
                self.candidates.pop();
                continue;
            }
            return id;
        }
        0
    }
}
