//! The run loop shared by the CLI and Python: build the case, step to t_end, sample the gauges
//! and write snapshots at their intervals, and report progress. A run that fails still leaves a
//! readable file: the last flush holds everything up to the last snapshot, and the `status`
//! attribute says why it stopped. At every output interval, and when interrupted, a run writes a
//! checkpoint that [`resume`] continues from (`output/checkpoint.rs`).

use crate::case::{BuiltCase, Case, CaseError, GaugeDef, GaugeKind};
use crate::gpu_run::GpuStepper;
pub use crate::output::RUN_FORMAT_VERSION;
use crate::output::{checkpoint_path, Checkpoint, CheckpointSize, GaugeValues, LoopState, OutputError, RunWriter};
use sph_core::measure::gauges::point_values;
use sph_core::{SimError, Simulation};
use std::path::{Path, PathBuf};
use std::time::Instant;

pub use crate::output::RunTiming;

#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error(transparent)]
    Case(#[from] CaseError),
    #[error(transparent)]
    Simulation(#[from] SimError),
    #[error(transparent)]
    Output(#[from] OutputError),
    /// The progress callback asked to stop (Ctrl-C in Python, for instance).
    #[error("interrupted at t = {time:.6} s: {reason}")]
    Interrupted { time: f64, reason: String },
    #[error("cannot resume the run in {dir}: {reason}")]
    Resume { dir: PathBuf, reason: String },
    /// An interrupted run whose checkpoint could not be written.
    #[error("{0}; and its checkpoint could not be written: {1}")]
    Checkpoint(Box<RunError>, String),
    /// The GPU backend stopped (or cannot run the case).
    #[error("{error} (at t = {time:.6} s, step {steps})")]
    Gpu { error: sph_gpu::GpuError, time: f64, steps: u64 },
}

/// What the progress callback tells the run loop.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Control {
    Continue,
    /// Stop now, flush what was computed, and fail with [`RunError::Interrupted`] and this reason.
    Stop(String),
}

/// Where and what to write.
#[derive(Clone, Debug)]
pub struct RunOptions {
    /// Folder of the output files.
    pub out_dir: PathBuf,
    /// Write particle snapshots (gauges and statistics are always written).
    pub snapshots: bool,
}

/// Handed to the progress callback after every step.
#[derive(Clone, Copy, Debug)]
pub struct Progress {
    /// s.
    pub time: f64,
    /// s.
    pub t_end: f64,
    pub steps: u64,
    pub particles: usize,
    /// Last step, s.
    pub dt: f64,
    /// s since the start of the loop.
    pub wall_s: f64,
    /// Snapshots the run still writes on its way to t_end (0 when it writes none;
    /// [`crate::output::snapshots_after`]).
    pub snapshots_left: u64,
    /// A bound of one checkpoint of the run as it stands, bytes
    /// ([`crate::output::CheckpointSize::bytes`]; written at every output interval and when
    /// the run is interrupted).
    pub checkpoint_bytes: u64,
}

/// What a run did.
#[derive(Clone, Debug, PartialEq)]
pub struct RunSummary {
    pub case_name: String,
    pub particles_initial: usize,
    pub particles_final: usize,
    pub fluid_initial: u64,
    pub steps: u64,
    /// s.
    pub sim_time: f64,
    pub timing: RunTiming,
    pub particle_steps: u64,
    /// Per reason: out of domain, density out of range, displacement.
    pub removed: [u64; 3],
    pub dt_clamped: u64,
    /// Σ over steps of the fluid particles the mDBC v2 penetration control corrected; `None`
    /// when it is off.
    pub no_penetration: Option<u64>,
    pub output: PathBuf,
    pub xdmf: PathBuf,
    /// Per floating body (empty without bodies).
    pub bodies: Vec<BodySummary>,
    /// Wall time spent in the rigid-body coupling (rapier and the contact law), s.
    pub coupling_wall_s: f64,
    /// Where the steps ran: `cpu`, or `gpu: <adapter>, <bytes> B/particle`.
    pub backend: String,
}

/// What a floating body went through.
#[derive(Clone, Debug, PartialEq)]
pub struct BodySummary {
    pub name: String,
    /// kg.
    pub mass: f64,
    /// The impact force as Stolle et al. (2018) define it, m·max|a_x| (N), and when (s).
    pub impact_force_x: f64,
    pub impact_time: f64,
    /// The same from the velocity samples (m·max|Δv_x/Δt| at `coupling.sample_interval`, as an
    /// accelerometer sampled at that rate would read it), N, and when (s).
    pub impact_force_x_sampled: f64,
    pub impact_time_sampled: f64,
    /// The largest contact force from each partner that touched it: (name, N, s).
    pub contact_peaks: Vec<(String, f64, f64)>,
    /// Centre of mass at the end, m.
    pub final_position: [f64; 3],
    /// Yaw (rotation about z, deg) at the sample nearest to the impact.
    pub impact_yaw_deg: f64,
}

impl RunSummary {
    pub fn particle_steps_per_s(&self) -> f64 {
        self.particle_steps as f64 / self.timing.wall_s.max(1e-12)
    }

    pub fn particle_steps_per_cpu_s(&self) -> f64 {
        self.particle_steps as f64 / self.timing.cpu_s.max(1e-12)
    }

    pub fn removed_total(&self) -> u64 {
        self.removed.iter().sum()
    }
}

/// A run that stopped early: the error, and what had been done and written by then.
#[derive(Debug)]
pub struct RunFailure {
    pub error: RunError,
    /// Boxed: a summary is large, and every `Result` of a run carries room for its error.
    pub summary: Option<Box<RunSummary>>,
}

impl std::fmt::Display for RunFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", self.error)?;
        if let Some(s) = &self.summary {
            write!(f, "\nresults up to t = {:.6} s ({} steps) are in {}", s.sim_time, s.steps, s.output.display())?;
        }
        Ok(())
    }
}

