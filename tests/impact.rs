//! The impact force does not grow as 1/dt: `cases/impact-2d.toml` (a dam break pushes a box
//! into a fixed block) at two time steps. The contact is resolved by its own substeps (a
//! Hertzian law, docs/coupling.md), so the peak force is the contact's, not a rigid impulse
//! divided by the SPH step; a 1/dt force would double when the CFL number is halved.

use debris_sph::case::Case;
use debris_sph::run::body_summaries;
use std::path::Path;

fn impact(cfl: f64) -> (f64, f64, f64) {
    let mut case = Case::from_path(Path::new("cases/impact-2d.toml")).unwrap();
    case.set_dp(0.01, "the test").unwrap();
    case.file.constants.cfl = cfl;
    let built = case.build().unwrap();
    let mut sim = built.simulation;
    while sim.time() < built.t_end {
        sim.step().unwrap();
    }
    let b = &body_summaries(&sim)[0];
    let block = b.contact_peaks.iter().find(|(n, _, _)| n == "block").expect("the box hit the block");
    (b.impact_force_x, b.impact_time, block.1)
}

#[test]
fn the_impact_force_converges_as_the_time_step_is_halved() {
    let (f1, t1, c1) = impact(0.2);
    let (f2, t2, c2) = impact(0.1);
    println!("CFL 0.2: impact {f1:.1} N at {t1:.4} s, block contact peak {c1:.1} N");
    println!("CFL 0.1: impact {f2:.1} N at {t2:.4} s, block contact peak {c2:.1} N");
    // The box reaches the block in both, at the same time within 5 ms.
    assert!((t1 - t2).abs() < 5e-3, "impact times {t1} and {t2}");
    // The impact is the contact force on the block (m·a_x is dominated by it).
    assert!((f1 - c1).abs() < 0.1 * c1, "m·a_x {f1} vs contact {c1}");
    // Not 1/dt: halving dt changes the peak by far less than the factor 2 of an impulse/dt.
    let change = (f2 - f1).abs() / f1;
    assert!(change < 0.15, "halving dt changed the impact force by {:.1} %", 100.0 * change);
}
