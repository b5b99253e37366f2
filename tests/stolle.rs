//! Smoke test of the Stolle et al. (2018) scene: its x–z section (`cases/stolle2018-2d.toml`) at a
//! very coarse dp (0.02 m, the coarsest the container allows), reservoir shortened to 3 m (its
//! reflection reaches the gate after 3 s), 1.6 s: the swing gate opens, the surge reaches the
//! container, which is carried downstream and stays in the flume. The 3D case is checked to
//! build. Results at useful resolutions: docs/stolle2018.md.

use debris_sph::case::Case;
use std::path::Path;

#[test]
fn the_3d_scene_and_its_lift_gate_variant_build() {
    for file in ["cases/stolle2018.toml", "cases/stolle2018-lift.toml"] {
        let mut case = Case::from_path(Path::new(file)).unwrap();
        // Coarse and short: building 0.9 M particles at the shipped dp is what `info` is for.
        case.set_key("fluid[0].min[0]", toml::Value::Float(-0.5), "the test").unwrap();
        case.set_key("wall[0].min[0]", toml::Value::Float(-0.5), "the test").unwrap();
        let built = case.build().unwrap();
        let names: Vec<&str> = built.objects.iter().map(|o| o.name.as_str()).collect();
        assert_eq!(names, ["reservoir", "flume", "gate", "gate_column_right", "gate_column_left", "structure", "container"]);
        assert!(built.simulation.body_dynamics().is_some());
    }
}

#[test]
fn the_container_is_carried_downstream_and_stays_in_the_flume() {
    let mut case = Case::from_path(Path::new("cases/stolle2018-2d.toml")).unwrap();
    case.set_dp(0.02, "the test").unwrap();
    case.set_t_end(1.6, "the test").unwrap();
    case.set_key("fluid[0].min[0]", toml::Value::Float(-3.0), "the test").unwrap();
    case.set_key("wall[0].min[0]", toml::Value::Float(-3.0), "the test").unwrap();
    let built = case.build().unwrap();
    let gauges = built.gauges.clone();
    let mut sim = built.simulation;
    let body = sim.objects().iter().position(|o| o.name == "container").unwrap();
    let gate = sim.objects().iter().position(|o| o.name == "gate").unwrap();
    let wg2 = gauges.iter().position(|g| g.name == "WG2").unwrap();
    let mut wg2_max: f64 = 0.0;
    let mut track = Vec::new();
    while sim.time() < 1.6 {
        sim.step().unwrap();
        if sim.stats().steps.is_multiple_of(50) {
            sim.refresh().unwrap();
            wg2_max = wg2_max.max(debris_sph::run::sample_gauges(&sim, &gauges)[wg2][1]);
        }
        let p = sim.poses()[body];
        track.push((sim.time(), [0, 1, 2].map(|a| p.centre[a] + p.offset[a])));
    }
    // The gate has swung open (90° at 0.3 s): its rotation matrix turned the plate horizontal.
    let g = sim.poses()[gate].rotation;
    assert!(g[2][2].abs() < 1e-6, "gate rotation {g:?}");
    let x0 = track[0].1[0];
    let (x_end, z_min, z_max) = track.iter().fold((0.0, f64::INFINITY, f64::NEG_INFINITY), |a, s| (s.1[0], a.1.min(s.1[2]), a.2.max(s.1[2])));
    println!("WG2 max depth {wg2_max:.3} m; container x {x0:.4} → {x_end:.4} m, z in [{z_min:.4}, {z_max:.4}] m; {} steps", sim.stats().steps);
    assert!(wg2_max > 0.05, "the surge did not reach WG2: {wg2_max} m");
    assert!(x_end > x0 + 0.1, "the container was not carried: {x0} → {x_end} m");
    assert!(x_end < 7.03 && z_min > 0.0 && z_max < 0.8, "the container left the flume: x {x_end}, z [{z_min}, {z_max}]");
}