impl std::error::Error for RunFailure {}

/// Sample every gauge on the (refreshed) state.
pub fn sample_gauges(sim: &Simulation, gauges: &[GaugeDef]) -> GaugeValues {
    let ctx = sim.measure_context();
    gauges
        .iter()
        .map(|g| match &g.kind {
            GaugeKind::Depth(d) => {
                let z = d.surface(&ctx);
                vec![z, z - d.bottom]
            }
            GaugeKind::Point { position, attached } => match point_values(&ctx, attached.map_or(*position, |o| sim.poses()[o as usize].place(*position))) {
                Some(v) => vec![v.pressure, v.density, v.velocity[0], v.velocity[1], v.velocity[2]],
                None => vec![f64::NAN; 5],
            },
            GaugeKind::Force { object, region } => {
                let f = sim.force_on(*object, *region);
                vec![f.pressure[0], f.pressure[1], f.pressure[2], f.viscous[0], f.viscous[1], f.viscous[2]]
            }
        })
        .collect()
}

/// CPU time of this process so far (user + system, all threads), s.
pub fn cpu_time_s() -> f64 {
    // SAFETY: getrusage only writes the struct it is given.
    let mut u: libc::rusage = unsafe { std::mem::zeroed() };
    if unsafe { libc::getrusage(libc::RUSAGE_SELF, &mut u) } != 0 {
        return f64::NAN;
    }
    let t = |v: libc::timeval| v.tv_sec as f64 + v.tv_usec as f64 * 1e-6;
    t(u.ru_utime) + t(u.ru_stime)
}

