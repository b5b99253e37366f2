//! SPHERIC Test 10 (`cases/sloshing-spheric10.toml`, coarser and shorter): the tank rolls with
//! the measured motion; no fluid particle may cross a wall — its centre may not pass the first
//! layer of wall particles, dp/2 behind the wall surface — and the first impact on sensor 1 is
//! compared with the experiment's (3683 Pa at t = 2.375 s).

use debris_sph::case::Case;
use debris_sph::run::sample_gauges;
use sph_core::ParticleKind;
use std::path::Path;

#[test]
fn sloshing_tank_keeps_its_water_and_hits_sensor_1_on_time() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("cases/sloshing-spheric10.toml");
    let mut case = Case::from_path(&path).unwrap();
    case.set_dp(0.006, "test").unwrap();
    case.set_t_end(2.55, "test").unwrap();
    let built = case.build().unwrap();
    let gauges = built.gauges.clone();
    let sensor = gauges.iter().position(|g| g.name == "sensor1").unwrap();
    let mut sim = built.simulation;
    let tank = sim.objects().iter().position(|o| o.name == "tank").unwrap();
    let (mut worst_outside, mut checks) = (f64::MIN, 0);
    let (mut peak, mut t_peak) = (0.0f64, 0.0);
    while sim.time() < 2.55 {
        sim.step().unwrap();
        if !sim.stats().steps.is_multiple_of(5) {
            continue;
        }
        // Every fluid particle inside the tank, in the tank's own frame.
        let pose = sim.poses()[tank];
        let p = sim.particles();
        for i in (0..p.len()).filter(|&i| p.kind[i] == ParticleKind::Fluid) {
            let x = p.pos.get(i);
            let d = [x[0] - pose.centre[0], x[1] - pose.centre[1], x[2] - pose.centre[2]];
            let r = pose.rotation;
            // Rᵀ d: back to the rest frame.
            let local = [0, 1, 2].map(|k| r[0][k] * d[0] + r[1][k] * d[1] + r[2][k] * d[2]);
            let outside = [local[0].abs() - 0.45, -local[2], local[2] - 0.508].into_iter().fold(f64::MIN, f64::max);
            worst_outside = worst_outside.max(outside);
        }
        checks += 1;
        if sim.time() > 2.2 {
            sim.refresh().unwrap();
            let v = sample_gauges(&sim, &gauges)[sensor][0];
            if v.is_finite() && v > peak {
                (peak, t_peak) = (v, sim.time());
            }
        }
    }
    let dp = 0.006;
    println!("sloshing, dp = 6 mm: {checks} checks, deepest fluid particle {:.3} dp past a wall surface (negative: inside)", worst_outside / dp);
    println!("first impact on sensor 1: {peak:.0} Pa at t = {t_peak:.3} s (experiment: 3683 Pa at 2.375 s)");
    assert!(worst_outside < 0.5 * dp, "a fluid particle went {:.3} dp into a wall", worst_outside / dp);
    assert_eq!(sim.stats().removed_total(), 0);
    assert!((t_peak - 2.375).abs() < 0.05, "first impact at {t_peak} s");
    assert!(peak > 0.5 * 3683.0 && peak < 2.0 * 3683.0, "first impact {peak} Pa");
}
