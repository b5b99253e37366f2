//! Floating bodies coupled with SPH (2D, x–z section of a body of given width): a box of
//! density 500 floats at half its height; the 1:40 container's section (W/H = 0.94, mean
//! density 378 kg/m³) capsizes as a uniform box and floats upright with a lowered centre of
//! gravity (PROVENANCE.md of the Stolle et al. 2018 data: W/H < √(6s(1 − s)) = 1.19); a heavy
//! cylinder across the plane sinks through the free surface as Fekken's VOF solution has it.

use debris_sph::case::Case;
use debris_sph::run::sample_gauges;

#[path = "common/series.rs"]
mod series;

fn tank(name: &str, dp: f64, width: f64, depth: f64, body: &str) -> String {
    format!(
        r#"name = "{name}"
dimensions = 2
dp = {dp}

[constants]
coefsound = 10.0
coefh = 1.2

[formulation]
boundary = "mdbc"
density_diffusion = "fourtakas"
alpha = 0.02

[time]
t_end = 1.0

[[fluid]]
name = "water"
min = [0.0, 0.0, 0.0]
max = [{width}, 0.0, {depth}]

[[wall]]
name = "tank"
min = [0.0, 0.0, 0.0]
max = [{width}, 0.0, {top}]
faces = ["bottom", "left", "right"]
layers = 3
material = "steel"

[[material]]
name = "steel"
youngs_modulus = 2.0e11
poisson_ratio = 0.3
restitution = 0.5
friction = 0.3

[[material]]
name = "hdpe"
youngs_modulus = 1.0e9
poisson_ratio = 0.4
restitution = 0.5
friction = 0.3

[[gauges.depth]]
name = "level"
x = {x_gauge}
bottom = 0.0

{body}
"#,
        top = depth * 2.0,
        x_gauge = 4.0 * dp,
    )
}

/// Run to `t_end`, returning (t, free surface z, body centre z, body pitch rad — the rotation
/// about y since t = 0).
fn run(text: &str, t_end: f64) -> Vec<(f64, f64, f64, f64)> {
    let case = Case::from_text(text, "floating-test").unwrap();
    let built = case.build().unwrap();
    let gauges = built.gauges.clone();
    let mut sim = built.simulation;
    let body = sim.objects().iter().position(|o| o.name == "box").unwrap();
    let mut out = Vec::new();
    while sim.time() < t_end {
        sim.step().unwrap();
        if sim.stats().steps.is_multiple_of(10) {
            sim.refresh().unwrap();
            let level = sample_gauges(&sim, &gauges)[0][0];
            let pose = sim.poses()[body];
            let z = pose.centre[2] + pose.offset[2];
            // Rotation about y: R[0][2] = sin θ.
            let pitch = pose.rotation[0][2].atan2(pose.rotation[0][0]);
            out.push((sim.time(), level, z, pitch));
        }
    }
    out
}

/// A square box of side `side` (m), density 500, centred at x = 0.25 m, z = `z0` (m).
fn box_of_density_500(side: f64, z0: f64) -> String {
    format!(
        r#"[[body]]
name = "box"
shape = "box"
size = [{side}, {side}, {side}]
centre = [0.25, 0.0, {z0}]
density = 500.0
material = "hdpe"
"#
    )
}

#[test]
fn a_box_of_density_500_floats_at_half_its_height() {
    let (dp, side, depth) = (0.01, 0.1, 0.2);
    // Released at a draft of 0.02 m (equilibrium 0.05 m): it must find its draft.
    let z0 = depth - 0.02 + 0.5 * side;
    let body = box_of_density_500(side, z0);
    let trace = run(&tank("buoyancy", dp, 0.5, depth, &body), 2.0);
    let late: Vec<_> = trace.iter().filter(|s| s.0 > 1.2).collect();
    let draft = late.iter().map(|s| s.1 - (s.2 - 0.5 * side)).sum::<f64>() / late.len() as f64;
    let err = (draft - 0.5 * side).abs() / (0.5 * side);
    println!("mean draft over t > 1.2 s: {draft:.5} m (H/2 = {:.5} m), error {:.2} %", 0.5 * side, 100.0 * err);
    assert!(err < 0.03, "draft {draft} m vs {} m", 0.5 * side);
}