/// `progress`, and after the first step (the output folder made, the particles counted) one call
/// of `warn` where the snapshots the run still writes into `dir` ([`Progress::snapshots_left`])
/// and its checkpoints ([`Progress::checkpoint_bytes`]) may not fit in its free space
/// ([`crate::output::disk_warning`], whose advice `resume` and `no_snapshots` word in the
/// caller's terms). For fresh and resumed runs, with or without snapshots, the CLI and Python
/// alike.
pub fn with_disk_check<'a>(
    dir: &'a Path,
    resume: &'a str,
    no_snapshots: &'a str,
    mut warn: impl FnMut(String) + 'a,
    progress: &'a mut dyn FnMut(&Progress) -> Control,
) -> impl FnMut(&Progress) -> Control + 'a {
    let mut checked = false;
    move |p: &Progress| {
        if !checked {
            checked = true;
            let free = crate::output::free_bytes(dir).ok();
            if let Some(w) =
                free.and_then(|free| crate::output::disk_warning(p.particles, p.snapshots_left, p.checkpoint_bytes, free, dir, resume, no_snapshots))
            {
                warn(w);
            }
        }
        progress(p)
    }
}

/// Run `case` to its t_end, writing into `opts.out_dir`, calling `progress` after every step.
pub fn run(case: &Case, opts: &RunOptions, progress: &mut dyn FnMut(&Progress) -> Control) -> Result<RunSummary, RunFailure> {
    let built = case.build().map_err(|e| RunFailure { error: e.into(), summary: None })?;
    run_built(case, built, opts, progress)
}

/// How the GPU backend's interaction pass visits the pairs (`interaction.wgsl`), whatever the case asks.
const GPU_PAIRS: &str = "gather";

/// Run `case` on the GPU backend (`crate::gpu_run`): the same loop, gauges, output file and
/// checkpoints as [`run`].
pub fn run_gpu(case: &Case, opts: &RunOptions, progress: &mut dyn FnMut(&Progress) -> Control) -> Result<RunSummary, RunFailure> {
    let fail = |error: RunError| RunFailure { error, summary: None };
    let inputs = case.build_inputs().map_err(|e| fail(e.into()))?;
    let gpu = sph_gpu::GpuSimulation::new(inputs.params, inputs.particles, inputs.objects, inputs.rest)
        .map_err(|error| fail(RunError::Gpu { error, time: 0.0, steps: 0 }))?;
    let built = case.build().map_err(|e| fail(e.into()))?;
    let writer = RunWriter::create(&opts.out_dir, case, &built).map_err(|e| fail(e.into()))?;
    let _ = std::fs::remove_file(checkpoint_path(&opts.out_dir, &case.file.name));
    let stepper = GpuStepper::new(gpu, &built.simulation).map_err(fail)?;
    writer.set_backend(&stepper.describe(), GPU_PAIRS, "none").map_err(|e| fail(e.into()))?;
    let cursor = Cursor { next_gauge: built.gauge_interval, next_out: built.output_interval, last_out: 0.0 };
    let mut state = Loop::new(case, built, writer, opts, cursor, (0.0, 0.0)).map_err(fail)?;
    state.gpu = Some(stepper);
    state.finish(opts, progress, true)
}

/// Run an already built case (as [`run`] does after [`Case::build`]).
pub fn run_built(case: &Case, built: BuiltCase, opts: &RunOptions, progress: &mut dyn FnMut(&Progress) -> Control) -> Result<RunSummary, RunFailure> {
    let writer = RunWriter::create(&opts.out_dir, case, &built).map_err(|e| RunFailure { error: e.into(), summary: None })?;
    // A checkpoint left by an earlier run in this folder belongs to a file just replaced.
    let _ = std::fs::remove_file(checkpoint_path(&opts.out_dir, &case.file.name));
    let cursor = Cursor { next_gauge: built.gauge_interval, next_out: built.output_interval, last_out: 0.0 };
    let state = Loop::new(case, built, writer, opts, cursor, (0.0, 0.0)).map_err(|error| RunFailure { error, summary: None })?;
    state.finish(opts, progress, true)
}

