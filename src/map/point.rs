//! World points outside the planning core.
//!
//! Maps, scenes, training data and the simulator name a world point as a
//! plain `[f64; D]` (what the grid's coordinate methods take); the planning
//! core works on `planning::Point<D>` (a nalgebra vector) and converts at
//! its edge with `Point::from` and `.into()`. The few helpers both need are
//! here, once.

/// The Euclidean distance between two world points.
pub fn distance<const D: usize>(a: [f64; D], b: [f64; D]) -> f64 {
    (0..D).map(|i| (a[i] - b[i]).powi(2)).sum::<f64>().sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distance_is_euclidean_in_2d_and_3d() {
        assert_eq!(distance([0.0, 0.0], [3.0, 4.0]), 5.0);
        assert_eq!(distance([1.0, 2.0, 2.0], [1.0, 2.0, 2.0]), 0.0);
        assert!((distance([0.0; 3], [1.0, 1.0, 1.0]) - 3f64.sqrt()).abs() < 1e-15);
    }
}
