//! Checkpoints: `<out>/<case name>.checkpoint.h5`, the state a run needs to continue bit for bit
//! (`debris-sph run --resume OUT`): the simulation's evolving state (`sph_core::SimState`: the
//! particles in cell order, time, counters, removed particles, the Verlet state at n−1, every
//! object's pose, and the floating bodies' dynamics: the rapier world with its contacts and the
//! bodies' records, as CBOR bytes in `/bodies/state`; for a GPU run, the GPU's particle set as
//! it lies in memory in `/gpu`), the case
//! as run (every key, overrides applied) and where the run loop and its output file stood.
//!
//! Written at every output interval and when a run is interrupted (SIGINT, SIGTERM, a Python
//! KeyboardInterrupt), into a temporary file renamed over the previous checkpoint, so that a
//! kill at any moment leaves either the old or the new checkpoint whole, never a torn one.

use super::hdf5_file::{set_f64, set_str, set_u64};
use super::OutputError;
use hdf5::types::VarLenUnicode;
use hdf5::{File, Group, H5Type};
use ndarray::{ArrayView1, ArrayView2};
use sph_core::boundary::motion::Pose;
use sph_core::soa::Soa3;
use sph_core::watchdog::{RemovalReason, RemovedParticle};
use sph_core::{ParticleKind, Particles, SimState, Stats};
use sph_gpu::{GpuState, GpuStats};
use std::path::{Path, PathBuf};

/// Version of the checkpoint layout (root attribute `format_version`).
pub const CHECKPOINT_FORMAT_VERSION: u64 = 2;

/// Where the run loop and its output file stood at the checkpoint.
#[derive(Clone, Debug, PartialEq)]
pub struct LoopState {
    /// Next gauge sample and output times, s; time of the last output, s.
    pub next_gauge: f64,
    pub next_out: f64,
    pub last_out: f64,
    /// Gauge rows and particle snapshots in the run file at the checkpoint.
    pub gauge_rows: u64,
    pub snapshots: u64,
    /// Whether the run writes particle snapshots.
    pub snapshots_on: bool,
    /// Wall and CPU time spent so far, s.
    pub wall_s: f64,
    pub cpu_s: f64,
    /// Worker threads of the run (bit-for-bit continuation needs the same count).
    pub threads: u64,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Checkpoint {
    pub sim: SimState,
    /// The case as run, as TOML; where it came from; the folder its relative paths are read from.
    pub case_toml: String,
    pub case_origin: String,
    pub case_dir: Option<PathBuf>,
    pub run: LoopState,
    /// For a GPU run: the GPU's own state (`sim` is then its CPU mirror's, which the output
    /// file is written from).
    pub gpu: Option<GpuState>,
}

/// What a checkpoint holds, by count, for [`CheckpointSize::bytes`]: the bound of its file
/// that the disk check of a run adds to its snapshots (`run::with_disk_check`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CheckpointSize {
    /// Particles of the simulation (of its CPU mirror, for a GPU run).
    pub particles: usize,
    /// Whether the Verlet integrator's state at n−1 is kept (it is empty for the symplectic one).
    pub verlet: bool,
    /// Slots of the GPU's particle set (0 for a CPU run).
    pub gpu_slots: usize,
    /// Particles in the removed-particle log.
    pub removed: usize,
    /// Objects, one pose each.
    pub objects: usize,
    /// The case text, its origin and folder, and the floating bodies' state, bytes.
    pub other_bytes: usize,
}

/// Bytes per particle of `/particles`: id u32, kind u8, object u16, position 3 × f64, velocity
/// 3 × f32, density f32; with Verlet also velocity and density at n−1, 4 × f32.
pub const CHECKPOINT_BYTES_PER_PARTICLE: u64 = 4 + 1 + 2 + 24 + 12 + 4;
const VERLET_BYTES_PER_PARTICLE: u64 = 16;
/// Bytes per slot of `/gpu`: pos and vel 4 × f32 each, cell and id u32; with Verlet prev 4 × f32.
const GPU_BYTES_PER_SLOT: u64 = 16 + 16 + 4 + 4;
/// Bytes per removed particle of `/removed`: id u32, object u16, time f64, position 3 × f64,
/// density f32, reason u8.
const REMOVED_BYTES: u64 = 4 + 2 + 8 + 24 + 4 + 1;
/// HDF5's share of a checkpoint besides the data counted (superblock, groups, dataset headers,
/// the attributes but the case text): 15.8–28.1 KB in the runs of `tests/output.rs`
/// (`the_checkpoint_bound_holds_the_checkpoint_a_run_writes`), bounded by this.
const CHECKPOINT_METADATA_BYTES: u64 = 64 * 1024;