/// Continue the run in `dir` from its checkpoint (`<dir>/<name>.checkpoint.h5`, written at every
/// output interval and when a run is interrupted): the case as it was run, the same output file
/// (what it got after the checkpoint is dropped), and, on the same thread count, bit for bit the
/// results an uninterrupted run gives.
pub fn resume(dir: &Path, progress: &mut dyn FnMut(&Progress) -> Control) -> Result<RunSummary, RunFailure> {
    let fail = |error: RunError| RunFailure { error, summary: None };
    let no = |reason: String| fail(RunError::Resume { dir: dir.to_path_buf(), reason });
    let entries = std::fs::read_dir(dir).map_err(|e| no(e.to_string()))?;
    let mut found: Vec<PathBuf> = entries.filter_map(|e| e.ok().map(|e| e.path())).filter(|p| p.to_string_lossy().ends_with(".checkpoint.h5")).collect();
    found.sort();
    let path = match found.as_slice() {
        [one] => one.clone(),
        [] => return Err(no("it holds no checkpoint (*.checkpoint.h5): runs write one at every output interval and when interrupted".into())),
        many => return Err(no(format!("it holds several checkpoints: {many:?}"))),
    };
    let ck = Checkpoint::read(&path).map_err(|e| fail(e.into()))?;
    let case = Case::from_text_in(&ck.case_toml, &ck.case_origin, ck.case_dir.clone()).map_err(|e| fail(e.into()))?;
    let mut built = case.build().map_err(|e| fail(e.into()))?;
    let initial = built.simulation.particles().len();
    let removed = ck.sim.removed_log.len();
    if built.simulation.body_dynamics().is_some() && ck.sim.bodies.is_none() {
        return Err(no(format!("{} has no body state (/bodies/state) and the case has floating bodies", path.display())));
    }
    built.simulation.restore(ck.sim).map_err(|e| fail(e.into()))?;
    // A GPU run continues on the GPU, from the particle set as it lay there.
    let stepper = match ck.gpu {
        None => None,
        Some(g) => {
            let inputs = case.build_inputs().map_err(|e| fail(e.into()))?;
            let gpu_fail = |error, time| fail(RunError::Gpu { error, time, steps: 0 });
            let mut gpu = sph_gpu::GpuSimulation::new(inputs.params, inputs.particles, inputs.objects, inputs.rest).map_err(|e| gpu_fail(e, 0.0))?;
            let time = g.time;
            gpu.restore(g).map_err(|e| gpu_fail(e, time))?;
            Some(GpuStepper::resumed(gpu, &built.simulation).map_err(fail)?)
        }
    };
    let r = &ck.run;
    let writer = RunWriter::reopen(dir, &case, &built, r.gauge_rows as usize, r.snapshots as usize, removed).map_err(|e| fail(e.into()))?;
    // What this process runs with (a resumed run may meet another DEBRIS_SPH_PAIRS or CPU).
    match &stepper {
        Some(g) => writer.set_backend(&g.describe(), GPU_PAIRS, "none"),
        None => writer.set_cpu_backend(&built.simulation),
    }
    .map_err(|e| fail(e.into()))?;
    let opts = RunOptions { out_dir: dir.to_path_buf(), snapshots: r.snapshots_on };
    let cursor = Cursor { next_gauge: r.next_gauge, next_out: r.next_out, last_out: r.last_out };
    let mut state = Loop::new(&case, built, writer, &opts, cursor, (r.wall_s, r.cpu_s)).map_err(fail)?;
    state.particles_initial = initial;
    state.gpu = stepper;
    state.finish(&opts, progress, false)
}

/// The next gauge sample and output times and the time of the last output, s.
#[derive(Clone, Copy, Debug)]
struct Cursor {
    next_gauge: f64,
    next_out: f64,
    last_out: f64,
}