/// The 1:40 container's section, tilted 5° and released at its floating draft; `com_z` is its
/// centre of gravity above the shape's centre (body frame), m.
fn container(com_z: f64) -> Vec<(f64, f64, f64, f64)> {
    let tilt = 5.0;
    let (w, l, h, s, depth) = (0.061, 0.1515, 0.0648, 378.0 / 1000.0, 0.15);
    let z0 = depth - s * h + 0.5 * h;
    let body = format!(
        r#"[[body]]
name = "box"
shape = "box"
size = [{w}, {l}, {h}]
centre = [0.2, 0.0, {z0}]
rotation_deg = [0.0, {tilt}, 0.0]
density = 378.0
centre_of_mass = [0.0, 0.0, {com_z}]
material = "hdpe"
"#
    );
    let mut trace = run(&tank(&format!("container-roll-{}", (com_z * 1e3).round() as i64), 0.005, 0.4, depth, &body), 1.5);
    // The heel: the initial tilt plus the rotation since.
    trace.iter_mut().for_each(|s| s.3 += f64::to_radians(tilt));
    trace
}

#[test]
fn the_container_section_capsizes_as_a_uniform_box_and_floats_upright_with_a_low_centre_of_gravity() {
    let uniform = container(0.0);
    let low = container(-0.02);
    let max_tilt = |t: &[(f64, f64, f64, f64)]| t.iter().map(|s| s.3.abs().to_degrees()).fold(0.0, f64::max);
    // The mean heel after 0.8 s (signed, and its magnitude).
    let late = |t: &[(f64, f64, f64, f64)]| {
        let l: Vec<f64> = t.iter().filter(|s| s.0 > 0.8).map(|s| s.3.to_degrees()).collect();
        (l.iter().sum::<f64>() / l.len() as f64, l.iter().map(|v| v.abs()).sum::<f64>() / l.len() as f64)
    };
    let (u, l) = (late(&uniform), late(&low));
    println!("uniform: largest heel {:.1}°, mean heel after 0.8 s {:.1}°", max_tilt(&uniform), u.1);
    println!("centre of gravity 20 mm lower: largest heel {:.1}°, mean heel after 0.8 s {:.1}° (signed {:.1}°)", max_tilt(&low), l.1, l.0);
    // Metacentric height KB + BM − KG: −7.5 mm uniform, +12.5 mm lowered. A uniform box of
    // nearly square section settles near 45°.
    assert!(u.1 > 25.0, "the uniform box did not capsize: mean heel {:.1}°", u.1);
    assert!(l.0.abs() < 3.0 && max_tilt(&low) < 15.0, "the ballasted box did not stay upright: mean heel {:.1}°, largest {:.1}°", l.0, max_tilt(&low));
}

/// (T, value) points of a reference table in `tests/data/floating_cylinder`.
fn cylinder_reference(name: &str) -> Vec<(f64, f64)> {
    series::read_pairs("floating_cylinder", name)
}

/// RMS of `run` − `reference` over the reference points inside the run with T ≤ `t_max` (`run`
/// interpolated).
fn rms_against(run: &[(f64, f64)], reference: &[(f64, f64)], t_max: f64) -> f64 {
    let t_end = run[run.len() - 1].0.min(t_max);
    let d: Vec<f64> = reference.iter().filter(|p| p.0 >= run[0].0 && p.0 <= t_end).map(|p| series::interp(run, p.0) - p.1).collect();
    (d.iter().map(|e| e * e).sum::<f64>() / d.len() as f64).sqrt()
}

/// `cases/floating-cylinder-2d.toml` (DualSPHysics' CaseFloatingSphereVal2D: R = 1 m, relative
/// density 1.2, released with its centre on the surface of a 14 m deep tank) at dp = R/5, to
/// T = t·√(g/R) = 4: the centre's displacement and velocity against Fekken's VOF solution (and
/// the velocity beside the potential-flow one of Moyo & Greenhow, which parts from both after
/// T ≈ 1.5). At R/5 the RMS differences are 0.089 R and 0.048 √(gR), at R/10 0.030 R and 0.018
/// √(gR) (docs/coupling.md).
#[test]
fn a_heavy_cylinder_sinks_through_the_surface_as_the_vof_solution_does() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("cases/floating-cylinder-2d.toml");
    let mut case = Case::from_path(&path).unwrap();
    let (r, g, z0) = (1.0f64, 9.81f64, 14.0);
    let t_scale = (g / r).sqrt();
    case.set_dp(0.2, "test").unwrap();
    case.set_t_end(4.0 / t_scale, "test").unwrap();
    // Half a metre wide: the body's mass and the fluid's loads on it both scale with the width.
    case.set_key("body[0].length", toml::Value::Float(0.5), "test").unwrap();
    let mut sim = case.build().unwrap().simulation;
    let body = sim.objects().iter().position(|o| o.name == "cylinder").unwrap();
    // (T, dz/R) and (T, v_z/√(gR)) every 10 steps, and the largest sideways drift, m.
    let (mut dz, mut v) = (vec![(0.0, 0.0)], vec![(0.0, 0.0)]);
    let mut drift: f64 = 0.0;
    while sim.time() < 4.0 / t_scale {
        sim.step().unwrap();
        if sim.stats().steps.is_multiple_of(10) {
            let p = sim.poses()[body];
            let t = sim.time() * t_scale;
            dz.push((t, (p.centre[2] + p.offset[2] - z0) / r));
            v.push((t, p.velocity[2] / (g * r).sqrt()));
            drift = drift.max((p.centre[0] + p.offset[0] - 5.0).abs());
        }
    }
    let e_dz = rms_against(&dz, &cylinder_reference("Fekken2004_displacement.csv"), 4.0);
    let e_v = rms_against(&v, &cylinder_reference("Fekken2004_velocity.csv"), 4.0);
    let e_v_moyo = rms_against(&v, &cylinder_reference("MoyoGreenhow2000_velocity.csv"), 2.0);
    println!(
        "dz/R at T = 4: {:.3} (Fekken −1.630); RMS against Fekken, T ≤ 4: dz/R {e_dz:.3}, v/√(gR) {e_v:.3}; against Moyo & Greenhow's velocity, T ≤ 2: {e_v_moyo:.3}; sideways drift {drift:.2e} m",
        dz.last().unwrap().1
    );
    assert!(e_dz < 0.12, "displacement off Fekken's by {e_dz:.3} R (RMS, T ≤ 4)");
    assert!(e_v < 0.07, "velocity off Fekken's by {e_v:.3} √(gR) (RMS, T ≤ 4)");
    assert!(e_v_moyo < 0.12, "velocity off Moyo & Greenhow's by {e_v_moyo:.3} √(gR) (RMS, T ≤ 2)");
    assert!(drift < 0.01 * r, "a symmetric sink drifted sideways by {drift} m");
    assert_eq!(sim.stats().removed_total(), 0);
}