impl CheckpointSize {
    /// The counts of a checkpoint of `sim` as it stands, for a GPU run with `gpu_slots` slots
    /// (0 on the CPU); `other_bytes` as [`CheckpointSize::other_bytes`].
    pub fn of(sim: &sph_core::Simulation, gpu_slots: usize, other_bytes: usize) -> Self {
        CheckpointSize {
            particles: sim.particles().len(),
            verlet: matches!(sim.params().settings.integrator, sph_core::Integrator::Verlet { .. }),
            gpu_slots,
            removed: sim.removed_log().len(),
            objects: sim.poses().len(),
            other_bytes,
        }
    }

    /// The bytes of `texts` (the case text, origin and folder) and of the floating bodies'
    /// state of `sim` as it stands (serialised once here: a run measures it when it begins, and
    /// it changes only by the contacts it records).
    pub fn other_bytes(sim: &sph_core::Simulation, texts: &[&str]) -> usize {
        let bodies = sim.body_dynamics().and_then(|d| d.save_state().ok()).map_or(0, |b| b.len());
        texts.iter().map(|t| t.len()).sum::<usize>() + bodies
    }

    /// An upper bound of the checkpoint's file, bytes: its datasets, which are stored whole
    /// (contiguous, uncompressed), and [`CHECKPOINT_METADATA_BYTES`].
    pub fn bytes(&self) -> u64 {
        let verlet = if self.verlet { VERLET_BYTES_PER_PARTICLE } else { 0 };
        self.particles as u64 * (CHECKPOINT_BYTES_PER_PARTICLE + verlet)
            + self.gpu_slots as u64 * (GPU_BYTES_PER_SLOT + verlet)
            + self.removed as u64 * REMOVED_BYTES
            + self.objects as u64 * POSE_WIDTH as u64 * 8
            + self.other_bytes as u64
            + CHECKPOINT_METADATA_BYTES
    }
}

/// The checkpoint of the run of case `name` in `dir`.
pub fn checkpoint_path(dir: &Path, name: &str) -> PathBuf {
    dir.join(format!("{name}.checkpoint.h5"))
}

impl Checkpoint {
    /// Write to `path` atomically (a temporary file beside it, then a rename). Where that
    /// fails (a full disk, say), the temporary file is removed and `path` keeps the checkpoint
    /// written before.
    pub fn write(&self, path: &Path) -> Result<(), OutputError> {
        let tmp = path.with_extension("h5.tmp");
        let written = (|| {
            let e = |error| OutputError::Hdf5 { path: tmp.clone(), error };
            {
                let f = File::create(&tmp).map_err(e)?;
                self.write_into(&f).map_err(e)?;
                f.flush().map_err(e)?;
            }
            std::fs::rename(&tmp, path).map_err(|source| OutputError::Io { path: path.to_path_buf(), source })
        })();
        if written.is_err() && tmp.is_file() {
            let _ = std::fs::remove_file(&tmp);
        }
        written
    }

