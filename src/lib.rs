//! debris-sph: an SPH solver (DualSPHysics formulation) for floating debris carried by extreme
//! flows. This library is the facade the CLI, the Python binding and the benchmarks use:
//!
//! - [`case`]: case files (TOML) → validated → a [`sph_core::Simulation`] with its gauges;
//! - [`convergence`]: the speed–accuracy study, on a [`measure`] of the runs;
//! - [`run`]: the run loop (gauges, snapshots, progress, summary);
//! - [`output`]: the HDF5 file of a run and its XDMF sidecar;
//! - [`gpu_run`]: a case run on the GPU backend (`sph-gpu`), `debris-sph run --backend gpu`.
//!
//! The physics lives in the `sph-core` crate, re-exported as [`sph_core`]; its GPU version in
//! `sph-gpu`, re-exported as [`sph_gpu`].

pub mod case;
pub mod convergence;
pub mod gpu_run;
pub mod measure;
pub mod output;
pub mod run;

pub use sph_core;
pub use sph_gpu;
