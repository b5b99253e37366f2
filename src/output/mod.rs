//! Run outputs: one HDF5 file per run (`docs/output-format.md`) and its XDMF sidecar for
//! ParaView.
mod bodies;
mod hdf5_file;
mod xdmf;

pub use hdf5_file::{columns, GaugeValues, OutputError, RunTiming, RunWriter, RUN_FORMAT_VERSION};
