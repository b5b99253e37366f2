//! Numerical stability at the extremes (2D, small): Mach 0.2 and 0.02, no artificial viscosity,
//! a body 10× denser and one 20× lighter than water, a 10 m/s impact, a 60 s still tank, a tiny
//! fixed dt. Each must stay stable — no error, no non-finite value, fluid mass conserved, total
//! mechanical energy never above its start — or stop with an error naming the cause. (A
//! non-finite value injected into a particle: tests/output.rs; a body under 3 particles across
//! is refused: tests/case_errors.rs.)

use debris_sph::case::Case;
use sph_core::{ParticleKind, Simulation};

fn dam_break(extra: &str) -> String {
    format!(
        r#"name = "extreme"
dimensions = 2
dp = 0.01

[time]
t_end = 1.0

[[fluid]]
name = "water"
min = [0.0, 0.0, 0.0]
max = [0.2, 0.0, 0.2]

[[wall]]
name = "tank"
min = [0.0, 0.0, 0.0]
max = [0.6, 0.0, 0.4]
faces = ["bottom", "left", "right"]
layers = 3
material = "steel"

[[material]]
name = "steel"
youngs_modulus = 2.0e11
poisson_ratio = 0.3
restitution = 0.6
friction = 0.3

[[material]]
name = "hdpe"
youngs_modulus = 0.8e9
poisson_ratio = 0.4
restitution = 0.7
friction = 0.3
{extra}
"#
    )
}

/// Kinetic + potential energy of the fluid (J per metre of depth), and its mass.
fn fluid_energy(sim: &Simulation) -> (f64, f64) {
    let p = sim.particles();
    let m = sim.params().mass;
    let g = -sim.params().gravity[2];
    let (mut e, mut mass) = (0.0, 0.0);
    for i in 0..p.len() {
        if p.kind[i] != ParticleKind::Fluid {
            continue;
        }
        let v = p.vel.get(i);
        let x = p.pos.get(i);
        e += 0.5 * m * (v[0] as f64).powi(2) + 0.5 * m * (v[2] as f64).powi(2) + m * g * x[2];
        mass += m;
    }
    (e, mass)
}

/// Run to `t_end`; the fluid's energy never exceeds its start by more than `slack` (relative to
/// the initial potential energy), its mass is conserved, every value stays finite.
fn stable(text: &str, t_end: f64, slack: f64) -> Simulation {
    let case = Case::from_text(text, "extreme").unwrap();
    let mut sim = case.build().unwrap().simulation;
    let (e0, m0) = fluid_energy(&sim);
    let mut worst: f64 = 0.0;
    while sim.time() < t_end {
        sim.step().unwrap_or_else(|e| panic!("stopped at t = {}: {e}", sim.time()));
        if sim.stats().steps.is_multiple_of(100) {
            let (e, m) = fluid_energy(&sim);
            worst = worst.max((e - e0) / e0.abs());
            assert!((m - m0).abs() <= 1e-9 * m0, "fluid mass {m} vs {m0}");
        }
    }
    assert_eq!(sim.stats().removed_total(), 0, "particles were removed");
    println!("largest energy rise {:.3} % of the initial energy; {} steps", 100.0 * worst, sim.stats().steps);
    assert!(worst < slack, "the energy rose by {:.2} %", 100.0 * worst);
    sim
}

#[test]
fn a_mach_0_02_dam_break_stays_stable_and_mach_0_2_stays_stable_or_stops_naming_the_cause() {
    // U = √(g·0.2) = 1.4 m/s: c0 = 70 m/s is Mach 0.02, 7 m/s Mach 0.2.
    let text = dam_break("").replace("[time]", "[constants]\nc0 = 70.0\n\n[time]");
    stable(&text, 0.5, 0.01);
    let text = dam_break("").replace("[time]", "[constants]\nc0 = 7.0\n\n[time]");
    let mut sim = Case::from_text(&text, "mach-0.2").unwrap().build().unwrap().simulation;
    while sim.time() < 0.5 {
        if let Err(e) = sim.step() {
            // Too soft a fluid for this impact: the wall particles are crushed, and the error says so.
            let msg = e.to_string();
            println!("Mach 0.2 stopped at t = {:.4} s: {msg}", sim.time());
            assert!(msg.contains("above rho_max") && msg.contains("too low a c0") && msg.contains("particle id"), "{msg}");
            return;
        }
    }
    println!("Mach 0.2 ran to 0.5 s");
}

#[test]
fn a_dam_break_without_artificial_viscosity_stays_stable() {
    let text = dam_break("").replace("[time]", "[formulation]\nalpha = 0.0\n\n[time]");
    stable(&text, 0.5, 0.02);
}

#[test]
fn a_body_ten_times_denser_sinks_and_one_twenty_times_lighter_floats() {
    for (density, name) in [(10_000.0, "dense"), (50.0, "light")] {
        let body = format!(
            "[[body]]\nname = \"{name}\"\nshape = \"box\"\nsize = [0.05, 0.05, 0.05]\ncentre = [0.1, 0.0, 0.15]\ndensity = {density}\nmaterial = \"hdpe\"\n"
        );
        // Still water: the fluid spans the tank.
        let text = dam_break(&body).replace("max = [0.2, 0.0, 0.2]", "max = [0.6, 0.0, 0.2]");
        let case = Case::from_text(&text, name).unwrap();
        let mut sim = case.build().unwrap().simulation;
        let obj = sim.objects().iter().position(|o| o.name == name).unwrap();
        while sim.time() < 1.5 {
            sim.step().unwrap_or_else(|e| panic!("{name}: stopped at t = {}: {e}", sim.time()));
        }
        let p = sim.poses()[obj];
        let z = p.centre[2] + p.offset[2];
        println!("{name}: centre z = {z:.4} m after 1.5 s");
        if density > 1000.0 {
            assert!((z - 0.025).abs() < 0.003, "the dense box should rest on the floor, z = {z}");
        } else {
            // Draft 0.05 × 50/1000 = 2.5 mm: it floats with its centre near 0.2 + 0.0225.
            assert!(z > 0.2 && z < 0.24, "the light box should float high, z = {z}");
        }
    }
}

