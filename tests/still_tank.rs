//! Still water with DBC walls: after settling, the pressure at the bottom is hydrostatic within 5 %,
//! under the artificial viscosity (the default) and under laminar + SPS.

use debris_sph::case::Case;
use debris_sph::run::sample_gauges;

const CASE: &str = r#"name = "still-tank-test"
dimensions = 2
dp = 0.0125

[time]
t_end = 1.0
gauge_interval = 0.01

[[fluid]]
name = "water"
min = [0.0, 0.0, 0.0]
max = [0.5, 0.0, 0.25]

[[wall]]
name = "tank"
min = [0.0, 0.0, 0.0]
max = [0.5, 0.0, 0.35]
faces = ["bottom", "left", "right"]
layers = 3

[[gauges.point]]
name = "p_bottom"
position = [0.25, 0.0, 0.025]

[[gauges.depth]]
name = "h"
x = 0.25
bottom = 0.0

[[gauges.force]]
name = "F_tank"
object = "tank"
"#;

#[test]
fn dbc_still_tank_bottom_pressure_is_hydrostatic() {
    settle(CASE, "artificial viscosity");
}

#[test]
fn dbc_still_tank_under_laminar_sps_viscosity_is_hydrostatic() {
    let text = format!("{CASE}\n[formulation]\nviscosity = \"laminar_sps\"\nnu = 1.0e-6\n");
    settle(&text, "laminar + SPS");
}

fn settle(text: &str, label: &str) {
    let case = Case::from_text(text, "still-tank-test").unwrap();
    let built = case.build().unwrap();
    let gauges = built.gauges.clone();
    let mut sim = built.simulation;
    let (rho0, g, h, width, z_probe) = (1000.0, 9.81, 0.25, 0.5, 0.025);
    let mut samples = Vec::new();
    while sim.time() < 1.0 {
        sim.step().unwrap();
        if sim.time() > 0.5 && sim.stats().steps.is_multiple_of(20) {
            sim.refresh().unwrap();
            samples.push(sample_gauges(&sim, &gauges));
        }
    }
    assert!(samples.len() > 50);
    let at = |name: &str| gauges.iter().position(|g| g.name == name).unwrap();
    let (ip, ih, iff) = (at("p_bottom"), at("h"), at("F_tank"));
    let mut worst_probe: f64 = 0.0;
    let mut worst_floor: f64 = 0.0;
    for s in &samples {
        let probe = s[ip][0];
        worst_probe = worst_probe.max((probe / (rho0 * g * (h - z_probe)) - 1.0).abs());
        // The vertical force of the water on the tank per metre of width is the mean bottom
        // pressure (the side walls carry no vertical load at rest).
        let floor = -s[iff][2] / width;
        worst_floor = worst_floor.max((floor / (rho0 * g * h) - 1.0).abs());
        let depth = s[ih][1];
        assert!((depth - h).abs() < 0.5 * 0.0125, "free surface at {depth} m, H = {h} m");
    }
    println!(
        "{label}: settled still tank (t in 0.5..1 s): worst probe error {:.2} %, worst mean-floor-pressure error {:.2} %",
        100.0 * worst_probe,
        100.0 * worst_floor
    );
    assert!(worst_probe < 0.05, "probe pressure off by {:.2} %", 100.0 * worst_probe);
    assert!(worst_floor < 0.05, "floor pressure off by {:.2} %", 100.0 * worst_floor);
    assert_eq!(sim.stats().removed_total(), 0);
    // Still means still.
    let vmax = sim.particles().vel.x.iter().zip(&sim.particles().vel.z).map(|(x, z)| (x * x + z * z).sqrt()).fold(0.0f32, f32::max);
    assert!(vmax < 0.05, "max |v| = {vmax} m/s in a still tank");
}
