//! A fluid particle thrown out of the domain is removed on the GPU as on the CPU: same step
//! count, same survivors.

mod common;

use sph_core::{DensityDiffusion, Dim, ParticleKind, Simulation};
use sph_gpu::GpuSimulation;

#[test]
fn a_particle_leaving_the_domain_is_removed_as_on_the_cpu() {
    let (mut params, mut particles, objects, rest) = common::dam_break(Dim::Two, DensityDiffusion::Molteni { delta: 0.1 });
    // The domain's top just above the column; the highest fluid particle thrown up at 3 m/s.
    params.settings.domain_max[2] = 0.21;
    let top = (0..particles.len())
        .filter(|&i| particles.kind[i] == ParticleKind::Fluid)
        .max_by(|&a, &b| particles.pos.z[a].total_cmp(&particles.pos.z[b]))
        .unwrap();
    particles.vel.set(top, [0.0, 0.0, 3.0]);
    let id = particles.id[top];
    let mut cpu = Simulation::new(params.clone(), particles.clone(), objects.clone(), rest.clone()).unwrap();
    let mut gpu = GpuSimulation::with_context(common::context(), params, particles, objects, rest).unwrap();
    for _ in 0..150 {
        cpu.step().unwrap();
        gpu.step().unwrap();
    }
    assert_eq!(cpu.stats().removed_total(), 1, "the CPU removed {:?}", cpu.removed_log());
    assert_eq!(cpu.removed_log()[0].id, id);
    assert_eq!(gpu.stats().removed, 1);
    let g = gpu.particles().unwrap();
    assert_eq!(g.len(), cpu.particles().len());
    assert!(!g.id.contains(&id), "particle {id} is still on the GPU");
}
