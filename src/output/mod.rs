//! Run outputs: one HDF5 file per run (`docs/output-format.md`) and its XDMF sidecar for
//! ParaView.
mod bodies;
mod checkpoint;
mod disk_estimate;
mod hdf5_file;
mod xdmf;

pub use checkpoint::{checkpoint_path, Checkpoint, CheckpointSize, LoopState, CHECKPOINT_BYTES_PER_PARTICLE, CHECKPOINT_FORMAT_VERSION};
pub use disk_estimate::{
    checkpoint_bytes, disk_warning, free_bytes, snapshot_count, snapshot_size, snapshots_after, SnapshotSize, SNAPSHOT_BYTES_PER_PARTICLE,
};
pub use hdf5_file::{columns, GaugeValues, OutputError, RunTiming, RunWriter, RUN_FORMAT_VERSION};
