//! `debris-sph run --backend gpu` through the library: a shipped case on the GPU (lavapipe in
//! CI) writes the same HDF5 file as on the CPU — gauges, snapshots, statistics — with the same
//! step count and values within the parity tolerances; a particle the GPU removes is logged with
//! its reason; a floating body (DBC and mDBC) moves as on the CPU.

use debris_sph::case::Case;
use debris_sph::run::{run, run_gpu, Control, RunOptions};
use std::path::{Path, PathBuf};

fn case(name: &str) -> Case {
    Case::from_path(&Path::new(env!("CARGO_MANIFEST_DIR")).join("cases").join(name)).unwrap()
}

fn tmp(tag: &str) -> PathBuf {
    std::env::temp_dir().join(format!("debris-sph-gpu-backend-{tag}-{}", std::process::id()))
}

fn read(f: &hdf5::File, path: &str) -> Vec<f64> {
    f.dataset(path).unwrap().read_raw::<f64>().unwrap()
}

/// The 2D dam break at dp = L/20 with a floor probe, and `extra` case text appended.
fn dambreak_2d(extra: &str) -> Case {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("cases");
    let text =
        std::fs::read_to_string(dir.join("dambreak-2d.toml")).unwrap() + "\n[[gauges.point]]\nname = \"p_floor\"\nposition = [0.05, 0.0, 0.01]\n" + extra;
    let mut c = Case::from_text_in(&text, "dambreak-2d.toml + p_floor", Some(dir)).unwrap();
    c.set_dp(0.0073, "test").unwrap();
    c.set_t_end(0.02, "test").unwrap();
    c
}

/// Run `c` on both backends and compare the files; returns how far the boundary particles moved
/// on the GPU between the first and the last snapshot (m).
fn gpu_matches_cpu(c: &Case, tag: &str) -> f64 {
    let (gdir, cdir) = (tmp(&format!("{tag}-gpu")), tmp(&format!("{tag}-cpu")));
    let g = run_gpu(c, &RunOptions { out_dir: gdir.clone(), snapshots: true }, &mut |_| Control::Continue).unwrap_or_else(|e| panic!("{e}"));
    let s = run(c, &RunOptions { out_dir: cdir.clone(), snapshots: true }, &mut |_| Control::Continue).unwrap();
    assert!(g.backend.starts_with("gpu: "), "{}", g.backend);
    assert_eq!(s.backend, "cpu");
    assert_eq!(g.steps, s.steps);
    assert_eq!(g.particle_steps, s.particle_steps);
    assert!((g.sim_time - s.sim_time).abs() < 1e-6 * s.sim_time, "t = {} vs {}", g.sim_time, s.sim_time);
    let (gf, cf) = (hdf5::File::open(&g.output).unwrap(), hdf5::File::open(&s.output).unwrap());
    let (tg, tc) = (read(&gf, "gauges/time"), read(&cf, "gauges/time"));
    assert_eq!(tg.len(), tc.len());
    assert!(tg.iter().zip(&tc).all(|(a, b)| (a - b).abs() <= 1e-6 * b), "the same sample times (to dt's rounding)");
    // Gauges within the parity tolerances' consequences: depth to 0.1 mm, pressure to 2 Pa
    // (2e-3 kg/m³ rms of density is ~0.9 Pa at c0 = 21 m/s).
    for (path, tol) in [("gauges/depth/h_back_wall/depth", 1e-4), ("gauges/point/p_floor/pressure", 2.0)] {
        let (a, b) = (read(&gf, path), read(&cf, path));
        assert_eq!(a.len(), b.len());
        let worst = a.iter().zip(&b).filter(|(x, y)| x.is_finite() || y.is_finite()).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
        println!("{tag} {path}: max |GPU − CPU| = {worst:.3e}");
        assert!(worst < tol, "{path}: max difference {worst}");
        assert!(a.iter().zip(&b).all(|(x, y)| x.is_finite() == y.is_finite()), "{path}: NaN at the same samples");
    }
    // The last snapshot, by id (both files store particles in id order).
    let last = |f: &hdf5::File| {
        let names = f.group("snapshots").unwrap().member_names().unwrap();
        f.group(&format!("snapshots/{}", names.iter().max().unwrap())).unwrap()
    };
    let (gs, cs) = (last(&gf), last(&cf));
    assert_eq!(gs.dataset("id").unwrap().read_raw::<u32>().unwrap(), cs.dataset("id").unwrap().read_raw::<u32>().unwrap());
    let (gr, cr) = (gs.dataset("density").unwrap().read_raw::<f32>().unwrap(), cs.dataset("density").unwrap().read_raw::<f32>().unwrap());
    let worst = gr.iter().zip(&cr).map(|(a, b)| (a - b).abs()).fold(0.0f32, f32::max);
    println!("{tag} last snapshot: max |Δρ| = {worst:.3e} kg/m³");
    assert!(worst < 2e-2, "max |Δρ| = {worst} kg/m³");
    let (gx, cx) = (gs.dataset("position").unwrap().read_raw::<f64>().unwrap(), cs.dataset("position").unwrap().read_raw::<f64>().unwrap());
    let worst = gx.iter().zip(&cx).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    println!("{tag} last snapshot: max |Δx| = {worst:.3e} m");
    assert!(worst < 2e-6, "max |Δx| = {worst} m");
    let status = |f: &hdf5::File| f.attr("status").unwrap().read_scalar::<hdf5::types::VarLenUnicode>().unwrap().to_string();
    assert_eq!(status(&gf), "finished");
    let backend = |f: &hdf5::File| f.group("run").unwrap().attr("backend").unwrap().read_scalar::<hdf5::types::VarLenUnicode>().unwrap().to_string();
    assert_eq!(backend(&gf), g.backend);
    assert_eq!(backend(&cf), "cpu");
    let first = gf.group("snapshots/000000").unwrap();
    let (x0, kind) = (first.dataset("position").unwrap().read_raw::<f64>().unwrap(), first.dataset("kind").unwrap().read_raw::<u8>().unwrap());
    let moved =
        (0..kind.len()).filter(|&i| kind[i] == 1).map(|i| (0..3).map(|a| (gx[3 * i + a] - x0[3 * i + a]).powi(2)).sum::<f64>().sqrt()).fold(0.0, f64::max);
    let _ = std::fs::remove_dir_all(&gdir);
    let _ = std::fs::remove_dir_all(&cdir);
    moved
}