    fn write_into(&self, f: &File) -> hdf5::Result<()> {
        set_str(f, "format", "debris-sph checkpoint")?;
        set_u64(f, "format_version", CHECKPOINT_FORMAT_VERSION)?;
        set_str(f, "code_version", env!("CARGO_PKG_VERSION"))?;
        set_str(f, "case_toml", &self.case_toml)?;
        set_str(f, "case_origin", &self.case_origin)?;
        set_str(f, "case_dir", &self.case_dir.as_ref().map_or(String::new(), |d| d.display().to_string()))?;
        let s = &self.sim;
        set_f64(f, "time", s.time)?;

        let r = f.create_group("run")?;
        let l = &self.run;
        for (k, v) in [("next_gauge", l.next_gauge), ("next_out", l.next_out), ("last_out", l.last_out), ("wall_s", l.wall_s), ("cpu_s", l.cpu_s)] {
            set_f64(&r, k, v)?;
        }
        for (k, v) in [("gauge_rows", l.gauge_rows), ("snapshots", l.snapshots), ("snapshots_on", l.snapshots_on as u64), ("threads", l.threads)] {
            set_u64(&r, k, v)?;
        }

        let st = f.create_group("stats")?;
        let t = &s.stats;
        for (k, v) in [
            ("steps", t.steps),
            ("dt_clamped", t.dt_clamped),
            ("particle_steps", t.particle_steps),
            ("initial_fluid", t.initial_fluid),
            ("no_penetration", t.no_penetration),
        ] {
            set_u64(&st, k, v)?;
        }
        for (i, v) in t.removed.iter().enumerate() {
            set_u64(&st, &format!("removed_{}", i + 1), *v)?;
        }
        set_f64(&st, "dt_smallest", t.dt_smallest)?;
        set_f64(&st, "dt_largest", t.dt_largest)?;
        set_u64(&st, "verlet_since_euler", s.verlet_since_euler as u64)?;

        let p = &s.particles;
        let g = f.create_group("particles")?;
        put(&g, "id", &p.id)?;
        put(&g, "kind", &p.kind.iter().map(|&k| k as u8).collect::<Vec<_>>())?;
        put(&g, "object", &p.object)?;
        put3(&g, "position", &p.pos)?;
        put3(&g, "velocity", &p.vel)?;
        put(&g, "density", &p.rho)?;
        put3(&g, "verlet_velocity_m1", &s.verlet_vel_m1)?;
        put(&g, "verlet_density_m1", &s.verlet_rho_m1)?;

        let o = f.create_group("objects")?;
        let poses: Vec<f64> = s.poses.iter().flat_map(pose_row).collect();
        let pd = o.new_dataset_builder().with_data(ArrayView2::from_shape((s.poses.len(), POSE_WIDTH), &poses).unwrap()).create("pose")?;
        set_str(&pd, "columns", "rotation (row-major, 9), centre (3, m), offset (3, m), angular velocity (3, rad/s), angular acceleration (3, rad/s^2), velocity (3, m/s), acceleration (3, m/s^2)")?;
        if let Some(bytes) = &s.bodies {
            let b = f.create_group("bodies")?;
            let d = b.new_dataset_builder().with_data(ArrayView1::from(&bytes[..])).create("state")?;
            set_str(&d, "encoding", "CBOR: the rapier world (serde) and the bodies' records")?;
        }

        set_str(f, "backend", if self.gpu.is_some() { "gpu" } else { "cpu" })?;
        if let Some(g) = &self.gpu {
            let grp = f.create_group("gpu")?;
            let n = g.id.len();
            grp.new_dataset_builder().with_data(ArrayView2::from_shape((n, 4), &g.pos).unwrap()).create("pos")?;
            grp.new_dataset_builder().with_data(ArrayView2::from_shape((n, 4), &g.vel).unwrap()).create("vel")?;
            put(&grp, "cell", &g.cell)?;
            put(&grp, "id", &g.id)?;
            set_str(&grp, "description", "set B of the GPU in slot order: pos = position relative to the cell corner (m) and density, vel = velocity and P/rho, cell, id word (id, code, removed bit); under Verlet prev = velocity and density at n - 1")?;
            if !g.prev.is_empty() {
                grp.new_dataset_builder().with_data(ArrayView2::from_shape((n, 4), &g.prev).unwrap()).create("prev")?;
            }
            set_u64(&grp, "since_euler", g.since_euler as u64)?;
            set_f64(&grp, "time", g.time)?;
            let t = &g.stats;
            for (k, v) in [
                ("steps", t.steps),
                ("particle_steps", t.particle_steps),
                ("dt_clamped", t.dt_clamped),
                ("removed", t.removed),
                ("initial_fluid", t.initial_fluid),
                ("no_penetration", t.no_penetration),
            ] {
                set_u64(&grp, k, v)?;
            }
        }

        let rm = f.create_group("removed")?;
        let log = &s.removed_log;
        put(&rm, "id", &log.iter().map(|x| x.id).collect::<Vec<_>>())?;
        put(&rm, "object", &log.iter().map(|x| x.object).collect::<Vec<_>>())?;
        put(&rm, "time", &log.iter().map(|x| x.time).collect::<Vec<_>>())?;
        put(&rm, "position", &log.iter().flat_map(|x| x.pos).collect::<Vec<_>>())?;
        put(&rm, "density", &log.iter().map(|x| x.rho).collect::<Vec<_>>())?;
        put(&rm, "reason", &log.iter().map(|x| x.reason as u8).collect::<Vec<_>>())?;
        Ok(())
    }

