//! The HDF5 file of a run: layout, statistics, gauges, XDMF sidecar; and a run that fails leaves a
//! readable file that says why, with an error that names the particle.

use debris_sph::case::Case;
use debris_sph::run::{self, RunOptions};
use hdf5::types::VarLenUnicode;
use sph_core::ParticleKind;
use std::path::PathBuf;

const TINY: &str = r#"name = "tiny"
dimensions = 2
dp = 0.02

[time]
t_end = 0.05
output_interval = 0.01
gauge_interval = 0.005

[[fluid]]
name = "water"
min = [0.0, 0.0, 0.0]
max = [0.2, 0.0, 0.2]

[[wall]]
name = "tank"
min = [0.0, 0.0, 0.0]
max = [0.5, 0.0, 0.4]
faces = ["bottom", "left", "right"]
layers = 2

[[gauges.depth]]
name = "h"
x = 0.1
bottom = 0.0

[[gauges.point]]
name = "p"
position = [0.1, 0.0, 0.03]

[[gauges.force]]
name = "F"
object = "tank"
"#;

fn out_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("debris-sph-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn attr_str(loc: &hdf5::Location, name: &str) -> String {
    loc.attr(name).unwrap().read_scalar::<VarLenUnicode>().unwrap().as_str().to_string()
}

