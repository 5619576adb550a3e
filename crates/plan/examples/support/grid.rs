//! The placement searches' grids (shared by `placement_search` and
//! `inverted_placement_search`).

/// Grid values from `a` to `b` (inclusive) in steps of `d` (only `a` unless `d > 0`).
pub fn grid(a: f64, b: f64, d: f64) -> Vec<f64> {
    let n = if d > 0.0 {
        ((b - a) / d + 1e-9).floor().max(0.0) as usize
    } else {
        0
    };
    (0..=n).map(|i| a + d * i as f64).collect()
}
