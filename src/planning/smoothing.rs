//! Path post-processing by shortcutting, against the planner's own checker.
//!
//! Two passes: a greedy pass (from each waypoint jump to the farthest
//! waypoint in free line of sight), then random shortcuts between points
//! interpolated on two segments (as OMPL's `PathSimplifier::shortcutPath`),
//! seeded for determinism. Endpoints never move, and a shortcut is only
//! taken when it is valid and strictly shorter.

use rand::Rng;

use super::checker::MotionValidator;
use super::rrt_star::path_length;
use super::{PlannerRng, Point};

/// Shortens `path` with `rounds` random shortcut attempts after a greedy pass.
pub fn shortcut<const D: usize, V: MotionValidator<D>>(
    path: &[Point<D>],
    validator: &V,
    rng: &mut PlannerRng,
    rounds: usize,
) -> Vec<Point<D>> {
    if path.len() < 3 {
        return path.to_vec();
    }
    let mut out = greedy(path, validator);
    for _ in 0..rounds {
        if out.len() < 3 {
            break;
        }
        let segments = out.len() - 1;
        let i = rng.random_range(0..segments);
        let j = rng.random_range(0..segments);
        let (i, j) = if i <= j { (i, j) } else { (j, i) };
        if j < i + 1 {
            continue;
        }
        let ti: f64 = rng.random();
        let tj: f64 = rng.random();
        let a = out[i] + (out[i + 1] - out[i]) * ti;
        let b = out[j] + (out[j + 1] - out[j]) * tj;
        let old = (out[i + 1] - a).norm() + path_length(&out[i + 1..=j]) + (b - out[j]).norm();
        if (b - a).norm() + 1e-9 >= old || !validator.is_motion_valid(&a, &b) {
            continue;
        }
        let mut next = Vec::with_capacity(out.len());
        next.extend_from_slice(&out[..=i]);
        if (a - out[i]).norm() > 1e-12 {
            next.push(a);
        }
        if (b - out[j + 1]).norm() > 1e-12 {
            next.push(b);
        }
        next.extend_from_slice(&out[j + 1..]);
        out = next;
    }
    out
}

/// Greedy line-of-sight pass.
fn greedy<const D: usize, V: MotionValidator<D>>(
    path: &[Point<D>],
    validator: &V,
) -> Vec<Point<D>> {
    string_pull(path, |a, b| validator.is_motion_valid(a, b))
}

/// Greedy string pulling: from each waypoint jump to the farthest later one
/// that `visible` connects to it. Consecutive input waypoints must be
/// visible to each other; the first and last waypoints are kept.
pub fn string_pull<P: Copy>(pts: &[P], mut visible: impl FnMut(&P, &P) -> bool) -> Vec<P> {
    let Some(&first) = pts.first() else {
        return Vec::new();
    };
    let mut out = vec![first];
    let last = pts.len() - 1;
    let mut i = 0;
    while i < last {
        let mut j = last;
        while j > i + 1 && !visible(&pts[i], &pts[j]) {
            j -= 1;
        }
        out.push(pts[j]);
        i = j;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::map::Grid;
    use crate::planning::checker::GridChecker;
    use rand::SeedableRng;

    #[test]
    fn shortcut_straightens_on_an_empty_map_and_respects_walls() {
        let g = Grid::<2>::empty([20, 20], 1.0, [0.0, 0.0]).unwrap();
        let c = GridChecker::new(&g);
        let zig: Vec<Point<2>> = (0..10)
            .map(|i| Point::<2>::new(1.0 + 2.0 * i as f64, if i % 2 == 0 { 2.0 } else { 6.0 }))
            .collect();
        let mut rng = PlannerRng::seed_from_u64(1);
        let s = shortcut(&zig, &c, &mut rng, 100);
        assert_eq!(s.len(), 2);
        assert_eq!(s[0], zig[0]);
        assert_eq!(*s.last().unwrap(), *zig.last().unwrap());

        let mut g = Grid::<2>::empty([20, 20], 1.0, [0.0, 0.0]).unwrap();
        for y in 0..15 {
            g.set_blocked([10, y], true);
        }
        let c = GridChecker::new(&g);
        let detour = vec![
            Point::<2>::new(2.0, 2.0),
            Point::<2>::new(5.0, 17.0),
            Point::<2>::new(15.0, 17.0),
            Point::<2>::new(18.0, 2.0),
        ];
        let s = shortcut(&detour, &c, &mut rng, 200);
        assert!(path_length(&s) < path_length(&detour));
        assert!(s.windows(2).all(|w| c.is_motion_valid(&w[0], &w[1])));
    }
}