#[test]
fn both_pair_schemes_give_a_floating_box_the_same_rates() {
    // The pass that computes each pair once (`PairScheme::Symmetric`) hands a floating particle
    // the exact reaction of what its fluid neighbours feel from it; the gather computes the same
    // terms from the body's side. After 40 steps of a box settling into the water (mDBC tank and
    // body, Fourtakas diffusion), the two must give every particle the same rates to f32 rounding.
    use debris_sph::sph_core::interaction::PairScheme;
    use debris_sph::sph_core::ParticleKind;
    let (dp, side, depth) = (0.01, 0.1, 0.2);
    let z0 = depth - 0.02 + 0.5 * side;
    let body = box_of_density_500(side, z0);
    let mut sim = Case::from_text(&tank("schemes", dp, 0.5, depth, &body), "floating-test").unwrap().build().unwrap().simulation;
    for _ in 0..40 {
        sim.step().unwrap();
    }
    sim.refresh().unwrap();
    let level = debris_sph::sph_core::simd::level();
    sim.set_pair_scheme(PairScheme::Gather);
    sim.interact_at(level);
    let base = sim.rates().clone();
    sim.set_pair_scheme(PairScheme::Symmetric);
    sim.interact_at(level);
    let r = sim.rates();
    let kind = &sim.particles().kind;
    let floating: Vec<usize> = (0..kind.len()).filter(|&i| kind[i] == ParticleKind::Floating).collect();
    let amax = base.ace.x.iter().chain(&base.ace.z).fold(0.0f32, |m, v| m.max(v.abs()));
    let rmax = base.arc.iter().fold(0.0f32, |m, v| m.max(v.abs()));
    let fmax = floating.iter().map(|&i| base.ace.x[i].abs().max(base.ace.z[i].abs())).fold(0.0f32, f32::max);
    assert!(floating.len() > 20 && fmax > 1.0, "the box is pushed by the fluid ({} particles, {fmax} m/s²)", floating.len());
    for (i, k) in kind.iter().enumerate() {
        for (a, b) in [(r.ace.x[i], base.ace.x[i]), (r.ace.z[i], base.ace.z[i])] {
            assert!((a - b).abs() <= 2e-5 * amax, "particle {i} ({k:?}): ace {a} vs {b}");
        }
        assert!((r.arc[i] - base.arc[i]).abs() <= 2e-5 * rmax, "particle {i} ({k:?}): arc {} vs {}", r.arc[i], base.arc[i]);
        assert!((r.visc_dt[i] - base.visc_dt[i]).abs() <= 1e-5 * base.visc_dt[i].abs().max(1.0), "particle {i}: visc_dt");
    }
    let force = |rt: &debris_sph::sph_core::interaction::Rates| floating.iter().map(|&i| rt.ace.z[i] as f64).sum::<f64>();
    let (fs, fg) = (force(r), force(&base));
    println!("{} floating particles; Σ a_z over them: {fs:.6} (symmetric) vs {fg:.6} (gather) m/s²", floating.len());
    assert!((fs - fg).abs() <= 1e-5 * fg.abs().max(1.0));
}
