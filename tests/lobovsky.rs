//! The Lobovsky et al. (2014) dam break (`cases/lobovsky-2d.toml`, mDBC, coarsened to dp = H/40
//! for the test suite): sensor 2 (z = 15 mm on the downstream wall) against the statistics of the
//! 100 repeats — the arrival of the surge, and the pressure after the impact inside the
//! 2.5–97.5 % band. The impact peak is printed beside the band (see docs/validation-mdbc.md: it
//! converges towards the band with resolution but stays above it at the resolutions run here).

use debris_sph::case::Case;
use debris_sph::run::sample_gauges;
use std::path::Path;

fn percentiles() -> Vec<[f64; 4]> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/lobovsky2014/lobovsky2014_H300_sensor2_z15mm_percentiles.csv");
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#') && l.starts_with(|c: char| c.is_ascii_digit() || c == '-'))
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.trim().parse().unwrap()).collect();
            [v[0], v[1], v[2], v[3]]
        })
        .collect()
}

#[test]
fn lobovsky_sensor_2_arrival_and_pressure_after_impact() {
    let (h, g): (f64, f64) = (0.3, 9.81);
    let t_ref = (h / g).sqrt();
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("cases/lobovsky-2d.toml");
    let mut case = Case::from_path(&path).unwrap();
    case.set_dp(h / 40.0, "test").unwrap();
    case.set_t_end(4.2 * t_ref, "test").unwrap();
    let built = case.build().unwrap();
    let gauges = built.gauges.clone();
    let s2 = gauges.iter().position(|g| g.name == "sensor2").unwrap();
    let mut sim = built.simulation;
    let mut series: Vec<(f64, f64)> = Vec::new();
    let mut next = 0.0;
    while sim.time() < 4.2 * t_ref {
        sim.step().unwrap();
        if sim.time() >= next {
            sim.refresh().unwrap();
            let p = sample_gauges(&sim, &gauges)[s2][0];
            series.push((sim.time() / t_ref, if p.is_finite() { p / (1000.0 * g * h) } else { 0.0 }));
            next += 0.0002;
        }
    }
    assert_eq!(sim.stats().removed_total(), 0);
    let exp = percentiles();
    let arrival = |s: &[(f64, f64)]| s.iter().find(|x| x.1 > 0.5).map(|x| x.0).unwrap();
    let exp_arrival = exp.iter().find(|r| r[2] > 0.5).unwrap()[0];
    let sim_arrival = arrival(&series);
    let peak = series.iter().map(|x| x.1).fold(0.0, f64::max);
    println!("Lobovsky sensor 2 at dp = H/40: surge arrives at t/T = {sim_arrival:.3} (experiment median {exp_arrival:.3}); raw peak {peak:.2} ρgH (experiment: median 1.87, band 1.77–2.03)");
    assert!((sim_arrival - exp_arrival).abs() < 0.1, "arrival at t/T = {sim_arrival}");
    for (a, b) in [(2.8, 3.5), (3.5, 4.2)] {
        let mean = |v: Vec<f64>| v.iter().sum::<f64>() / v.len() as f64;
        let sim_mean = mean(series.iter().filter(|x| x.0 >= a && x.0 < b).map(|x| x.1).collect());
        let rows: Vec<&[f64; 4]> = exp.iter().filter(|r| r[0] >= a && r[0] < b).collect();
        let band = |k: usize| mean(rows.iter().map(|r| r[k]).collect());
        println!("  t/T in [{a}, {b}]: mean {sim_mean:.3} ρgH; experiment median {:.3}, band [{:.3}, {:.3}]", band(2), band(1), band(3));
        assert!(sim_mean >= band(1) && sim_mean <= band(3), "mean pressure {sim_mean} outside the band");
    }
}
