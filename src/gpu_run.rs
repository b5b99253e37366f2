//! A case run on the GPU backend: the same case, particles and constants as [`crate::run`], the
//! steps on the GPU (`sph_gpu::GpuSimulation`). What it does not do yet: gauges and HDF5
//! snapshots (they read the CPU simulation's grid); it writes the final particles as CSV
//! instead. Cases with floating bodies, moving walls or mDBC walls are refused with an error.

use crate::case::{Case, CaseError};
use sph_gpu::{GpuError, GpuSimulation};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(Debug, thiserror::Error)]
pub enum GpuRunError {
    #[error(transparent)]
    Case(#[from] CaseError),
    #[error("{error} (at t = {time:.6} s, step {steps})")]
    Gpu { error: GpuError, time: f64, steps: u64 },
    #[error("cannot write {path}: {reason}")]
    Output { path: PathBuf, reason: String },
}

/// What a GPU run did.
#[derive(Clone, Debug, PartialEq)]
pub struct GpuRunSummary {
    pub case_name: String,
    /// The adapter, e.g. "llvmpipe (LLVM 15.0.7, 256 bits) (Vulkan, Cpu, …)".
    pub adapter: String,
    pub particles: usize,
    pub steps: u64,
    /// s.
    pub sim_time: f64,
    /// s, the step loop only.
    pub wall_s: f64,
    pub particle_steps: u64,
    pub removed: u64,
    pub dt_clamped: u64,
    /// Bytes per particle of the GPU buffers.
    pub bytes_per_particle: f64,
    /// The final particles, CSV.
    pub output: PathBuf,
}

/// Run `case` to its t_end on the GPU, calling `progress(time, steps)` after every step, and
/// write the final particles to `<out_dir>/<name>-gpu-final.csv`.
pub fn run_gpu(case: &Case, out_dir: &Path, progress: &mut dyn FnMut(f64, u64)) -> Result<GpuRunSummary, GpuRunError> {
    let inputs = case.build_inputs()?;
    let t_end = inputs.t_end;
    let fail = |error: GpuError, time: f64, steps: u64| GpuRunError::Gpu { error, time, steps };
    let mut sim = GpuSimulation::new(inputs.params, inputs.particles, inputs.objects, inputs.rest).map_err(|e| fail(e, 0.0, 0))?;
    let start = Instant::now();
    while sim.time() < t_end - 1e-12 * t_end {
        sim.step().map_err(|e| fail(e, sim.time(), sim.stats().steps))?;
        progress(sim.time(), sim.stats().steps);
    }
    let wall_s = start.elapsed().as_secs_f64();
    let p = sim.particles().map_err(|e| fail(e, sim.time(), sim.stats().steps))?;
    std::fs::create_dir_all(out_dir).map_err(|e| GpuRunError::Output { path: out_dir.into(), reason: e.to_string() })?;
    let output = out_dir.join(format!("{}-gpu-final.csv", case.file.name));
    let write = || -> std::io::Result<()> {
        let mut w = std::io::BufWriter::new(std::fs::File::create(&output)?);
        writeln!(w, "# t = {} s; id,kind,x_m,y_m,z_m,vx_m_s,vy_m_s,vz_m_s,rho_kg_m3", sim.time())?;
        for i in 0..p.len() {
            let (x, v) = (p.pos.get(i), p.vel.get(i));
            writeln!(w, "{},{:?},{},{},{},{},{},{},{}", p.id[i], p.kind[i], x[0], x[1], x[2], v[0], v[1], v[2], p.rho[i])?;
        }
        w.flush()
    };
    write().map_err(|e| GpuRunError::Output { path: output.clone(), reason: e.to_string() })?;
    let st = sim.stats();
    Ok(GpuRunSummary {
        case_name: case.file.name.clone(),
        adapter: sim.context().describe(),
        particles: sim.len(),
        steps: st.steps,
        sim_time: sim.time(),
        wall_s,
        particle_steps: st.particle_steps,
        removed: st.removed,
        dt_clamped: st.dt_clamped,
        bytes_per_particle: sim.bytes_per_particle(),
        output,
    })
}
