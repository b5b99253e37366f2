//! Checkpoint and restart: a run killed with SIGKILL midway (and one stopped by SIGTERM) leaves a
//! readable output file up to its last flush; `debris-sph run --resume` continues it from its
//! checkpoint, and the finished file equals an uninterrupted run's bit for bit — every snapshot's
//! positions, velocities and densities, every gauge sample, the step count — on the same threads.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_debris-sph");

fn case() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("cases/dambreak-2d.toml")
}

/// The 2D dam break at L/20, long enough (~4 s on 2 cores) to be interrupted midway.
fn args(out: &Path) -> Vec<String> {
    let c = case().display().to_string();
    let o = out.display().to_string();
    ["run", &c, "--dp", "0.0073", "--t-end", "0.5", "--threads", "2", "--out", &o].iter().map(|s| s.to_string()).collect()
}

fn fresh_dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn run_ok(args: &[String]) {
    let out = Command::new(BIN).args(args).output().expect("the binary runs");
    assert!(out.status.success(), "{:?} failed:\n{}", args, String::from_utf8_lossy(&out.stderr));
}

/// Start a run, wait for its second checkpoint, then send `signal`; returns the out dir.
fn interrupted(name: &str, signal: libc::c_int) -> PathBuf {
    let dir = fresh_dir(name);
    let mut child = Command::new(BIN).args(args(&dir)).stdout(Stdio::null()).stderr(Stdio::piped()).spawn().expect("the binary starts");
    let ck = dir.join("dambreak-2d.checkpoint.h5");
    let t0 = Instant::now();
    // Every output interval (0.02 s) replaces the checkpoint: wait for the first, then a bit more.
    while !ck.exists() {
        assert!(child.try_wait().unwrap().is_none(), "the run ended before its first checkpoint");
        assert!(t0.elapsed() < Duration::from_secs(120), "no checkpoint after 120 s");
        std::thread::sleep(Duration::from_millis(20));
    }
    std::thread::sleep(Duration::from_millis(400));
    assert!(child.try_wait().unwrap().is_none(), "the run finished before it could be interrupted: make it longer");
    // SAFETY: kill(2) on our own child's pid.
    unsafe { libc::kill(child.id() as libc::pid_t, signal) };
    let status = child.wait().unwrap();
    assert!(!status.success(), "an interrupted run must not report success");
    dir
}

struct Snapshot {
    time: f64,
    position: Vec<f64>,
    velocity: Vec<f32>,
    density: Vec<f32>,
    id: Vec<u32>,
}

fn snapshots(file: &hdf5::File) -> Vec<Snapshot> {
    let g = file.group("snapshots").unwrap();
    let mut names = g.member_names().unwrap();
    names.sort();
    names
        .iter()
        .map(|n| {
            let s = g.group(n).unwrap();
            Snapshot {
                time: s.attr("time").unwrap().read_scalar().unwrap(),
                position: s.dataset("position").unwrap().read_raw().unwrap(),
                velocity: s.dataset("velocity").unwrap().read_raw().unwrap(),
                density: s.dataset("density").unwrap().read_raw().unwrap(),
                id: s.dataset("id").unwrap().read_raw().unwrap(),
            }
        })
        .collect()
}

fn gauge_series(file: &hdf5::File) -> Vec<(String, Vec<f64>)> {
    let mut out = vec![("time".to_string(), file.dataset("gauges/time").unwrap().read_raw().unwrap())];
    for kind in ["depth", "point", "force"] {
        let Ok(k) = file.group(&format!("gauges/{kind}")) else { continue };
        for g in k.member_names().unwrap() {
            for d in k.group(&g).unwrap().member_names().unwrap() {
                let v: Vec<f64> = k.dataset(&format!("{g}/{d}")).unwrap().read_raw().unwrap();
                out.push((format!("{kind}/{g}/{d}"), v));
            }
        }
    }
    out
}

