//! The speed–accuracy study on a tiny case: three spacings, the finest as the reference; the
//! error falls as dp is refined, the cost rises, the table is written.

use debris_sph::case::Case;
use debris_sph::convergence::convergence;
use std::path::Path;

#[test]
fn a_convergence_study_errors_fall_and_costs_rise_with_resolution() {
    let case = Case::from_path(Path::new("tests/data/tiny-2d.toml")).unwrap();
    let mut seen = Vec::new();
    let c = convergence(&case, &[0.01, 0.02, 0.005], Some("h_back"), &mut |dp| seen.push(dp)).unwrap();
    assert_eq!(seen, [0.02, 0.01, 0.005], "coarsest first");
    let r = &c.rows;
    assert_eq!(r.len(), 3);
    assert_eq!(r[2].error, 0.0);
    assert!(r[0].error > r[1].error && r[1].error > 0.0, "errors {:?}", r.iter().map(|x| x.error).collect::<Vec<_>>());
    assert!(r[0].particle_steps < r[1].particle_steps && r[1].particle_steps < r[2].particle_steps);
    assert!(c.observed_order > 0.0 && c.observed_order.is_finite());
    let md = c.markdown();
    assert!(md.contains("| 0.005 |") && md.contains("observed order"));
    assert_eq!(c.csv().lines().count(), 4);
    assert!(convergence(&case, &[0.01], None, &mut |_| {}).is_err());
    assert!(convergence(&case, &[0.02, 0.01], Some("nope"), &mut |_| {}).unwrap_err().to_string().contains("no gauge named 'nope'"));
}
