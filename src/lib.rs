//! debris-sph: an SPH solver (DualSPHysics formulation) for floating debris carried by extreme
//! flows. This library is the facade the CLI, the Python binding and the benchmarks use:
//!
//! - [`case`]: case files (TOML) → validated → a [`sph_core::Simulation`] with its gauges;
//! - [`run`]: the run loop (gauges, snapshots, progress, summary);
//! - [`output`]: the HDF5 file of a run and its XDMF sidecar.
//!
//! The physics lives in the `sph-core` crate, re-exported as [`sph_core`].

pub mod case;
pub mod convergence;
pub mod output;
pub mod run;

pub use sph_core;