/// Where checkpoints go and the case text they carry.
struct CheckpointTarget {
    path: PathBuf,
    case_toml: String,
    case_origin: String,
    case_dir: Option<PathBuf>,
    /// The bytes of a checkpoint that do not scale with the particles: the case text, its
    /// origin and folder, and the floating bodies' state when the loop began.
    other_bytes: usize,
}

struct Loop {
    writer: RunWriter,
    built: BuiltCase,
    case_name: String,
    start: Instant,
    cpu0: f64,
    /// Wall and CPU time before a resume, s.
    before: (f64, f64),
    particles_initial: usize,
    cursor: Cursor,
    snapshots_on: bool,
    checkpoint: CheckpointTarget,
    /// The GPU backend, when the steps run there; `built.simulation` is then its mirror.
    gpu: Option<GpuStepper>,
}

impl Loop {
    fn new(case: &Case, built: BuiltCase, writer: RunWriter, opts: &RunOptions, cursor: Cursor, before: (f64, f64)) -> Result<Loop, RunError> {
        let case_toml = case.to_toml()?;
        // Absolute, so that a resume from another folder finds the case's data files.
        let case_dir = case.base_dir().map(|d| std::fs::canonicalize(d).unwrap_or_else(|_| d.to_path_buf()));
        let dir_text = case_dir.as_ref().map_or(String::new(), |d| d.display().to_string());
        let other_bytes = CheckpointSize::other_bytes(&built.simulation, &[&case_toml, &case.origin, &dir_text]);
        let checkpoint =
            CheckpointTarget { path: checkpoint_path(&opts.out_dir, &case.file.name), case_toml, case_origin: case.origin.clone(), case_dir, other_bytes };
        Ok(Loop {
            particles_initial: built.simulation.particles().len(),
            writer,
            built,
            case_name: case.file.name.clone(),
            start: Instant::now(),
            cpu0: cpu_time_s(),
            before,
            cursor,
            snapshots_on: opts.snapshots,
            checkpoint,
            gpu: None,
        })
    }

    /// One step, on the CPU or the GPU; its dt, s.
    fn step(&mut self) -> Result<f64, RunError> {
        match &mut self.gpu {
            Some(g) => g.step(&mut self.built.simulation),
            None => Ok(self.built.simulation.step()?.dt),
        }
    }

    /// Simulated time, s.
    fn time(&self) -> f64 {
        self.gpu.as_ref().map_or_else(|| self.built.simulation.time(), |g| g.time())
    }

    /// Make `built.simulation` current (from the GPU, for a GPU run) and refresh it for the
    /// gauges and snapshots.
    fn sync(&mut self) -> Result<(), RunError> {
        if let Some(g) = &mut self.gpu {
            g.sync(&mut self.built.simulation)?;
        }
        self.built.simulation.refresh()?;
        Ok(())
    }

    /// Run to t_end (`fresh`: from the start, with the initial sample and snapshot), then
    /// flush, and on an interruption write a checkpoint.
    fn finish(mut self, opts: &RunOptions, progress: &mut dyn FnMut(&Progress) -> Control, fresh: bool) -> Result<RunSummary, RunFailure> {
        match self.run(opts, progress, fresh) {
            Ok(()) => {
                let timing = self.timing();
                self.writer.flush(&self.built.simulation, &timing, "finished").map_err(|e| self.fail(e.into()))?;
                // A finished run has nothing to resume.
                let _ = std::fs::remove_file(&self.checkpoint.path);
                Ok(self.summary())
            }
            Err(error) => {
                let status = format!("failed: {error}");
                let timing = self.timing();
                // The error is reported either way; a failing flush must not hide it.
                let flushed = self.writer.flush(&self.built.simulation, &timing, &status).is_ok();
                if flushed && matches!(error, RunError::Interrupted { .. }) {
                    if let Err(e) = self.save_checkpoint() {
                        return Err(self.fail(RunError::Checkpoint(Box::new(error), e.to_string())));
                    }
                }
                Err(self.fail(error))
            }
        }
    }

