//! The sampler's random draws: a mixture component.

use rand::Rng;

use crate::planning::PlannerRng;

/// A component index drawn by `softmax(logits)`; `None` when the logits
/// are not finite.
pub(super) fn pick_component(logits: &[f32], rng: &mut PlannerRng) -> Option<usize> {
    let max = logits.iter().copied().fold(f32::NEG_INFINITY, f32::max) as f64;
    let weights: Vec<f64> = logits.iter().map(|&l| (l as f64 - max).exp()).collect();
    let total: f64 = weights.iter().sum();
    if !(total.is_finite() && total > 0.0) {
        return None;
    }
    let mut r = rng.random::<f64>() * total;
    for (i, w) in weights.iter().enumerate() {
        if r < *w {
            return Some(i);
        }
        r -= w;
    }
    Some(weights.len() - 1)
}
