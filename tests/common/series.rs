//! Time series against published tables: two-column CSV tables as the reference data are kept in
//! `tests/data/` (comment lines starting with `#` and one header line skipped) and linear
//! interpolation inside a series. Included with `#[path = "common/series.rs"] mod series;` by the
//! tests that compare a run with them.

use std::path::Path;

/// The (first, second) column pairs of `tests/data/<dir>/<name>`.
pub fn read_pairs(dir: &str, name: &str) -> Vec<(f64, f64)> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data").join(dir).join(name);
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.chars().next().is_some_and(|c| c.is_alphabetic()) && !l.trim().is_empty())
        .map(|l| {
            let mut it = l.split(',').map(|v| v.trim().parse::<f64>().unwrap());
            (it.next().unwrap(), it.next().unwrap())
        })
        .collect()
}

/// `series` (sorted by its first column) linearly interpolated at `t`, which must lie inside it.
pub fn interp(series: &[(f64, f64)], t: f64) -> f64 {
    let (first, last) = (series[0].0, series[series.len() - 1].0);
    assert!(t >= first && t <= last, "t = {t} outside the series ({first} .. {last})");
    let i = series.partition_point(|p| p.0 < t).max(1);
    let ((t0, z0), (t1, z1)) = (series[i - 1], series[i]);
    z0 + (z1 - z0) * (t - t0) / (t1 - t0)
}