    fn run(&mut self, opts: &RunOptions, progress: &mut dyn FnMut(&Progress) -> Control, fresh: bool) -> Result<(), RunError> {
        let (t_end, out_dt, gauge_dt) = (self.built.t_end, self.built.output_interval, self.built.gauge_interval);
        self.sync()?;
        if fresh {
            self.sample()?;
            if opts.snapshots {
                self.writer.snapshot(&self.built.simulation)?;
            }
            self.writer.flush(&self.built.simulation, &self.timing(), "running")?;
        }
        // The time of the last gauge sample this call took (the end takes one unless it is).
        let mut gauged_at = None;
        // Stop within half a step of t_end rather than take a sliver of a step.
        while self.time() < t_end - 1e-12 * t_end {
            let dt = self.step()?;
            let t = self.time();
            if t >= self.cursor.next_gauge {
                if self.gpu.is_none() {
                    self.sync()?;
                }
                self.sample()?;
                gauged_at = Some(t);
                self.cursor.next_gauge = next_after(t, gauge_dt);
            }
            if t >= self.cursor.next_out {
                self.sync()?;
                if opts.snapshots {
                    self.writer.snapshot(&self.built.simulation)?;
                }
                self.writer.flush(&self.built.simulation, &self.timing(), "running")?;
                self.cursor.next_out = next_after(t, out_dt);
                self.cursor.last_out = t;
                self.save_checkpoint()?;
            }
            let (steps, particles) = match &self.gpu {
                Some(g) => (g.steps(), g.particles()),
                None => (self.built.simulation.stats().steps, self.built.simulation.particles().len()),
            };
            let snapshots_left = if opts.snapshots { crate::output::snapshots_after(t, t_end, out_dt) } else { 0 };
            let checkpoint_bytes = self.checkpoint_size().bytes();
            let wall_s = self.start.elapsed().as_secs_f64() + self.before.0;
            let control = progress(&Progress { time: t, t_end, steps, particles, dt, wall_s, snapshots_left, checkpoint_bytes });
            if let Control::Stop(reason) = control {
                self.sync()?;
                return Err(RunError::Interrupted { time: t, reason });
            }
        }
        let t = self.time();
        self.sync()?;
        if t > self.cursor.last_out {
            if gauged_at != Some(t) {
                self.sample()?;
            }
            if opts.snapshots {
                self.writer.snapshot(&self.built.simulation)?;
            }
        }
        Ok(())
    }

    /// What the checkpoint of the present state holds, by count.
    fn checkpoint_size(&self) -> CheckpointSize {
        CheckpointSize::of(&self.built.simulation, self.gpu.as_ref().map_or(0, GpuStepper::slots), self.checkpoint.other_bytes)
    }

    /// Write the checkpoint of the current (flushed) state.
    fn save_checkpoint(&mut self) -> Result<(), RunError> {
        let target = &self.checkpoint;
        let timing = self.timing();
        let (gauge_rows, snapshots) = self.writer.written();
        let ck = Checkpoint {
            sim: self.built.simulation.state()?,
            case_toml: target.case_toml.clone(),
            case_origin: target.case_origin.clone(),
            case_dir: target.case_dir.clone(),
            gpu: self.gpu.as_ref().map(GpuStepper::state).transpose()?,
            run: LoopState {
                next_gauge: self.cursor.next_gauge,
                next_out: self.cursor.next_out,
                last_out: self.cursor.last_out,
                gauge_rows: gauge_rows as u64,
                snapshots: snapshots as u64,
                snapshots_on: self.snapshots_on,
                wall_s: timing.wall_s,
                cpu_s: timing.cpu_s,
                threads: timing.threads as u64,
            },
        };
        ck.write(&target.path)?;
        Ok(())
    }