#[test]
fn run_writes_a_complete_readable_file() {
    let case = Case::from_text(TINY, "tiny.toml").unwrap();
    let dir = out_dir("complete");
    let mut calls = 0;
    let summary = run::run(&case, &RunOptions { out_dir: dir.clone(), snapshots: true }, &mut |_| {
        calls += 1;
        run::Control::Continue
    })
    .unwrap();
    assert_eq!(calls as u64, summary.steps);
    assert!(summary.sim_time >= 0.05);
    let f = hdf5::File::open(&summary.output).unwrap();
    assert_eq!(attr_str(&f, "status"), "finished");
    assert_eq!(attr_str(&f, "case_toml"), TINY);
    assert_eq!(f.attr("format_version").unwrap().read_scalar::<u64>().unwrap(), 1);
    let run = f.group("run").unwrap();
    assert_eq!(run.attr("steps").unwrap().read_scalar::<u64>().unwrap(), summary.steps);
    assert_eq!(run.attr("removed_total").unwrap().read_scalar::<u64>().unwrap(), 0);
    // Snapshots at t = 0, every 0.01 s, and the end.
    let snaps = f.group("snapshots").unwrap().member_names().unwrap();
    assert!((6..=7).contains(&snaps.len()), "{} snapshots", snaps.len());
    let s0 = f.group("snapshots/000000").unwrap();
    let pos = s0.dataset("position").unwrap().read_2d::<f64>().unwrap();
    let n = summary.particles_initial;
    assert_eq!(pos.shape(), &[n, 3]);
    let ids = s0.dataset("id").unwrap().read_1d::<u32>().unwrap();
    assert!(ids.iter().enumerate().all(|(i, &id)| id as usize == i), "snapshots are in id order");
    let kind = s0.dataset("kind").unwrap().read_1d::<u8>().unwrap();
    assert_eq!(kind.iter().filter(|&&k| k == 0).count(), 100);
    // Gauges: one row per sample, the same count everywhere.
    let t = f.dataset("gauges/time").unwrap().read_1d::<f64>().unwrap();
    assert!(t.len() >= 10, "{} gauge samples", t.len());
    let depth = f.dataset("gauges/depth/h/depth").unwrap().read_1d::<f64>().unwrap();
    assert_eq!(depth.len(), t.len());
    assert!((depth[0] - 0.2).abs() < 0.01, "initial depth {}", depth[0]);
    let force = f.dataset("gauges/force/F/force").unwrap().read_2d::<f64>().unwrap();
    assert_eq!(force.shape(), &[t.len(), 3]);
    assert!(force[[0, 2]] < 0.0, "the water pushes the tank down");
    let vel = f.dataset("gauges/point/p/velocity").unwrap().read_2d::<f64>().unwrap();
    assert_eq!(vel.shape(), &[t.len(), 3]);
    // The sidecar lists every snapshot with its particle count.
    let xdmf = std::fs::read_to_string(&summary.xdmf).unwrap();
    assert_eq!(xdmf.matches("<Time Value=").count(), snaps.len());
    assert!(xdmf.contains(&format!("NumberOfElements=\"{n}\"")));
    assert!(xdmf.contains("tiny.h5:/snapshots/000000/position"));
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn the_disk_estimate_counts_the_snapshots_a_run_writes_and_bounds_their_size() {
    let case = Case::from_text(TINY, "tiny.toml").unwrap();
    let mut built = case.build().unwrap();
    for _ in 0..3 {
        built.simulation.step().unwrap();
    }
    let n = built.simulation.particles().len() as u64;
    let size = debris_sph::output::snapshot_size(&case, &built).unwrap();
    // position 3 × f64, velocity 3 × f32, density and pressure f32, kind u8, object u16, id u32,
    // and the metadata.
    assert_eq!(debris_sph::output::SNAPSHOT_BYTES_PER_PARTICLE, 51);
    assert!(size.raw > 51 * n && size.raw < 51 * n + 65536, "{size:?}");
    assert!(size.stored > 0 && size.stored < size.raw, "{size:?}");
    let probes = std::fs::read_dir(std::env::temp_dir())
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains(&format!("size-probe-{}-", std::process::id())))
        .count();
    assert_eq!(probes, 0, "the probe's folder was left behind");

    let dir = out_dir("disk-estimate");
    let summary = run::run(&case, &RunOptions { out_dir: dir.clone(), snapshots: true }, &mut |_| run::Control::Continue).unwrap();
    let f = hdf5::File::open(&summary.output).unwrap();
    let snaps = f.group("snapshots").unwrap().member_names().unwrap();
    let count = debris_sph::output::snapshot_count(0.05, 0.01);
    assert_eq!(count, 6);
    assert!((count..=count + 1).contains(&(snaps.len() as u64)), "{} snapshots written, {count} estimated", snaps.len());
    for s in &snaps {
        let g = f.group(&format!("snapshots/{s}")).unwrap();
        let data: u64 = g.datasets().unwrap().iter().map(|d| d.storage_size()).sum();
        assert!(data <= 51 * n, "snapshot {s}: {data} B of data stored, {} B uncompressed", 51 * n);
    }
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn a_run_whose_snapshots_may_not_fit_is_warned_of() {
    let dir = std::env::temp_dir();
    let free = debris_sph::output::free_bytes(&dir).unwrap();
    assert!(free > 0);
    assert!(debris_sph::output::free_bytes(std::path::Path::new("/no/such/folder")).is_err());
    // 31 snapshots of 39,659 particles: 62.7 MB uncompressed; checkpoints of 2.0 MB, two at a time.
    let warning = |snapshots, free| debris_sph::output::disk_warning(39_659, snapshots, 2_000_000, free, &dir, "`RESUME`", "NONE");
    assert_eq!(warning(31, 66_800_000), None);
    let w = warning(31, 66_700_000).unwrap();
    assert!(w.starts_with("31 more snapshots of 39659 particles take up to 62.7 MB uncompressed, its checkpoints up to 4.0 MB (two while one replaces the other), and 66.7 MB are free on "), "{w}");
    assert!(w.ends_with("a run that fills the disk stops, and `RESUME` continues it once space is freed (NONE writes no snapshots)"), "{w}");
    // Without snapshots the checkpoints still need their room.
    assert_eq!(warning(0, 4_000_000), None);
    let w = warning(0, 3_999_999).unwrap();
    assert!(w.starts_with("the run's checkpoints of 39659 particles take up to 4.0 MB (two while one replaces the other) and 4.0 MB are free on "), "{w}");
    assert!(w.ends_with("a run that fills the disk stops, and `RESUME` continues it once space is freed"), "{w}");
    // What a run still writes: every 0.01 s to 0.3 s, 31 from the start (the first at t = 0),
    // 30 once it has begun, 29 after its output at 0.01 s, none at the end or without an interval.
    use debris_sph::output::{snapshot_count, snapshots_after};
    assert_eq!(snapshot_count(0.3, 0.01), 31);
    assert_eq!(snapshots_after(1e-5, 0.3, 0.01), 30);
    assert_eq!(snapshots_after(0.0099, 0.3, 0.01), 30);
    assert_eq!(snapshots_after(0.0101, 0.3, 0.01), 29);
    assert_eq!(snapshots_after(0.295, 0.3, 0.01), 1);
    assert_eq!(snapshots_after(0.3, 0.3, 0.01), 0);
    assert_eq!(snapshots_after(0.1, 0.3, 0.0), 0);
}

/// The bound of a checkpoint that the disk check counts (`Progress::checkpoint_bytes`) holds the
/// file an interrupted run writes, and is not loose by more than HDF5's metadata: with the
/// symplectic integrator, with Verlet's state at n−1, and with a floating body's rapier world.
#[test]
fn the_checkpoint_bound_holds_the_checkpoint_a_run_writes() {
    let body = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/tiny-body-2d.toml");
    let cases = [
        ("symplectic", Case::from_text(TINY, "tiny.toml").unwrap(), "tiny"),
        ("verlet", Case::from_text(&format!("{TINY}\n[formulation]\nintegrator = \"verlet\"\n"), "tiny.toml").unwrap(), "tiny"),
        (
            "body",
            Case::from_text_in(&std::fs::read_to_string(&body).unwrap(), "tiny-body-2d.toml", body.parent().map(|d| d.to_path_buf())).unwrap(),
            "tiny-body-2d",
        ),
    ];
    for (what, case, name) in cases {
        let dir = out_dir(&format!("checkpoint-bound-{what}"));
        let mut last = None;
        let stopped = run::run(&case, &RunOptions { out_dir: dir.clone(), snapshots: true }, &mut |p| {
            last = Some(*p);
            if p.time > 0.03 {
                run::Control::Stop("test".into())
            } else {
                run::Control::Continue
            }
        });
        assert!(matches!(stopped.unwrap_err().error, run::RunError::Interrupted { .. }), "{what}");
        let p = last.unwrap();
        let file = std::fs::metadata(dir.join(format!("{name}.checkpoint.h5"))).unwrap().len();
        // The bound counts 64 KiB for the metadata: what the file holds besides the data it counts.
        let metadata = (file + 65_536).saturating_sub(p.checkpoint_bytes);
        println!("{what}: {} particles, checkpoint {file} B, bound {} B, metadata {metadata} B", p.particles, p.checkpoint_bytes);
        assert!(file <= p.checkpoint_bytes && p.checkpoint_bytes < file + 65_536, "{what}: {file} B written, {} B bound", p.checkpoint_bytes);
        let _ = std::fs::remove_dir_all(dir);
    }
}

type Ran = Result<run::RunSummary, run::RunFailure>;

/// `go` (a run or a resume) given `progress` with the disk check around it, stopped at its first
/// report: the warnings and that report.
fn stopped_at_first_report(dir: &std::path::Path, go: impl FnOnce(&mut dyn FnMut(&run::Progress) -> run::Control) -> Ran) -> (Vec<String>, run::Progress) {
    let (mut warnings, mut at) = (Vec::new(), None);
    let mut stop = |p: &run::Progress| {
        at.get_or_insert(*p);
        run::Control::Stop("test".into())
    };
    let mut progress = run::with_disk_check(dir, "R", "N", |w| warnings.push(w), &mut stop);
    let failure = go(&mut progress).unwrap_err();
    drop(progress);
    assert!(matches!(failure.error, run::RunError::Interrupted { .. }), "{}", failure.error);
    (warnings, at.unwrap())
}

/// The disk check ([`run::with_disk_check`]) warns once, after the first step, of the snapshots
/// the run still writes: for a fresh run and for a resumed one (which writes them as the run it
/// continues did), and never for a run without snapshots.
#[test]
fn fresh_and_resumed_runs_are_warned_of_the_snapshots_they_still_write() {
    // An output every nanosecond to 10 s: about 1e10 snapshots, more than any disk holds.
    let text = TINY.replace("t_end = 0.05", "t_end = 10.0").replace("output_interval = 0.01", "output_interval = 1e-9");
    let case = Case::from_text(&text, "tiny.toml").unwrap();
    for snapshots in [true, false] {
        let dir = out_dir(if snapshots { "disk-check-resume" } else { "disk-check-none" });
        let opts = RunOptions { out_dir: dir.clone(), snapshots };
        let (fresh, p) = stopped_at_first_report(&dir, |progress| run::run(&case, &opts, progress));
        let (resumed, q) = stopped_at_first_report(&dir, |progress| run::resume(&dir, progress));
        assert!(q.time > p.time && q.steps == p.steps + 1, "the resumed run went on: {p:?}, then {q:?}");
        if snapshots {
            for (w, p) in [(&fresh, p), (&resumed, q)] {
                let n = debris_sph::output::snapshots_after(p.time, 10.0, 1e-9);
                assert!(n > 9_999_000_000 && p.snapshots_left == n, "{p:?}");
                assert_eq!(w.len(), 1, "{w:?}");
                assert!(w[0].starts_with(&format!("{n} more snapshots of {} particles take up to ", p.particles)), "{}", w[0]);
                assert!(w[0].ends_with("and R continues it once space is freed (N writes no snapshots)"), "{}", w[0]);
            }
        } else {
            assert_eq!((p.snapshots_left, q.snapshots_left), (0, 0));
            // Its checkpoints are counted still (a few kB here, far below the free space).
            assert!(p.checkpoint_bytes > 0 && q.checkpoint_bytes > 0, "{p:?} {q:?}");
            assert!(fresh.is_empty() && resumed.is_empty(), "{fresh:?} {resumed:?}");
        }
        let _ = std::fs::remove_dir_all(dir);
    }
}

/// A run that ends between two outputs takes one more gauge sample at its end, unless its last
/// step took one already: the gauge times rise strictly (a repeated row made the times of
/// `gauges/time` step by zero at the end of most runs).
#[test]
fn the_gauge_rows_end_at_the_last_step_without_a_repeat() {
    // t_end on a gauge time (a multiple of 0.005 s), between two outputs (0.04 and 0.05 s).
    let text = TINY.replace("t_end = 0.05", "t_end = 0.045");
    let case = Case::from_text(&text, "tiny.toml").unwrap();
    let dir = out_dir("gauge-end");
    let summary = run::run(&case, &RunOptions { out_dir: dir.clone(), snapshots: true }, &mut |_| run::Control::Continue).unwrap();
    let f = hdf5::File::open(&summary.output).unwrap();
    let t = f.dataset("gauges/time").unwrap().read_raw::<f64>().unwrap();
    assert!(t.windows(2).all(|w| w[1] > w[0]), "gauge times not rising: last {:?}", &t[t.len() - 3..]);
    assert!((t[t.len() - 1] - summary.sim_time).abs() < 1e-12, "the last row is the end, {} against {}", t[t.len() - 1], summary.sim_time);
    let depth = f.dataset("gauges/depth/h/depth").unwrap().read_1d::<f64>().unwrap();
    assert_eq!(depth.len(), t.len());
    // The end is still snapshotted.
    let snaps = f.group("snapshots").unwrap().member_names().unwrap();
    let last: f64 = f.group(&format!("snapshots/{}", snaps.iter().max().unwrap())).unwrap().attr("time").unwrap().read_scalar().unwrap();
    assert_eq!(last, summary.sim_time);
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn a_non_finite_value_stops_the_run_naming_the_particle_and_the_file_stays_readable() {
    let case = Case::from_text(TINY, "tiny.toml").unwrap();
    let mut built = case.build().unwrap();
    let p = built.simulation.particles_mut();
    let i = (0..p.len()).find(|&i| p.kind[i] == ParticleKind::Fluid).unwrap();
    let id = p.id[i];
    p.vel.x[i] = f32::NAN;
    let dir = out_dir("nan");
    let failure = run::run_built(&case, built, &RunOptions { out_dir: dir.clone(), snapshots: true }, &mut |_| run::Control::Continue).unwrap_err();
    let msg = failure.to_string();
    assert!(msg.contains("non-finite velocity"), "{msg}");
    assert!(msg.contains(&format!("in Fluid particle id {id} (object 'water')")), "{msg}");
    assert!(msg.contains("results up to t ="), "{msg}");
    let summary = failure.summary.unwrap();
    let f = hdf5::File::open(&summary.output).unwrap();
    let status = attr_str(&f, "status");
    assert!(status.starts_with("failed: non-finite"), "{status}");
    assert!(f.group("snapshots/000000").is_ok());
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn a_checkpoint_that_cannot_be_written_stops_the_run_and_leaves_no_temporary_file() {
    // The checkpoint's path taken by a folder: its rename fails, as a full disk fails its write.
    let case = Case::from_text(TINY, "tiny.toml").unwrap();
    let dir = out_dir("checkpoint-blocked");
    std::fs::create_dir_all(dir.join("tiny.checkpoint.h5").join("taken")).unwrap();
    let failure = run::run(&case, &RunOptions { out_dir: dir.clone(), snapshots: true }, &mut |_| run::Control::Continue).unwrap_err();
    let msg = failure.to_string();
    assert!(msg.contains("tiny.checkpoint.h5"), "{msg}");
    assert!(!dir.join("tiny.checkpoint.h5.tmp").exists(), "the temporary checkpoint was left behind");
    let summary = failure.summary.unwrap();
    let f = hdf5::File::open(&summary.output).unwrap();
    let status = attr_str(&f, "status");
    assert!(status.starts_with("failed: output") && status.contains("tiny.checkpoint.h5"), "{status}");
    assert!(f.group("snapshots/000000").is_ok());
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn a_crushed_wall_stops_the_run_naming_the_particle() {
    let case = Case::from_text(TINY, "tiny.toml").unwrap();
    let mut built = case.build().unwrap();
    let p = built.simulation.particles_mut();
    let i = (0..p.len()).find(|&i| p.kind[i] == ParticleKind::Boundary).unwrap();
    let id = p.id[i];
    p.rho[i] = 1500.0;
    let err = built.simulation.step().unwrap_err().to_string();
    assert!(err.contains(&format!("boundary particle id {id} (object 'tank')")), "{err}");
    assert!(err.contains("rho_max = 1300"), "{err}");
}

#[test]
fn fluid_leaving_the_domain_is_removed_counted_and_logged() {
    let text = TINY.replace("[time]", "[domain]\nmin = [-0.1, 0.0, -0.1]\nmax = [0.6, 0.0, 0.6]\n\n[time]");
    let case = Case::from_text(&text, "tiny.toml").unwrap();
    let mut built = case.build().unwrap();
    let p = built.simulation.particles_mut();
    let i = (0..p.len()).find(|&i| p.kind[i] == ParticleKind::Fluid).unwrap();
    let id = p.id[i];
    p.pos.z[i] = 0.59;
    p.vel.z[i] = 50.0;
    let n0 = built.simulation.particles().len();
    // At 50 m/s the variable dt is ≈ 1e-5 s: 0.01 m takes some 20 steps.
    for _ in 0..100 {
        built.simulation.step().unwrap();
    }
    built.simulation.refresh().unwrap();
    let st = built.simulation.stats();
    assert_eq!(st.removed_by(sph_core::watchdog::RemovalReason::OutOfDomain), 1);
    assert_eq!(built.simulation.particles().len(), n0 - 1);
    let log = built.simulation.removed_log();
    assert_eq!(log.len(), 1);
    assert_eq!(log[0].id, id);
    assert!(log[0].pos[2] > 0.6);
}