    /// Read a checkpoint written by [`Checkpoint::write`].
    pub fn read(path: &Path) -> Result<Checkpoint, OutputError> {
        let f = File::open(path).map_err(|error| OutputError::Hdf5 { path: path.to_path_buf(), error })?;
        Self::read_from(&f).map_err(|error| OutputError::Hdf5 { path: path.to_path_buf(), error })
    }

    fn read_from(f: &File) -> hdf5::Result<Checkpoint> {
        let format = get_str(f, "format")?;
        let version: u64 = f.attr("format_version")?.read_scalar()?;
        if format != "debris-sph checkpoint" || version != CHECKPOINT_FORMAT_VERSION {
            return Err(hdf5::Error::from(format!("not a debris-sph checkpoint of format {CHECKPOINT_FORMAT_VERSION} (format '{format}', version {version})")));
        }
        let f64a = |g: &Group, k: &str| -> hdf5::Result<f64> { g.attr(k)?.read_scalar() };
        let u64a = |g: &Group, k: &str| -> hdf5::Result<u64> { g.attr(k)?.read_scalar() };
        let r = f.group("run")?;
        let run = LoopState {
            next_gauge: f64a(&r, "next_gauge")?,
            next_out: f64a(&r, "next_out")?,
            last_out: f64a(&r, "last_out")?,
            gauge_rows: u64a(&r, "gauge_rows")?,
            snapshots: u64a(&r, "snapshots")?,
            snapshots_on: u64a(&r, "snapshots_on")? != 0,
            wall_s: f64a(&r, "wall_s")?,
            cpu_s: f64a(&r, "cpu_s")?,
            threads: u64a(&r, "threads")?,
        };
        let st = f.group("stats")?;
        let mut removed = [0u64; 3];
        for (i, v) in removed.iter_mut().enumerate() {
            *v = u64a(&st, &format!("removed_{}", i + 1))?;
        }
        let stats = Stats {
            steps: u64a(&st, "steps")?,
            dt_clamped: u64a(&st, "dt_clamped")?,
            dt_smallest: f64a(&st, "dt_smallest")?,
            dt_largest: f64a(&st, "dt_largest")?,
            particle_steps: u64a(&st, "particle_steps")?,
            removed,
            initial_fluid: u64a(&st, "initial_fluid")?,
            // Checkpoints written before the penetration control existed lack it.
            no_penetration: u64a(&st, "no_penetration").unwrap_or(0),
        };
        let g = f.group("particles")?;
        let kind = get::<u8>(&g, "kind")?
            .into_iter()
            .map(|k| match k {
                0 => Ok(ParticleKind::Fluid),
                1 => Ok(ParticleKind::Boundary),
                2 => Ok(ParticleKind::Floating),
                _ => Err(hdf5::Error::from(format!("particle kind code {k} is not 0, 1 or 2"))),
            })
            .collect::<hdf5::Result<Vec<_>>>()?;
        let particles = Particles {
            id: get(&g, "id")?,
            kind,
            object: get(&g, "object")?,
            pos: get3(&g, "position")?,
            vel: get3(&g, "velocity")?,
            rho: get(&g, "density")?,
        };
        let rm = f.group("removed")?;
        let (ids, objects, times, pos, rhos, reasons) = (
            get::<u32>(&rm, "id")?,
            get::<u16>(&rm, "object")?,
            get::<f64>(&rm, "time")?,
            get::<f64>(&rm, "position")?,
            get::<f32>(&rm, "density")?,
            get::<u8>(&rm, "reason")?,
        );
        let removed_log = (0..ids.len())
            .map(|i| {
                let reason = RemovalReason::from_code(reasons[i]).ok_or_else(|| hdf5::Error::from(format!("removal reason code {} is unknown", reasons[i])))?;
                Ok(RemovedParticle { id: ids[i], object: objects[i], time: times[i], pos: [pos[3 * i], pos[3 * i + 1], pos[3 * i + 2]], rho: rhos[i], reason })
            })
            .collect::<hdf5::Result<Vec<_>>>()?;
        let sim = SimState {
            particles,
            time: f64a(f, "time")?,
            stats,
            removed_log,
            verlet_vel_m1: get3(&g, "verlet_velocity_m1")?,
            verlet_rho_m1: get(&g, "verlet_density_m1")?,
            verlet_since_euler: u64a(&st, "verlet_since_euler")? as u32,
            poses: get::<f64>(&f.group("objects")?, "pose")?.chunks_exact(POSE_WIDTH).map(pose_from_row).collect(),
            bodies: match f.group("bodies") {
                Ok(b) => Some(get::<u8>(&b, "state")?),
                Err(_) => None,
            },
        };
        let gpu = match f.group("gpu") {
            Err(_) => None,
            Ok(g) => Some(GpuState {
                pos: get(&g, "pos")?,
                vel: get(&g, "vel")?,
                cell: get(&g, "cell")?,
                id: get(&g, "id")?,
                // Checkpoints of symplectic runs (and of versions before the GPU ran Verlet)
                // have neither.
                prev: if g.link_exists("prev") { get(&g, "prev")? } else { Vec::new() },
                since_euler: u64a(&g, "since_euler").unwrap_or(0) as u32,
                time: f64a(&g, "time")?,
                stats: GpuStats {
                    steps: u64a(&g, "steps")?,
                    particle_steps: u64a(&g, "particle_steps")?,
                    dt_clamped: u64a(&g, "dt_clamped")?,
                    removed: u64a(&g, "removed")?,
                    initial_fluid: u64a(&g, "initial_fluid")?,
                    no_penetration: u64a(&g, "no_penetration").unwrap_or(0),
                },
            }),
        };
        let dir = get_str(f, "case_dir")?;
        Ok(Checkpoint {
            gpu,
            sim,
            case_toml: get_str(f, "case_toml")?,
            case_origin: get_str(f, "case_origin")?,
            case_dir: (!dir.is_empty()).then(|| PathBuf::from(dir)),
            run,
        })
    }
}

