//! Draws down the cost-to-go [`Guide`] while the model's reply is on its
//! way.
//!
//! In concurrent mode a learned draw that finds no usable prediction (the
//! request is still within its lag, or a new one was just submitted) used
//! to be uniform: about `inference_lag` of them per model call, so on the
//! hard maps the model shaped only a few per cent of the samples. With a
//! guide at hand the draw instead walks a few model cells down the field
//! from the draw's node (the way to the goal around the obstacles the
//! model grid shows) and samples inside the cell reached, widened per
//! failed draw like a model draw. It is booked as a learned draw, so a
//! node whose guided draws keep failing becomes a dead end and the next
//! node by the guide is tried. It costs about a microsecond, no inference.

use std::sync::Arc;
use std::time::Instant;

use rand::Rng;

use super::LearnedSampler;
use crate::learned::guide::{cell_of, Guide};
use crate::planning::{PlannerRng, Point, SampleContext, Tree};

/// How far past the tree's node nearest the goal (by the field) the
/// partial field of the hand-over reaches, in model cells: four training
/// steps, so the nodes ranked next have values too when the first one
/// turns out a dead end.
const TOWARDS_TREE_MARGIN_CELLS: f64 = 16.0;

/// The map at the model's size and the normalised goal, for the field
/// the sampler computes at its first draw ([`LearnedSampler::with_guide_towards_tree`]).
#[derive(Debug)]
pub(super) struct GuideSource {
    pub(super) occupancy: Vec<f32>,
    pub(super) goal: Vec<f64>,
}

impl<const D: usize> LearnedSampler<D> {
    /// The cost-to-go field between the goal and `tree`
    /// ([`Guide::compute_towards`]): the search stops past the first cell
    /// round an alive node that it reaches. Its time counts in
    /// [`super::LearnedStats::guide_time`].
    pub(super) fn guide_towards_tree(&mut self, source: GuideSource, tree: &Tree<D>) {
        let t = Instant::now();
        let size = self.model.info().model_size.clone();
        let mut reached = vec![false; source.occupancy.len()];
        for id in 0..tree.id_count() as u32 {
            let node = tree.node(id);
            if !node.alive {
                continue;
            }
            let u = self.to_norm(&node.pos);
            let cell: [usize; D] = std::array::from_fn(|a| cell_of(u[a], size[a]));
            // The node's cell and its neighbours: the conservative
            // resampling can close the node's own cell, and the field
            // there is then read from the neighbours (`Guide::at`).
            mark_around(&mut reached, &size, &cell);
        }
        let guide = Guide::compute_towards(
            &source.occupancy,
            &size,
            &source.goal,
            &reached,
            TOWARDS_TREE_MARGIN_CELLS,
        );
        self.set_guide(Arc::new(guide));
        self.partial_guide = true;
        self.stats.guide_time += t.elapsed();
    }

    /// The draw while no prediction serves node `id` (at normalised `u`):
    /// down the guide when [`LearnedSampler::guided_draw`] can, otherwise
    /// uniform.
    pub(super) fn draw_while_waiting(
        &mut self,
        id: u32,
        u: [f64; D],
        ctx: &SampleContext<'_, D>,
        rng: &mut PlannerRng,
    ) -> Point<D> {
        if let Some(p) = self.guided_draw(id, u, ctx, rng) {
            return p;
        }
        self.stats.uniform_samples += 1;
        ctx.bounds.sample_uniform(rng)
    }

    /// A draw from node `id` (at normalised `u`) down the guide, or `None`
    /// without a guide, with guided draws off, or where the guide has no
    /// way on from `u`'s cell.
    fn guided_draw(
        &mut self,
        id: u32,
        u: [f64; D],
        ctx: &SampleContext<'_, D>,
        rng: &mut PlannerRng,
    ) -> Option<Point<D>> {
        if !self.config.guided_draws {
            return None;
        }
        let guide = self.guide.as_ref()?;
        let size = guide.size();
        let longest = *size.iter().max()? as f64;
        // One training step ahead: where the model's next node would be.
        let cells = (self.model.info().step * longest).round().max(1.0) as usize;
        let cell = guide.descend(&u, cells)?;
        let spread =
            self.model.info().step * self.config.min_spread_steps * f64::from(self.failures);
        let mut v = [0.0; D];
        for a in 0..D {
            let n = size[a] as f64;
            let inside = (cell[a] as f64 + rng.random::<f64>()) / n;
            v[a] = inside + spread * (2.0 * rng.random::<f64>() - 1.0);
        }
        let mut p = self.to_world(&v);
        for a in 0..D {
            p[a] = p[a].clamp(ctx.bounds.lo[a], ctx.bounds.hi[a]);
        }
        self.from = Some((id, u));
        self.pending = Some(ctx.tree.id_count());
        self.stats.guided_samples += 1;
        Some(p)
    }
}

/// Flags `cell` and its 3^D − 1 neighbours inside the grid of `size`.
fn mark_around<const D: usize>(flags: &mut [bool], size: &[usize], cell: &[usize; D]) {
    let neighbours = 3usize.pow(D as u32);
    'next: for k in 0..neighbours {
        let (mut rest, mut index, mut stride) = (k, 0usize, 1usize);
        for a in 0..D {
            let c = cell[a] as i64 + (rest % 3) as i64 - 1;
            rest /= 3;
            if c < 0 || c >= size[a] as i64 {
                continue 'next;
            }
            index += c as usize * stride;
            stride *= size[a];
        }
        flags[index] = true;
    }
}
