//! Time axes: the one definition of a strictly increasing one, which every reader (CSV, JSON,
//! trajectories) and every grid checks.

/// The first index k whose time is not after the one before it (t_k ≤ t_{k−1}, or NaN), if
/// any: the one definition of a strictly increasing time axis that every reader checks.
pub fn first_not_increasing(t: &[f64]) -> Option<usize> {
    (1..t.len()).find(|&k| t[k].partial_cmp(&t[k - 1]) != Some(std::cmp::Ordering::Greater))
}
