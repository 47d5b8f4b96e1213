//! Sample statistics for the reports, in one place: the benchmark tables
//! ([`super::report`]) and the sim's latency summaries
//! (`crate::sim::report`, `crate::sim::load`) take them from here.
//!
//! Two quantile rules remain, on purpose, each used where it has always
//! been: [`median`] is the sample median (an even-sized sample's is the mean
//! of its two middle values), the benchmark tables' "median" columns;
//! [`quantile`] is the nearest-rank quantile (always an observed value),
//! the sim's latency p50 / p99. Folding one into the other would change the
//! published figures.

/// The arithmetic mean; `None` for an empty sample.
pub fn mean(v: &[f64]) -> Option<f64> {
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}

/// The sample median of `v` (any order); `None` when empty.
pub fn median(v: &[f64]) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let n = s.len();
    Some(if n % 2 == 1 {
        s[n / 2]
    } else {
        0.5 * (s[n / 2 - 1] + s[n / 2])
    })
}

/// The `q`-quantile (0–1) of `sorted` (ascending) by nearest rank; `None`
/// when empty.
pub fn quantile(sorted: &[f64], q: f64) -> Option<f64> {
    if sorted.is_empty() {
        return None;
    }
    let rank = (q * sorted.len() as f64).ceil().max(1.0) as usize;
    Some(sorted[rank.min(sorted.len()) - 1])
}

/// The geometric mean of the positive, finite values of `v`; `None` when
/// there are none.
pub fn geo_mean(v: &[f64]) -> Option<f64> {
    let v: Vec<f64> = v
        .iter()
        .copied()
        .filter(|x| *x > 0.0 && x.is_finite())
        .collect();
    (!v.is_empty()).then(|| (v.iter().map(|x| x.ln()).sum::<f64>() / v.len() as f64).exp())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_median_averages_the_middle_pair_and_the_quantile_picks_a_value() {
        let v: Vec<f64> = (1..=100).map(f64::from).collect();
        assert_eq!(median(&v), Some(50.5));
        assert_eq!(quantile(&v, 0.5), Some(50.0));
        assert_eq!(quantile(&v, 0.99), Some(99.0));
        assert_eq!(median(&[3.0, 1.0, 2.0]), Some(2.0));
        assert_eq!(quantile(&[3.0], 0.99), Some(3.0));
        assert_eq!((median(&[]), quantile(&[], 0.5)), (None, None));
    }

    #[test]
    fn means() {
        assert_eq!(mean(&[1.0, 2.0, 6.0]), Some(3.0));
        assert_eq!(geo_mean(&[2.0, 8.0, 0.0, f64::NAN]), Some(4.0));
        assert_eq!((mean(&[]), geo_mean(&[-1.0])), (None, None));
    }
}