    /// Sample the gauges: on the CPU state (refreshed by the caller), or on the GPU's.
    fn sample(&mut self) -> Result<(), RunError> {
        let values = match &mut self.gpu {
            Some(g) => g.sample_gauges(&self.built.gauges, &self.built.simulation)?,
            None => sample_gauges(&self.built.simulation, &self.built.gauges),
        };
        self.writer.record_gauges(self.time(), &values);
        Ok(())
    }

    fn timing(&self) -> RunTiming {
        RunTiming {
            wall_s: self.start.elapsed().as_secs_f64() + self.before.0,
            cpu_s: cpu_time_s() - self.cpu0 + self.before.1,
            threads: rayon::current_num_threads(),
        }
    }

    fn summary(&self) -> RunSummary {
        let s = &self.built.simulation;
        let st = s.stats();
        RunSummary {
            case_name: self.case_name.clone(),
            particles_initial: self.particles_initial,
            particles_final: s.particles().len(),
            fluid_initial: st.initial_fluid,
            steps: st.steps,
            sim_time: s.time(),
            timing: self.timing(),
            particle_steps: st.particle_steps,
            removed: st.removed,
            dt_clamped: st.dt_clamped,
            no_penetration: s.params().settings.no_penetration.then_some(st.no_penetration),
            output: self.writer.path().to_path_buf(),
            xdmf: self.writer.xdmf_path().to_path_buf(),
            bodies: body_summaries(s),
            coupling_wall_s: s.body_dynamics().and_then(|d| d.as_any().downcast_ref::<coupling::RigidBodies>()).map_or(0.0, |w| w.time_spent),
            backend: self.gpu.as_ref().map_or_else(|| "cpu".to_string(), |g| g.describe()),
        }
    }

    fn fail(&self, error: RunError) -> RunFailure {
        RunFailure { error, summary: Some(Box::new(self.summary())) }
    }
}

/// The first multiple of `interval` after `t`.
fn next_after(t: f64, interval: f64) -> f64 {
    ((t / interval).floor() + 1.0) * interval
}

/// The output folder a run of `case` uses by default: `out/<case name>`.
pub fn default_out_dir(case: &Case) -> PathBuf {
    Path::new("out").join(&case.file.name)
}

/// The bodies' summaries from the coupling's records.
pub fn body_summaries(sim: &Simulation) -> Vec<BodySummary> {
    let Some(w) = sim.body_dynamics().and_then(|d| d.as_any().downcast_ref::<coupling::RigidBodies>()) else { return Vec::new() };
    let r = w.records();
    let names = r.object_names();
    (0..r.body_count())
        .map(|k| {
            let p = r.peaks(k);
            let coupling::Peak { value: ax, time: t } = p.ax_extreme();
            let contact_peaks = p
                .contact_max
                .iter()
                .enumerate()
                .filter(|(_, (peak, _))| peak.value.is_finite() && peak.value > 0.0)
                .map(|(o, (peak, _))| (names[o].clone(), peak.value, peak.time))
                .collect();
            let final_position = r.samples(k).last().map_or([f64::NAN; 3], |s| s.position);
            let (a_s, t_s) = coupling::records::sampled_peak_ax(r.samples(k));
            let impact_yaw_deg = r.samples(k).iter().min_by(|a, b| (a.time - t).abs().total_cmp(&(b.time - t).abs())).map_or(f64::NAN, |s| {
                let [w, x, y, z] = s.quaternion;
                (2.0 * (w * z + x * y)).atan2(1.0 - 2.0 * (y * y + z * z)).to_degrees()
            });
            BodySummary {
                impact_yaw_deg,
                name: r.body_name(k).to_string(),
                mass: w.mass(k),
                impact_force_x: w.mass(k) * ax.abs(),
                impact_time: t,
                impact_force_x_sampled: w.mass(k) * a_s,
                impact_time_sampled: t_s,
                contact_peaks,
                final_position,
            }
        })
        .collect()
}
