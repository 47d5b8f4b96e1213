//! Path post-processing by shortcutting, against the planner's own checker.
//!
//! Two passes: a greedy pass (from each waypoint jump to the farthest
//! waypoint in free line of sight), then random shortcuts between points
//! interpolated on two segments (as OMPL's `PathSimplifier::shortcutPath`),
//! seeded for determinism. Endpoints never move, and a shortcut is only
//! taken when it is valid and strictly cheaper under the objective (with
//! cell costs, a straight line of sight may cost more than the detour).

use rand::Rng;

use super::checker::MotionValidator;
use super::objective::Objective;
use super::{PlannerRng, Point};

/// Lowers the cost of `path` under `objective` with `rounds` random
/// shortcut attempts after a greedy pass.
pub fn shortcut<const D: usize, V: MotionValidator<D>, O: Objective<D>>(
    path: &[Point<D>],
    validator: &V,
    objective: &O,
    rng: &mut PlannerRng,
    rounds: usize,
) -> Vec<Point<D>> {
    if path.len() < 3 {
        return path.to_vec();
    }
    let mut out = greedy(path, validator, objective);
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
        let old = objective.motion_cost(&a, &out[i + 1])
            + objective.path_cost(&out[i + 1..=j])
            + objective.motion_cost(&out[j], &b);
        if objective.motion_cost(&a, &b) + 1e-9 >= old || !validator.is_motion_valid(&a, &b) {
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

/// Greedy line-of-sight pass: from each waypoint to the farthest one in
/// free line of sight, when the straight motion costs no more than the
/// path it replaces (always true for the length).
fn greedy<const D: usize, V: MotionValidator<D>, O: Objective<D>>(
    path: &[Point<D>],
    validator: &V,
    objective: &O,
) -> Vec<Point<D>> {
    if objective.is_length() {
        return string_pull(path, |a, b| validator.is_motion_valid(a, b));
    }
    // Cost along the input from its start, to price the replaced stretch.
    let mut along = vec![0.0; path.len()];
    for k in 1..path.len() {
        along[k] = along[k - 1] + objective.motion_cost(&path[k - 1], &path[k]);
    }
    let indices: Vec<usize> = (0..path.len()).collect();
    string_pull(&indices, |&i, &j| {
        let (a, b) = (&path[i], &path[j]);
        objective.motion_cost(a, b) <= along[j] - along[i] + 1e-9 && validator.is_motion_valid(a, b)
    })
    .into_iter()
    .map(|i| path[i])
    .collect()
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
    use crate::planning::{path_length, CostWeightedLength, PathLength};
    use rand::SeedableRng;

    #[test]
    fn shortcut_straightens_on_an_empty_map_and_respects_walls() {
        let g = Grid::<2>::empty([20, 20], 1.0, [0.0, 0.0]).unwrap();
        let c = GridChecker::new(&g);
        let zig: Vec<Point<2>> = (0..10)
            .map(|i| Point::<2>::new(1.0 + 2.0 * i as f64, if i % 2 == 0 { 2.0 } else { 6.0 }))
            .collect();
        let mut rng = PlannerRng::seed_from_u64(1);
        let s = shortcut(&zig, &c, &PathLength, &mut rng, 100);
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
        let s = shortcut(&detour, &c, &PathLength, &mut rng, 200);
        assert!(path_length(&s) < path_length(&detour));
        assert!(s.windows(2).all(|w| c.is_motion_valid(&w[0], &w[1])));
    }

    #[test]
    fn shortcuts_never_raise_the_objective() {
        // A costly band (x 8–12) with a free way around it at the top.
        let g = Grid::<2>::empty([20, 20], 1.0, [0.0, 0.0]).unwrap();
        let costs = (0..400)
            .map(|i| {
                if (8..12).contains(&(i % 20)) && i / 20 < 16 {
                    252
                } else {
                    0
                }
            })
            .collect();
        let g = g.with_costs(costs).unwrap();
        let c = GridChecker::new(&g);
        let around = vec![
            Point::<2>::new(2.0, 2.0),
            Point::<2>::new(6.0, 17.0),
            Point::<2>::new(14.0, 17.0),
            Point::<2>::new(18.0, 2.0),
        ];
        let heavy = CostWeightedLength::new(&g, 10.0);
        let before = heavy.path_cost(&around);
        let mut rng = PlannerRng::seed_from_u64(3);
        let s = shortcut(&around, &c, &heavy, &mut rng, 200);
        assert!(heavy.path_cost(&s) <= before + 1e-9);
        assert!(s.len() > 2, "the line of sight through the band costs more");
        // Without the costs the straight line wins.
        let s = shortcut(
            &around,
            &c,
            &CostWeightedLength::new(&g, 0.0),
            &mut rng,
            200,
        );
        assert_eq!(s.len(), 2);
    }
}