#[test]
fn dambreak_2d_on_the_gpu_writes_the_cpu_runs_file() {
    assert_eq!(gpu_matches_cpu(&dambreak_2d(""), "dambreak"), 0.0, "fixed walls stay");
}

/// The Verlet integrator on the GPU, against the CPU's file.
#[test]
fn a_verlet_case_on_the_gpu_writes_the_cpu_runs_file() {
    let mut c = dambreak_2d("");
    c.set_key("formulation.integrator", toml::Value::String("verlet".into()), "test").unwrap();
    assert_eq!(gpu_matches_cpu(&c, "verlet"), 0.0, "fixed walls stay");
}

/// The laminar + SPS viscosity (the SPS stress pass) on the GPU, against the CPU's file.
#[test]
fn a_laminar_sps_case_on_the_gpu_writes_the_cpu_runs_file() {
    let mut c = dambreak_2d("");
    c.set_key("formulation.viscosity", toml::Value::String("laminar_sps".into()), "test").unwrap();
    assert_eq!(gpu_matches_cpu(&c, "laminar"), 0.0, "fixed walls stay");
}

#[test]
fn a_swing_gate_moves_on_the_gpu_as_on_the_cpu() {
    // The Stolle gate's assumed opening (0.3 s) on a DBC gate 2 dp thick in front of the column,
    // hinged at its top and opening downstream.
    let gate = "\n[[obstacle]]\nname = \"gate\"\nmin = [0.146, 0.0, 0.0]\nmax = [0.1606, 0.0, 0.3]\n\
                motion = { type = \"rotation\", centre = [0.1533, 0.0, 0.3], axis = [0.0, -1.0, 0.0], file = \"data/stolle_swing_gate_T0.30s.csv\" }\n";
    let mut c = dambreak_2d(gate);
    c.set_t_end(0.05, "test").unwrap();
    let moved = gpu_matches_cpu(&c, "swing gate");
    println!("the gate's bottom moved {moved:.4} m");
    assert!(moved > 5e-3, "the gate moved {moved} m");
}

