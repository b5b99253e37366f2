//! The `debris-sph` command line: `run` a case, print its `info` without running it, write a
//! `report` of a run, or run a `study`.

use anyhow::{Context, Result};
use clap::{Args, Parser, Subcommand};
use debris_sph::case::{BuiltCase, Case};
use debris_sph::run::{self, Progress, RunOptions, RunSummary};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::PathBuf;
use std::time::Instant;

#[derive(Parser)]
#[command(name = "debris-sph", version, about = "SPH for floating debris in extreme flows (DualSPHysics formulation)")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a case to its t_end and write <out>/<name>.h5 (+ .xdmf for ParaView), with a
    /// checkpoint at every output interval and on SIGINT/SIGTERM; or --resume an interrupted run.
    Run {
        /// Case file (TOML), e.g. cases/dambreak-3d.toml.
        #[arg(required_unless_present = "resume")]
        case: Option<PathBuf>,
        #[command(flatten)]
        set: Overrides,
        /// Output folder [default: out/<case name>].
        #[arg(long)]
        out: Option<PathBuf>,
        /// Do not write particle snapshots (gauges and statistics only).
        #[arg(long)]
        no_snapshots: bool,
        /// Continue the interrupted run in this output folder from its checkpoint (same case,
        /// same output file, same backend; on the same thread count the results equal an
        /// uninterrupted run's bit for bit).
        #[arg(long, value_name = "RUN_DIR", conflicts_with_all = ["case", "dp", "t_end", "keys", "out", "no_snapshots", "backend"])]
        resume: Option<PathBuf>,
        /// Where the steps run: `cpu` (sph-core), or `gpu` (sph-gpu through Vulkan: symplectic,
        /// DBC and mDBC walls, fixed or moving, floating bodies; the same HDF5 file and
        /// checkpoints as a CPU run).
        #[arg(long, value_enum, default_value_t = Backend::Cpu)]
        backend: Backend,
    },
    /// Print particle counts, h, c0, the first dt, memory and an estimated run time, without running.
    Info {
        #[command(flatten)]
        case: CaseArgs,
    },
    /// Write PNG plots and a markdown page of a run (Python with h5py, numpy and matplotlib:
    /// $DEBRIS_SPH_PYTHON, else the project's .venv, else python3).
    Report {
        /// The run's HDF5 file.
        run: PathBuf,
        /// Folder of the report [default: <run>_report beside the file].
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Run a family of cases and tabulate them.
    #[command(subcommand)]
    Study(Study),
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
enum Backend {
    Cpu,
    Gpu,
}

#[derive(Subcommand)]
enum Study {
    /// The position study of Stolle et al. (2018, Figure 5): the structure at d_i/4, d_i/2 and d_i
    /// from the body (d_i: their initial clear distance along x); impact force, time and
    /// orientation of each.
    Positions {
        #[command(flatten)]
        case: CaseArgs,
        /// The obstacle that is moved.
        #[arg(long, default_value = "structure")]
        structure: String,
        /// Output folder [default: out/<case name>-positions].
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// The speed–accuracy study: the case at several dp (and in formulation variants), a measure
    /// compared with the case's reference data and with the finest run, wall time beside it; a
    /// table (markdown, CSV), the observed order, a Pareto plot (PNG).
    Convergence {
        #[command(flatten)]
        case: CaseArgs,
        /// Particle spacings, m, comma-separated (e.g. 0.02,0.01,0.005).
        #[arg(long, value_delimiter = ',', required = true, allow_negative_numbers = true)]
        dps: Vec<f64>,
        /// What is compared: a gauge's name, front_x (the surge front) or body:NAME:x (a body's
        /// centre) [default: the measure of the case's first [[reference]], else its first gauge].
        #[arg(long, alias = "gauge")]
        measure: Option<String>,
        /// A formulation variant run beside the case, repeatable: 'NAME: key=value; key=value',
        /// e.g. --variant 'mdbc: formulation.boundary=mdbc' --variant 'alpha0.05: formulation.alpha=0.05'.
        #[arg(long = "variant")]
        variants: Vec<String>,
        /// Output folder [default: out/<case name>-convergence].
        #[arg(long)]
        out: Option<PathBuf>,
    },
}

#[derive(Args)]
struct CaseArgs {
    /// Case file (TOML), e.g. cases/dambreak-3d.toml.
    case: PathBuf,
    #[command(flatten)]
    set: Overrides,
}

impl CaseArgs {
    fn load(&self) -> Result<Case> {
        self.set.load(&self.case)
    }
}

/// What the command line sets on a case.
#[derive(Args)]
struct Overrides {
    /// Override the particle spacing dp, m.
    // A negative value is taken as the value (and refused by the case's check, which names it),
    // not as an unknown flag.
    #[arg(long, allow_negative_numbers = true)]
    dp: Option<f64>,
    /// Override the simulated time t_end, s.
    #[arg(long, allow_negative_numbers = true)]
    t_end: Option<f64>,
    /// Worker threads [default: all cores].
    #[arg(long)]
    threads: Option<usize>,
    /// Set any key of the case (repeatable), as the case file would: e.g.
    /// --set formulation.pairs=symmetric --set formulation.alpha=0.02 --set 'body[0].centre[0]=3.3'.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    keys: Vec<String>,
}

impl Overrides {
    fn set_threads(&self) -> Result<()> {
        if let Some(n) = self.threads {
            anyhow::ensure!(n > 0, "--threads must be at least 1");
            rayon::ThreadPoolBuilder::new().num_threads(n).build_global().context("cannot set up the thread pool")?;
        }
        Ok(())
    }

    fn load(&self, path: &std::path::Path) -> Result<Case> {
        self.set_threads()?;
        let mut case = Case::from_path(path)?;
        if let Some(dp) = self.dp {
            case.set_dp(dp, "--dp")?;
        }
        if let Some(t) = self.t_end {
            case.set_t_end(t, "--t-end")?;
        }
        let settings: Vec<(String, toml::Value)> = self
            .keys
            .iter()
            .map(|item| debris_sph::case::parse_setting(item).map_err(|why| anyhow::anyhow!("--set {why} (write --set KEY=VALUE)")))
            .collect::<Result<_>>()?;
        case.set_keys(&settings, "--set")?;
        Ok(case)
    }
}

fn main() {
    let cli = Cli::parse();
    if !matches!(cli.command, Command::Study(_)) {
        default_sigpipe();
    }
    let result = match cli.command {
        Command::Run { resume: Some(dir), set, .. } => cmd_resume(&dir, &set),
        Command::Run { case, set, out, no_snapshots, backend, .. } => {
            let case = CaseArgs { case: case.expect("clap requires a case without --resume"), set };
            match backend {
                Backend::Cpu => cmd_run(&case, out, no_snapshots),
                Backend::Gpu => cmd_run_gpu(&case, out, no_snapshots),
            }
        }
        Command::Info { case } => cmd_info(&case),
        Command::Report { run, out } => cmd_report(&run, out),
        Command::Study(Study::Positions { case, structure, out }) => cmd_study_positions(&case, &structure, out),
        Command::Study(Study::Convergence { case, dps, measure, variants, out }) => cmd_study_convergence(&case, &dps, measure, &variants, out),
    };
    if let Err(e) = result {
        eprintln!("error: {}", describe(&e));
        std::process::exit(1);
    }
}

/// The error and its causes, "outer: inner: …", each cause once: the library errors end their
/// message with their cause's (a caller printing only that message sees it) and give it as their
/// source too, which `{:#}` would print a second time.
fn describe(e: &anyhow::Error) -> String {
    let mut text = String::new();
    for cause in e.chain() {
        let m = cause.to_string();
        if !text.ends_with(&m) {
            if !text.is_empty() {
                text.push_str(": ");
            }
            text.push_str(&m);
        }
    }
    text
}

/// Set by SIGINT and SIGTERM: the run loop stops at the end of the step, flushes its file and
/// writes a checkpoint.
static SIGNALLED: std::sync::atomic::AtomicI32 = std::sync::atomic::AtomicI32::new(0);

extern "C" fn on_signal(sig: libc::c_int) {
    SIGNALLED.store(sig, std::sync::atomic::Ordering::SeqCst);
}

/// What a loop should do after a signal, if one came.
fn signal_control() -> run::Control {
    match SIGNALLED.load(std::sync::atomic::Ordering::SeqCst) {
        0 => run::Control::Continue,
        libc::SIGINT => run::Control::Stop("SIGINT".into()),
        sig => run::Control::Stop(format!("signal {sig}")),
    }
}

/// Writing to a closed pipe (`debris-sph info case.toml | head -3`) ends the process quietly, as
/// other command-line tools do, instead of a panic in `println!` (Rust ignores SIGPIPE, so the
/// write fails). `run` writes to stdout only once its file is finished; the studies print as they
/// go and keep the default, so that a closed pipe cannot cut them short.
fn default_sigpipe() {
    // SAFETY: restoring a signal's default disposition.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

fn catch_signals() {
    // SAFETY: the handler only stores to an atomic, which is async-signal-safe.
    unsafe {
        libc::signal(libc::SIGINT, on_signal as *const () as libc::sighandler_t);
        libc::signal(libc::SIGTERM, on_signal as *const () as libc::sighandler_t);
    }
}

/// A progress bar on stderr over simulated time up to `t_end` (s), in µs.
fn time_bar(t_end: f64) -> ProgressBar {
    let bar = ProgressBar::new((t_end * 1e6).round() as u64);
    bar.set_style(ProgressStyle::with_template("{spinner} [{bar:30}] {percent:>3}% {msg}  ETA {eta}").expect("valid template").progress_chars("=> "));
    bar
}

/// A progress bar on stderr, and the callback that drives it and stops on a signal.
fn progress_bar(t_end: f64) -> (ProgressBar, impl FnMut(&Progress) -> run::Control) {
    let bar = time_bar(t_end);
    let mut last = (Instant::now(), 0u64);
    let mut rate = 0.0;
    let b = bar.clone();
    let on_progress = move |p: &Progress| {
        let now = Instant::now();
        let dt = now.duration_since(last.0).as_secs_f64();
        if dt >= 0.5 {
            rate = (p.steps - last.1) as f64 / dt;
            last = (now, p.steps);
        }
        b.set_position((p.time * 1e6).round() as u64);
        b.set_message(format!("t = {:.4}/{:.4} s  {} steps  {:.0} steps/s  {} particles", p.time, p.t_end, p.steps, rate, p.particles));
        signal_control()
    };
    (bar, on_progress)
}

fn cmd_run(args: &CaseArgs, out: Option<PathBuf>, no_snapshots: bool) -> Result<()> {
    let case = args.load()?;
    let out_dir = out.unwrap_or_else(|| run::default_out_dir(&case));
    catch_signals();
    let (bar, mut on_progress) = progress_bar(case.file.time.t_end);
    eprintln!("debris-sph: running {} ({} threads) → {}", case.origin, rayon::current_num_threads(), out_dir.display());
    let opts = RunOptions { out_dir, snapshots: !no_snapshots };
    let mut checked_progress = with_disk_check(&opts.out_dir, "--no-snapshots", &bar, &mut on_progress);
    let result = run::run(&case, &opts, &mut checked_progress);
    bar.finish_and_clear();
    report_result(result, &case.origin)
}

/// The run's disk check ([`run::with_disk_check`]) in the CLI's words, printed above the bar;
/// `no_snapshots` says how a run writes none.
fn with_disk_check<'a>(
    dir: &'a std::path::Path,
    no_snapshots: &'a str,
    bar: &'a ProgressBar,
    on_progress: &'a mut dyn FnMut(&Progress) -> run::Control,
) -> impl FnMut(&Progress) -> run::Control + 'a {
    run::with_disk_check(dir, "`debris-sph run --resume`", no_snapshots, |w| bar.suspend(|| eprintln!("debris-sph: warning: {w}")), on_progress)
}

fn cmd_resume(dir: &std::path::Path, set: &Overrides) -> Result<()> {
    set.set_threads()?;
    catch_signals();
    eprintln!("debris-sph: resuming the run in {} ({} threads)", dir.display(), rayon::current_num_threads());
    // The bar's length is set once the checkpoint tells t_end; until then it counts from 0.
    let (bar, mut on_progress) = progress_bar(0.0);
    let b = bar.clone();
    let mut with_length = |p: &Progress| {
        if b.length() != Some((p.t_end * 1e6).round() as u64) {
            b.set_length((p.t_end * 1e6).round() as u64);
        }
        on_progress(p)
    };
    // A resumed run writes snapshots as the run it continues did.
    let mut checked_progress = with_disk_check(dir, "a run with --no-snapshots", &bar, &mut with_length);
    let result = run::resume(dir, &mut checked_progress);
    bar.finish_and_clear();
    report_result(result, &dir.display().to_string())
}

fn report_result(result: std::result::Result<RunSummary, run::RunFailure>, what: &str) -> Result<()> {
    match result {
        Ok(summary) => {
            print_summary(&summary);
            Ok(())
        }
        Err(failure) => {
            if let Some(s) = &failure.summary {
                print_summary(s);
            }
            if let (run::RunError::Interrupted { .. }, Some(s)) = (&failure.error, &failure.summary) {
                let dir = s.output.parent().map_or_else(|| ".".into(), |d| d.display().to_string());
                eprintln!("debris-sph: checkpoint written; continue with: debris-sph run --resume {dir}");
            }
            Err(anyhow::Error::new(failure).context(format!("the run of {what} stopped")))
        }
    }
}

fn cmd_run_gpu(args: &CaseArgs, out: Option<PathBuf>, no_snapshots: bool) -> Result<()> {
    let case = args.load()?;
    let out_dir = out.unwrap_or_else(|| run::default_out_dir(&case));
    catch_signals();
    let (bar, mut on_progress) = progress_bar(case.file.time.t_end);
    eprintln!("debris-sph: running {} on the GPU backend → {}", case.origin, out_dir.display());
    if case.file.formulation.pairs != debris_sph::case::schema::PairsName::Gather {
        eprintln!("debris-sph: formulation.pairs = \"symmetric\" is for the CPU backend; the GPU backend gathers");
    }
    let opts = RunOptions { out_dir, snapshots: !no_snapshots };
    let mut checked_progress = with_disk_check(&opts.out_dir, "--no-snapshots", &bar, &mut on_progress);
    let result = run::run_gpu(&case, &opts, &mut checked_progress);
    bar.finish_and_clear();
    report_result(result, &case.origin)
}

/// The report script, shared with the Python package (`python -m debris_sph.report`).
const REPORT_PY: &str = include_str!("../crates/py/python/debris_sph/report.py");

/// The Python that draws plots: $DEBRIS_SPH_PYTHON, else the project's .venv, else python3.
fn plotting_python() -> PathBuf {
    let venv = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(".venv/bin/python");
    std::env::var_os("DEBRIS_SPH_PYTHON").map(PathBuf::from).unwrap_or_else(|| if venv.is_file() { venv } else { PathBuf::from("python3") })
}

/// The Pareto plot of a convergence study (error against wall time), from its CSV.
const PARETO_PY: &str = include_str!("../crates/py/python/debris_sph/pareto.py");

fn cmd_study_convergence(args: &CaseArgs, dps: &[f64], measure: Option<String>, variants: &[String], out: Option<PathBuf>) -> Result<()> {
    let base = args.load()?;
    let out_root = out.unwrap_or_else(|| PathBuf::from("out").join(format!("{}-convergence", base.file.name)));
    let variants = variants.iter().map(|v| debris_sph::convergence::Variant::parse(v)).collect::<Result<Vec<_>, _>>()?;
    let spec = debris_sph::convergence::StudySpec { dps: dps.to_vec(), measure, variants };
    catch_signals();
    let mut bar: Option<ProgressBar> = None;
    let result = debris_sph::convergence::convergence(&base, &spec, &mut |p| {
        if p.time == 0.0 {
            if let Some(b) = bar.take() {
                b.finish_and_clear();
            }
            eprintln!("debris-sph: convergence study, run {}/{}: variant {}, dp = {} m, {} particles", p.run, p.runs, p.variant, p.dp, p.particles);
            bar = Some(time_bar(p.t_end));
        }
        if let Some(b) = &bar {
            b.set_position((p.time * 1e6).round() as u64);
            b.set_message(format!("t = {:.4}/{:.4} s", p.time, p.t_end));
        }
        signal_control()
    });
    if let Some(b) = bar.take() {
        b.finish_and_clear();
    }
    match result {
        Ok(c) => write_study(&c, &out_root, &base.file.name),
        Err(debris_sph::convergence::StudyError::Stopped { variant, dp, reason, partial }) => {
            write_study(&partial, &out_root, &base.file.name)?;
            anyhow::bail!("the study was stopped ({reason}) in variant '{variant}' at dp = {dp} m; the runs finished before it are in {}", out_root.display())
        }
        Err(e) => Err(e.into()),
    }
}

/// The study's tables (markdown, CSV) and its Pareto plot in `out_root`.
fn write_study(result: &debris_sph::convergence::Convergence, out_root: &std::path::Path, case_name: &str) -> Result<()> {
    let table = result.markdown();
    print!("{table}");
    std::fs::create_dir_all(out_root)?;
    let csv = out_root.join("convergence.csv");
    std::fs::write(out_root.join("convergence.md"), &table)?;
    std::fs::write(&csv, result.csv())?;
    let png = out_root.join("pareto.png");
    let title = format!("{case_name}: {} ({})", result.measure, result.quantity);
    let status = std::process::Command::new(plotting_python()).arg("-c").arg(PARETO_PY).arg(&csv).arg(&png).arg(&title).status();
    match status {
        Ok(s) if s.success() => eprintln!("debris-sph: {} and the Pareto plot {}", csv.display(), png.display()),
        _ => eprintln!("debris-sph: {} written; no plot (needs Python with matplotlib: set DEBRIS_SPH_PYTHON)", csv.display()),
    }
    Ok(())
}

fn cmd_report(run_file: &std::path::Path, out: Option<PathBuf>) -> Result<()> {
    use std::io::Write;
    use std::process::{Command as Proc, Stdio};
    if !run_file.is_file() {
        anyhow::bail!("{}: no such run file", run_file.display());
    }
    // Opened by the HDF5 library first, so that a file it cannot read is named here rather than
    // in the script's traceback.
    if let Err(e) = hdf5::File::open(run_file) {
        anyhow::bail!("{}: not an HDF5 file that can be read (a run's .h5 file, written by `debris-sph run`): {e}", run_file.display());
    }
    let python = plotting_python();
    let mut cmd = Proc::new(&python);
    cmd.arg("-").arg(run_file);
    if let Some(o) = &out {
        cmd.arg("--out").arg(o);
    }
    let mut child = cmd.stdin(Stdio::piped()).spawn().with_context(|| format!("cannot start {} for the report (set DEBRIS_SPH_PYTHON)", python.display()))?;
    child.stdin.take().expect("piped").write_all(REPORT_PY.as_bytes())?;
    let status = child.wait()?;
    if !status.success() {
        anyhow::bail!("the report script failed ({status}) with {}: its message is above (it needs h5py, numpy and matplotlib)", python.display());
    }
    Ok(())
}

fn cmd_study_positions(args: &CaseArgs, structure: &str, out: Option<PathBuf>) -> Result<()> {
    let base = args.load()?;
    let f = &base.file;
    let Some(si) = f.obstacle.iter().position(|o| o.name == structure) else {
        anyhow::bail!("{}: no obstacle named '{structure}' to move (--structure)", base.origin);
    };
    let Some(body) = f.body.first() else { anyhow::bail!("{}: the case has no [[body]]", base.origin) };
    let half_x = match (body.size, body.radius) {
        (Some(s), _) => 0.5 * s[0],
        (None, Some(r)) => r,
        _ => 0.0,
    };
    let front = f.obstacle[si].min[0];
    let d_i = front - (body.centre[0] + half_x);
    if d_i <= 0.0 {
        anyhow::bail!("the structure's front face (x = {front} m) is not downstream of the body");
    }
    let out_root = out.unwrap_or_else(|| PathBuf::from("out").join(format!("{}-positions", f.name)));
    let mut rows = Vec::new();
    for (label, frac) in [("d_i/4", 0.25), ("d_i/2", 0.5), ("d_i", 1.0)] {
        let mut case = base.clone();
        let shift = (frac - 1.0) * d_i;
        let (lo, hi) = (f.obstacle[si].min[0] + shift, f.obstacle[si].max[0] + shift);
        case.set_key(&format!("obstacle[{si}].min[0]"), toml::Value::Float(lo), "the position study")?;
        case.set_key(&format!("obstacle[{si}].max[0]"), toml::Value::Float(hi), "the position study")?;
        let dir = out_root.join(label.replace('/', "_"));
        eprintln!("debris-sph: position {label}: structure front at x = {lo:.4} m → {}", dir.display());
        let summary = run::run(&case, &RunOptions { out_dir: dir, snapshots: false }, &mut |_| run::Control::Continue).map_err(|e| anyhow::anyhow!("{e}"))?;
        let b = summary.bodies.first().cloned();
        rows.push((label, lo, summary, b));
    }
    let mut table = String::from("| position | structure front x [m] | impact force m·max|a_x| [N] | impact time [s] | yaw at impact [deg] | orientation | peak contact from the structure [N] | wall time [s] |\n|---|---|---|---|---|---|---|---|\n");
    for (label, x, s, b) in &rows {
        let (f_imp, t_imp, yaw, peak) = b.as_ref().map_or((f64::NAN, f64::NAN, f64::NAN, f64::NAN), |b| {
            let peak = b.contact_peaks.iter().find(|(n, _, _)| n == structure).map_or(0.0, |p| p.1);
            (b.impact_force_x, b.impact_time, b.impact_yaw_deg, peak)
        });
        let r = ((yaw + 45.0).rem_euclid(90.0) - 45.0).abs();
        let orient = if peak <= 0.0 {
            "no impact"
        } else if r < 15.0 {
            "face"
        } else {
            "corner"
        };
        table.push_str(&format!("| {label} | {x:.4} | {f_imp:.2} | {t_imp:.4} | {yaw:.1} | {orient} | {peak:.2} | {:.1} |\n", s.timing.wall_s));
    }
    print!("{table}");
    std::fs::create_dir_all(&out_root)?;
    std::fs::write(out_root.join("positions.md"), &table)?;
    eprintln!("debris-sph: table written to {}", out_root.join("positions.md").display());
    Ok(())
}

fn print_summary(s: &RunSummary) {
    println!("case            {}", s.case_name);
    if s.backend != "cpu" {
        println!("backend         {}", s.backend);
    }
    println!("particles       {} at start, {} at end ({} fluid at start)", s.particles_initial, s.particles_final, s.fluid_initial);
    println!("simulated       {:.6} s in {} steps", s.sim_time, s.steps);
    println!("wall time       {:.2} s ({} threads), CPU time {:.2} s", s.timing.wall_s, s.timing.threads, s.timing.cpu_s);
    println!("throughput      {:.3e} particle-steps/s, {:.3e} particle-steps per CPU-second", s.particle_steps_per_s(), s.particle_steps_per_cpu_s());
    println!(
        "removed         {} fluid particles (out of domain {}, density out of range {}, displacement {})",
        s.removed_total(),
        s.removed[0],
        s.removed[1],
        s.removed[2]
    );
    println!("dt clamped      {} steps at dt_min", s.dt_clamped);
    if let Some(n) = s.no_penetration {
        println!("penetration     {n} particle corrections by the mDBC v2 penetration control");
    }
    for b in &s.bodies {
        println!(
            "body {:<10} impact force m·max|a_x| = {:.2} N at t = {:.4} s (m = {} kg); final centre [{:.4}, {:.4}, {:.4}] m",
            b.name, b.impact_force_x, b.impact_time, b.mass, b.final_position[0], b.final_position[1], b.final_position[2]
        );
        println!("                from the velocity samples (m·max|Δv_x/Δt|): {:.2} N at t = {:.4} s", b.impact_force_x_sampled, b.impact_time_sampled);
        for (other, f, t) in &b.contact_peaks {
            println!("                peak contact force from {other}: {f:.2} N at t = {t:.4} s");
        }
    }
    if !s.bodies.is_empty() {
        println!(
            "coupling        {:.2} s wall time in the rigid bodies ({:.1} % of the run)",
            s.coupling_wall_s,
            100.0 * s.coupling_wall_s / s.timing.wall_s.max(1e-12)
        );
    }
    let size = std::fs::metadata(&s.output).map_or_else(|_| String::new(), |m| format!("{:.1} MB; ", m.len() as f64 / 1e6));
    println!("output          {} ({size}ParaView: {})", s.output.display(), s.xdmf.display());
}

fn cmd_info(args: &CaseArgs) -> Result<()> {
    let case = args.load()?;
    let mut built = case.build()?;
    print_info(&case, &mut built)
}

fn print_info(case: &Case, built: &mut BuiltCase) -> Result<()> {
    let p = built.simulation.params().clone();
    println!("case            {} ({})", case.file.name, case.origin);
    if !case.file.description.is_empty() {
        println!("                {}", case.file.description);
    }
    for (k, by) in case.overrides() {
        println!("override        {k} from {by}");
    }
    println!("dimensions      {}", p.dim.count());
    println!("dp              {} m", p.dp);
    println!("h               {:.6} m (h/dp = {:.3}), kernel support 2h = {:.6} m", p.h, p.h / p.dp, 2.0 * p.h);
    println!("particle mass   {:.6e} kg{}", p.mass, if p.dim.count() == 2 { " per metre of depth" } else { "" });
    println!("c0              {:.3} m/s (hswl = {:.4} m), B = {:.4e} Pa", p.c0, p.settings.hswl, p.b);
    for t in case.reservoir_trims() {
        if t.length_after < t.length_before {
            println!(
                "trimmed         fluid '{}': {:.3} m → {:.3} m long (causality needs {:.3} m until t_end; ≈ {:.0} fluid particles saved)",
                t.block, t.length_before, t.length_after, t.needed, t.fluid_particles_saved
            );
        } else {
            println!("trim            fluid '{}': {:.3} m long, no longer than causality needs ({:.3} m): kept", t.block, t.length_before, t.needed);
        }
    }
    println!("objects:");
    for o in &built.objects {
        println!(
            "  {:<8} {:<20} {:>10} particles   [{:.4}, {:.4}, {:.4}] .. [{:.4}, {:.4}, {:.4}] m",
            o.kind, o.name, o.particles, o.min[0], o.min[1], o.min[2], o.max[0], o.max[1], o.max[2]
        );
    }
    let sim = &mut built.simulation;
    let n = sim.particles().len();
    let fluid = sim.particles().count(sph_core::ParticleKind::Fluid);
    let floating = sim.particles().count(sph_core::ParticleKind::Floating);
    println!("particles       {n} ({fluid} fluid, {} boundary, {floating} floating)", n - fluid - floating);
    for b in &case.file.body {
        println!(
            "body            {}: {} particles, material {}; contacts resolved by rapier3d (Hertz law, docs/coupling.md)",
            b.name,
            built.objects.iter().find(|o| o.name == b.name).map_or(0, |o| o.particles),
            b.material
        );
    }
    let d = &p.settings;
    println!(
        "domain          [{:.4}, {:.4}, {:.4}] .. [{:.4}, {:.4}, {:.4}] m, {} cells of {:.5} m",
        d.domain_min[0],
        d.domain_min[1],
        d.domain_min[2],
        d.domain_max[0],
        d.domain_max[1],
        d.domain_max[2],
        sim.grid().cell_count(),
        p.cell_size
    );
    println!(
        "pairs           {} on the CPU ({} instructions; `formulation.pairs`, DEBRIS_SPH_PAIRS overrides it); the GPU backend gathers",
        sim.pair_scheme().name(),
        sph_core::simd::level().name()
    );
    let first = sim.next_dt()?;
    println!(
        "first dt        {:.4e} s (CFL {} · min(dt_f = {:.3e}, dt_cv = {:.3e})); dt_min = {:.3e} s",
        first.dt, d.cfl, first.dt_force, first.dt_cv, p.dt_min
    );
    // Time a few real steps on a copy of the state for the estimate.
    let t0 = Instant::now();
    let probe_steps = 3;
    for _ in 0..probe_steps {
        sim.step()?;
    }
    let per_step = t0.elapsed().as_secs_f64() / probe_steps as f64;
    let steps = (built.t_end / first.dt).ceil();
    println!(
        "memory          {:.1} MB ({:.0} B/particle, measured after {probe_steps} steps)",
        sim.memory_bytes() as f64 / 1e6,
        sim.memory_bytes() as f64 / n as f64
    );
    println!(
        "estimate        ~{steps:.0} steps to t_end = {} s at the first dt; {:.3} s per step measured on {} threads → ~{:.0} s wall time",
        built.t_end,
        per_step,
        rayon::current_num_threads(),
        steps * per_step
    );
    println!("gauges          {}", built.gauges.iter().map(|g| g.name.as_str()).collect::<Vec<_>>().join(", "));
    for r in &case.file.reference {
        let what = match (&r.file, r.value) {
            (Some(f), _) => format!("table {f}"),
            (None, Some(v)) => format!("constant {v}"),
            (None, None) => String::new(),
        };
        let window = match (r.t_min, r.t_max) {
            (None, None) => String::new(),
            (a, b) => format!(", t in [{}, {}] s", a.unwrap_or(0.0), b.map_or("t_end".into(), |b| b.to_string())),
        };
        println!("reference       {}: {} against {what}{window} (study convergence)", r.name, r.measure);
    }
    println!("output          every {} s (snapshots), gauges every {} s", built.output_interval, built.gauge_interval);
    let snapshots = debris_sph::output::snapshot_count(built.t_end, built.output_interval);
    let size = debris_sph::output::snapshot_size(case, built)?;
    let mb = |n: u64| n as f64 / 1e6;
    let checkpoint = debris_sph::output::checkpoint_bytes(case, built)?;
    println!(
        "disk            ~{:.1} to {:.1} MB: {snapshots} snapshots of {:.2} MB compressed (one written and measured after {probe_steps} steps; a flowing state compresses less) up to {:.2} MB uncompressed; none with --no-snapshots; and a checkpoint of up to {:.2} MB while it runs (two while one replaces the other)",
        mb(snapshots * size.stored),
        mb(snapshots * size.raw),
        mb(size.stored),
        mb(size.raw),
        mb(checkpoint)
    );
    Ok(())
}
