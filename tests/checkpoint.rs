//! Checkpoint and restart: a run killed with SIGKILL midway (and one stopped by SIGTERM) leaves a
//! readable output file up to its last flush; `debris-sph run --resume` continues it from its
//! checkpoint, and the finished file equals an uninterrupted run's bit for bit — every snapshot's
//! positions, velocities and densities, every gauge sample, the step count — on the same threads.

mod common;

use common::{assert_same_run, fresh_dir, snapshots};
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
