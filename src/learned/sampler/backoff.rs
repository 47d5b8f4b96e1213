//! Backing off when the model does not help (the module docs of
//! [`super`]): progress checks, pauses that double.

use super::{LearnedSampler, LearnedSamplerConfig};
use crate::planning::SampleContext;

/// Learned draws between progress checks when no model call comes (see
/// [`LearnedSamplerConfig::max_unproductive_calls`]).
pub(super) const PROGRESS_WINDOW: u32 = 64;

pub(super) fn config_pause(c: &LearnedSamplerConfig) -> u32 {
    c.stall_pause.max(1)
}

impl<const D: usize> LearnedSampler<D> {
    /// Books a model call about to be made: whether the previous one was
    /// productive, and whether the model must pause now (true: draw
    /// uniform instead of calling it).
    pub(super) fn stalled(&mut self, ctx: &SampleContext<'_, D>) -> bool {
        self.draws_since_check = 0;
        if self.config.max_unproductive_calls == 0 {
            return false;
        }
        let nearest = self.nearest_to_goal(ctx.tree, &ctx.goal);
        let d = self.goal_distance(&ctx.tree.node(nearest).pos, &ctx.goal);
        if let Some(mark) = self.progress_mark {
            if mark - d >= 0.5 * self.model.info().step {
                self.unproductive = 0;
            } else {
                self.unproductive += 1;
            }
        }
        self.progress_mark = Some(d);
        if self.unproductive < self.config.max_unproductive_calls {
            return false;
        }
        self.unproductive = 0;
        self.progress_mark = None;
        self.pause_left = self.next_pause;
        self.next_pause = self.next_pause.saturating_mul(2);
        self.head = None;
        self.stats.stalls += 1;
        true
    }
}
