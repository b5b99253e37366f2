//! What the GPU backend refuses, as error values.

mod common;

use sph_core::boundary::BoundaryCondition;
use sph_core::{DensityDiffusion, Dim, ObjectInfo};
use sph_gpu::GpuSimulation;

#[test]
fn floating_bodies_need_their_dynamics() {
    use sph_core::boundary::Slip;
    for condition in [BoundaryCondition::Dbc, BoundaryCondition::Mdbc(Slip::Vel0)] {
        let (params, mut particles, mut objects, rest) = common::dam_break(Dim::Two, DensityDiffusion::None);
        // The tank as a floating body.
        for i in 0..particles.len() {
            if particles.object[i] == 1 {
                particles.kind[i] = sph_core::ParticleKind::Floating;
            }
        }
        objects[1] = ObjectInfo::floating("tank", condition);
        let mut sim = GpuSimulation::with_context(common::context(), params, particles, objects, rest).unwrap();
        let e = sim.step().unwrap_err().to_string();
        assert!(e.contains("no body dynamics was attached"), "{e}");
    }
}

#[test]
fn a_gate_leaving_the_domain_stops_the_run() {
    // The lift gate rises 0.2 m, past the domain's top (0.1 m above the tank): the run stops
    // naming a gate particle, as on the CPU.
    let (params, particles, objects, rest) = common::dam_break_gate(common::lift_gate());
    let mut gpu = GpuSimulation::with_context(common::context(), params, particles, objects, rest).unwrap();
    let err = loop {
        match gpu.step() {
            Ok(_) if gpu.time() < 0.2 => {}
            Ok(_) => panic!("the gate left the domain without an error"),
            Err(e) => break e.to_string(),
        }
    };
    assert!(err.contains("gate"), "{err}");
}

#[test]
fn a_case_without_fluid_is_refused() {
    let (params, mut particles, objects, rest) = common::dam_break(Dim::Two, DensityDiffusion::None);
    let keep: Vec<usize> = (0..particles.len()).filter(|&i| particles.kind[i].is_solid()).collect();
    particles.id = keep.iter().map(|&i| particles.id[i]).collect();
    particles.kind = keep.iter().map(|&i| particles.kind[i]).collect();
    particles.object = keep.iter().map(|&i| particles.object[i]).collect();
    particles.rho = keep.iter().map(|&i| particles.rho[i]).collect();
    for c in [&mut particles.pos.x, &mut particles.pos.y, &mut particles.pos.z] {
        *c = keep.iter().map(|&i| c[i]).collect();
    }
    for c in [&mut particles.vel.x, &mut particles.vel.y, &mut particles.vel.z] {
        *c = keep.iter().map(|&i| c[i]).collect();
    }
    let e = GpuSimulation::with_context(common::context(), params, particles, objects, rest).err().expect("no fluid accepted");
    assert!(e.to_string().contains("no fluid"), "{e}");
}

#[test]
fn the_download_before_a_step_is_the_input() {
    let (params, particles, objects, rest) = common::dam_break(Dim::Three, DensityDiffusion::None);
    let gpu = GpuSimulation::with_context(common::context(), params, particles.clone(), objects, rest).unwrap();
    let p = gpu.particles().unwrap();
    assert_eq!(p.len(), particles.len());
    for i in 0..p.len() {
        let k = particles.id.iter().position(|&v| v == p.id[i]).unwrap();
        assert_eq!(p.rho[i], particles.rho[k]);
        assert_eq!(p.vel.get(i), particles.vel.get(k));
        let (a, b) = (p.pos.get(i), particles.pos.get(k));
        assert!((0..3).all(|d| (a[d] - b[d]).abs() < 1e-8), "{a:?} vs {b:?}");
    }
    // Per-particle GPU memory within the goal of 120 B.
    assert!(gpu.bytes_per_particle() <= 120.0, "{} B per particle", gpu.bytes_per_particle());
}
