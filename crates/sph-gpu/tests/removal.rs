//! A fluid particle whose density leaves [rho_min, rho_max] is removed on the GPU as on the CPU:
//! same survivors, and the state stays in parity.

mod common;

use sph_core::{DensityDiffusion, Dim, ParticleKind, Simulation};
use sph_gpu::GpuSimulation;

#[test]
fn a_particle_out_of_the_density_range_is_removed_as_on_the_cpu() {
    let (params, mut particles, objects, rest) = common::dam_break(Dim::Two, DensityDiffusion::Molteni { delta: 0.1 });
    // A fluid particle inside the column above rho_max (1300 kg/m³).
    let k = (0..particles.len()).filter(|&i| particles.kind[i] == ParticleKind::Fluid).nth(400).unwrap();
    particles.rho[k] = 1350.0;
    let id = particles.id[k];
    let mut cpu = Simulation::new(params.clone(), particles.clone(), objects.clone(), rest.clone()).unwrap();
    let mut gpu = GpuSimulation::with_context(common::context(), params, particles, objects, rest).unwrap();
    for _ in 0..20 {
        cpu.step().unwrap();
        gpu.step().unwrap();
    }
    assert_eq!(cpu.stats().removed_total(), 1, "the CPU removed {:?}", cpu.removed_log());
    assert_eq!(cpu.removed_log()[0].id, id);
    assert_eq!(gpu.stats().removed, 1);
    let g = gpu.particles().unwrap();
    let c = cpu.particles();
    assert_eq!(g.len(), c.len());
    assert!(!g.id.contains(&id), "particle {id} is still on the GPU");
    let mut max_drho = 0.0f32;
    for i in 0..c.len() {
        let j = g.id.binary_search(&c.id[i]).unwrap();
        max_drho = max_drho.max((g.rho[j] - c.rho[i]).abs());
    }
    assert!(max_drho < 2e-2, "max |Δρ| = {max_drho} kg/m³ after the removal");
}