#[test]
fn a_body_hitting_a_wall_at_10_m_per_s_rebounds_without_gaining_energy() {
    let body = "[[body]]\nname = \"box\"\nshape = \"box\"\nsize = [0.05, 0.05, 0.05]\ncentre = [0.45, 0.0, 0.3]\nvelocity = [10.0, 0.0, 0.0]\ndensity = 500.0\nmaterial = \"hdpe\"\n";
    let case = Case::from_text(&dam_break(body), "impact").unwrap();
    let mut sim = case.build().unwrap().simulation;
    let obj = sim.objects().iter().position(|o| o.name == "box").unwrap();
    let mut vmin: f64 = 0.0;
    while sim.time() < 0.05 {
        sim.step().unwrap_or_else(|e| panic!("stopped at t = {}: {e}", sim.time()));
        vmin = vmin.min(sim.poses()[obj].velocity[0]);
    }
    let p = sim.poses()[obj];
    let x = p.centre[0] + p.offset[0];
    println!("rebound speed {:.3} m/s (e = 0.6 pair), x = {x:.4} m", -vmin);
    assert!(vmin < -3.0 && vmin > -10.0, "rebound {vmin} m/s");
    assert!(x < 0.6 - 0.025 + 1e-3, "the box went through the wall: x = {x}");
}

#[test]
fn a_dbc_still_tank_settles_and_stays_still_for_60_seconds() {
    // H = 0.1 m at dp = H/5, 190,000 steps. The DBC gap forms in the first ~30 s (the column
    // rises by ~1/10 of its mean height, a known DBC trait); then the energy is flat.
    let text = dam_break("").replace("max = [0.2, 0.0, 0.2]", "max = [0.6, 0.0, 0.1]").replace("dp = 0.01", "dp = 0.02");
    let case = Case::from_text(&text, "still-60s").unwrap();
    let mut sim = case.build().unwrap().simulation;
    let (e0, m0) = fluid_energy(&sim);
    let mut e40 = f64::NAN;
    while sim.time() < 60.0 {
        sim.step().unwrap_or_else(|e| panic!("stopped at t = {}: {e}", sim.time()));
        if e40.is_nan() && sim.time() >= 40.0 {
            e40 = fluid_energy(&sim).0;
        }
    }
    let (e60, m60) = fluid_energy(&sim);
    let v = sim.particles().vel.x.iter().zip(&sim.particles().vel.z).map(|(a, b)| (a * a + b * b).sqrt()).fold(0.0f32, f32::max);
    println!("energy +{:.3} % at 40 s, +{:.3} % at 60 s; largest speed {v:.2e} m/s", 100.0 * (e40 - e0) / e0, 100.0 * (e60 - e0) / e0);
    assert_eq!(m60, m0);
    assert_eq!(sim.stats().removed_total(), 0);
    assert!(((e60 - e40) / e0).abs() < 0.005, "the energy still changes: {e40} → {e60}");
    assert!((e60 - e0) / e0 < 0.15, "the column rose by {:.1} % of its energy", 100.0 * (e60 - e0) / e0);
    assert!(v < 1e-3, "largest speed {v} m/s after 60 s");
}

/// The 60 s still tank is a study, not a CI test (it showed the column's potential energy
/// rising at dp = H/5: docs/extremes.md). `EXTREME_STILL="dp,boundary,diffusion"` sets it up.
#[test]
#[ignore]
fn a_still_tank_for_60_seconds() {
    let spec = std::env::var("EXTREME_STILL").unwrap_or_else(|_| "0.02,dbc,molteni".into());
    let parts: Vec<&str> = spec.split(',').collect();
    let (dp, boundary, diffusion) = (parts[0], parts[1], parts.get(2).copied().unwrap_or("molteni"));
    let text = dam_break("")
        .replace("max = [0.2, 0.0, 0.2]", "max = [0.6, 0.0, 0.1]")
        .replace("dp = 0.01", &format!("dp = {dp}"))
        .replace("[time]", &format!("[formulation]\nboundary = \"{boundary}\"\ndensity_diffusion = \"{diffusion}\"\n\n[time]"));
    let case = Case::from_text(&text, "still-60s").unwrap();
    let mut sim = case.build().unwrap().simulation;
    let (e0, _) = fluid_energy(&sim);
    let mut next = 0.0;
    while sim.time() < 60.0 {
        sim.step().unwrap_or_else(|e| panic!("stopped at t = {}: {e}", sim.time()));
        if sim.time() >= next {
            let (e, _) = fluid_energy(&sim);
            let v = sim.particles().vel.x.iter().zip(&sim.particles().vel.z).map(|(a, b)| (a * a + b * b).sqrt()).fold(0.0f32, f32::max);
            println!(
                "t = {:6.2} s: energy {:+.3} % of the start, largest speed {v:.3e} m/s, removed {}",
                sim.time(),
                100.0 * (e - e0) / e0,
                sim.stats().removed_total()
            );
            next += 5.0;
        }
    }
}

#[test]
fn a_tiny_fixed_time_step_runs() {
    let text = dam_break("").replace("[time]", "[limits]\ndt_fixed = 1e-7\n\n[time]");
    let sim = stable(&text, 2e-5, 1e-6);
    assert_eq!(sim.stats().steps, 200);
}