#[test]
fn particles_the_gpu_removes_are_counted_and_logged_with_their_reason() {
    // The column falls through a tank without a floor and leaves the domain at its bottom.
    let mut c = case("dambreak-2d.toml");
    c.set_dp(0.0073, "test").unwrap();
    c.set_t_end(0.15, "test").unwrap();
    c.set_key("wall[0].faces", toml::Value::Array(vec![toml::Value::String("left".into()), toml::Value::String("right".into())]), "test").unwrap();
    let domain: toml::Table = toml::from_str("min = [-0.05, 0.0, -0.05]\nmax = [0.65, 0.0, 0.5]").unwrap();
    c.set_key("domain", toml::Value::Table(domain), "test").unwrap();
    let dir = tmp("removed");
    let g = run_gpu(&c, &RunOptions { out_dir: dir.clone(), snapshots: false }, &mut |_| Control::Continue).unwrap_or_else(|e| panic!("{e}"));
    println!("removed by reason: {:?}", g.removed);
    assert!(g.removed[0] > 100, "removed out of the domain: {:?}", g.removed);
    assert_eq!(g.removed[1] + g.removed[2], 0, "{:?}", g.removed);
    let f = hdf5::File::open(&g.output).unwrap();
    let reasons = f.dataset("run/removed/reason").unwrap().read_raw::<u8>().unwrap();
    assert_eq!(reasons.len() as u64, g.removed[0]);
    assert!(reasons.iter().all(|&r| r == 1));
    let z = f.dataset("run/removed/position").unwrap().read_2d::<f64>().unwrap();
    assert!(z.column(2).iter().all(|&z| z < -0.05), "removed below the domain");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A box pushed along the floor by a 2D dam break, on both backends, with DBC and with mDBC body
/// particles (and DBC under the Verlet integrator, one body update per step): the GPU sums the box's fluid load per stage, the mirror's rapier world moves it, the
/// poses go back up (and turn the mDBC ghost vectors). Step counts within one of each other (the
/// backends round differently: the time steps, computed in f32, drift apart by an ulp now and
/// then, and 0.2 s of 1,720 steps may end a step apart), the box's path within
/// 0.4 % of the distance it is pushed (the samples' times differ by dt's f32 rounding), the peak
/// fluid force within 0.5 %, the impact force m·max|a_x| within 1 %.
#[test]
fn a_floating_body_moves_on_the_gpu_as_on_the_cpu() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/tiny-body-2d.toml");
    for (boundary, integrator) in [("dbc", "symplectic"), ("mdbc", "symplectic"), ("dbc", "verlet")] {
        let text = std::fs::read_to_string(&path).unwrap().replace("material = \"hdpe\"", &format!("material = \"hdpe\"\nboundary = \"{boundary}\""));
        let mut c = Case::from_text_in(&text, "tiny-body-2d.toml", path.parent().map(Path::to_path_buf)).unwrap();
        c.set_t_end(0.2, "test").unwrap();
        c.set_key("formulation.integrator", toml::Value::String(integrator.into()), "test").unwrap();
        let boundary = format!("{boundary} {integrator}");
        let (gdir, cdir) = (tmp(&format!("body-{boundary}-gpu").replace(' ', "-")), tmp(&format!("body-{boundary}-cpu").replace(' ', "-")));
        let g = run_gpu(&c, &RunOptions { out_dir: gdir.clone(), snapshots: false }, &mut |_| Control::Continue).unwrap_or_else(|e| panic!("{e}"));
        let s = run(&c, &RunOptions { out_dir: cdir.clone(), snapshots: false }, &mut |_| Control::Continue).unwrap();
        assert!(g.steps.abs_diff(s.steps) <= 1, "{boundary}: {} steps on the GPU, {} on the CPU", g.steps, s.steps);
        let (gf, cf) = (hdf5::File::open(&g.output).unwrap(), hdf5::File::open(&s.output).unwrap());
        let (xg, xc) = (read(&gf, "bodies/box/position"), read(&cf, "bodies/box/position"));
        assert_eq!(xg.len(), xc.len());
        let worst = xg.iter().zip(&xc).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        let moved = xc[xc.len() - 3] - xc[0];
        println!("{boundary} box: moved {moved:.4} m, max |GPU − CPU| = {worst:.3e} m");
        assert!(moved > 0.02, "{boundary}: the box was pushed {moved} m");
        assert!(worst < 4e-3 * moved, "{boundary}: the box's path differs by {worst} m");
        let (fg, fc) = (read(&gf, "bodies/box/fluid_force"), read(&cf, "bodies/box/fluid_force"));
        let peak = |f: &[f64]| f.chunks(3).map(|v| v[0]).fold(0.0, f64::max);
        let (pg, pc) = (peak(&fg), peak(&fc));
        println!("{boundary} peak fluid force x: GPU {pg:.4} N, CPU {pc:.4} N");
        assert!(pc > 0.1 && (pg / pc - 1.0).abs() < 5e-3, "{boundary}: peak fluid force {pg} vs {pc} N");
        let (ig, ic) = (g.bodies[0].impact_force_x, s.bodies[0].impact_force_x);
        println!("{boundary} impact force: GPU {ig:.3} N, CPU {ic:.3} N");
        assert!((ig / ic - 1.0).abs() < 1e-2, "{boundary}: impact force {ig} vs {ic} N");
        let _ = std::fs::remove_dir_all(&gdir);
        let _ = std::fs::remove_dir_all(&cdir);
    }
}

