//! `cases/dambreak-cube.toml` (DualSPHysics-Chrono example 07_DamBreakCubes) at a coarse dp,
//! short: the cube waits for the flow, is pushed downstream along the bed, and its x(t) is
//! compared with the experimental points (cases/data/canelas_cube1_x_exp.csv). The fine run
//! and its figures are in docs/coupling.md.

use debris_sph::case::Case;
use std::path::Path;

/// (t_shifted [s], x [m], |x_err| [m]) of the experiment.
fn experiment() -> Vec<(f64, f64, f64)> {
    let text = std::fs::read_to_string("cases/data/canelas_cube1_x_exp.csv").unwrap();
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("t_exp"))
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.trim().parse().unwrap()).collect();
            (v[1], v[2], v[3].abs())
        })
        .collect()
}

#[test]
fn the_cube_waits_for_the_flow_then_is_pushed_along_the_bed() {
    let mut case = Case::from_path(Path::new("cases/dambreak-cube.toml")).unwrap();
    case.set_dp(0.04, "the test").unwrap();
    case.set_t_end(1.05, "the test").unwrap();
    let built = case.build().unwrap();
    let mut sim = built.simulation;
    let cube = sim.objects().iter().position(|o| o.name == "cube").unwrap();
    let mut trace = Vec::new();
    while sim.time() < 1.05 {
        sim.step().unwrap();
        let p = sim.poses()[cube];
        trace.push((sim.time(), [0, 1, 2].map(|a| p.centre[a] + p.offset[a])));
    }
    let at = |t: f64| trace.iter().find(|s| s.0 >= t).unwrap().1;
    let exp = experiment();
    let mut inside = 0;
    let mut compared = 0;
    for &(t, x, err) in exp.iter().filter(|e| e.0 >= 0.0 && e.0 <= 1.05) {
        let xs = at(t)[0];
        compared += 1;
        inside += ((xs - x).abs() <= err) as usize;
        println!("t = {t:.3} s: x = {xs:.4} m, experiment {x:.4} ± {err:.4} m");
    }
    println!("{inside} of {compared} points inside the error bars at dp = 0.04 m");
    let z_range = trace.iter().map(|s| s.1[2]).fold((f64::INFINITY, f64::NEG_INFINITY), |a, z| (a.0.min(z), a.1.max(z)));
    // At rest on the bed until the surge arrives (about 0.35 s).
    assert!((at(0.25)[0] - 1.775).abs() < 2e-3, "the cube moved before the flow came: x(0.25 s) = {}", at(0.25)[0]);
    // Pushed downstream, and still on the bed (centre 0.075 m up) — sliding, not flying.
    let x_end = trace.last().unwrap().1[0];
    assert!(x_end > 1.85, "the cube was not carried: x(1.05 s) = {x_end}");
    assert!(z_range.0 > 0.06 && z_range.1 < 0.2, "the cube's centre went from z = {} to {} m", z_range.0, z_range.1);
    assert!(compared >= 4);
}
