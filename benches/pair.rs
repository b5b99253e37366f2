//! The interaction pass alone — per-particle fields (EOS), the neighbour scan and the fused pair
//! terms (continuity, density diffusion, pressure, viscosity) — on a flowing state of
//! `cases/dambreak-3d.toml` at dp = 0.015 m (≈ 40k particles, the DualSPHysics reference
//! resolution) and dp = 0.007 m (≈ 300k), on 1 and 2 threads.
//!
//! And the per-particle fields alone (`StageFields::compute`: pressure, 1/ρ, P/ρ, wall code and
//! the neighbour rows), one thread.
//!
//! `cargo bench --bench pair` (add `-- --quick` for a short run; `-- "stage fields"` for the
//! fields alone). Throughput is reported in particles per second ("elements"); a symplectic step
//! runs two passes.

#[path = "common/flowing.rs"]
mod flowing;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use flowing::flowing_dambreak;
use sph_core::interaction::{self, InteractionInput, Rates, StageFields};
use std::time::Duration;

fn pair(c: &mut Criterion) {
    let mut group = c.benchmark_group("dambreak-3d interaction pass");
    group.sample_size(10).measurement_time(Duration::from_secs(10)).warm_up_time(Duration::from_secs(2));
    for dp in [0.015, 0.007] {
        let mut sim = flowing_dambreak(dp);
        sim.refresh().unwrap();
        let p = sim.particles();
        let conditions: Vec<_> = sim.objects().iter().map(|o| o.boundary).collect();
        let (grid, eos, pc) = (sim.grid(), sim.eos(), sim.pair_constants());
        let n = p.len() as u64;
        group.throughput(Throughput::Elements(n));
        for threads in [1, 2] {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            let mut fields = StageFields::default();
            let mut rates = Rates::default();
            group.bench_function(format!("dp={dp} ({n} particles), {threads} thread(s)"), |b| {
                b.iter(|| {
                    pool.install(|| {
                        fields.compute(eos, p, &conditions, None);
                        let inp = InteractionInput { grid, kind: &p.kind, vel: &p.vel, rho: &p.rho, fields: &fields, tau: &[] };
                        interaction::compute(pc, &inp, &mut rates);
                    })
                })
            });
        }
    }
    group.finish();
}

fn stage_fields(c: &mut Criterion) {
    let mut group = c.benchmark_group("dambreak-3d stage fields");
    group.sample_size(30).measurement_time(Duration::from_secs(5)).warm_up_time(Duration::from_secs(1));
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    for dp in [0.015, 0.007] {
        let mut sim = flowing_dambreak(dp);
        sim.refresh().unwrap();
        let p = sim.particles();
        let conditions: Vec<_> = sim.objects().iter().map(|o| o.boundary).collect();
        let n = p.len() as u64;
        group.throughput(Throughput::Elements(n));
        let eos = sim.eos();
        let mut fields = StageFields::default();
        group.bench_function(format!("dp={dp} ({n} particles), 1 thread"), |b| b.iter(|| pool.install(|| fields.compute(eos, p, &conditions, None))));
    }
    group.finish();
}

criterion_group!(benches, pair, stage_fields);
criterion_main!(benches);