/// Values per pose in `/objects/pose`.
const POSE_WIDTH: usize = 27;

fn pose_row(p: &Pose) -> Vec<f64> {
    let mut r: Vec<f64> = p.rotation.iter().flatten().copied().collect();
    for v in [p.centre, p.offset, p.omega, p.alpha, p.velocity, p.acceleration] {
        r.extend_from_slice(&v);
    }
    r
}

fn pose_from_row(r: &[f64]) -> Pose {
    let v = |k: usize| [r[9 + 3 * k], r[10 + 3 * k], r[11 + 3 * k]];
    Pose {
        rotation: [[r[0], r[1], r[2]], [r[3], r[4], r[5]], [r[6], r[7], r[8]]],
        centre: v(0),
        offset: v(1),
        omega: v(2),
        alpha: v(3),
        velocity: v(4),
        acceleration: v(5),
    }
}

fn put<T: H5Type>(g: &Group, name: &str, v: &[T]) -> hdf5::Result<()> {
    g.new_dataset_builder().with_data(ArrayView1::from(v)).create(name).map(|_| ())
}

fn put3<T: H5Type + Copy + Default>(g: &Group, name: &str, v: &Soa3<T>) -> hdf5::Result<()> {
    let flat: Vec<T> = (0..v.len()).flat_map(|i| v.get(i)).collect();
    g.new_dataset_builder().with_data(ArrayView2::from_shape((v.len(), 3), &flat).unwrap()).create(name).map(|_| ())
}

fn get<T: H5Type>(g: &Group, name: &str) -> hdf5::Result<Vec<T>> {
    g.dataset(name)?.read_raw()
}

fn get3<T: H5Type + Copy + Default>(g: &Group, name: &str) -> hdf5::Result<Soa3<T>> {
    let flat: Vec<T> = g.dataset(name)?.read_raw()?;
    let mut out = Soa3::with_capacity(flat.len() / 3);
    for c in flat.chunks_exact(3) {
        out.push([c[0], c[1], c[2]]);
    }
    Ok(out)
}

fn get_str(loc: &hdf5::Location, name: &str) -> hdf5::Result<String> {
    Ok(loc.attr(name)?.read_scalar::<VarLenUnicode>()?.as_str().to_string())
}