fn bits<T: Copy + Into<f64>>(v: &[T]) -> Vec<u64> {
    v.iter().map(|&x| x.into().to_bits()).collect()
}

/// The resumed file must equal the reference bit for bit.
fn assert_same_run(resumed: &Path, reference: &Path) {
    let a = hdf5::File::open(resumed).unwrap();
    let b = hdf5::File::open(reference).unwrap();
    let status: hdf5::types::VarLenUnicode = a.attr("status").unwrap().read_scalar().unwrap();
    assert_eq!(status.as_str(), "finished");
    let steps = |f: &hdf5::File| -> u64 { f.group("run").unwrap().attr("steps").unwrap().read_scalar().unwrap() };
    assert_eq!(steps(&a), steps(&b), "step counts");
    let (sa, sb) = (snapshots(&a), snapshots(&b));
    assert_eq!(sa.len(), sb.len(), "snapshot counts");
    assert!(sa.len() > 10);
    for (x, y) in sa.iter().zip(&sb) {
        assert_eq!(x.time.to_bits(), y.time.to_bits(), "snapshot times");
        assert_eq!(x.id, y.id, "ids at t = {}", x.time);
        assert!(bits(&x.position) == bits(&y.position), "positions differ at t = {}", x.time);
        assert!(bits(&x.velocity) == bits(&y.velocity), "velocities differ at t = {}", x.time);
        assert!(bits(&x.density) == bits(&y.density), "densities differ at t = {}", x.time);
    }
    let (ga, gb) = (gauge_series(&a), gauge_series(&b));
    assert_eq!(ga.len(), gb.len());
    assert!(ga[0].1.len() > 100, "gauge samples: {}", ga[0].1.len());
    for ((na, va), (nb, vb)) in ga.iter().zip(&gb) {
        assert_eq!(na, nb);
        assert!(bits(va) == bits(vb), "gauge {na} differs");
    }
}

#[test]
fn a_killed_run_resumes_to_the_same_bits_as_an_uninterrupted_one() {
    let reference = fresh_dir("ck-reference");
    run_ok(&args(&reference));
    assert!(!reference.join("dambreak-2d.checkpoint.h5").exists(), "a finished run removes its checkpoint");

    let dir = interrupted("ck-killed", libc::SIGKILL);
    // What a killed run wrote stays readable up to its last flush.
    {
        let f = hdf5::File::open(dir.join("dambreak-2d.h5")).expect("the killed run's file opens");
        let status: hdf5::types::VarLenUnicode = f.attr("status").unwrap().read_scalar().unwrap();
        assert_eq!(status.as_str(), "running");
        let snaps = snapshots(&f);
        assert!(!snaps.is_empty() && snaps.iter().all(|s| s.position.len() == 3 * s.id.len()));
    }
    let d = dir.display().to_string();
    run_ok(&["run".into(), "--resume".into(), d, "--threads".into(), "2".into()]);
    assert_same_run(&dir.join("dambreak-2d.h5"), &reference.join("dambreak-2d.h5"));

    // SIGTERM: the run stops at the end of its step, says how to resume, and writes a checkpoint
    // there (not at an output time).
    let dir = interrupted("ck-term", libc::SIGTERM);
    let d = dir.display().to_string();
    run_ok(&["run".into(), "--resume".into(), d, "--threads".into(), "2".into()]);
    assert_same_run(&dir.join("dambreak-2d.h5"), &reference.join("dambreak-2d.h5"));
}

#[test]
fn resume_names_what_is_missing() {
    let dir = fresh_dir("ck-none");
    std::fs::create_dir_all(&dir).unwrap();
    let out = Command::new(BIN).args(["run", "--resume", &dir.display().to_string()]).output().unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("cannot resume") && err.contains("no checkpoint"), "{err}");
    // --resume takes no case.
    let out = Command::new(BIN).args(["run", &case().display().to_string(), "--resume", "x"]).output().unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("cannot be used with"));
}
