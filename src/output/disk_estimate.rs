//! What a run's output file takes on disk, for `debris-sph info`: one particle snapshot of the
//! case written into a temporary folder as a run writes it (chunked, compressed) and measured.

use super::hdf5_file::{OutputError, RunTiming, RunWriter};
use crate::case::{BuiltCase, Case};
use std::path::Path;
use std::sync::atomic::{AtomicU64, Ordering};

/// One particle snapshot in the run file, bytes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SnapshotSize {
    /// What the snapshot added to the file, compressed as a run writes it.
    pub stored: u64,
    /// The same with its datasets uncompressed (elements × element size, and the metadata
    /// the snapshot added: dataset headers, chunk indices, attributes): the bound for a state
    /// that does not compress.
    pub raw: u64,
}

/// One particle snapshot of `built`'s present state, written and measured. Velocities and
/// densities that vary compress less than a state at rest: measure after a few steps.
pub fn snapshot_size(case: &Case, built: &BuiltCase) -> Result<SnapshotSize, OutputError> {
    // A folder of its own per call: two threads of one process (Python's, say) may measure at once.
    static CALLS: AtomicU64 = AtomicU64::new(0);
    let call = CALLS.fetch_add(1, Ordering::Relaxed);
    let dir = std::env::temp_dir().join(format!("debris-sph-size-probe-{}-{call}", std::process::id()));
    let measured = (|| {
        // The writer closed (dropped) before the file is opened again to read its datasets.
        let (path, stored) = {
            let mut w = RunWriter::create(&dir, case, built)?;
            let timing = RunTiming::default();
            w.flush(&built.simulation, &timing, "size probe")?;
            let before = file_len(w.path())?;
            w.snapshot(&built.simulation)?;
            w.flush(&built.simulation, &timing, "size probe")?;
            (w.path().to_path_buf(), file_len(w.path())?.saturating_sub(before))
        };
        let e = |error| OutputError::Hdf5 { path: path.clone(), error };
        let f = hdf5::File::open(&path).map_err(e)?;
        let (mut data, mut compressed) = (0, 0);
        for ds in f.group("snapshots/000000").and_then(|g| g.datasets()).map_err(e)? {
            data += (ds.size() * ds.dtype().map_err(e)?.size()) as u64;
            compressed += ds.storage_size();
        }
        Ok(SnapshotSize { stored, raw: stored.saturating_sub(compressed) + data })
    })();
    let _ = std::fs::remove_dir_all(&dir);
    measured
}

/// A bound of the checkpoint (bytes) a CPU run of `case` writes while its particles are those
/// of `built` ([`super::CheckpointSize::bytes`]); a run writes a new one beside the last before
/// it replaces it, so it holds up to twice this.
pub fn checkpoint_bytes(case: &Case, built: &BuiltCase) -> Result<u64, crate::case::CaseError> {
    let toml = case.to_toml()?;
    let other = super::CheckpointSize::other_bytes(&built.simulation, &[&toml, &case.origin]);
    Ok(super::CheckpointSize::of(&built.simulation, 0, other).bytes())
}

/// Snapshots a run to `t_end` writes every `interval` (s): one at the start, one at each
/// interval, and one at the end where the last interval falls short of it.
pub fn snapshot_count(t_end: f64, interval: f64) -> u64 {
    1 + snapshots_after(0.0, t_end, interval)
}

/// Snapshots a run at time `t` (s) still writes on its way to `t_end` every `interval` (s):
/// one at each output time after `t` and one at the end where the last interval falls short of
/// it (a step longer than the interval writes one for several, so this bounds them).
pub fn snapshots_after(t: f64, t_end: f64, interval: f64) -> u64 {
    if interval > 0.0 && t_end > t {
        ((t_end - t) / interval - 1e-9).ceil() as u64
    } else {
        0
    }
}

/// Bytes per particle of a snapshot's datasets before compression: position 3 × f64, velocity
/// 3 × f32, density and pressure f32, kind u8, object u16, id u32 (`RunWriter::snapshot`).
pub const SNAPSHOT_BYTES_PER_PARTICLE: u64 = 51;

/// Bytes free to an unprivileged writer on the file system of `dir`.
pub fn free_bytes(dir: &Path) -> std::io::Result<u64> {
    use std::os::unix::ffi::OsStrExt;
    let c = std::ffi::CString::new(dir.as_os_str().as_bytes()).map_err(std::io::Error::other)?;
    let mut st: libc::statvfs = unsafe { std::mem::zeroed() };
    // SAFETY: `c` is a NUL-terminated path and `st` a valid statvfs to fill.
    if unsafe { libc::statvfs(c.as_ptr(), &mut st) } != 0 {
        return Err(std::io::Error::last_os_error());
    }
    Ok(st.f_bavail as u64 * st.f_frsize as u64)
}

/// The warning for a run whose snapshots (`snapshots` still to write, `particles` each,
/// uncompressed) and checkpoints (`checkpoint` bytes each, [`crate::output::CheckpointSize`];
/// twice that while a new one is written beside the last before replacing it) may not fit in
/// `free` bytes; none where they do. `resume` and `none` name, in the caller's terms, how to
/// continue a stopped run and how to write no snapshots (the CLI's `debris-sph run --resume`
/// and `--no-snapshots`, Python's `debris_sph.resume(out)` and `snapshots=False`).
pub fn disk_warning(particles: usize, snapshots: u64, checkpoint: u64, free: u64, dir: &Path, resume: &str, none: &str) -> Option<String> {
    let data = particles as u64 * SNAPSHOT_BYTES_PER_PARTICLE * snapshots;
    let checkpoints = 2 * checkpoint;
    let mb = |b: u64| b as f64 / 1e6;
    (data + checkpoints > free).then(|| {
        let (free, dir) = (mb(free), dir.display());
        let stops = format!("a run that fills the disk stops, and {resume} continues it once space is freed");
        if snapshots > 0 {
            format!(
                "{snapshots} more snapshots of {particles} particles take up to {:.1} MB uncompressed, its checkpoints up to {:.1} MB \
                 (two while one replaces the other), and {free:.1} MB are free on {dir}; {stops} ({none} writes no snapshots)",
                mb(data),
                mb(checkpoints)
            )
        } else {
            format!(
                "the run's checkpoints of {particles} particles take up to {:.1} MB (two while one replaces the other) \
                 and {free:.1} MB are free on {dir}; {stops}",
                mb(checkpoints)
            )
        }
    })
}

fn file_len(path: &Path) -> Result<u64, OutputError> {
    std::fs::metadata(path).map(|m| m.len()).map_err(|source| OutputError::Io { path: path.to_path_buf(), source })
}