/// The gauges read on the GPU (kernel sums at the depth lines' samples and the probes, forces
/// summed on the GPU) against sph-core's gauges on the same state downloaded into the mirror:
/// depth, probes, a whole-tank force and a sensor patch, on DBC and mDBC walls. Measuring must
/// not change the run: a second GPU run that never measured takes the same steps to the same
/// bits.
#[test]
fn gauges_read_on_the_gpu_match_the_cpu_gauges_on_the_same_state() {
    use debris_sph::gpu_run::GpuStepper;
    use debris_sph::run::sample_gauges;
    let forces = "\n[[gauges.force]]\nname = \"F_tank\"\nobject = \"tank\"\n\
                  \n[[gauges.force]]\nname = \"F_patch\"\nobject = \"tank\"\nmin = [-0.1, -1.0, -0.1]\nmax = [0.02, 1.0, 0.06]\n";
    for (boundary, viscosity) in [("dbc", "artificial"), ("mdbc", "artificial"), ("dbc", "laminar_sps")] {
        let mut c = dambreak_2d(forces);
        c.set_key("formulation.boundary", toml::Value::String(boundary.into()), "test").unwrap();
        // Under laminar + SPS the viscous part of the wall force is the laminar term and the
        // fluid's SPS stress (each backend's own stress pass).
        c.set_key("formulation.viscosity", toml::Value::String(viscosity.into()), "test").unwrap();
        // The Stolle study's factor: the walls' α (or ν) differs from the fluid's, as in the
        // force sum.
        c.set_key("formulation.alpha_boundary_factor", toml::Value::Float(0.5), "test").unwrap();
        let stepper = |c: &Case| {
            let inputs = c.build_inputs().unwrap();
            let gpu = sph_gpu::GpuSimulation::new(inputs.params, inputs.particles, inputs.objects, inputs.rest).unwrap_or_else(|e| panic!("{e}"));
            let built = c.build().unwrap();
            (GpuStepper::new(gpu, &built.simulation).unwrap(), built)
        };
        let (mut g, mut built) = stepper(&c);
        let (mut quiet, mut quiet_mirror) = stepper(&c);
        let mut worst = [0.0f64; 6];
        for round in 0..3 {
            for _ in 0..60 {
                g.step(&mut built.simulation).unwrap();
                quiet.step(&mut quiet_mirror.simulation).unwrap();
            }
            let on_gpu = g.sample_gauges(&built.gauges, &built.simulation).unwrap();
            g.sync(&mut built.simulation).unwrap();
            built.simulation.refresh().unwrap();
            let on_cpu = sample_gauges(&built.simulation, &built.gauges);
            for (k, (gdef, (a, b))) in built.gauges.iter().zip(on_gpu.iter().zip(&on_cpu)).enumerate() {
                assert_eq!(a.len(), b.len());
                let scale = b.iter().map(|v| v.abs()).fold(0.0, f64::max).max(1e-12);
                let diff = a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
                println!("{boundary} {viscosity} round {round} {}: GPU {a:.6?}, CPU {b:.6?}", gdef.name);
                assert!(a.iter().zip(b).all(|(x, y)| x.is_finite() == y.is_finite()), "{}: {a:?} vs {b:?}", gdef.name);
                worst[k] = worst[k].max(diff / scale);
            }
        }
        println!("{boundary} {viscosity}: worst relative difference per gauge {:?}", worst.iter().map(|w| format!("{w:.2e}")).collect::<Vec<_>>());
        // Depths and probes: f32 sums against f64 ones (seen: 2.9e-7). Forces on DBC walls, whose
        // densities both sides read from the same state: f32 sums in another order (seen: 1e-7).
        // On mDBC walls each backend extrapolates the wall densities with its own mDBC pass
        // (f32 solves; the parity tests' bound), which moves the forces by up to 3.5e-4.
        for (k, gdef) in built.gauges.iter().enumerate() {
            let tol = match (gdef.name.starts_with("F_"), boundary) {
                (false, _) => 1e-5,
                (true, "dbc") => 1e-6,
                (true, _) => 2e-3,
            };
            assert!(worst[k] < tol, "{boundary} {viscosity} {}: relative difference {:.2e}", gdef.name, worst[k]);
        }
        // Measuring did not change the run (the next steps redo what it computed).
        for _ in 0..10 {
            g.step(&mut built.simulation).unwrap();
            quiet.step(&mut quiet_mirror.simulation).unwrap();
        }
        let (a, b) = (g.state().unwrap(), quiet.state().unwrap());
        assert_eq!(g.steps(), quiet.steps());
        assert!(a.pos == b.pos && a.vel == b.vel && a.id == b.id, "{boundary} {viscosity}: a run that measured differs from one that did not");
    }
}
