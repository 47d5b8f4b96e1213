//! The order in which a benchmark runs its planners on a scene.
//!
//! The first run on a scene pays for cold caches (the grid, the
//! allocator) and each run leaves warm state to the next, so the order is
//! a permutation that changes with the seed: over `n!` consecutive seeds
//! each planner runs first, and right after each other planner, equally
//! often. (A rotation, used before, kept each planner right after the
//! same other one, which moved set-up-heavy first-solution ratios by up to
//! about 20 %; docs/benchmarks.md, "The model against its own guide".)

/// The order `n` planners run in on the scene of `seed`: permutation
/// number `seed mod n!` (lexicographic), so over `n!` consecutive seeds each
/// planner runs first, and right after each other planner, equally often.
pub(crate) fn planner_order(n: usize, seed: u64) -> Vec<usize> {
    let mut left: Vec<usize> = (0..n).collect();
    let factorial = |k: usize| (1..=k as u64).fold(1u64, u64::saturating_mul);
    let mut index = seed % factorial(n).max(1);
    let mut order = Vec::with_capacity(n);
    for k in (0..n).rev() {
        let f = factorial(k);
        let pick = (index / f) as usize;
        index %= f;
        order.push(left.remove(pick.min(left.len() - 1)));
    }
    order
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn planner_orders_are_permutations_balanced_over_n_factorial_seeds() {
        assert_eq!(planner_order(0, 5), Vec::<usize>::new());
        assert_eq!(planner_order(1, 5), vec![0]);
        let orders: Vec<Vec<usize>> = (0..6).map(|s| planner_order(3, s)).collect();
        let mut distinct = orders.clone();
        distinct.sort();
        distinct.dedup();
        assert_eq!(distinct.len(), 6, "every order once: {orders:?}");
        let mut first = [0; 3];
        let mut after = [[0; 3]; 3];
        for o in &orders {
            first[o[0]] += 1;
            for w in o.windows(2) {
                after[w[0]][w[1]] += 1;
            }
        }
        assert_eq!(first, [2, 2, 2]);
        for (a, row) in after.iter().enumerate() {
            for (b, &count) in row.iter().enumerate() {
                assert_eq!(count, if a == b { 0 } else { 2 }, "{a} then {b}");
            }
        }
        assert_eq!(planner_order(3, 6), planner_order(3, 0));
    }
}
