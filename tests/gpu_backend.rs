//! `debris-sph run --backend gpu` through the library: a shipped case on the GPU (lavapipe in
//! CI) ends at the same particles and time as on the CPU within rounding; a case with a floating
//! body is refused with the backend's message.

use debris_sph::case::Case;
use debris_sph::gpu_run::{run_gpu, GpuRunError};
use std::path::Path;

fn case(name: &str) -> Case {
    Case::from_path(&Path::new(env!("CARGO_MANIFEST_DIR")).join("cases").join(name)).unwrap()
}

#[test]
fn dambreak_2d_runs_on_the_gpu_like_on_the_cpu() {
    let mut c = case("dambreak-2d.toml");
    c.set_dp(0.0073, "test").unwrap();
    c.set_t_end(0.01, "test").unwrap();
    let out = std::env::temp_dir().join(format!("debris-sph-gpu-backend-{}", std::process::id()));
    let s = run_gpu(&c, &out, &mut |_, _| {}).unwrap_or_else(|e| panic!("{e}"));
    let mut cpu = c.build().unwrap().simulation;
    while cpu.time() < 0.01 - 1e-14 {
        cpu.step().unwrap();
    }
    assert_eq!(s.steps, cpu.stats().steps);
    assert!((s.sim_time - cpu.time()).abs() < 1e-6 * cpu.time(), "t = {} vs {}", s.sim_time, cpu.time());
    let text = std::fs::read_to_string(&s.output).unwrap();
    let rows: Vec<&str> = text.lines().skip(1).collect();
    assert_eq!(rows.len(), cpu.particles().len());
    // Densities by id against the CPU's.
    let p = cpu.particles();
    let mut worst = 0.0f64;
    for row in rows {
        let f: Vec<&str> = row.split(',').collect();
        let id: u32 = f[0].parse().unwrap();
        let rho: f64 = f[8].parse().unwrap();
        let i = p.id.iter().position(|&v| v == id).unwrap();
        worst = worst.max((rho - p.rho[i] as f64).abs());
    }
    assert!(worst < 2e-2, "max |Δρ| = {worst} kg/m³");
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn a_floating_body_is_refused() {
    let mut c = case("dambreak-cube.toml");
    c.set_dp(0.04, "test").unwrap();
    let out = std::env::temp_dir().join("debris-sph-gpu-refused");
    match run_gpu(&c, &out, &mut |_, _| {}) {
        Err(GpuRunError::Gpu { error, .. }) => assert_eq!(error.to_string(), sph_gpu_message()),
        Err(e) => panic!("wrong error: {e}"),
        Ok(_) => panic!("a floating body ran on the GPU"),
    }
}

fn sph_gpu_message() -> String {
    debris_sph::sph_gpu::NO_MOVING.to_string()
}
