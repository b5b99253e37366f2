//! The cost of mDBC against DBC: one full step of `cases/dambreak-3d.toml` at dp = 0.015 m
//! with DBC walls as shipped (one layer), with DBC walls of 3 layers, and with mDBC walls of 3
//! layers (the least mDBC needs at coefh 1 in 3D), the mDBC pass in both symplectic stages (the
//! default) or in the predictor only (`formulation.mdbc_corrector = false`, DualSPHysics'
//! MDBCCorrector = 0); and the mDBC pass alone (every ghost node's sums and solve,
//! `boundary/mdbc.rs`) on the mDBC variant.
//!
//! `cargo bench --bench mdbc` (`cargo bench --bench mdbc -- "ghost pass"` for the pass alone)

#[path = "common/walls.rs"]
mod walls;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use sph_core::boundary::mdbc::{self, MdbcConstants, MdbcInput, MdbcResult};
use sph_core::interaction::CandidateScan;
use std::time::Duration;
use walls::variant;

fn step(c: &mut Criterion) {
    let mut group = c.benchmark_group("dambreak-3d walls");
    group.sample_size(10).measurement_time(Duration::from_secs(20)).warm_up_time(Duration::from_secs(3));
    for (layers, boundary, extra, what) in
        [(1, "dbc", "", ""), (3, "dbc", "", ""), (3, "mdbc", "", ""), (3, "mdbc", "mdbc_corrector = false\n", ", pass in the predictor only")]
    {
        let mut sim = variant(layers, boundary, extra).build().unwrap().simulation;
        for _ in 0..100 {
            sim.step().unwrap();
        }
        let n = sim.particles().len() as u64;
        group.throughput(Throughput::Elements(n));
        group.bench_function(format!("{boundary}, {layers} layers{what} ({n} particles)"), |b| b.iter(|| sim.step().unwrap()));
    }
    group.finish();
}

/// The mDBC pass alone, on the state after 100 steps of the 3-layer mDBC variant.
fn ghost_pass(c: &mut Criterion) {
    let mut sim = variant(3, "mdbc", "").build().unwrap().simulation;
    for _ in 0..100 {
        sim.step().unwrap();
    }
    sim.refresh().unwrap();
    let consts = MdbcConstants::new(sim.params());
    let conditions: Vec<_> = sim.objects().iter().map(|o| o.boundary).collect();
    let input = MdbcInput { grid: sim.grid(), particles: sim.particles(), rest: sim.rest_frame(), conditions: &conditions, poses: sim.poses() };
    let mut out = MdbcResult::default();
    let mut group = c.benchmark_group("mdbc ghost pass");
    group.sample_size(20).measurement_time(Duration::from_secs(10)).warm_up_time(Duration::from_secs(2));
    group.throughput(Throughput::Elements(sim.particles().len() as u64));
    group.bench_function(format!("3 layers ({} particles)", sim.particles().len()), |b| {
        b.iter(|| mdbc::compute(sph_core::simd::level(), CandidateScan::Grouped, &consts, &input, &mut out))
    });
    group.finish();
}

criterion_group!(benches, step, ghost_pass);
criterion_main!(benches);
